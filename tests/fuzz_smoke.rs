//! Fixed-seed fuzzing of the scene parser and validation, the sweep parser and design expansion, and the MCAP reader, inspect and recover, seeded from `scenes/` and a recorded run; `SEATLAB_FUZZ_SECS=600` turns each target's bounded smoke run into a long one.

mod common;

use std::path::PathBuf;
use std::time::Duration;

use common::root;
use seatlab::fuzzing;

/// Cases per target in the smoke run, and the wall-clock cap (a long run: `SEATLAB_FUZZ_SECS`).
fn budget(smoke_cases: u64) -> (u64, Duration) {
    match std::env::var("SEATLAB_FUZZ_SECS").ok().and_then(|s| s.parse::<u64>().ok()) {
        Some(secs) => (u64::MAX, Duration::from_secs(secs)),
        None => (smoke_cases, Duration::from_secs(120)),
    }
}

fn seed() -> u64 {
    std::env::var("SEATLAB_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(20_261_216)
}

fn files(dir: &std::path::Path, suffix: &str) -> Vec<Vec<u8>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.to_string_lossy().ends_with(suffix)).collect())
        .unwrap_or_default();
    v.sort();
    v.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

fn findings(name: &str) -> PathBuf {
    root().join("target/fuzz-findings").join(name)
}

fn report(name: &str, s: &fuzzing::FuzzStats) {
    println!("fuzz {name}: {} cases, slowest {:.3} s, {} findings", s.cases, s.slowest_s, s.findings.len());
    assert!(s.findings.is_empty(), "{name}: inputs that panic: {:?}", s.findings);
    assert!(s.slowest_s < 10.0, "{name}: an input took {:.1} s (a hang?)", s.slowest_s);
}

#[test]
fn fuzz_scene_parser_and_validation() {
    let mut seeds = files(&root().join("scenes"), ".ron");
    seeds.retain(|s| !String::from_utf8_lossy(s).contains("blocks:"));
    // Inputs that once panicked run first, every time.
    seeds.extend(files(&root().join("tests/data/fuzz_regressions/scene"), ".ron"));
    assert!(seeds.len() >= 10, "{} scene seeds", seeds.len());
    let (cases, time) = budget(1500);
    let s = fuzzing::fuzz(fuzzing::scene, &seeds, true, seed(), cases, time, &findings("scene"));
    report("scene", &s);
}

#[test]
fn fuzz_sweep_parser_and_design_expansion() {
    let seeds = files(&root().join("scenes/studies"), ".sweep.ron");
    assert!(seeds.len() >= 3, "{} sweep seeds", seeds.len());
    let (cases, time) = budget(300);
    let s = fuzzing::fuzz(fuzzing::sweep, &seeds, true, seed(), cases, time, &findings("sweep"));
    report("sweep", &s);
}

#[test]
fn fuzz_mcap_reader_inspect_and_recover() {
    // A short run of the default scene keeps each case cheap; its chunks, attachments, metadata
    // and summary have every record kind of a long one.
    let dir = std::env::temp_dir().join(format!("seatlab-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(root().join("scenes/frontal_50m_3pt.ron")).unwrap_or_else(|e| panic!("{e}"));
    let short = text.replacen("duration_ms: 150.0", "duration_ms: 12.0", 1);
    let scene_path = root().join("scenes/fuzz_seed.ron");
    let scene = seatlab::scene::Scene::from_ron_str(&short, &scene_path).unwrap_or_else(|e| panic!("{e}"));
    let mcap = dir.join("seed.mcap");
    let opts = seatlab::run::RunOptions { record: Some(&mcap), ..Default::default() };
    seatlab::run::run_scene(&scene, &scene_path, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let whole = std::fs::read(&mcap).unwrap_or_else(|e| panic!("{e}"));
    let seeds = vec![whole.clone(), whole[..whole.len() / 2].to_vec(), whole[..whole.len() - 30].to_vec()];
    let (cases, time) = budget(400);
    let s = fuzzing::fuzz(fuzzing::mcap, &seeds, false, seed(), cases, time, &findings("mcap"));
    report("mcap", &s);
}

/// `SEATLAB_FUZZ_REPLAY=DIR` (files named by target: `scene`, `sweep` or `mcap` in the path)
/// runs each saved input again with the panic message shown.
#[test]
fn replay_saved_findings() {
    let Some(dir) = std::env::var_os("SEATLAB_FUZZ_REPLAY") else { return };
    let dir = PathBuf::from(dir);
    let target: fn(&[u8]) = match dir.to_string_lossy() {
        d if d.contains("sweep") => fuzzing::sweep,
        d if d.contains("mcap") => fuzzing::mcap,
        _ => fuzzing::scene,
    };
    let mut paths: Vec<PathBuf> =
        std::fs::read_dir(&dir).map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).collect()).unwrap_or_default();
    paths.sort();
    let mut failed = 0;
    for p in &paths {
        let data = std::fs::read(p).unwrap_or_default();
        if std::panic::catch_unwind(|| target(&data)).is_err() {
            println!("^^^ {}", p.display());
            failed += 1;
        }
    }
    assert_eq!(failed, 0, "{failed} of {} saved inputs still panic", paths.len());
}
