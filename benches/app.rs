//! Benchmarks: edit-to-updated-criteria latency on the default scene (the background
//! re-simulation an edit starts, until its criteria are shown), and the UI frame time (layout,
//! viewport render through its paint callback and egui's wgpu render of the window, read back)
//! while a run plays, in a 1500x900 headless harness; and the time per fresh set of criteria
//! while a field is dragged (edits at 60 Hz, the newest value re-run as each run finishes);
//! and the longest UI frame while a recording is written, opened and a video exported.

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
    // The longest UI frame over one cycle of the window's background work: record the run to
    // MCAP, open that recording, export the run's video. Two figures: the frame's own work on
    // the UI thread (`step`: input, layout, the session's polling; what could block the window,
    // target 100 ms) and the whole frame with egui's render through the software rasteriser and
    // the read-back (which shares the machine's cores with the worker). Each iteration's time is
    // that cycle's longest frame.
    let dir = std::env::temp_dir().join(format!("seatlab-bench-cycle-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let scene_path = dir.join("cycle.ron");
    let text = std::fs::read_to_string(&path).expect("default scene");
    std::fs::write(&scene_path, text).expect("scratch scene");
    h.state_mut().0.open_scene(&scene_path).expect("scratch scene opens");
    while h.state().0.busy() {
        h.step();
    }
    let rec = dir.join("cycle.mcap");
    g.sample_size(10);
    for (name, with_render) in
        [("longest_step_record_open_export_1500x900", false), ("longest_frame_record_open_export_1500x900", true)]
    {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    // One frame: its step (timed), then the render (timed when `with_render`).
                    let frame = |h: &mut egui_kittest::Harness<'_, (AppState, UiState)>| {
                        let start = std::time::Instant::now();
                        h.step();
                        let step = start.elapsed();
                        h.render().expect("the window renders");
                        if with_render { start.elapsed() } else { step }
                    };
                    let mut worst = [std::time::Duration::ZERO; 3];
                    h.state_mut().0.record_in_background(&rec);
                    worst[0] = frame(&mut h);
                    while h.state().0.busy() {
                        worst[0] = worst[0].max(frame(&mut h));
                    }
                    h.state_mut().0.open_recording_in_background(&rec);
                    worst[1] = frame(&mut h);
                    while h.state().0.busy() {
                        worst[1] = worst[1].max(frame(&mut h));
                    }
                    let (a, u) = h.state_mut();
                    u.export_video(a).expect("video export starts");
                    worst[2] = frame(&mut h);
                    while h.state().1.video_progress().is_some() {
                        worst[2] = worst[2].max(frame(&mut h));
                    }
                    if std::env::var_os("SEATLAB_BENCH_PHASES").is_some() {
                        eprintln!("{name}: recording {:?}, opening {:?}, exporting {:?}", worst[0], worst[1], worst[2]);
                    }
                    total += worst.into_iter().max().unwrap_or_default();
                }
                total
            })
        });
    }
    let _ = std::fs::remove_dir_all(&dir);
    g.finish();
}

criterion_group!(app_benches, benches);
criterion_main!(app_benches);
