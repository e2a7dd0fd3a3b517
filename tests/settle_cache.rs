//! Settled worlds shared between runs: a duplicated world steps to the same bits, and a sweep
//! that settles once per settling-relevant configuration gives the bits of separate runs.

mod common;

use common::root;
use seatlab::scene::Scene;
use seatlab::sim::World;

fn crash_samples(w: &mut World, steps: usize) -> Vec<Vec<u64>> {
    (0..steps)
        .map(|_| {
            w.step().unwrap_or_else(|e| panic!("{e}"));
            w.sample().iter().map(|v| v.to_bits()).collect()
        })
        .collect()
}

#[test]
fn a_duplicated_settled_world_steps_to_the_same_bits() {
    for name in [
        "frontal_50m_3pt.ron",
        "seed002_suspension_belt_on_seat.ron",
        "rear_bench_2x50m.ron",
        "frontal_50m_3pt_airbag.ron",
    ] {
        let path = root().join("scenes").join(name);
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut a = World::new(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
        a.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
        let mut b = a.duplicate();
        let (sa, sb) = (crash_samples(&mut a, 600), crash_samples(&mut b, 600));
        assert!(sa == sb, "{name}: the duplicate diverged");
    }
}

/// Runs a small sweep through the library and each of its runs on its own; every criterion
/// must agree to the bit.
fn sweep_equals_separate_runs(backset_mm: f64) -> bool {
    use seatlab::sweep::{SweepOptions, run_sweep};
    let dir = std::env::temp_dir().join(format!("seatlab-settle-cache-{}-{backset_mm}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(root().join("scenes/rear_50m_headrest.ron")).unwrap_or_else(|e| panic!("{e}"));
    let text = text.replacen("duration_ms: 200.0", "duration_ms: 80.0", 1).replacen(
        "backset_mm: 40.0",
        &format!("backset_mm: {backset_mm:.1}"),
        1,
    );
    std::fs::write(dir.join("base.ron"), text).unwrap_or_else(|e| panic!("{e}"));
    let sweep = dir.join("s.sweep.ron");
    std::fs::write(
        &sweep,
        r#"(name: "cache", base: "base.ron", blocks: [(design: Factorial, parameters: [
            (path: "seat.headrest.law.Linear.stiffness_n_per_m", values: List([5000.0, 20000.0])),
            (path: "pulse.shape.Triangle.peak_g", values: List([8.0, 12.0])),
            (path: "belts[0].stiffness_scale", values: List([0.8, 1.2])),
        ])])"#,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let plan = seatlab::sweep::Plan::load(&sweep).unwrap_or_else(|e| panic!("{e}"));
    let table = run_sweep(&plan, &SweepOptions { threads: 2, ..SweepOptions::default() }, |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(table.rows.len(), 8);
    let mut loaded = false;
    for run in &plan.runs {
        let scene = plan.scene_for(run).unwrap_or_else(|e| panic!("{e}"));
        let mut w = World::new(&scene, &plan.base_path).unwrap_or_else(|e| panic!("{e}"));
        w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
        loaded |= w.headrest_loaded_while_settling();
    }
    rows_equal_separate_runs(&plan, &table);
    loaded
}

/// Asserts that each row of a sweep has, to the bit, the criteria of its run made on its own;
/// returns those criteria.
fn rows_equal_separate_runs(
    plan: &seatlab::sweep::Plan,
    table: &seatlab::sweep::results::ResultsTable,
) -> Vec<std::collections::BTreeMap<String, f64>> {
    let mut out = Vec::new();
    for (run, row) in plan.runs.iter().zip(&table.rows) {
        let scene = plan.scene_for(run).unwrap_or_else(|e| panic!("{e}"));
        let report = seatlab::run::run_scene(&scene, &plan.base_path, &Default::default(), |_, _| {})
            .unwrap_or_else(|e| panic!("{e}"));
        let (alone, _) = seatlab::sweep::results::criterion_columns(report.criteria.as_ref().expect("criteria"));
        assert_eq!(row.status, "ok");
        assert_eq!(alone.len(), row.criteria.len(), "run {}", run.index);
        for (k, v) in &alone {
            assert_eq!(row.criteria.get(k).map(|x| x.to_bits()), Some(v.to_bits()), "run {}: {k}", run.index);
        }
        out.push(alone);
    }
    out
}

#[test]
fn sweeps_that_share_a_settling_give_the_bits_of_separate_runs() {
    // 40 mm backset: the head is clear of the headrest while settling, all 8 runs share one.
    assert!(!sweep_equals_separate_runs(40.0), "the head should not load the headrest while settling");
    // Head against the headrest while settling: its stiffness shapes the settled state, so runs
    // of different stiffness settle on their own; still the bits of separate runs.
    assert!(sweep_equals_separate_runs(0.0), "the head should load the headrest while settling");
}

#[test]
fn airbag_variants_share_a_settling_and_give_the_bits_of_separate_runs() {
    use seatlab::sweep::{SweepOptions, run_sweep};
    let dir = std::env::temp_dir().join(format!("seatlab-settle-cache-bag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    common::write_short_base(&dir, "frontal_50m_3pt_airbag.ron", 90.0);
    let sweep = dir.join("s.sweep.ron");
    std::fs::write(
        &sweep,
        r#"(name: "bag", base: "base.ron", blocks: [(design: Factorial, parameters: [
            (path: "airbags[0].vents[0].area_mm2", values: List([500.0, 2500.0])),
            (path: "airbags[0].inflator.scale", values: List([0.8, 1.2])),
        ])])"#,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let plan = seatlab::sweep::Plan::load(&sweep).unwrap_or_else(|e| panic!("{e}"));
    let table = run_sweep(&plan, &SweepOptions { threads: 2, ..SweepOptions::default() }, |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(table.rows.len(), 4);
    let keys: Vec<String> = plan
        .runs
        .iter()
        .map(|r| seatlab::sim::settling_key(&plan.scene_for(r).unwrap_or_else(|e| panic!("{e}"))))
        .collect();
    assert!(keys.iter().all(|k| *k == keys[0]), "airbag settings do not change the settled state");
    let hic: Vec<f64> = rows_equal_separate_runs(&plan, &table)
        .iter()
        .map(|c| c.iter().find(|(k, _)| k.starts_with("hic15")).map_or(0.0, |(_, v)| *v))
        .collect();
    assert!(hic.windows(2).any(|w| w[0] != w[1]), "the variants differ: {hic:?}");
}

/// A world of `scene` settled as the caches settle it (without belts, which act after t = 0),
/// then given the scene's crash settings.
fn settled_for(scene: &Scene, path: &std::path::Path) -> World {
    let mut bare = scene.clone();
    bare.belts.clear();
    let mut w = World::new(&bare, path).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    w
}

#[test]
fn a_headrest_moved_clear_of_the_settling_head_reuses_the_settling_bit_for_bit() {
    let path = root().join("scenes/rear_50m_headrest.ron");
    let base = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let with = |backset_mm: f64, tilt_deg: f64, height_mm: f64, stiffness: Option<f64>| {
        let mut s = base.clone();
        let h = s.seat.as_mut().and_then(|s| s.headrest.as_mut()).expect("the scene has a headrest");
        (h.backset_mm, h.tilt_deg, h.height_mm) = (backset_mm, tilt_deg, h.height_mm + height_mm);
        if let (Some(k), seatlab::scene::ContactLaw::Linear { stiffness_n_per_m, .. }) = (stiffness, &mut h.law) {
            *stiffness_n_per_m = k;
        }
        s
    };
    let first = with(40.0, 0.0, 0.0, None);
    let settled = settled_for(&first, &path);
    assert!(!settled.headrest_loaded_while_settling());
    for (backset, tilt, height, stiffness) in [
        (60.0, 0.0, 0.0, None),
        (80.0, 10.0, 0.0, Some(5000.0)),
        (70.0, 5.0, -10.0, None),
        (40.0, 0.0, 0.0, Some(20000.0)),
    ] {
        let scene = with(backset, tilt, height, stiffness);
        assert_eq!(seatlab::sim::settling_key(&scene), seatlab::sim::settling_key(&first));
        assert!(settled.settling_fits(&scene), "backset {backset} mm, tilt {tilt}°: the head stayed clear");
        let mut reused = settled.duplicate();
        reused.apply_crash_settings(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
        let mut fresh = settled_for(&scene, &path);
        fresh.apply_crash_settings(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            crash_samples(&mut reused, 800) == crash_samples(&mut fresh, 800),
            "backset {backset} mm, tilt {tilt}°: the reused settling diverged from its own"
        );
    }
    // A headrest moved into the head's reach is not reused: it would have shaped the settling.
    assert!(!settled.settling_fits(&with(0.0, 0.0, 0.0, None)));
    assert!(!settled.settling_fits(&with(-30.0, 0.0, 0.0, None)));
    // Nor is a settling whose own headrest the head reached.
    let touched = settled_for(&with(0.0, 0.0, 0.0, None), &path);
    assert!(!touched.settling_fits(&with(60.0, 0.0, 0.0, None)));
}
