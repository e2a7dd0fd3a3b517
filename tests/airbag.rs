//! The uniform-pressure airbag against closed forms: adiabatic compression, mass balance, orifice flow, a sphere dropped on a bag, the crash sensor; and the passenger-airbag scene end to end.

mod common;

use common::{column, rel, root, run, scene};
use std::f64::consts::PI;

const P_AMBIENT: f64 = 101_325.0;
const GAMMA: f64 = 1040.0 / 743.0;
const R_GAS: f64 = 1040.0 - 743.0;

/// A bag with its axis up, mounted on the floor, fully unfolded at firing (t = 0), with
/// `vents` and `extra` (bodies); the inflator gives `flow` kg/s for 20 ms at 600 K.
fn bag_scene(flow: f64, vents: &str, leak: f64, extra: &str, trigger: &str, pulse: &str, duration_ms: f64) -> String {
    format!(
        r#"(
    name: "bag",
    {extra}
    airbags: [(
        name: "bag",
        mount_mm: (0.0, 0.0, 0.0),
        direction: (0.0, 0.0, 1.0),
        semi_axes_mm: (150.0, 300.0, 300.0),
        trigger: {trigger},
        deploy_ms: 0.0,
        inflator: (mass_flow_ms_kg_per_s: [(0.0, {flow}), (20.0, {flow})], temperature_ms_k: [(0.0, 600.0)]),
        vents: [{vents}],
        fabric: (leak_mm2_per_m2: {leak}),
    )],
    pulse: (direction: (1.0, 0.0, 0.0), shape: {pulse}),
    simulation: (
        dt_ms: 0.1,
        duration_ms: {duration_ms},
        gravity_m_per_s2: 9.81,
        settling: (enabled: false, dt_ms: 0.1, kinetic_energy_threshold_j: 1e-7,
                   min_duration_ms: 100.0, max_duration_ms: 5000.0),
    ),
)"#
    )
}

/// A 60 kg sphere of radius 150 mm released 100 mm above the top of the bag.
const SPHERE: &str = r#"rigid_bodies: [(name: "ball", mass_kg: 60.0, semi_axes_mm: (150.0, 150.0, 150.0),
    position_mm: (0.0, 0.0, 550.0))],"#;

#[test]
fn closed_bag_compressed_by_a_dropped_sphere_keeps_p_v_gamma_and_stops_where_the_pressure_says() {
    let text = bag_scene(2.0, "", 0.0, SPHERE, "Time(0.0)", "None", 300.0);
    let (names, times, rows) = run(&scene(&text));
    let p: Vec<f64> = column(&names, &rows, "airbag.bag.pressure").iter().map(|g| g + P_AMBIENT).collect();
    let v = column(&names, &rows, "airbag.bag.volume");
    let force = column(&names, &rows, "airbag.bag.force.ball");
    let z = column(&names, &rows, "ball.pos.vehicle.z");
    let first = force.iter().position(|f| *f > 0.0).expect("the ball meets the bag");
    assert!(times[first] > 0.1, "the ball lands after the inflator stops (t = {})", times[first]);
    // Closed and no inflow after 20 ms: p V^γ is constant through the compression.
    let k0 = first - 1;
    let invariant = p[k0] * v[k0].powf(GAMMA);
    let deepest = (first..z.len()).min_by(|&a, &b| z[a].total_cmp(&z[b])).unwrap_or(first);
    assert!(v[deepest] < 0.97 * v[k0], "the bag is compressed by {:.1} %", 100.0 * (1.0 - v[deepest] / v[k0]));
    for k in first..z.len() {
        let drift = rel(p[k] * v[k].powf(GAMMA), invariant);
        assert!(drift < 0.01, "t = {:.4}: p V^γ off by {:.3} %", times[k], 100.0 * drift);
    }
    // Where it stops: m g (h + δ) = ∫ (p − p_a) dΔV over the sphere's cap ΔV = π(Rδ² − δ³/3),
    // p = p0 (V0 / (V0 − ΔV))^γ.
    let (m, r, h) = (60.0, 0.15, 0.1);
    let (p0, v0) = (p[k0], v[k0]);
    let work = |d: f64| {
        let dv = PI * (r * d * d - d * d * d / 3.0);
        p0 * v0 / (GAMMA - 1.0) * ((v0 / (v0 - dv)).powf(GAMMA - 1.0) - 1.0) - P_AMBIENT * dv
    };
    let (mut lo, mut hi) = (0.0, r);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if work(mid) < m * 9.81 * (h + mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let predicted = lo;
    let measured = 0.3 + r - z[deepest];
    let worst = (first..z.len()).map(|k| rel(p[k] * v[k].powf(GAMMA), invariant)).fold(0.0, f64::max);
    eprintln!(
        "sphere drop: {:.2} mm deep (predicted {:.2} mm), volume −{:.1} %, p V^γ within {:.2e}",
        measured * 1e3,
        predicted * 1e3,
        100.0 * (1.0 - v[deepest] / v[k0]),
        worst
    );
    assert!(
        rel(measured, predicted) < 0.02,
        "stops {:.2} mm deep, the pressure predicts {:.2} mm",
        measured * 1e3,
        predicted * 1e3
    );
    // The mount carries what the bag pushes on the ball.
    let mount_z = column(&names, &rows, "airbag.bag.mount_force.vehicle.z");
    assert!(rel(-mount_z[deepest], force[deepest]) < 1e-9, "{} vs {}", mount_z[deepest], force[deepest]);
}

#[test]
fn vented_bag_flows_by_the_orifice_formula_and_balances_its_mass() {
    let vents = "(area_mm2: 1000.0, discharge_coefficient: 0.6), (area_mm2: 500.0, discharge_coefficient: 0.7, opens_at_kpa: Some(80.0))";
    let text = bag_scene(12.0, vents, 200.0, "", "Time(0.0)", "None", 100.0);
    let (names, times, rows) = run(&scene(&text));
    let p: Vec<f64> = column(&names, &rows, "airbag.bag.pressure").iter().map(|g| g + P_AMBIENT).collect();
    let t = column(&names, &rows, "airbag.bag.temperature");
    let vent = column(&names, &rows, "airbag.bag.vent_flow");
    let open = column(&names, &rows, "airbag.bag.vent_open");
    let (inflow, leak, mass) = (
        column(&names, &rows, "airbag.bag.inflow"),
        column(&names, &rows, "airbag.bag.leak_flow"),
        column(&names, &rows, "airbag.bag.mass"),
    );
    // Each step's vent flow is the orifice's at the state it starts from (the previous sample):
    // choked, ṁ = cd A p √(γ/RT) (2/(γ+1))^((γ+1)/(2(γ−1))), above p_a / 0.528.
    let critical = (2.0 / (GAMMA + 1.0)).powf(GAMMA / (GAMMA - 1.0));
    let mut choked = 0;
    for k in 1..p.len() {
        if p[k - 1] * critical > P_AMBIENT {
            let area = 0.6e-3 + if open[k - 1] > 0.0 { 0.7 * 0.5e-3 } else { 0.0 };
            let formula = area
                * p[k - 1]
                * (GAMMA / (R_GAS * t[k - 1])).sqrt()
                * (2.0 / (GAMMA + 1.0)).powf((GAMMA + 1.0) / (2.0 * (GAMMA - 1.0)));
            // The newly opened vent joins in the step after the one that opened it.
            if open[k] == open[k - 1] {
                assert!(rel(vent[k], formula) < 1e-9, "t = {:.4}: {} vs {formula}", times[k], vent[k]);
                choked += 1;
            }
        }
    }
    assert!(choked > 50, "{choked} choked steps");
    let opened = open.iter().position(|o| *o > 0.0).expect("the pressure vent opens");
    // It opens in the first step that starts at 80 kPa gauge or more.
    assert!(p[opened - 1] - P_AMBIENT >= 80e3 && p[opened - 2] - P_AMBIENT < 80e3, "opened at {} s", times[opened]);
    // Mass in − mass out = mass inside, within 0.1 %.
    let dt = 1e-4;
    let net: f64 = inflow.iter().zip(&vent).zip(&leak).map(|((i, v), l)| (i - v - l) * dt).sum();
    let inside = *mass.last().unwrap_or(&0.0);
    assert!(leak.iter().any(|l| *l > 0.0), "the fabric leaks");
    eprintln!("vented bag: {choked} choked steps, inside {inside} kg, in − out {net} kg");
    assert!(rel(inside, net) < 1e-3, "inside {inside} kg, in − out {net} kg");
}

#[test]
fn crash_sensor_fires_after_its_delay() {
    // Half-sine 50 km/h over 70 ms: 31.6 g peak; 8 g is first reached at 70/π·asin(8/31.6) ms.
    let text = bag_scene(
        2.0,
        "",
        0.0,
        "",
        "Sensor(g: 8.0, delay_ms: 10.0)",
        "HalfSine(delta_v_kmh: 50.0, duration_ms: 70.0)",
        40.0,
    );
    let (names, times, rows) = run(&scene(&text));
    let state = column(&names, &rows, "airbag.bag.state");
    let fired = times[state.iter().position(|s| *s > 0.0).expect("fires")];
    let peak_g = 50.0 / 3.6 * PI / (2.0 * 0.07) / 9.80665;
    let expected = 0.07 / PI * (8.0 / peak_g).asin() + 0.010;
    assert!((fired - expected).abs() <= 2e-4, "fired at {fired} s, expected {expected} s");
}

#[test]
fn passenger_airbag_catches_the_head() {
    let path = root().join("scenes/frontal_50m_3pt_airbag.ron");
    let s = seatlab::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let (names, times, rows) = run(&s);
    let head = column(&names, &rows, "airbag.passenger.force.head");
    let gauge = column(&names, &rows, "airbag.passenger.pressure");
    let mount_x = column(&names, &rows, "airbag.passenger.mount_force.vehicle.x");
    let k = (0..head.len()).max_by(|&a, &b| head[a].total_cmp(&head[b])).unwrap_or(0);
    assert!(head[k] > 300.0, "peak bag force on the head {} N at {} s", head[k], times[k]);
    assert!(gauge[k] > 5e3, "gauge pressure {} Pa at the head's peak", gauge[k]);
    // The occupant pushes the bag forward: the mount takes it forward (+x).
    assert!(mount_x[k] > 0.0, "mount force x {}", mount_x[k]);
    // Fired by its sensor before the head arrives.
    let state = column(&names, &rows, "airbag.passenger.state");
    let fired = times[state.iter().position(|v| *v > 0.0).unwrap_or(0)];
    assert!(fired > 0.01 && fired < times[k], "fired at {fired} s");
}

#[test]
fn recording_replays_the_bag_and_its_events() {
    use seatlab::run::{RunOptions, run_scene};
    let path = root().join("scenes/frontal_50m_3pt_airbag.ron");
    let s = seatlab::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let dir = std::env::temp_dir().join(format!("seatlab-airbag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let mcap = dir.join("run.mcap");
    let opts = RunOptions { record: Some(&mcap), ..RunOptions::default() };
    run_scene(&s, &path, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut w = seatlab::sim::World::new(&s, &path).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut frames = Vec::new();
    for _ in 0..800 {
        frames.push(w.frame());
        w.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let rec = seatlab::record::Recording::open(&mcap).unwrap_or_else(|e| panic!("{e}"));
    for k in [0usize, 300, 600, 799] {
        let f = rec.frame_at(k as f64 * rec.dt_s()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f, frames[k], "frame at step {k}");
    }
    assert!(frames[600].airbags.len() == 1 && frames[0].airbags.is_empty(), "the bag is drawn once out");
    let events = rec.events().unwrap_or_else(|e| panic!("{e}"));
    let kinds: Vec<(&str, &str)> = events.iter().map(|e| (e.kind.as_str(), e.subject.as_str())).collect();
    for want in
        [("airbag_fired", "passenger"), ("airbag_deployed", "passenger"), ("contact_start", "airbag.passenger/head")]
    {
        assert!(kinds.contains(&want), "{want:?} in {kinds:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_driver_bag_presses_the_sternum() {
    let path = root().join("scenes/frontal_50m_4pt_airbag.ron");
    let with = seatlab::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    // The same bag that does not touch the thorax.
    let mut without = with.clone();
    without.airbags[0].bodies =
        seatlab::anthropometry::SEGMENT_NAMES.iter().filter(|s| **s != "thorax").map(|s| (*s).to_owned()).collect();
    let (names, times, rows) = run(&with);
    let (names2, _, rows2) = run(&without);
    let on_chest = column(&names, &rows, "airbag.driver.force.thorax");
    let k = (0..on_chest.len()).max_by(|&a, &b| on_chest[a].total_cmp(&on_chest[b])).unwrap_or(0);
    assert!(on_chest[k] > 500.0, "bag on the chest {} N at {} s", on_chest[k], times[k]);
    assert!(!names2.iter().any(|n| n == "airbag.driver.force.thorax"), "the thorax is off the bag's list");
    // J211: compression is negative; the bag's push on the chest's front deflects it further.
    let (d, d2) =
        (column(&names, &rows, "chest.deflection.sae.x")[k], column(&names2, &rows2, "chest.deflection.sae.x")[k]);
    assert!(d < d2 - 1e-3, "deflection {:.1} mm with the bag on the chest, {:.1} mm without", -d * 1e3, -d2 * 1e3);
}
