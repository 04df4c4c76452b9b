//! Station planning on the UR5e test cell (`tests/common/plan_cell.rs`): the choice of 8 and of
//! 30 stations from the information of 1000 feasible candidates (greedy and exchanges), and the
//! whole plan of 8 and of 30 stations with the drawing of the 1000 candidates (inverse
//! kinematics) and the 50 random plans compared with. One thread: nothing in planning is
//! parallel. `cargo bench -p handeye --bench plan`.

use criterion::{Criterion, criterion_group, criterion_main};
use handeye::motion::Setup;
use handeye::plan::{Information, PlanOptions, choose, feasible_candidates, plan};

#[path = "../tests/common/plan_cell.rs"]
mod plan_cell;

fn planning(c: &mut Criterion) {
    let cell = plan_cell::cell(Setup::EyeInHand);
    let options = PlanOptions {
        stations: 8,
        ..PlanOptions::default()
    };
    let candidates = feasible_candidates(&cell, &options).unwrap();
    let info = Information::new(&options.noise, options.tolerance_deg, options.tolerance_mm);
    let blocks: Vec<_> = candidates
        .stations
        .iter()
        .map(|s| info.station(&cell, s).unwrap())
        .collect();
    eprintln!("{} feasible candidates from {} views", blocks.len(), candidates.tried);
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    for n in [8, 30] {
        group.bench_function(format!("choose {n} of {} candidates", blocks.len()), |b| {
            b.iter(|| choose(&info, &blocks, n).unwrap())
        });
    }
    for n in [8, 30] {
        let options = PlanOptions {
            stations: n,
            ..options.clone()
        };
        group.bench_function(format!("whole plan, {n} stations, 1000 candidates drawn (IK)"), |b| {
            b.iter(|| plan(&cell, &options).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, planning);
criterion_main!(benches);
