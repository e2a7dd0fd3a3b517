//! The seat suspension (seed 002): hand calculations of a mass on the suspended seat, the
//! servo preload, belt loads through the guide, moving seat plates in frames and recordings.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use common::{column, rel, root, run, scene};
use seatlab::record::Recording;
use seatlab::run::{RunOptions, run_scene};
use seatlab::scene::Scene;
use seatlab::sim::World;

const G: f64 = 9.81;
const BALL_KG: f64 = 50.0;
const SEAT_KG: f64 = 10.0;

/// A 50 kg ball resting on a flat, stiff cushion of a seat on a vertical suspension (no occupant,
/// no pulse, no settling): the seat is released at its design position with no preload.
fn ball_on_suspended_seat(k: f64, c: f64, stroke_down_mm: f64, stop_k: f64) -> String {
    format!(
        r#"(
    name: "suspension",
    seat: Some((
        bight_mm: (0.0, 300.0), cushion_angle_deg: 0.0, cushion_length_mm: 400.0, width_mm: 400.0,
        backrest_angle_deg: 30.0, backrest_height_mm: 500.0,
        cushion_law: Linear(stiffness_n_per_m: 5.0e6, damping_n_s_per_m: 0.0),
        backrest_law: Linear(stiffness_n_per_m: 5.0e6, damping_n_s_per_m: 0.0),
        foam_thickness_mm: 100.0,
        suspension: Some((
            seat_mass_kg: {SEAT_KG}, stiffness_n_per_m: {k}, damping_n_s_per_m: {c}, preload_n: Some(0.0),
            stroke_mm: ({stroke_down_mm}, 100.0), stop_stiffness_n_per_m: {stop_k},
        )),
    )),
    rigid_bodies: [(name: "ball", mass_kg: {BALL_KG}, semi_axes_mm: (100.0, 100.0, 100.0),
                    position_mm: (200.0, 0.0, 400.0))],
    pulse: (shape: None),
    simulation: (
        dt_ms: 0.1, duration_ms: 500.0, gravity_m_per_s2: {G},
        settling: (enabled: false, dt_ms: 0.1, kinetic_energy_threshold_j: 1e-7,
                   min_duration_ms: 100.0, max_duration_ms: 5000.0),
    ),
)"#
    )
}

/// First local minimum of `x`: (index, value).
fn first_minimum(x: &[f64]) -> (usize, f64) {
    let i = (1..x.len() - 1).find(|&i| x[i] <= x[i - 1] && x[i] < x[i + 1]).unwrap_or(0);
    (i, x[i])
}

#[test]
fn undamped_seat_and_load_drop_to_twice_the_static_sag_at_half_a_period() {
    let k = 2.0e4;
    let (names, times, rows) = run(&scene(&ball_on_suspended_seat(k, 0.0, 100.0, 1.0e6)));
    let s = column(&names, &rows, "seat.suspension.disp");
    let m = BALL_KG + SEAT_KG;
    let sag = m * G / k;
    let (i, s_min) = first_minimum(&s);
    assert!(rel(s_min, -2.0 * sag) < 0.01, "lowest seat {s_min} m vs -2(M+m)g/k {}", -2.0 * sag);
    let half_period = PI * (m / k).sqrt();
    assert!(rel(times[i], half_period) < 0.01, "lowest at {} s vs π√((M+m)/k) {half_period} s", times[i]);
    // The ball rides on the seat: its centre follows the seat within the cushion's sag.
    let z = column(&names, &rows, "ball.pos.vehicle.z");
    assert!((z[i] - (0.4 + s_min)).abs() < 1e-3, "ball {} vs seat {}", z[i], 0.4 + s_min);
    // Spring force at the bottom, k·2δ, and the ball's weight on the cushion at rest.
    let f = column(&names, &rows, "seat.suspension.force");
    assert!(rel(f[i], 2.0 * m * G) < 0.01, "spring force {} vs 2(M+m)g {}", f[i], 2.0 * m * G);
}

#[test]
fn damped_seat_overshoots_by_the_damping_ratio() {
    let k = 2.0e4;
    let m = BALL_KG + SEAT_KG;
    let zeta: f64 = 0.1;
    let c = 2.0 * zeta * (k * m).sqrt();
    let (names, _, rows) = run(&scene(&ball_on_suspended_seat(k, c, 100.0, 1.0e6)));
    let s = column(&names, &rows, "seat.suspension.disp");
    let sag = m * G / k;
    let (i, s_min) = first_minimum(&s);
    let decrement = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
    let expected = -sag * (1.0 + decrement);
    assert!(rel(s_min, expected) < 0.01, "first minimum {s_min} m vs {expected} m");
    // The next maximum, half a damped period later: −δ(1 − e^(−2ζπ/√(1−ζ²))).
    let back: Vec<f64> = s[i..].iter().map(|x| -x).collect();
    let (_, s_max) = first_minimum(&back);
    let expected = -sag * (1.0 - decrement * decrement);
    assert!(rel(-s_max, expected) < 0.02, "first maximum {} m vs {expected} m", -s_max);
}

#[test]
fn bump_stop_takes_the_energy_beyond_the_stroke() {
    let (k, k_stop, stroke) = (2.0e4, 2.0e5, 0.03);
    let (names, _, rows) = run(&scene(&ball_on_suspended_seat(k, 0.0, stroke * 1e3, k_stop)));
    let s = column(&names, &rows, "seat.suspension.disp");
    let w = (BALL_KG + SEAT_KG) * G;
    // W d = k d²/2 + k_s (d − stroke)²/2  →  (k + k_s) d² − 2 (W + k_s stroke) d + k_s stroke² = 0.
    let (a, b, cc) = (k + k_stop, -2.0 * (w + k_stop * stroke), k_stop * stroke * stroke);
    let d = (-b + (b * b - 4.0 * a * cc).sqrt()) / (2.0 * a);
    let (_, s_min) = first_minimum(&s);
    assert!(d > stroke && rel(-s_min, d) < 0.01, "lowest {s_min} m vs energy balance {} m", -d);
}

fn seed002(name: &str) -> (std::path::PathBuf, Scene) {
    let path = root().join("scenes").join(name);
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (path, scene)
}

#[test]
fn servo_preload_holds_the_settled_occupant_at_the_design_height() {
    let (_, mut s) = seed002("seed002_suspension_belt_on_seat.ron");
    s.pulse.shape = seatlab::scene::PulseShape::None;
    s.simulation.duration_ms = 100.0;
    let (names, _, rows) = run(&s);
    let disp = column(&names, &rows, "seat.suspension.disp");
    let worst = disp.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(worst < 1e-3, "the seat moves {worst} m with no pulse");
    // The preload carries the seat and the occupant's share: about the occupant's weight less feet.
    let f = column(&names, &rows, "seat.suspension.force");
    assert!(f[0] > 400.0 && f[0] < 1000.0, "preload {} N", f[0]);
}

#[test]
fn belt_on_the_seat_loads_the_guide_belt_on_the_vehicle_loads_the_spring() {
    let peak = |name: &str, ch: &str| {
        let (_, mut s) = seed002(name);
        s.simulation.duration_ms = 150.0;
        let (names, _, rows) = run(&s);
        column(&names, &rows, ch).iter().fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let guide_seat = peak("seed002_suspension_belt_on_seat.ron", "seat.guide.force.res");
    let guide_vehicle = peak("seed002_suspension_belt_on_vehicle.ron", "seat.guide.force.res");
    assert!(guide_seat > 1.5 * guide_vehicle, "guide: belt on seat {guide_seat} N, on vehicle {guide_vehicle} N");
    let load_seat = peak("seed002_suspension_belt_on_seat.ron", "contact.cushion.total.vehicle.z");
    let load_vehicle = peak("seed002_suspension_belt_on_vehicle.ron", "contact.cushion.total.vehicle.z");
    assert!(load_vehicle > load_seat, "cushion: belt on vehicle {load_vehicle} N, on seat {load_seat} N");
}

#[test]
fn seat_plates_move_in_live_frames_and_in_the_recording() {
    let (path, mut scene) = seed002("seed002_suspension_belt_on_seat.ron");
    scene.simulation.duration_ms = 150.0;
    let dir = std::env::temp_dir().join(format!("seatlab-suspension-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let mcap = dir.join("run.mcap");
    let opts = RunOptions { record: Some(&mcap), ..RunOptions::default() };
    run_scene(&scene, &path, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let rec = Recording::open(&mcap).unwrap_or_else(|e| panic!("{e}"));
    assert!(rec.statics().seat_moves);

    let mut w = World::new(&scene, Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let design_z = |f: &seatlab::frame::Frame, name: &str| {
        f.plates.iter().find(|p| p.name == name).map(|p| p.center_m[2]).unwrap_or(f32::NAN)
    };
    let f0 = w.frame();
    let (cushion0, floor0) = (design_z(&f0, "cushion"), design_z(&f0, "floor"));
    let mut moved = 0;
    for k in 0..1500 {
        if k % 100 == 0 {
            let live = w.frame();
            let s = w.seat_offset_m().z as f32;
            assert!((design_z(&live, "cushion") - (cushion0 + s)).abs() < 1e-6, "step {k}: cushion not on the seat");
            assert_eq!(design_z(&live, "floor"), floor0, "the floor stays put");
            let replayed = rec.frame_at(k as f64 * rec.dt_s()).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(replayed, live, "step {k}: replayed frame differs from the live one");
            moved += usize::from(s.abs() > 0.01);
        }
        w.step().unwrap_or_else(|e| panic!("{e}"));
    }
    assert!(moved >= 3, "the seat moved more than 10 mm at only {moved} of 15 frames");
}

#[test]
fn bad_suspension_values_name_the_field() {
    let text = ball_on_suspended_seat(2.0e4, 0.0, 100.0, 1.0e6).replace("seat_mass_kg: 10", "seat_mass_kg: 0");
    let e = Scene::from_ron_str(&text, Path::new("s.ron")).expect_err("zero seat mass").to_string();
    assert!(e.contains("s.ron") && e.contains("seat.suspension.seat_mass_kg") && e.contains("(0, 500]"), "{e}");
    let text = ball_on_suspended_seat(2.0e4, 0.0, 100.0, 1.0e6).replace("stroke_mm: (100", "stroke_mm: (-5");
    let e = Scene::from_ron_str(&text, Path::new("s.ron")).expect_err("negative stroke").to_string();
    assert!(e.contains("seat.suspension.stroke_mm.0") && e.contains("[0, 500]"), "{e}");
}

#[test]
fn an_unstable_seat_stops_with_a_message_naming_time_and_seat() {
    // A 1 g seat on a 1e8 N/m bump stop at 0.2 ms steps (the largest allowed): ω·dt = 63, far
    // past stability.
    let text = ball_on_suspended_seat(2.0e4, 0.0, 0.0, 1.0e8)
        .replace("seat_mass_kg: 10", "seat_mass_kg: 0.001")
        .replace("dt_ms: 0.1, duration_ms", "dt_ms: 0.2, duration_ms");
    let s = scene(&text);
    let mut w = World::new(&s, Path::new("s.ron")).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let err = (0..500).find_map(|_| w.step().err()).map(|e| e.to_string()).unwrap_or_default();
    assert!(err.contains("seat") && err.contains("t = "), "{err}");
}
