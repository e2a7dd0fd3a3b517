//! Every shipped scene loads, validates and runs; the default scene's belt channels show the
//! retractor lock, the pretension and the load-limiter plateau.

mod common;

use common::{column, rel, root, run};
use seatlab::scene::Scene;

#[test]
fn every_scene_in_scenes_runs_its_first_40_ms() {
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("scenes")).expect("scenes/") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        scene.simulation.duration_ms = 40.0;
        let (names, _, rows) = run(&scene);
        assert_eq!(rows.len(), 400, "{}", path.display());
        assert!(names.iter().any(|n| n.starts_with("belt.")), "{} has a belt", path.display());
        count += 1;
    }
    assert!(count >= 7, "{count} scenes");
}

#[test]
fn default_scene_shows_lock_pretension_and_load_limiter_plateau() {
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let (names, times, rows) = run(&scene);
    let state = column(&names, &rows, "belt.belt.retractor_state");
    let tension = column(&names, &rows, "belt.belt.retractor.tension");
    let stroke = column(&names, &rows, "belt.belt.pretensioner_stroke");
    let first = |code: f64| state.iter().position(|&s| s == code).map(|k| times[k]);
    let (locked, pretension, limiting) = (first(1.0), first(3.0), first(2.0));
    // Vehicle-sensitive lock at 0.45 g (half-sine 35.6 g peak: 0.45 g at 0.28 ms) + 5 ms delay.
    let lock_t = locked.expect("retractor locks");
    assert!((lock_t - 0.00528).abs() < 2e-4, "locked at {lock_t} s");
    let pt = pretension.expect("pretensioner fires");
    assert!((pt - 0.010).abs() < 1.5e-4, "fired at {pt} s");
    let ll = limiting.expect("load limiter engages");
    assert!(ll > pt, "limiting after the pretension");
    let max_stroke = stroke.iter().copied().fold(0.0, f64::max);
    assert!(max_stroke > 0.005 && max_stroke <= 0.080 + 1e-9, "pretensioner stroke {max_stroke} m");
    for k in (0..rows.len()).filter(|&k| state[k] == 2.0).skip(1) {
        assert!(rel(tension[k], 4000.0) < 0.02, "plateau at t = {}: {} N", times[k], tension[k]);
    }
}

#[test]
fn every_channel_names_its_unit_as_the_sensors_write_it() {
    for name in ["frontal_50m_3pt_airbag.ron", "seed002_suspension_belt_on_seat.ron", "rear_bench_2x50m.ron"] {
        let path = common::root().join("scenes").join(name);
        let scene = seatlab::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let w = seatlab::sim::World::new(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
        for c in w.channels() {
            assert_eq!(seatlab::channels::unit_of(&c.name), c.unit, "{name}: {}", c.name);
        }
    }
}
