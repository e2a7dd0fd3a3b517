//! The vendored rapier's untracked force setter (`vendor/README.md`): the same motion to the bit as rapier's own `get_mut` force calls on a jointed chain, and a refusal for a removed body.

use rapier3d::prelude::*;

/// A pendulum of three capsules on spherical joints with damped motors, hung from a fixed body.
fn chain() -> (PhysicsWorld, Vec<RigidBodyHandle>) {
    let mut w = PhysicsWorld::new();
    w.integration_parameters.dt = 1.0e-4;
    let root = w.insert_body(RigidBodyBuilder::fixed());
    let mut handles = Vec::new();
    let mut parent = root;
    for k in 0..3 {
        let h = w.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 0.0, -0.3 * (k + 1) as f32)));
        w.insert_collider(ColliderBuilder::capsule_z(0.1, 0.04).density(1000.0), Some(h));
        let mut j = SphericalJointBuilder::new()
            .local_anchor1(Vector::new(0.0, 0.0, if k == 0 { 0.0 } else { -0.15 }))
            .local_anchor2(Vector::new(0.0, 0.0, 0.15))
            .contacts_enabled(false);
        for axis in [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ] {
            j = j.motor_model(axis, MotorModel::ForceBased).motor_velocity(axis, 0.0, 0.5);
        }
        w.insert_impulse_joint(parent, h, j.build());
        handles.push(h);
        parent = h;
    }
    (w, handles)
}

/// The force and torque on body `i` at step `k`: varying, so a stale or missing force shows.
fn load(k: usize, i: usize) -> (Vector, Vector) {
    let s = (k as f32 * 0.01 + i as f32).sin();
    (Vector::new(20.0 * s, -5.0 * s, 3.0), Vector::new(0.0, 0.5 * s, -0.2 * s))
}

/// The poses after `steps` steps, forces handed over as `how` says.
fn run(how: &str, steps: usize) -> Vec<[f32; 7]> {
    let (mut w, handles) = chain();
    for k in 0..steps {
        for (i, &h) in handles.iter().enumerate() {
            let (f, m) = load(k, i);
            match how {
                "tracked" => {
                    let rb = &mut w.bodies[h];
                    rb.reset_forces(false);
                    rb.reset_torques(false);
                    rb.add_force(f, false);
                    rb.add_torque(m, false);
                }
                "untracked" => assert!(w.bodies.set_user_force_and_torque_untracked(h, f, m)),
                _ => {}
            }
        }
        w.step();
    }
    handles
        .iter()
        .map(|&h| {
            let (t, q) = (w.bodies[h].translation(), *w.bodies[h].rotation());
            [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
        })
        .collect()
}

#[test]
fn untracked_forces_move_a_jointed_chain_exactly_as_tracked_ones() {
    let tracked = run("tracked", 2000);
    let untracked = run("untracked", 2000);
    let bits = |p: &[[f32; 7]]| p.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&tracked), bits(&untracked), "tracked {tracked:?}\nuntracked {untracked:?}");
    // The forces act: without them the chain hangs still.
    let free = run("none", 2000);
    let moved = tracked.iter().zip(&free).map(|(a, b)| (a[0] - b[0]).abs()).fold(0.0_f32, f32::max);
    assert!(moved > 1.0e-3, "the forces moved the chain by only {moved} m");
}

#[test]
fn an_untracked_force_on_a_missing_body_is_refused() {
    let (mut w, handles) = chain();
    let last = *handles.last().expect("three bodies");
    w.remove_body(last);
    assert!(!w.bodies.set_user_force_and_torque_untracked(last, Vector::X, Vector::ZERO));
}
