//! The ISO-MME export re-read by pyisomme (PyPI), a reader that is not SeatLab's, with the same values.

mod common;

use std::path::PathBuf;
use std::process::Command;

use common::root;
use seatlab::run::{RunOptions, run_scene};
use seatlab::scene::Scene;

/// A Python that can import pyisomme (installed under `target/pydeps` when missing).
fn python_with_pyisomme() -> (String, Option<PathBuf>) {
    ("python3".into(), common::python_with("pyisomme", &["pyisomme"]))
}

#[test]
fn iso_mme_export_reads_back_in_pyisomme_with_the_same_values() {
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let dir = std::env::temp_dir().join(format!("seatlab-isomme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mme_dir = dir.join("mme");
    let opts = RunOptions { out_dir: Some(&dir), iso_mme_dir: Some(&mme_dir), ..RunOptions::default() };
    run_scene(&scene, &path, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));

    let (py, pythonpath) = python_with_pyisomme();
    let mut cmd = Command::new(py);
    cmd.arg(root().join("tests/read_iso_mme.py")).arg(mme_dir.join(format!("{}.mme", scene.name)));
    if let Some(p) = pythonpath {
        cmd.env("PYTHONPATH", p);
    }
    let out = cmd.output().expect("python runs");
    assert!(out.status.success(), "pyisomme failed: {}", String::from_utf8_lossy(&out.stderr));
    let read: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json from the reader");

    // Our own values: channels.csv, whose coded columns carry the same codes and signs.
    let csv = std::fs::read_to_string(dir.join("channels.csv")).expect("csv");
    let mut lines = csv.lines();
    let header: Vec<String> =
        lines.next().expect("header").split(',').map(|h| h.split(" [").next().unwrap_or("").to_owned()).collect();
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
    let obj = read.as_object().expect("object");
    assert!(obj.len() >= 30, "{} channels read back", obj.len());
    for code in [
        "11HEAD0000H3ACX0",
        "11NECKUP00H3FOZ0",
        "11NECKUP00H3MOY0",
        "11CHST0000H3ACR0",
        "11SEBE0000B3FO00",
        "11FEMRLE00H3FOZ0",
    ] {
        let ch = &obj[code];
        let k = header.iter().position(|h| h == code).unwrap_or_else(|| panic!("{code} in channels.csv"));
        let col: Vec<f64> = rows.iter().map(|r| r[k]).collect();
        assert_eq!(ch["n"].as_u64(), Some(col.len() as u64), "{code}");
        assert!((ch["dt"].as_f64().unwrap_or(0.0) - 1e-4).abs() < 1e-12, "{code}");
        let max = col.iter().copied().fold(f64::MIN, f64::max);
        let min = col.iter().copied().fold(f64::MAX, f64::min);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * b.abs().max(1.0);
        assert!(close(ch["max"].as_f64().unwrap_or(f64::NAN), max), "{code} max {} vs {max}", ch["max"]);
        assert!(close(ch["min"].as_f64().unwrap_or(f64::NAN), min), "{code} min");
        assert!(close(ch["at_500"].as_f64().unwrap_or(f64::NAN), col[500]), "{code} sample 500");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_occupants_get_codes_at_their_seat_positions_each_code_once() {
    let path = root().join("scenes/rear_bench_2x50m.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut w = seatlab::sim::World::new(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = w.channels().iter().map(|c| c.name.as_str()).collect();
    let codes = seatlab::run::iso_codes(&scene, &names);
    let code_of = |ch: &str| {
        let i = names.iter().position(|n| *n == ch).unwrap_or_else(|| panic!("no channel {ch}"));
        codes[i].as_ref().map(|c| c.code.clone())
    };
    assert_eq!(code_of("rear_left.head.acc.sae.x").as_deref(), Some("14HEAD0000H3ACX0"));
    assert_eq!(code_of("rear_right.head.acc.sae.x").as_deref(), Some("16HEAD0000H3ACX0"));
    assert_eq!(code_of("belt.belt_left.lap.tension").as_deref(), Some("14SEBE0000B6FO00"));
    assert_eq!(code_of("belt.belt_right.shoulder.tension").as_deref(), Some("16SEBE0000B3FO00"));
    assert_eq!(code_of("vehicle.decel").as_deref(), Some("10SLED000000ACX0"));
    let all: Vec<&String> = codes.iter().flatten().map(|c| &c.code).collect();
    let unique: std::collections::BTreeSet<&String> = all.iter().copied().collect();
    assert_eq!(all.len(), unique.len(), "every code names one channel");
    assert!(all.len() > 60, "{} coded channels", all.len());
}
