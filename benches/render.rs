//! Benchmark: off-screen frame time at 1280×720 of the default scene at 80 ms (software adapter here), with and without supersampling, and a print-resolution figure.

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use seatlab::render::{Camera, FigureText, Msaa, RenderOptions, Renderer, Supersample, View};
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
    for (label, msaa, supersample) in [
        ("no_aa", Msaa::Off, Supersample::Off),
        ("auto", Msaa::Auto, Supersample::Auto),
        ("ssaa_x2", Msaa::Off, Supersample::X(2)),
        ("msaa_x4", Msaa::X4, Supersample::Off),
    ] {
        let renderer = Renderer::new_headless(msaa).expect("adapter");
        let opts = RenderOptions { supersample, ..opts.clone() };
        eprintln!(
            "{label}: adapter {} (MSAA x{}, supersampling x{})",
            renderer.adapter(),
            renderer.samples(),
            supersample.factor(renderer.samples())
        );
        g.bench_function(format!("frame_1280x720_side_{label}"), |b| {
            b.iter(|| renderer.render(&frames[0], &cam, &opts).expect("render"))
        });
    }
    let renderer = Renderer::new_headless(Msaa::Auto).expect("adapter");
    let figure = RenderOptions {
        width: 2400,
        height: 1600,
        figure: Some(FigureText { title: scene.name.clone(), ghost: None }),
        ..opts.clone()
    };
    g.bench_function("figure_2400x1600_side_auto", |b| {
        b.iter(|| renderer.render(&frames[0], &cam, &figure).expect("render"))
    });
    g.finish();
}

criterion_group!(render_benches, bench);
criterion_main!(render_benches);
