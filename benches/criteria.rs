//! Benchmarks: HIC36 of a 1 s, 10 kHz channel, and the full criteria report of the default scene.

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use seatlab::criteria::{ChannelTable, Dummy, Impact, LimitSets, evaluate, hic::hic};
use seatlab::scene::Scene;
use seatlab::sim::World;

fn default_table() -> ChannelTable {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("default scene");
    let mut w = World::new(&scene, &path).expect("world");
    w.settle(|_| {}).expect("settles");
    let n = w.channels().len();
    let mut columns = vec![Vec::new(); n];
    let steps = (w.duration_s() / w.dt_s()).round() as usize;
    for _ in 0..steps {
        w.step().expect("step");
        for (c, &v) in columns.iter_mut().zip(w.sample()) {
            c.push(v);
        }
    }
    ChannelTable { dt_s: w.dt_s(), t0_s: 0.0, names: w.channels().iter().map(|c| c.name.clone()).collect(), columns }
}

fn benches(c: &mut Criterion) {
    let dt = 1e-4;
    // A 1 s record: a 70 ms half-sine head pulse with two later secondary impacts and noise.
    let a: Vec<f64> = (0..10_000)
        .map(|i| {
            let t = i as f64 * dt;
            let pulse = |t0: f64, w: f64, amp: f64| {
                if (t0..t0 + w).contains(&t) { amp * (std::f64::consts::PI * (t - t0) / w).sin() } else { 0.0 }
            };
            pulse(0.02, 0.07, 55.0)
                + pulse(0.4, 0.012, 80.0)
                + pulse(0.7, 0.03, 30.0)
                + 2.0 * (i as f64 * 0.37).sin().abs()
        })
        .collect();
    c.bench_function("hic36_1s_10kHz", |b| b.iter(|| hic(std::hint::black_box(&a), dt, 0.0, 0.036)));
    let table = default_table();
    let limits = LimitSets::shipped();
    c.bench_function("criteria_report_default_scene", |b| {
        b.iter(|| evaluate(std::hint::black_box(&table), Dummy::M50, Impact::Frontal, &limits))
    });
}

criterion_group!(criteria_benches, benches);
criterion_main!(criteria_benches);
