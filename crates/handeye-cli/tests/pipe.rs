//! `handeye paper | head -1`: a closed stdout ends the command quietly with exit code 0 (as
//! ripgrep does), not with a panic.

use std::process::{Command, Stdio};

#[test]
fn closed_stdout_exits_quietly() {
    // The read end is closed before the command starts, so its first write meets a broken pipe.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_handeye"))
        .arg("paper")
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(stderr.is_empty(), "stderr: {stderr}");
}
