//! Steps the settled default scene's bare rapier world (no force elements) 1500 times, with no, tracked or untracked force calls (`none`, `tracked`, `untracked`; profiling aid for callgrind).
fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "none".into());
    let path = std::path::PathBuf::from("scenes/frontal_50m_3pt.ron");
    let scene = seatlab::scene::Scene::load(&path).expect("scene");
    let mut w = seatlab::sim::World::new(&scene, &path).expect("world");
    w.settle(|_| {}).expect("settles");
    let (pulse, dt) = (w.pulse().clone(), w.dt_s());
    let mut physics = w.into_physics();
    physics.integration_parameters.dt = dt as f32;
    crash_steps(&mut physics, &pulse, dt, &mode);
    println!("{:?}", physics.bodies.iter().map(|(_, b)| b.translation()).next());
}

/// The 1500 crash steps (callgrind: `--toggle-collect='bare_rapier_profile::crash_steps'`).
#[inline(never)]
fn crash_steps(physics: &mut rapier3d::prelude::PhysicsWorld, pulse: &seatlab::sim::pulse::Pulse, dt: f64, mode: &str) {
    let handles: Vec<_> = physics.bodies.iter().map(|(h, _)| h).collect();
    for k in 0..1500 {
        for &h in &handles {
            match mode {
                "tracked" => {
                    if let Some(rb) = physics.bodies.get_mut(h) {
                        rb.reset_forces(false);
                        rb.add_force(glam::Vec3::ZERO, false);
                    }
                }
                "untracked" => {
                    physics.bodies.set_user_force_and_torque_untracked(h, glam::Vec3::ZERO, glam::Vec3::ZERO);
                }
                _ => {}
            }
        }
        let a = pulse.vehicle_acc_m_per_s2(k as f64 * dt);
        physics.gravity = glam::Vec3::new(-a.x as f32, -a.y as f32, (-9.81 - a.z) as f32);
        physics.step();
    }
}
