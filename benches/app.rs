//! Benchmarks: edit-to-updated-criteria latency on the default scene (the background
//! re-simulation an edit starts, until its criteria are shown), and the UI frame time (layout,
//! viewport render through its paint callback and egui's wgpu render of the window, read back)
//! while a run plays, in a 1500x900 headless harness; and the time per fresh set of criteria
//! while a field is dragged (edits at 60 Hz, the newest value re-run as each run finishes).

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use seatlab::render::Msaa;
use seatlab::scene::Scene;
use seatlab::ui::{AppState, UiState, draw, install_viewport};

fn app() -> AppState {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("default scene");
    let mut a = AppState::new(scene, path);
    a.wait();
    a
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("app");
    g.sample_size(10);
    // What streaming costs: the same run in one go, and streamed in blocks to a receiver.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("default scene");
    g.bench_function("simulate_default_scene_in_one_go", |b| b.iter(|| seatlab::session::simulate(&scene, &path)));
    g.bench_function("simulate_default_scene_streamed", |b| {
        b.iter(|| {
            let (tx, rx) = std::sync::mpsc::channel();
            let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let r = seatlab::session::stream::simulate_streaming(&scene, &path, &cancel, Some(&tx), None);
            drop(tx);
            (r, rx.iter().count())
        })
    });
    let mut a = app();
    let mut flip = false;
    g.bench_function("edit_headrest_backset_to_criteria", |b| {
        b.iter(|| {
            flip = !flip;
            let backset = if flip { 70.0 } else { 60.0 };
            a.edit(|s| {
                if let Some(h) = s.seat.as_mut().and_then(|s| s.headrest.as_mut()) {
                    h.backset_mm = backset;
                }
            })
            .expect("valid edit");
            a.wait();
            assert!(a.result.as_ref().is_some_and(|r| r.report.is_some()));
        })
    });
    // A drag: edits of the belt stiffness scale every 16 ms; one iteration is the wall time
    // until one more run has finished (fresh criteria); its inverse is criteria sets per second.
    let mut value = 1.0;
    a.begin_drag();
    g.bench_function("drag_belt_stiffness_time_per_fresh_criteria", |b| {
        b.iter_custom(|iters| {
            let start = std::time::Instant::now();
            for _ in 0..iters {
                let target = a.finished_runs() + 1;
                while a.finished_runs() < target {
                    value = if value > 1.5 { 1.0 } else { value + 0.01 };
                    let v = value;
                    a.edit(move |s| s.belts[0].stiffness_scale = v).expect("valid edit");
                    a.poll();
                    std::thread::sleep(std::time::Duration::from_millis(16));
                    a.poll();
                }
            }
            start.elapsed()
        })
    });
    a.end_drag();
    a.wait();
    g.finish();

    let mut state = (app(), UiState::default());
    state.0.playing = true;
    state.0.speed = 0.05;
    // The viewport draws through its paint callback on the harness's device, as in the window.
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    install_viewport(&rs, Msaa::Auto, &mut state.1.viewport);
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1500.0, 900.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, s: &mut (AppState, UiState)| draw(ui, &mut s.0, &mut s.1), state);
    h.step();
    let mut g = c.benchmark_group("app_ui");
    g.sample_size(30);
    g.bench_function("frame_while_playing_1500x900", |b| {
        b.iter(|| {
            // Advance the run by one frame (1 ms) per UI frame so every frame re-renders.
            let t = h.state().0.time_s;
            h.state_mut().0.time_s = if t > 0.149 { 0.0 } else { t + 0.001 };
            h.step();
            h.render().expect("the window renders");
        })
    });
    // The frame in which a recording starts (the UI only starts it; the run and the file are
    // written on a worker), and the frames while it is written.
    let out = std::env::temp_dir().join(format!("seatlab-bench-{}.mcap", std::process::id()));
    g.bench_function("frame_while_recording_1500x900", |b| {
        b.iter_custom(|iters| {
            let mut timed = std::time::Duration::ZERO;
            for _ in 0..iters {
                h.state_mut().0.record_in_background(&out);
                let start = std::time::Instant::now();
                h.step();
                h.render().expect("the window renders");
                timed += start.elapsed();
                while h.state().0.busy() {
                    h.step();
                }
            }
            timed
        })
    });
    let _ = std::fs::remove_file(&out);
    g.finish();
}

criterion_group!(app_benches, benches);
criterion_main!(app_benches);
