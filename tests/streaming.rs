//! Runs stepped live in the session: they stream in blocks (frames and plots follow the solver's
//! front), a burst of edits cancels the runs it supersedes and leaves one finished run and no
//! threads, a drag re-runs at the pace runs finish, a what-if gives each criterion's change per
//! unit, and every streamed run is bit for bit the run `seatlab run` computes.

mod common;

use std::path::PathBuf;

use common::root;
use seatlab::criteria::ChannelTable;
use seatlab::run::driver::{self, TableObserver};
use seatlab::scene::Scene;
use seatlab::session::{AppState, Progress, simulate};

fn default_scene() -> (Scene, PathBuf) {
    let path = root().join("scenes/frontal_50m_3pt.ron");
    (Scene::load(&path).unwrap_or_else(|e| panic!("{e}")), path)
}

/// The channels as `seatlab run` computes them: settle with belts, drive the crash.
fn run_table(scene: &Scene, path: &std::path::Path) -> ChannelTable {
    let (mut w, _) = driver::settled(scene, path, |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let steps = driver::crash_steps(&w);
    let mut t = TableObserver::with_capacity(&w, steps);
    let d = driver::drive(&mut w, steps, &mut [&mut t]).unwrap_or_else(|e| panic!("{e}"));
    assert!(d.error.is_none());
    t.into_table(&w)
}

fn assert_same_bits(a: &ChannelTable, b: &ChannelTable, what: &str) {
    assert_eq!(a.names, b.names, "{what}: channel names");
    assert_eq!(a.columns.len(), b.columns.len());
    for (name, (x, y)) in a.names.iter().zip(a.columns.iter().zip(&b.columns)) {
        assert_eq!(x.len(), y.len(), "{what}: {name} length");
        assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()), "{what}: {name} differs");
    }
}

fn set_belt_scale(s: &mut Scene, v: f64) {
    s.belts[0].stiffness_scale = v;
}

#[test]
fn a_run_streams_in_blocks_and_ends_bit_identical_to_seatlab_run() {
    let (scene, path) = default_scene();
    let mut app = AppState::new(scene.clone(), path.clone());
    let (mut saw_settling, mut saw_partial, mut streamed_lengths) = (false, false, Vec::new());
    while app.busy() {
        app.poll();
        match app.progress {
            Progress::Settling(_) => saw_settling = true,
            Progress::Crash { front_s, duration_s } if front_s < duration_s => {
                if let Some(r) = app.result.as_ref().filter(|r| r.streaming) {
                    saw_partial = true;
                    assert!(r.report.is_none(), "no criteria before the run ends");
                    streamed_lengths.push(r.frames.len());
                }
            }
            _ => {}
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    app.wait();
    assert!(saw_settling, "settling progress shown");
    assert!(saw_partial, "frames shown before the run ended");
    assert!(streamed_lengths.windows(2).all(|w| w[0] <= w[1]), "the front only moves on");
    let r = app.result.as_ref().expect("finished run");
    assert!(!r.streaming && r.report.is_some());
    assert!(streamed_lengths.iter().all(|n| *n < r.frames.len()));
    let direct = run_table(&scene, &path);
    assert_same_bits(r.table.as_ref().expect("table"), &direct, "streamed vs run");
    // An edit that keeps the settling starts from the session's settled world: still the same bits.
    app.edit(|s| set_belt_scale(s, 1.2)).unwrap_or_else(|e| panic!("{e}"));
    app.wait();
    let mut edited = scene.clone();
    set_belt_scale(&mut edited, 1.2);
    assert_same_bits(
        app.result.as_ref().and_then(|r| r.table.as_ref()).expect("table"),
        &run_table(&edited, &path),
        "edited",
    );
}

#[test]
fn a_burst_of_twenty_edits_ends_with_one_finished_run_and_no_threads() {
    let (scene, path) = default_scene();
    let mut app = AppState::new(scene.clone(), path.clone());
    app.wait();
    assert_eq!(app.finished_runs(), 1);
    for k in 1..=20 {
        // A different settling each time (the backrest), so every run settles.
        app.edit(move |s| s.seat.iter_mut().for_each(|x| x.backrest_angle_deg = 20.0 + f64::from(k) * 0.2))
            .unwrap_or_else(|e| panic!("{e}"));
        app.poll();
        assert!(app.live_workers() <= 21);
    }
    app.wait();
    assert_eq!(app.finished_runs(), 2, "only the last edit's run finished");
    assert_eq!(app.live_workers(), 0, "superseded runs stopped, their threads ended");
    let mut last = scene.clone();
    last.seat.iter_mut().for_each(|x| x.backrest_angle_deg = 24.0);
    assert_eq!(app.scene, last);
    assert_same_bits(
        app.result.as_ref().and_then(|r| r.table.as_ref()).expect("table"),
        &run_table(&last, &path),
        "last edit",
    );
}

#[test]
fn a_drag_reruns_at_the_pace_runs_finish_and_is_one_undo_step() {
    let (scene, path) = default_scene();
    let mut app = AppState::new(scene.clone(), path.clone());
    app.wait();
    let before = app.finished_runs();
    app.begin_drag();
    let start = std::time::Instant::now();
    let mut v = 1.0;
    // Edits at 60 Hz for 1.5 s: each run finishes and the newest value runs next.
    while start.elapsed().as_secs_f64() < 1.5 {
        v += 0.01;
        let value = v;
        app.edit(move |s| set_belt_scale(s, value)).unwrap_or_else(|e| panic!("{e}"));
        app.poll();
        std::thread::sleep(std::time::Duration::from_millis(16));
    }
    let during = app.finished_runs() - before;
    app.end_drag();
    app.wait();
    assert!(during >= 2, "{during} runs finished during a 1.5 s drag");
    let mut last = scene.clone();
    set_belt_scale(&mut last, v);
    assert_eq!(app.scene, last);
    assert_same_bits(
        app.result.as_ref().and_then(|r| r.table.as_ref()).expect("table"),
        &run_table(&last, &path),
        "drag end",
    );
    app.undo();
    assert_eq!(app.scene, scene, "the whole drag is one undo step");
    app.wait();
}

#[test]
fn what_if_gives_each_criterion_change_per_unit_by_central_difference() {
    let (scene, path) = default_scene();
    let mut app = AppState::new(scene.clone(), path.clone());
    app.wait();
    app.what_if("bs0", "belt stiffness scale [-]", 1.0, std::sync::Arc::new(set_belt_scale));
    while !app.what_if.as_ref().is_some_and(seatlab::session::what_if::WhatIf::done) {
        app.poll();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let w = app.what_if.as_ref().expect("what-if");
    let delta = w.delta;
    assert!((delta - 0.1).abs() < 1e-12, "1 % of 1.0 is under the 0.1 floor: δ = {delta}");
    let sens = w.sensitivities();
    let run_at = |v: f64| {
        let mut s = scene.clone();
        set_belt_scale(&mut s, v);
        simulate(&s, &path).report.expect("criteria")
    };
    let (lo, hi) = (run_at(1.0 - delta), run_at(1.0 + delta));
    let hic = sens.iter().find(|x| x.criterion == "hic15").expect("hic15 row");
    let (a, b) = (
        lo.rows.iter().find(|r| r.criterion == "hic15").expect("hic15").value,
        hi.rows.iter().find(|r| r.criterion == "hic15").expect("hic15").value,
    );
    assert_eq!(hic.per_unit.to_bits(), ((b - a) / (2.0 * delta)).to_bits());
    assert!(sens.len() > 10, "{} rows", sens.len());
}

#[test]
fn moving_a_headrest_the_head_stays_clear_of_skips_the_settling_and_keeps_the_bits() {
    let path = root().join("scenes/rear_50m_headrest.ron");
    let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    scene.simulation.duration_ms = 90.0;
    let mut app = AppState::new(scene.clone(), path.clone());
    app.wait();
    let set = |s: &mut Scene| {
        if let Some(h) = s.seat.as_mut().and_then(|s| s.headrest.as_mut()) {
            (h.backset_mm, h.tilt_deg) = (65.0, 5.0);
        }
    };
    app.edit(set).unwrap_or_else(|e| panic!("{e}"));
    let mut saw_settling = false;
    while app.busy() {
        app.poll();
        // A run starts showing Settling(0); settling itself reports its fraction done.
        saw_settling |= matches!(app.progress, Progress::Settling(f) if f > 0.0);
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    app.wait();
    assert!(!saw_settling, "the head never reached either headrest: the settled world is reused");
    let mut edited = scene.clone();
    set(&mut edited);
    assert_same_bits(
        app.result.as_ref().and_then(|r| r.table.as_ref()).expect("table"),
        &run_table(&edited, &path),
        "reused settling vs its own",
    );
}
