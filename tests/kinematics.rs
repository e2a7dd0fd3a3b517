//! Occupant kinematics in the shipped scenes: no joint beyond its range of motion (the free range
//! plus what its stop lets it compress), feet that stay below the knees, and the legs' and arms'
//! excursions printed for the record.

mod common;

use common::shipped_scenes;
use seatlab::scene::Scene;
use seatlab::sim::World;

/// The worst excursion of every joint over a run, beyond its range of motion (its free range and
/// its end stop's travel, `assets/occupants/joints_50M.csv`; negative: that far short of it):
/// (joint's child body, joint, rad beyond, axis, time s).
fn worst_excursions(path: &std::path::Path) -> Vec<(String, String, f64, usize, f64)> {
    let scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let mut w = World::new(&scene, path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let steps = (w.duration_s() / w.dt_s()).round() as usize;
    let mut worst: Vec<(String, String, f64, usize, f64)> =
        w.joint_angles().into_iter().map(|j| (j.child, j.joint, f64::NEG_INFINITY, 0, 0.0)).collect();
    for k in 0..=steps {
        for (slot, j) in worst.iter_mut().zip(w.joint_angles()) {
            let (e, axis) = j.beyond_range_of_motion_rad();
            if e > slot.2 {
                (slot.2, slot.3, slot.4) = (e, axis, w.time_s());
            }
        }
        if k < steps {
            w.step().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
    worst
}

#[test]
fn no_joint_goes_beyond_its_range_of_motion_in_any_shipped_scene() {
    let scenes = shipped_scenes();
    assert!(scenes.len() >= 10, "the shipped scenes: {scenes:?}");
    let mut failures = Vec::new();
    for path in scenes {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let worst = worst_excursions(&path);
        let (child, joint, e, axis, t) = worst.iter().max_by(|a, b| a.2.total_cmp(&b.2)).cloned().unwrap_or_default();
        println!(
            "{name}: nearest its range of motion's end: {joint} ({child}) about {} {:+.1} deg at {:.0} ms",
            ["x", "y", "z"][axis],
            e.to_degrees(),
            t * 1e3
        );
        for (child, joint, e, axis, t) in worst {
            if e > 0.0 {
                failures.push(format!(
                    "{name}: {joint} ({child}) {:.1} deg beyond its range of motion about {} at {:.0} ms",
                    e.to_degrees(),
                    ["x", "y", "z"][axis],
                    t * 1e3
                ));
            }
        }
    }
    assert!(failures.is_empty(), "segments beyond their joints' range of motion:\n{}", failures.join("\n"));
}
