#!/usr/bin/env python3
"""Fuzz targets until their coverage stops growing (docs/checks.md).

    python3 fuzz/run_until_stable.py DEADLINE_EPOCH WORKERS TARGET...

Runs the release builds of `cargo fuzz build --sanitizer none` on WORKERS processes, taking
TARGETs from a queue in order. A target stops when its edge coverage has not grown for PLATEAU
seconds after its corpus is loaded, after MAX_SECONDS, or at the deadline; no target starts with
less than PLATEAU seconds left; dict/TARGET.dict is the dictionary where it exists. New inputs
go to NEW/TARGET (merge them into `corpus/` with `-merge=1` afterwards), logs to NEW/TARGET.log,
the numbers of docs/checks.md's table to NEW/summary.json. Environment: FUZZ_NEW (NEW, default
/tmp/fuzz-new), FUZZ_PLATEAU (480 s), FUZZ_MAX_SECONDS (1200 s).
"""
import json, os, re, signal, subprocess, sys, threading, time

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.path.join(HERE, 'target/x86_64-unknown-linux-gnu/release')
NEW = os.environ.get('FUZZ_NEW', '/tmp/fuzz-new')
PLATEAU = int(os.environ.get('FUZZ_PLATEAU', 480))
MAX_SECONDS = int(os.environ.get('FUZZ_MAX_SECONDS', 1200))
LINE = re.compile(r'^#(\d+)\s+(\w+)\s+cov: (\d+) ft: \d+')


def fuzz(target, deadline):
    """One target until its stopping rule; returns its row of the table."""
    out = os.path.join(NEW, target)
    os.makedirs(out, exist_ok=True)
    dirs = [out] + [d for d in (os.path.join(HERE, 'corpus', target), os.path.join(HERE, 'regressions', target))
                    if os.path.isdir(d)]
    cmd = [os.path.join(BIN, target), '-max_len=4096', '-timeout=10', '-rss_limit_mb=2048',
           '-malloc_limit_mb=2048', '-print_final_stats=1', f'-artifact_prefix={out}-']
    dictionary = os.path.join(HERE, 'dict', target + '.dict')
    if os.path.isfile(dictionary):
        cmd.append(f'-dict={dictionary}')
    cmd += dirs
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors='replace')
    row = dict(target=target, execs=0, new=0, cov0=None, cov=None, stop=None)
    inited = last = None

    def watchdog():
        while p.poll() is None:
            now = time.time()
            if now >= deadline:
                row['stop'] = 'deadline'
            elif inited is not None and now - last >= PLATEAU:
                row['stop'] = 'plateau'
            elif inited is not None and now - inited >= MAX_SECONDS:
                row['stop'] = 'max_time'
            if row['stop']:
                p.send_signal(signal.SIGINT)
                return
            time.sleep(2)

    threading.Thread(target=watchdog, daemon=True).start()
    with open(out + '.log', 'w') as log:
        for line in p.stdout:
            log.write(line)
            m = LINE.match(line)
            if not m:
                continue
            now, kind, cov = time.time(), m[2], int(m[3])
            row['execs'] = int(m[1])
            if kind == 'INITED':
                inited = last = now
                row.update(cov0=cov, cov=cov)
            elif inited is not None:
                row['new'] += kind == 'NEW'
                if cov > row['cov']:
                    row['cov'], last = cov, now
    row['rc'] = p.wait()
    end = time.time()
    row['seconds'] = round(end - (inited or end))
    row['plateau_s'] = round(end - (last or end))
    return row


def main():
    deadline, workers, queue = float(sys.argv[1]), int(sys.argv[2]), sys.argv[3:]
    lock, rows = threading.Lock(), {}

    def worker():
        while True:
            with lock:
                if not queue or deadline - time.time() < PLATEAU:
                    return
                target = queue.pop(0)
            row = fuzz(target, deadline)
            with lock:
                rows[target] = row
                with open(os.path.join(NEW, 'summary.json'), 'w') as f:
                    json.dump(rows, f, indent=1)

    threads = [threading.Thread(target=worker) for _ in range(workers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print('not run:', ' '.join(queue) or 'none')


if __name__ == '__main__':
    main()
