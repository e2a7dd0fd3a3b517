//! Helpers shared by the integration tests: build scenes from RON text, run them, read channels.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use seatlab::scene::Scene;
use seatlab::sim::World;

/// Parses a scene from RON text (panics with the error: test scenes are ours).
pub fn scene(text: &str) -> Scene {
    Scene::from_ron_str(text, Path::new("test.ron")).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs the crash phase of a scene, returning (times, samples) and the channel names.
pub fn run(scene: &Scene) -> (Vec<String>, Vec<f64>, Vec<Vec<f64>>) {
    let mut w = World::new(scene, Path::new("test.ron")).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<String> = w.channels().iter().map(|c| c.name.clone()).collect();
    let steps = (w.duration_s() / w.dt_s()).round() as usize;
    let mut times = Vec::with_capacity(steps);
    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        times.push(w.time_s());
        w.step().unwrap_or_else(|e| panic!("{e}"));
        rows.push(w.sample().to_vec());
    }
    (names, times, rows)
}

/// Column of channel `name`.
pub fn column(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no channel {name}"));
    rows.iter().map(|r| r[i]).collect()
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Relative error |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A Python that can import `module`: the system one, or one with `packages` installed from PyPI
/// under `target/pydeps` (returned as the PYTHONPATH to use).
pub fn python_with(module: &str, packages: &[&str]) -> Option<PathBuf> {
    use std::process::Command;
    let ok = |pythonpath: Option<&Path>| {
        let mut c = Command::new("python3");
        c.args(["-c", &format!("import {module}")]);
        if let Some(p) = pythonpath {
            c.env("PYTHONPATH", p);
        }
        c.output().is_ok_and(|o| o.status.success())
    };
    if ok(None) {
        return None;
    }
    let deps = root().join("target/pydeps");
    if !ok(Some(&deps)) {
        let out = Command::new("python3")
            .args(["-m", "pip", "install", "--quiet", "--target"])
            .arg(&deps)
            .args(packages)
            .output()
            .expect("python3 runs");
        assert!(out.status.success(), "pip install {packages:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    assert!(ok(Some(&deps)), "{module} not importable after install");
    Some(deps)
}

/// The shipped scenes (`scenes/*.ron`), sorted.
pub fn shipped_scenes() -> Vec<PathBuf> {
    let mut scenes: Vec<_> = std::fs::read_dir(root().join("scenes"))
        .expect("scenes/")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    scenes.sort();
    scenes
}

/// Writes `dir/base.ron`: the shipped scene `scene_file` with its 150 ms run shortened to
/// `duration_ms` (a sweep's quick base scene).
#[allow(dead_code)]
pub fn write_short_base(dir: &std::path::Path, scene_file: &str, duration_ms: f64) {
    let text = std::fs::read_to_string(root().join("scenes").join(scene_file)).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(
        dir.join("base.ron"),
        text.replacen("duration_ms: 150.0", &format!("duration_ms: {duration_ms:.1}"), 1),
    )
    .unwrap_or_else(|e| panic!("{e}"));
}
