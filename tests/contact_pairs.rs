//! Segment-to-segment contact: in every shipped scene no pair of segments that can meet and is
//! not joined penetrates more than 10 mm beyond its overlap in the positioned pose, at any instant
//! (sampled every millisecond; depth measured by sampling the superellipsoid surfaces; against a
//! thorax, beyond the sternum's deflection, by which its front has moved back).

mod common;

use common::root;
use glam::{DQuat, DVec3};
use seatlab::scene::Scene;
use seatlab::sim::{ContactPair, World};

/// A body's surface: centre, orientation, semi-axes, degree.
#[derive(Clone, Copy)]
struct Surface {
    c: DVec3,
    q: DQuat,
    s: DVec3,
    n: f64,
}

impl Surface {
    fn level(&self, p: DVec3) -> (f64, DVec3) {
        let l = self.q.inverse() * (p - self.c);
        let f = (l.x / self.s.x).abs().powf(self.n)
            + (l.y / self.s.y).abs().powf(self.n)
            + (l.z / self.s.z).abs().powf(self.n);
        (f, l)
    }

    /// The surface point along the local unit direction `u`.
    fn point(&self, u: DVec3) -> DVec3 {
        let f = (u.x / self.s.x).abs().powf(self.n)
            + (u.y / self.s.y).abs().powf(self.n)
            + (u.z / self.s.z).abs().powf(self.n);
        self.c + self.q * (u / f.powf(1.0 / self.n))
    }
}

/// Unit directions spread evenly over the sphere (Fibonacci lattice).
fn directions(count: usize) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// How deep the deepest sampled surface point of either body lies inside the other, m (radial
/// distance to the other's surface; 0 when apart).
fn penetration(a: &Surface, b: &Surface, dirs: &[DVec3]) -> f64 {
    let mut worst = 0.0f64;
    for (x, y) in [(a, b), (b, a)] {
        for &u in dirs {
            let (f, l) = y.level(x.point(u));
            if f < 1.0 {
                worst = worst.max(l.length() * (f.powf(-1.0 / y.n) - 1.0));
            }
        }
    }
    worst
}

/// A channel's value at the world's latest step.
fn sample(w: &World, name: &str) -> f64 {
    let k = w.channels().iter().position(|c| c.name == name).unwrap_or_else(|| panic!("no channel {name}"));
    w.sample()[k]
}

fn surfaces(w: &World) -> std::collections::HashMap<String, Surface> {
    w.body_poses().into_iter().map(|(name, c, q, s, n)| (name, Surface { c, q, s, n })).collect()
}

/// The two surfaces a pair's contact acts between (the part of `b` where only part of it does).
fn pair_surfaces(now: &std::collections::HashMap<String, Surface>, p: &ContactPair) -> (Surface, Surface) {
    let b = now[&p.b];
    let b = match p.b_part {
        Some((s, n, centre)) => Surface { c: b.c + b.q * centre, q: b.q, s, n },
        None => b,
    };
    (now[&p.a], b)
}

#[test]
fn no_segment_pair_penetrates_more_than_10_mm_in_any_shipped_scene() {
    let dirs = directions(250);
    let mut failures = Vec::new();
    let scenes = common::shipped_scenes();
    assert!(scenes.len() >= 10, "the shipped scenes: {scenes:?}");
    for path in scenes {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut w = World::new(&scene, &path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let pairs = w.contact_pairs();
        let at0 = surfaces(&w);
        let rest: Vec<f64> = pairs
            .iter()
            .map(|p| {
                let (a, b) = pair_surfaces(&at0, p);
                penetration(&a, &b, &dirs)
            })
            .collect();
        w.settle(|_| {}).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let steps = (w.duration_s() / w.dt_s()).round() as usize;
        let every = ((1e-3 / w.dt_s()).round() as usize).max(1);
        let mut worst: Vec<(f64, f64)> = vec![(0.0, 0.0); pairs.len()];
        for k in 0..=steps {
            if k % every == 0 {
                let now = surfaces(&w);
                for (i, p) in pairs.iter().enumerate() {
                    let (a, b) = pair_surfaces(&now, p);
                    // Against a thorax, the rib cage's front has moved back by up to the
                    // sternum's deflection: the deflected surface is the one not to pass.
                    let sternum_m = [&p.a, &p.b]
                        .into_iter()
                        .filter_map(|n| n.strip_suffix("thorax"))
                        .map(|prefix| -sample(&w, &format!("{prefix}chest.deflection.sae.x")))
                        .fold(0.0, f64::max);
                    let beyond = penetration(&a, &b, &dirs) - rest[i] - sternum_m;
                    if beyond > worst[i].0 {
                        worst[i] = (beyond, w.time_s());
                    }
                }
            }
            if k < steps {
                w.step().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            }
        }
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        for (i, p) in pairs.iter().enumerate() {
            if worst[i].0 > 0.010 {
                failures.push(format!(
                    "{name}: {}–{} {:.1} mm beyond its positioned overlap ({:.1} mm) at {:.0} ms",
                    p.a,
                    p.b,
                    worst[i].0 * 1e3,
                    rest[i] * 1e3,
                    worst[i].1 * 1e3
                ));
            }
        }
    }
    assert!(failures.is_empty(), "segments pass through each other:\n{}", failures.join("\n"));
}

#[test]
fn every_unjoined_pair_that_can_meet_has_a_contact() {
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let w = World::new(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
    let pairs = w.contact_pairs();
    let has = |a: &str, b: &str| pairs.iter().any(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a));
    for (a, b) in [
        ("head", "thorax"),
        ("head", "L_upper_arm"),
        ("head", "R_hand"),
        ("head", "L_shank"),
        ("L_thigh", "abdomen"),
        ("R_thigh", "thorax"),
        ("L_upper_arm", "thorax"),
        ("L_shank", "R_shank"),
        ("L_thigh", "R_thigh"),
        ("L_hand", "R_hand"),
    ] {
        assert!(has(a, b), "{a}–{b} has no contact");
    }
    // The head meets the chest with its chin only.
    assert!(pairs.iter().any(|p| p.a == "thorax" && p.b == "head" && p.b_part.is_some()), "chin–chest");
    // Joined segments have none (their joint holds them).
    assert!(!has("head", "upper_neck") && !has("L_thigh", "pelvis"), "joined segments must not be in contact");
}
