//! Benchmark: the default scene's 150 ms crash phase at dt = 0.1 ms, against a bare rapier world
//! with the same bodies and joints (no contacts, belts, joint resistance or sensors), and the
//! same scene with a passenger airbag (the bag's cost per step is the difference over the steps).

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use seatlab::scene::Scene;
use seatlab::sim::World;

fn settled_world(scene: &Scene, path: &Path) -> World {
    let mut w = World::new(scene, path).expect("default scene builds");
    w.settle(|_| {}).expect("default scene settles");
    w
}

/// How the bare world's bodies get a (zero) force each step.
#[derive(Clone, Copy)]
enum ForceCalls {
    /// None: rapier alone.
    None,
    /// Through `RigidBodySet::get_mut`, which enters the body in rapier's modified set.
    Tracked,
    /// Through the vendored rapier's `set_user_force_and_torque_untracked`, as SeatLab does.
    Untracked,
}

/// Time of `steps` steps of the settled world's bare rapier world (no force elements), with a
/// zero force handed to every body each step as `calls` says.
fn time_bare(scene: &Scene, path: &Path, steps: usize, iters: u64, calls: ForceCalls) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let w = settled_world(scene, path);
        let pulse = w.pulse().clone();
        let dt = w.dt_s();
        let mut physics = w.into_physics();
        physics.integration_parameters.dt = dt as f32;
        let handles: Vec<_> = physics.bodies.iter().map(|(h, _)| h).collect();
        let t0 = Instant::now();
        for k in 0..steps {
            for &h in &handles {
                match calls {
                    ForceCalls::None => {}
                    ForceCalls::Tracked => {
                        if let Some(rb) = physics.bodies.get_mut(h) {
                            rb.reset_forces(false);
                            rb.add_force(glam::Vec3::ZERO, false);
                        }
                    }
                    ForceCalls::Untracked => {
                        physics.bodies.set_user_force_and_torque_untracked(h, glam::Vec3::ZERO, glam::Vec3::ZERO);
                    }
                }
            }
            let a = pulse.vehicle_acc_m_per_s2(k as f64 * dt);
            physics.gravity = glam::Vec3::new(-a.x as f32, -a.y as f32, (-9.81 - a.z) as f32);
            physics.step();
        }
        total += t0.elapsed();
        std::hint::black_box(&physics.bodies);
    }
    total
}

/// Time of `steps` crash steps of the settled SeatLab world.
fn time_world(scene: &Scene, path: &Path, steps: usize, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let mut w = settled_world(scene, path);
        let t0 = Instant::now();
        for _ in 0..steps {
            w.step().expect("no divergence");
        }
        total += t0.elapsed();
        std::hint::black_box(w.sample());
    }
    total
}

fn crash_phase(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("default scene loads");
    let bag_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt_airbag.ron");
    let bag_scene = Scene::load(&bag_path).expect("airbag scene loads");
    let steps = (scene.simulation.duration_ms / scene.simulation.dt_ms).round() as usize;
    let mut g = c.benchmark_group("crash_phase_150ms");
    g.sample_size(10);
    g.bench_function("seatlab_world", |b| {
        b.iter_custom(|iters| time_world(&scene, &path, steps, iters));
    });
    // The same scene with a passenger airbag: its gas, contacts with all 20 segments, channels.
    g.bench_function("seatlab_world_with_airbag", |b| {
        b.iter_custom(|iters| time_world(&bag_scene, &bag_path, steps, iters));
    });
    g.bench_function("bare_rapier_same_bodies_joints", |b| {
        b.iter_custom(|iters| time_bare(&scene, &path, steps, iters, ForceCalls::None));
    });
    // The same bare world, but every body receives a (zero) force through rapier's `get_mut`
    // each step: rapier treats any mutable body access as a modification and rebuilds its
    // cached joint assembly (rapier3d 0.36 user_changes.rs).
    g.bench_function("bare_rapier_with_user_force_calls", |b| {
        b.iter_custom(|iters| time_bare(&scene, &path, steps, iters, ForceCalls::Tracked));
    });
    // The same through the untracked setter SeatLab uses (vendor/README.md): no rebuild.
    g.bench_function("bare_rapier_with_untracked_force_calls", |b| {
        b.iter_custom(|iters| time_bare(&scene, &path, steps, iters, ForceCalls::Untracked));
    });
    g.finish();
}

criterion_group!(benches, crash_phase);
criterion_main!(benches);
