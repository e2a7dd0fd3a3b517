//! Analytic checks of the force elements and the pulse field on simple rigid bodies.

mod common;

use common::{column, rel, run, scene};
use std::f64::consts::PI;

fn rigid(extra: &str, pulse: &str, duration_ms: f64, settle: bool, gravity: f64) -> String {
    format!(
        r#"(
    name: "analytic",
    {extra}
    pulse: (direction: (1.0, 0.0, 0.0), shape: {pulse}),
    simulation: (
        dt_ms: 0.1,
        duration_ms: {duration_ms},
        gravity_m_per_s2: {gravity},
        settling: (enabled: {settle}, dt_ms: 0.1, kinetic_energy_threshold_j: 1e-7,
                   min_duration_ms: 100.0, max_duration_ms: 5000.0),
    ),
)"#
    )
}

#[test]
fn free_body_moves_as_twice_integrated_pulse() {
    let text = rigid(
        r#"rigid_bodies: [(name: "box", mass_kg: 5.0, semi_axes_mm: (100.0, 100.0, 100.0), position_mm: (0.0, 0.0, 500.0))],"#,
        "HalfSine(delta_v_kmh: 50.0, duration_ms: 80.0)",
        120.0,
        false,
        0.0,
    );
    let (names, times, rows) = run(&scene(&text));
    let x = column(&names, &rows, "box.pos.vehicle.x");
    let dv = 50.0 / 3.6;
    let t_end = 0.08;
    let a = dv * PI / (2.0 * t_end);
    let w = PI / t_end;
    for (k, (&t, &xk)) in times.iter().zip(&x).enumerate() {
        // x(t) = (A/ω)(t − sin(ωt)/ω) during the pulse, then linear at Δv.
        let expected = if t <= t_end { a / w * (t - (w * t).sin() / w) } else { a / w * t_end + dv * (t - t_end) };
        assert!((xk - expected).abs() < 1e-3 + 2e-3 * expected.abs(), "step {k} t={t}: {xk} vs {expected}");
    }
    let last = *x.last().unwrap_or(&0.0);
    assert!(last > 0.5, "the body is thrown forward (x = {last})");
}

#[test]
fn body_on_linear_contact_sinks_mg_over_k_and_rings_at_sqrt_k_over_m() {
    let (m, k) = (10.0, 1.0e5);
    let floor = |damping: f64| {
        format!(
            r#"plates: [(center_mm: (0.0, 0.0, 0.0), normal: (0.0, 0.0, 1.0), half_length_mm: 500.0,
                half_width_mm: 500.0, thickness_mm: 100.0,
                law: Linear(stiffness_n_per_m: {k}, damping_n_s_per_m: {damping}))],
               rigid_bodies: [(name: "ball", mass_kg: {m}, semi_axes_mm: (100.0, 100.0, 100.0),
                position_mm: (0.0, 0.0, 100.0))],"#
        )
    };
    // Undamped, released touching the surface: oscillates between 0 and 2mg/k about mg/k.
    let text = rigid(&floor(0.0), "None", 400.0, false, 9.81);
    let (names, times, rows) = run(&scene(&text));
    let z = column(&names, &rows, "ball.pos.vehicle.z");
    let depth: Vec<f64> = z.iter().map(|z| 0.1 - z).collect();
    let static_depth = m * 9.81 / k;
    let max = depth.iter().copied().fold(f64::MIN, f64::max);
    assert!(rel(max, 2.0 * static_depth) < 0.01, "max depth {max} vs 2mg/k {}", 2.0 * static_depth);
    // Period from up-crossings of the static depth.
    let mut ups = Vec::new();
    for i in 1..depth.len() {
        if depth[i - 1] < static_depth && depth[i] >= static_depth {
            let f = (static_depth - depth[i - 1]) / (depth[i] - depth[i - 1]);
            ups.push(times[i - 1] + f * (times[i] - times[i - 1]));
        }
    }
    assert!(ups.len() >= 4, "{} crossings", ups.len());
    let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    let expected = 2.0 * PI / (k / m).sqrt();
    assert!(rel(period, expected) < 0.01, "period {period} vs 2π/√(k/m) {expected}");

    // Damped and settled: rests at mg/k.
    let text = rigid(&floor(300.0), "None", 10.0, true, 9.81);
    let (names, _, rows) = run(&scene(&text));
    let z = column(&names, &rows, "ball.pos.vehicle.z");
    assert!(rel(0.1 - z[0], static_depth) < 0.01, "rest depth {} vs mg/k {static_depth}", 0.1 - z[0]);
}

#[test]
fn tethered_body_in_half_sine_matches_ode_peak_force() {
    let (m, k, dv_kmh, t_p) = (20.0, 4.0e4, 40.0, 0.06);
    let text = rigid(
        &format!(
            r#"rigid_bodies: [(name: "mass", mass_kg: {m}, semi_axes_mm: (100.0, 100.0, 100.0),
                position_mm: (0.0, 0.0, 500.0))],
               tethers: [(name: "belt", body: "mass", anchor_mm: (-1000.0, 0.0, 500.0),
                stiffness_n_per_m: {k})],"#
        ),
        &format!("HalfSine(delta_v_kmh: {dv_kmh}, duration_ms: {})", t_p * 1e3),
        150.0,
        false,
        0.0,
    );
    let (names, _, rows) = run(&scene(&text));
    let tension = column(&names, &rows, "tether.belt.tension");
    let peak = tension.iter().copied().fold(0.0, f64::max);
    // Reference: m x'' = m a(t) − k max(x, 0), RK4 at 1 µs.
    let a_peak = dv_kmh / 3.6 * PI / (2.0 * t_p);
    let acc = |t: f64, x: f64| {
        let a = if t <= t_p { a_peak * (PI * t / t_p).sin() } else { 0.0 };
        a - k / m * x.max(0.0)
    };
    let (mut x, mut v, mut t, h) = (0.0f64, 0.0f64, 0.0f64, 1e-6);
    let mut ref_peak: f64 = 0.0;
    while t < 0.15 {
        let (k1x, k1v) = (v, acc(t, x));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(t + 0.5 * h, x + 0.5 * h * k1x));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(t + 0.5 * h, x + 0.5 * h * k2x));
        let (k4x, k4v) = (v + h * k3v, acc(t + h, x + h * k3x));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        t += h;
        ref_peak = ref_peak.max(k * x.max(0.0));
    }
    assert!(rel(peak, ref_peak) < 0.02, "peak {peak} N vs ODE {ref_peak} N");
    assert!(ref_peak > 5_000.0, "a real load case: {ref_peak} N");
}

fn slope_slide_mm(theta_deg: f64, mu: f64) -> f64 {
    let th = theta_deg.to_radians();
    // Plate through the origin with its normal tilted toward −x: the slope descends toward −x.
    let (nx, nz) = (-th.sin(), th.cos());
    let c = 50.0;
    let text = rigid(
        &format!(
            r#"plates: [(center_mm: (0.0, 0.0, 0.0), normal: ({nx}, 0.0, {nz}), half_length_mm: 2000.0,
                half_width_mm: 500.0, thickness_mm: 50.0,
                law: Linear(stiffness_n_per_m: 1.0e6, damping_n_s_per_m: 2000.0),
                friction: (mu: {mu}, v0_m_per_s: 0.001))],
               rigid_bodies: [(name: "block", mass_kg: 10.0, semi_axes_mm: (100.0, 100.0, {c}), exponent: 8.0,
                position_mm: ({px}, 0.0, {pz}), rotation_deg: (0.0, {neg_theta}, 0.0))],"#,
            neg_theta = -theta_deg,
            px = -c * th.sin() * 0.999,
            pz = c * th.cos() * 0.999,
        ),
        "None",
        500.0,
        false,
        9.81,
    );
    let (names, _, rows) = run(&scene(&text));
    let x = column(&names, &rows, "block.pos.vehicle.x");
    let z = column(&names, &rows, "block.pos.vehicle.z");
    let (dx, dz) = (x[x.len() - 1] - x[0], z[z.len() - 1] - z[0]);
    (dx * dx + dz * dz).sqrt() * 1e3
}

#[test]
fn friction_holds_below_atan_mu_and_slides_above() {
    let mu = 0.5; // atan μ = 26.57°
    let held = slope_slide_mm(20.0, mu);
    assert!(held < 2.0, "block creeps {held} mm at 20° < atan μ (regularised friction: v0 = 1 mm/s)");
    let th = 32f64.to_radians();
    let slid = slope_slide_mm(32.0, mu);
    let expected = 0.5 * 9.81 * (th.sin() - mu * th.cos()) * 0.5 * 0.5 * 1e3;
    assert!(rel(slid, expected) < 0.05, "slides {slid} mm at 32°, expected ½ g (sinθ − μ cosθ) t² = {expected} mm");
}
