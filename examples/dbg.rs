//! debug
fn main() {
    let text = r#"(name: "a", plates: [(center_mm: (0.0, 0.0, 0.0), normal: (0.0, 0.0, 1.0), half_length_mm: 500.0,
                half_width_mm: 500.0, thickness_mm: 100.0,
                law: Linear(stiffness_n_per_m: 1e5, damping_n_s_per_m: 300.0))],
               rigid_bodies: [(name: "ball", mass_kg: 10.0, semi_axes_mm: (100.0, 100.0, 100.0),
                position_mm: (0.0, 0.0, 100.0))], pulse: (shape: None),
    simulation: (dt_ms: 0.1, duration_ms: 10.0, gravity_m_per_s2: 9.81,
        settling: (enabled: false, dt_ms: 0.1, kinetic_energy_threshold_j: 1e-7, min_duration_ms: 100.0, max_duration_ms: 5000.0)))"#;
    let scene = seatlab::scene::Scene::from_ron_str(text, std::path::Path::new("x")).unwrap();
    let mut w = seatlab::sim::World::new(&scene, std::path::Path::new("x")).unwrap();
    for k in 0..20000 { w.step().unwrap(); if k % 1000 == 0 { let p = w.body_poses(); println!("{} {:.7} ke {:e}", k, 0.1 - p[0].1.z, w.kinetic_energy_j()); } }
}
