//! Refactors change no result: every channel of every shipped scene, every study sweep's `results.csv` and the rendered golden frames hash to the values stored in `tests/data/result_hashes.txt` (`UPDATE_HASHES=1` rewrites them after an intended change).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::root;
use seatlab::scene::Scene;
use seatlab::sim::World;

fn hashes_file() -> PathBuf {
    root().join("tests/data/result_hashes.txt")
}

fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// Hash of every channel name and every sample's bits, steps in order.
fn scene_hash(path: &Path) -> u64 {
    let scene = Scene::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut w = World::new(&scene, path).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut h = 0xcbf2_9ce4_8422_2325;
    for c in w.channels() {
        fnv(&mut h, c.name.as_bytes());
    }
    let steps = (w.duration_s() / w.dt_s()).round() as usize;
    for _ in 0..steps {
        w.step().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for v in w.sample() {
            fnv(&mut h, &v.to_bits().to_le_bytes());
        }
    }
    h
}

fn sweep_hash(path: &Path) -> u64 {
    let plan = seatlab::sweep::Plan::load(path).unwrap_or_else(|e| panic!("{e}"));
    let opts = seatlab::sweep::SweepOptions { threads: 2, ..Default::default() };
    let table = seatlab::sweep::run_sweep(&plan, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut h = 0xcbf2_9ce4_8422_2325;
    fnv(&mut h, table.to_csv().as_bytes());
    h
}

fn sorted(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    v.sort();
    v
}

fn compare(kind: &str, now: &BTreeMap<String, u64>) {
    let text = std::fs::read_to_string(hashes_file()).unwrap_or_default();
    if std::env::var_os("UPDATE_HASHES").is_some() {
        let mut all: BTreeMap<String, String> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .filter_map(|l| l.split_once(' ').map(|(k, v)| (k.to_owned(), v.to_owned())))
            .filter(|(k, _)| !k.starts_with(&format!("{kind}:")))
            .collect();
        all.extend(now.iter().map(|(k, v)| (k.clone(), format!("{v:016x}"))));
        let mut out = String::from("# name hash (FNV-1a 64): tests/bit_identity.rs\n");
        for (k, v) in all {
            out.push_str(&format!("{k} {v}\n"));
        }
        std::fs::create_dir_all(root().join("tests/data")).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(hashes_file(), out).unwrap_or_else(|e| panic!("{e}"));
        return;
    }
    let stored: BTreeMap<&str, &str> =
        text.lines().filter(|l| l.starts_with(&format!("{kind}:"))).filter_map(|l| l.split_once(' ')).collect();
    assert_eq!(stored.len(), now.len(), "{kind}: stored {:?}, computed {:?}", stored.keys(), now.keys());
    for (k, v) in now {
        assert_eq!(stored.get(k.as_str()).copied(), Some(format!("{v:016x}").as_str()), "{k} changed");
    }
}

#[test]
fn every_shipped_scene_gives_the_stored_channels_bit_for_bit() {
    let now: BTreeMap<String, u64> = sorted(&root().join("scenes"), ".ron")
        .iter()
        .map(|p| (format!("scene:{}", p.file_name().unwrap_or_default().to_string_lossy()), scene_hash(p)))
        .collect();
    compare("scene", &now);
}

#[test]
fn every_study_sweep_gives_the_stored_results_bit_for_bit() {
    let now: BTreeMap<String, u64> = sorted(&root().join("scenes/studies"), ".sweep.ron")
        .iter()
        .map(|p| (format!("sweep:{}", p.file_name().unwrap_or_default().to_string_lossy()), sweep_hash(p)))
        .collect();
    compare("sweep", &now);
}

#[cfg(feature = "gui")]
#[test]
fn the_golden_frames_render_to_the_stored_pixels() {
    use seatlab::render::{Camera, Msaa, RenderOptions, Renderer, View};
    let r = Renderer::new_headless_on(wgpu::Backends::GL, Msaa::Off).unwrap_or_else(|e| panic!("{e}"));
    let mut now = BTreeMap::new();
    for scene in ["frontal_50m_3pt.ron", "rear_bench_2x50m.ron"] {
        let path = root().join("scenes").join(scene);
        let s = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let frames = seatlab::run::driver::frames_at(&s, &path, &[0.0, 0.08]).unwrap_or_else(|e| panic!("{e}"));
        for (f, t) in frames.iter().zip(["000ms", "080ms"]) {
            for view in [View::Side, View::Iso] {
                let opts = RenderOptions { width: 320, height: 180, ..RenderOptions::default() };
                let img = r.render(f, &Camera::fit(view, f), &opts).unwrap_or_else(|e| panic!("{e}"));
                let mut h = 0xcbf2_9ce4_8422_2325;
                fnv(&mut h, &img.rgba);
                now.insert(format!("frame:{scene}:{t}:{view:?}"), h);
            }
        }
    }
    compare("frame", &now);
}
