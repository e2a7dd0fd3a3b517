//! Benchmark: seed 004's whole study (both tables, 96 runs of two occupants) with 1 and 2 threads.

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use seatlab::sweep::{Plan, SweepOptions, run_sweep};

fn seed004(c: &mut Criterion) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/studies/seed004_all.sweep.ron");
    let plan = Plan::load(&file).expect("seed 004 sweep");
    let mut g = c.benchmark_group("sweep_seed004_96_runs");
    g.sample_size(10).measurement_time(Duration::from_secs(120));
    for threads in [1, 2] {
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| {
                let opts = SweepOptions { threads, ..SweepOptions::default() };
                let t = run_sweep(&plan, &opts, |_, _| {}).expect("sweep");
                assert_eq!(t.rows.len(), 96);
                t
            });
        });
    }
    g.finish();
}

criterion_group!(benches, seed004);
criterion_main!(benches);
