//! Restraint hand calculations: slip ring statics, retractor locking, pretensioner force limit,
//! load-limiter plateau.

mod common;

use common::{column, rel, run, scene};

const K: f64 = 1.4e5;

/// A rigid body `ball` at the origin height 0.5 m with the given belt and pulse.
fn belt_scene(mass: f64, belt: &str, pulse: &str, duration_ms: f64, gravity: f64, extra: &str) -> String {
    format!(
        r#"(
    name: "restraint",
    rigid_bodies: [(name: "ball", mass_kg: {mass}, semi_axes_mm: (50.0, 50.0, 50.0), position_mm: (0.0, 0.0, 500.0))],
    {extra}
    belts: [{belt}],
    pulse: (direction: (1.0, 0.0, 0.0), shape: {pulse}),
    simulation: (dt_ms: 0.1, duration_ms: {duration_ms}, gravity_m_per_s2: {gravity},
        settling: (enabled: false, dt_ms: 0.1, kinetic_energy_threshold_j: 0.01, min_duration_ms: 0.0, max_duration_ms: 1.0)),
)"#
    )
}

#[test]
fn hanging_mass_over_frictionless_ring_equal_tensions_and_static_elongation() {
    // Anchor – strand – ball – strand – ring – horizontal part – anchor; the ball hangs in the V.
    let belt = format!(
        r#"(name: "b", path: [
            Anchor(Vehicle((-300.0, 0.0, 1000.0))),
            Body(segment: "ball", y_mm: 0.0, z_mm: 49.9),
            Ring(at: Vehicle((300.0, 0.0, 1000.0)), friction: 0.0),
            Anchor(Vehicle((800.0, 0.0, 1000.0))),
        ], webbing: Linear(stiffness_n_per_strain: {K}, damping_n_s_per_strain: 300.0))"#
    );
    let m = 10.0;
    let text = belt_scene(m, &belt, "None", 1500.0, 9.81, "");
    let (names, _, rows) = run(&scene(&text));
    let t0 = column(&names, &rows, "belt.b.part0.tension");
    let t1 = column(&names, &rows, "belt.b.part1.tension");
    let l0 = column(&names, &rows, "belt.b.part0.length");
    let l1 = column(&names, &rows, "belt.b.part1.length");
    let x = column(&names, &rows, "ball.pos.vehicle.x");
    let z = column(&names, &rows, "ball.pos.vehicle.z");
    let n = rows.len() - 1;
    for k in 0..=n {
        assert!((t0[k] - t1[k]).abs() <= 1e-6 * t0[k].max(1.0), "step {k}: tensions {} vs {}", t0[k], t1[k]);
    }
    // Statics over the last 0.5 s (a residual vibration of ±0.05 mm remains): the ball rests with
    // the belt node above its centre, T (sin α1 + sin α2) = m g from the strand elevations.
    let last = n - 5000..=n;
    let mean = |c: &[f64]| last.clone().map(|k| c[k]).sum::<f64>() / 5001.0;
    let (xm, zm, tm) = (mean(&x), mean(&z), mean(&t0));
    let top = (xm, zm + 0.05);
    let s1 = (1.0 - top.1) / ((top.0 + 0.3).hypot(1.0 - top.1));
    let s2 = (1.0 - top.1) / ((0.3 - top.0).hypot(1.0 - top.1));
    let t_hand = m * 9.81 / (s1 + s2);
    assert!(rel(tm, t_hand) < 0.01, "tension {tm} vs m g / (sin α1 + sin α2) = {t_hand}");
    // Static elongation of the law: Σ L = (1 + T/k) Σ L0, Σ L0 the fitted length.
    let fitted = l0[0] + l1[0];
    let expected = fitted * (1.0 + tm / K);
    let length = mean(&l0) + mean(&l1);
    assert!((length - expected).abs() < 2e-5, "length {length} vs {expected}");
}

fn retractor_belt(retractor: &str) -> String {
    format!(
        r#"(name: "b", path: [
            Retractor(Vehicle((-600.0, 100.0, 500.0))),
            Body(segment: "ball", y_mm: 0.0, z_mm: 0.0),
            Anchor(Vehicle((-600.0, -100.0, 500.0))),
        ], webbing: Linear(stiffness_n_per_strain: {K}, damping_n_s_per_strain: 0.0),
        retractor: Some({retractor}))"#
    )
}

fn first_time(times: &[f64], state: &[f64], code: f64) -> f64 {
    state.iter().position(|&s| s == code).map_or(f64::NAN, |k| times[k])
}

#[test]
fn retractor_locks_at_its_threshold_after_its_delay() {
    // Triangle 10 g at 20 ms: 0.45 g at 0.9 ms; +5 ms delay → lock at 5.9 ms.
    let pulse = "Triangle(peak_g: 10.0, peak_ms: 20.0, duration_ms: 40.0)";
    let r = "(vehicle_lock_g: Some(0.45), lock_delay_ms: 5.0, spool_stiffness_n_per_m: 200000.0)";
    let text = belt_scene(10.0, &retractor_belt(r), pulse, 30.0, 0.0, "");
    let (names, times, rows) = run(&scene(&text));
    let state = column(&names, &rows, "belt.b.retractor_state");
    let lock = first_time(&times, &state, 1.0);
    assert!((lock - 0.0059).abs() <= 1.01e-4, "locked at {lock} s");
    // Before the lock the spool pays out against the rewind spring only.
    let tension = column(&names, &rows, "belt.b.part0.tension");
    let payout = column(&names, &rows, "belt.b.payout");
    let k_lock = times.iter().position(|&t| t >= 0.0055).unwrap_or(0);
    assert!(payout[k_lock] > 1e-4, "paid out {} m before locking", payout[k_lock]);
    assert!((tension[k_lock] - 5.0).abs() < 0.5, "rewind force {} N", tension[k_lock]);
    // Locked: the two strands hold the 10 kg body against the 10 g peak (≈ 490 N each).
    let peak = tension.iter().copied().fold(0.0, f64::max);
    assert!(peak > 300.0, "locked belt restrains: {peak} N");

    // Webbing-sensitive: lock 2 ms after the payout acceleration (second difference of the
    // payout channel) first reaches 20 m/s².
    let r = "(webbing_lock_m_per_s2: Some(20.0), lock_delay_ms: 2.0, spool_stiffness_n_per_m: 200000.0)";
    let text = belt_scene(10.0, &retractor_belt(r), pulse, 30.0, 0.0, "");
    let (names, times, rows) = run(&scene(&text));
    let lock = first_time(&times, &column(&names, &rows, "belt.b.retractor_state"), 1.0);
    let payout = column(&names, &rows, "belt.b.payout");
    let dt = 1e-4;
    let sensed = (2..payout.len())
        .find(|&k| (payout[k] - 2.0 * payout[k - 1] + payout[k - 2]) / (dt * dt) >= 20.0)
        .map_or(f64::NAN, |k| times[k]);
    assert!(sensed > 0.001 && sensed < 0.004, "payout acceleration reaches 20 m/s² at {sensed} s");
    assert!((lock - (sensed + 0.002)).abs() <= 2.01e-4, "webbing-sensitive lock at {lock} s, sensed at {sensed} s");
}

#[test]
fn pretensioner_follows_its_curve_until_its_force_limit() {
    // A 100 t body does not move: the pull-in stretches the webbing, T = k · stroke / L0.
    let r = "(spool_stiffness_n_per_m: 200000.0, pretensioner: Some((trigger: Time(5.0),
        pull_in_ms_mm: [(0.0, 0.0), (10.0, 50.0)], force_limit_n: 2000.0)))";
    let text = belt_scene(1.0e5, &retractor_belt(r), "None", 30.0, 0.0, "");
    let (names, times, rows) = run(&scene(&text));
    let stroke = column(&names, &rows, "belt.b.pretensioner_stroke");
    let tension = column(&names, &rows, "belt.b.part0.tension");
    let length = column(&names, &rows, "belt.b.part0.length");
    // Stroke at the force limit: K (L − (L_fit − s)) / (L_fit − s) = F with L the current length.
    let n = rows.len() - 1;
    let stall_stroke = length[0] - length[n] * K / (K + 2000.0);
    for (k, &t) in times.iter().enumerate() {
        let curve = ((t - 0.005) / 0.010 * 0.050).clamp(0.0, 0.050);
        if curve < 0.9 * stall_stroke {
            assert!((stroke[k] - curve).abs() < 2e-4, "t {t}: stroke {} vs curve {curve}", stroke[k]);
        }
    }
    assert!(rel(stroke[n], stall_stroke) < 0.01, "stalled at {} m, expected {stall_stroke} m", stroke[n]);
    let peak = tension.iter().copied().fold(0.0, f64::max);
    assert!(rel(peak, 2000.0) < 0.02, "tension limited to {peak} N");
}

#[test]
fn load_limiter_holds_its_plateau_while_paying_out() {
    let r = "(vehicle_lock_g: Some(0.45), spool_stiffness_n_per_m: 200000.0, load_limiter: [(force_n: 3000.0)])";
    // 50 kg at 15 g needs 7.4 kN: the limiter pays out at 3 kN (two strands: 6 kN on the body).
    let text = belt_scene(50.0, &retractor_belt(r), "Constant(decel_g: 15.0, duration_ms: 200.0)", 80.0, 0.0, "");
    let (names, _, rows) = run(&scene(&text));
    let state = column(&names, &rows, "belt.b.retractor_state");
    let tension = column(&names, &rows, "belt.b.part0.tension");
    let payout = column(&names, &rows, "belt.b.payout");
    let limiting: Vec<usize> = (0..rows.len()).filter(|&k| state[k] == 2.0).collect();
    assert!(limiting.len() > 100, "limiter engaged for {} samples", limiting.len());
    for w in limiting.windows(2) {
        assert!(rel(tension[w[1]], 3000.0) < 0.02, "plateau {} N", tension[w[1]]);
        assert!(payout[w[1]] >= payout[w[0]] - 1e-12, "payout never returns while limiting");
    }
    let (a, b) = (limiting[0], *limiting.last().unwrap_or(&0));
    assert!(payout[b] - payout[a] > 0.05, "paid out {} m at the plateau", payout[b] - payout[a]);
}

#[test]
fn two_stage_load_limiter_steps_down_after_its_payout() {
    // 4 kN until 30 mm of limiter payout, then 2.5 kN.
    let r = "(vehicle_lock_g: Some(0.45), spool_stiffness_n_per_m: 200000.0,
        load_limiter: [(force_n: 4000.0, until_payout_mm: Some(30.0)), (force_n: 2500.0)])";
    let text = belt_scene(60.0, &retractor_belt(r), "Constant(decel_g: 15.0, duration_ms: 200.0)", 100.0, 0.0, "");
    let (names, _, rows) = run(&scene(&text));
    let state = column(&names, &rows, "belt.b.retractor_state");
    let tension = column(&names, &rows, "belt.b.part0.tension");
    let limiting: Vec<usize> = (0..rows.len()).filter(|&k| state[k] == 2.0).collect();
    let first = tension[limiting[5]];
    let last = tension[*limiting.last().unwrap_or(&0)];
    assert!(rel(first, 4000.0) < 0.02, "first stage {first} N");
    assert!(rel(last, 2500.0) < 0.02, "second stage {last} N");
}

#[test]
fn ring_riding_on_a_body_carries_it_with_equal_tensions_when_frictionless() {
    // Anchor – ring on the ball – anchor: the ball hangs from a ring it carries (a buckle tongue).
    let belt = format!(
        r#"(name: "b", path: [
            Anchor(Vehicle((-300.0, 0.0, 1000.0))),
            BodyRing(segment: "ball", y_mm: 0.0, z_mm: 49.9, friction: 0.0),
            Anchor(Vehicle((300.0, 0.0, 1000.0))),
        ], part_names: ["left", "right"],
        webbing: Linear(stiffness_n_per_strain: {K}, damping_n_s_per_strain: 300.0))"#
    );
    let m = 10.0;
    let text = belt_scene(m, &belt, "None", 1500.0, 9.81, "");
    let (names, _, rows) = run(&scene(&text));
    let tl = column(&names, &rows, "belt.b.left.tension");
    let tr = column(&names, &rows, "belt.b.right.tension");
    let force = column(&names, &rows, "belt.b.force.ball");
    let n = rows.len() - 1;
    let last = n - 5000..=n;
    let mean = |c: &[f64]| last.clone().map(|k| c[k]).sum::<f64>() / 5001.0;
    assert!(rel(mean(&tl), mean(&tr)) < 0.01, "{} vs {}", mean(&tl), mean(&tr));
    assert!(rel(mean(&force), m * 9.81) < 0.01, "ring carries the weight: {} N", mean(&force));
}
