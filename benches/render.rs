//! Benchmark: off-screen frame time at 1280×720 of the default scene at 80 ms (software adapter here).

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use seatlab::render::{Camera, Msaa, RenderOptions, Renderer, View};
use seatlab::run::driver::frames_at;
use seatlab::scene::Scene;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("default scene");
    let frames = frames_at(&scene, &path, &[0.08]).expect("frames");
    let cam = Camera::fit(View::Side, &frames[0]);
    let opts = RenderOptions::default();
    let mut g = c.benchmark_group("render");
    g.sample_size(20);
    for (label, msaa) in [("auto", Msaa::Auto), ("msaa_x4", Msaa::X4)] {
        let renderer = Renderer::new_headless(msaa).expect("adapter");
        eprintln!("{label}: adapter {} (MSAA x{})", renderer.adapter(), renderer.samples());
        g.bench_function(format!("frame_1280x720_side_{label}"), |b| {
            b.iter(|| renderer.render(&frames[0], &cam, &opts).expect("render"))
        });
    }
    g.finish();
}

criterion_group!(render_benches, bench);
criterion_main!(render_benches);
