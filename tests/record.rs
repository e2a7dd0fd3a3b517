//! Recording to MCAP: record → replay equals the live run, seeking, truncation and corruption,
//! Foxglove's schemas, and a reader that is not ours (the official Python `mcap` package).

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::root;
use foxglove::Encode;
use seatlab::frame::Frame;
use seatlab::record::{ChunkCompression, Recording};
use seatlab::run::{RunOptions, run_scene};
use seatlab::scene::Scene;
use seatlab::sim::World;

struct Live {
    mcap: PathBuf,
    frames: Vec<Frame>,
    samples: Vec<Vec<f64>>,
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seatlab-record-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{e}"));
    d
}

/// The default scene recorded by `run_scene`, and the same scene stepped live (every frame and
/// sample kept).
fn live() -> &'static Live {
    static LIVE: OnceLock<Live> = OnceLock::new();
    LIVE.get_or_init(|| {
        let path = root().join("scenes/frontal_50m_3pt.ron");
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let dir = tmp("live");
        let mcap = dir.join("run.mcap");
        let opts = RunOptions { record: Some(&mcap), ..RunOptions::default() };
        run_scene(&scene, &path, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
        let mut w = World::new(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
        w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
        let steps = (w.duration_s() / w.dt_s()).round() as usize;
        let (mut frames, mut samples) = (Vec::new(), Vec::new());
        for _ in 0..steps {
            frames.push(w.frame());
            w.step().unwrap_or_else(|e| panic!("{e}"));
            samples.push(w.sample().to_vec());
        }
        frames.push(w.frame());
        Live { mcap, frames, samples }
    })
}

fn open(p: &Path) -> Recording {
    Recording::open(p).unwrap_or_else(|e| panic!("{e}"))
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A frame taken between steps shows the bodies at its time, as it shows the seat and the probes
/// (the bodies' pose at t_k is what the step from t_k starts from, and what `body_poses` gives
/// after it); before, it showed them one step late.
#[test]
fn a_frame_between_steps_shows_the_bodies_at_its_time() {
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut w = World::new(&scene, &path).unwrap_or_else(|e| panic!("{e}"));
    w.settle(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    // Into the crash, where every body moves between steps.
    for _ in 0..400 {
        w.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let started_from = w.body_poses();
    let snap = w.snapshot();
    assert!((snap.time_s - 400.0 * w.dt_s()).abs() < 1e-12, "{}", snap.time_s);
    w.step().unwrap_or_else(|e| panic!("{e}"));
    let at_its_time = w.body_poses();
    for (((p, q), now), before) in snap.poses.iter().zip(&at_its_time).zip(&started_from) {
        assert_eq!(*p, now.1.to_array(), "{}", now.0);
        assert_eq!(*q, now.2.to_array(), "{}", now.0);
        if now.0 == "head" {
            // One step earlier the head was elsewhere: the test tells the two apart.
            assert!((now.1 - before.1).length() > 1e-5, "{:?} {:?}", now.1, before.1);
        }
    }
    assert_eq!(snap.poses.len(), at_its_time.len());
}

#[test]
fn replay_gives_the_live_frames_and_channels() {
    let live = live();
    let rec = open(&live.mcap);
    assert_eq!(rec.last_step() as usize, live.frames.len() - 1);
    let table = rec.channel_table().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(table.columns[0].len(), live.samples.len());
    for (k, s) in live.samples.iter().enumerate() {
        let row: Vec<f64> = table.columns.iter().map(|c| c[k]).collect();
        assert!(same_bits(&row, s), "channels differ at step {k}");
    }
    for k in [0usize, 1, 400, 800, 1500] {
        let f = rec.frame_at(k as f64 * rec.dt_s()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f, live.frames[k], "frame at step {k}");
    }
    // With history (trail and running peaks), as `seatlab render` draws them.
    let scene_path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    let times = [0.0, 0.04, 0.08, 0.15];
    let want = seatlab::run::driver::frames_at(&scene, &scene_path, &times).unwrap_or_else(|e| panic!("{e}"));
    let got = rec.frames_with_history(&times).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(got, want);
}

#[test]
fn lz4_and_zstd_recordings_hold_the_same_frames_and_channels() {
    let live = live();
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let dir = tmp("compressed");
    let plain = open(&live.mcap);
    let plain_table = plain.channel_table().unwrap_or_else(|e| panic!("{e}"));
    let mut sizes = Vec::new();
    for (name, c) in [("lz4", ChunkCompression::Lz4), ("zstd", ChunkCompression::Zstd(1))] {
        let mcap = dir.join(format!("{name}.mcap"));
        let opts = RunOptions { record: Some(&mcap), record_compression: c, ..RunOptions::default() };
        run_scene(&scene, &path, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
        let rec = open(&mcap);
        let table = rec.channel_table().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(table.columns.len(), plain_table.columns.len(), "{name}");
        for (a, b) in table.columns.iter().zip(&plain_table.columns) {
            assert!(same_bits(a, b), "{name}: a channel differs");
        }
        for k in [0usize, 750, 1500] {
            let f = rec.frame_at(k as f64 * rec.dt_s()).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(f, live.frames[k], "{name}: frame at step {k}");
        }
        sizes.push(std::fs::metadata(&mcap).map(|m| m.len()).unwrap_or(0));
    }
    let plain_size = std::fs::metadata(&live.mcap).map(|m| m.len()).unwrap_or(0);
    assert!(sizes.iter().all(|&s| s > 0 && s < plain_size), "compressed {sizes:?} vs plain {plain_size}");
}

#[test]
fn seeking_to_50_random_times_returns_the_right_samples() {
    let live = live();
    let rec = open(&live.mcap);
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    for _ in 0..50 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let t = (x % 1_000_000) as f64 / 1e6 * 0.15;
        let k = (t / rec.dt_s()).round() as usize;
        let f = rec.frame_at(t).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f, live.frames[k], "frame at t = {t}");
        if k < live.samples.len() {
            let (ts, s) = rec.sample_at(t).unwrap_or_else(|e| panic!("{e}")).unwrap_or_else(|| panic!("no sample"));
            assert!(same_bits(&s, &live.samples[k]), "sample at t = {t} (step {k})");
            assert!((ts - k as f64 * rec.dt_s()).abs() < 1e-9, "sample time {ts} for step {k}");
        }
    }
}

#[test]
fn the_embedded_scene_reproduces_the_recorded_channels_bit_for_bit() {
    let live = live();
    let rec = open(&live.mcap);
    let dir = tmp("rerun");
    let scene_path = rec.extract_scene(&dir).unwrap_or_else(|e| panic!("{e}"));
    let original = Scene::load(&root().join("scenes/frontal_50m_3pt.ron")).unwrap_or_else(|e| panic!("{e}"));
    let embedded = Scene::load(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(embedded, original);
    let (_, _, rows) = common::run(&embedded);
    let table = rec.channel_table().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rows.len(), table.columns[0].len());
    for (k, r) in rows.iter().enumerate() {
        let recorded: Vec<f64> = table.columns.iter().map(|c| c[k]).collect();
        assert!(same_bits(r, &recorded), "step {k}");
    }
    assert!(rec.report_json().is_some_and(|r| r.contains("hic15")), "report attached");
    let events = rec.events().unwrap_or_else(|e| panic!("{e}"));
    let kinds: Vec<&str> = events.iter().map(|e| e.kind.as_str()).collect();
    for k in ["settled", "retractor", "pretensioner_fired", "contact_start"] {
        assert!(kinds.contains(&k), "event {k} in {kinds:?}");
    }
}

#[test]
fn schemas_are_foxgloves_by_name_and_content() {
    let live = live();
    let bytes = std::fs::read(&live.mcap).unwrap_or_else(|e| panic!("{e}"));
    let summary = mcap::Summary::read(&bytes).ok().flatten().unwrap_or_else(|| panic!("summary"));
    let want = [
        ("/tf", foxglove::messages::FrameTransforms::get_schema()),
        ("/scene", foxglove::messages::SceneUpdate::get_schema()),
        ("/scene/dynamic", foxglove::messages::SceneUpdate::get_schema()),
        ("/events", foxglove::messages::Log::get_schema()),
    ];
    for (topic, schema) in want {
        let schema = schema.unwrap_or_else(|| panic!("foxglove schema"));
        let ch = summary.channels.values().find(|c| c.topic == topic).unwrap_or_else(|| panic!("{topic}"));
        let got = ch.schema.as_ref().unwrap_or_else(|| panic!("{topic} schema"));
        assert_eq!(got.name, schema.name, "{topic}");
        assert_eq!(got.encoding, "protobuf");
        assert_eq!(&*got.data, &*schema.data, "{topic}: descriptor bytes");
        assert_eq!(ch.message_encoding, "protobuf");
    }
}

#[test]
fn the_official_python_mcap_reader_decodes_every_message() {
    let live = live();
    let pythonpath = common::python_with("mcap_protobuf.decoder", &["mcap", "mcap-protobuf-support"]);
    let probe = 800usize;
    let mut cmd = std::process::Command::new("python3");
    cmd.arg(root().join("tests/read_mcap.py")).arg(&live.mcap).arg(probe.to_string());
    if let Some(p) = &pythonpath {
        cmd.env("PYTHONPATH", p);
    }
    let out = cmd.output().unwrap_or_else(|e| panic!("python3: {e}"));
    assert!(out.status.success(), "read_mcap.py failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}"));
    let rec = open(&live.mcap);
    for t in rec.topics() {
        assert_eq!(v["topics"][&t.topic].as_u64(), Some(t.messages), "{}", t.topic);
        assert_eq!(v["schemas"][&t.topic].as_str(), Some(t.schema.as_str()));
    }
    let children: Vec<&str> = v["tf_children"].as_array().into_iter().flatten().filter_map(|c| c.as_str()).collect();
    let bodies: Vec<&str> = rec.statics().bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(children, bodies);
    let head = rec.channels().position(|(n, _)| n == "head.acc.vehicle.res").unwrap_or_else(|| panic!("head"));
    let py: f64 = v["probe"]["head_acc_vehicle_res"].as_str().and_then(|s| s.parse().ok()).unwrap_or(f64::NAN);
    assert_eq!(py.to_bits(), live.samples[probe][head].to_bits(), "python decodes the same value");
    let attachments: Vec<&str> = v["attachments"].as_array().into_iter().flatten().filter_map(|c| c.as_str()).collect();
    assert_eq!(attachments, ["scene.ron", "report.json"]);
    assert_eq!(v["metadata"]["seatlab"]["scene_name"].as_str(), Some("frontal_50m_3pt"));
}

/// Messages in the chunks that end at or before `offset` (from the full file's chunk index).
fn messages_in_complete_chunks(bytes: &[u8], offset: usize) -> usize {
    let summary = mcap::Summary::read(bytes).ok().flatten().unwrap_or_else(|| panic!("summary"));
    summary
        .chunk_indexes
        .iter()
        .filter(|c| (c.chunk_start_offset + c.chunk_length) as usize <= offset)
        .map(|c| {
            let rec = &bytes[c.chunk_start_offset as usize..(c.chunk_start_offset + c.chunk_length) as usize];
            match mcap::parse_record(rec[0], &rec[9..]) {
                Ok(mcap::records::Record::Chunk { header, data }) => mcap::read::ChunkReader::new(header, &data)
                    .unwrap_or_else(|e| panic!("{e}"))
                    .filter(|r| matches!(r, Ok(mcap::records::Record::Message { .. })))
                    .count(),
                _ => panic!("not a chunk"),
            }
        })
        .sum()
}

#[test]
fn truncation_at_random_offsets_never_panics_and_recovers_complete_chunks() {
    let live = live();
    let bytes = std::fs::read(&live.mcap).unwrap_or_else(|e| panic!("{e}"));
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut offsets = vec![0, 4, 8, 9, 100, bytes.len() - 1];
    for _ in 0..24 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        offsets.push((x % bytes.len() as u64) as usize);
    }
    let mut recovered = 0;
    let n = offsets.len();
    for off in offsets {
        let cut = bytes[..off].to_vec();
        match Recording::from_bytes(Path::new("cut.mcap"), cut.clone()) {
            Ok(rec) => {
                let r = rec.recovery().unwrap_or_else(|| panic!("cut at {off} not reported as recovered"));
                recovered += 1;
                assert_eq!(r.messages, messages_in_complete_chunks(&bytes, off), "messages recovered at {off}");
                let t = rec.duration_s() * 0.5;
                rec.frame_at(t).unwrap_or_else(|e| panic!("frame at {t} after cut at {off}: {e}"));
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.starts_with("cut.mcap: "), "error names the file: {msg}");
                if off >= 8 {
                    let r = seatlab::record::recover_bytes(Path::new("cut.mcap"), &cut).map(|(_, r)| r.messages);
                    assert!(
                        r.as_ref().map_or(true, |m| *m <= 2),
                        "cut at {off}: {msg}, yet {r:?} messages were recoverable"
                    );
                }
            }
        }
    }
    assert!(recovered * 2 > n, "most random cuts leave complete chunks: {recovered} of {n}");
}

#[test]
fn corrupt_and_foreign_files_give_clear_errors() {
    let live = live();
    let bytes = std::fs::read(&live.mcap).unwrap_or_else(|e| panic!("{e}"));
    let p = Path::new("bad.mcap");
    let e = Recording::from_bytes(p, b"hello, not a recording".to_vec()).err().map(|e| e.to_string());
    assert!(e.as_deref().is_some_and(|m| m.contains("not an MCAP file")), "{e:?}");
    let e = Recording::from_bytes(p, Vec::new()).err().map(|e| e.to_string());
    assert!(e.is_some_and(|m| m.contains("bad.mcap")));
    // Flipped bytes inside the data section and the summary: an error or a partial recovery.
    let mut x: u64 = 12345;
    for _ in 0..20 {
        let mut b = bytes.clone();
        for _ in 0..8 {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let i = 8 + (x >> 33) as usize % (b.len() - 8);
            b[i] ^= 0x5a;
        }
        if let Ok(rec) = Recording::from_bytes(p, b) {
            let _ = rec.frame_at(0.05);
            let _ = rec.channel_table();
        }
    }
}

#[test]
fn a_run_killed_mid_recording_leaves_a_readable_file() {
    let dir = tmp("kill");
    let text = std::fs::read_to_string(root().join("scenes/frontal_50m_3pt.ron")).unwrap_or_else(|e| panic!("{e}"));
    let long = text.replacen("duration_ms: 150.0", "duration_ms: 2000.0", 1);
    assert_ne!(long, text, "scene has duration_ms: 150.0");
    let scene = dir.join("long.ron");
    std::fs::write(&scene, long).unwrap_or_else(|e| panic!("{e}"));
    let mcap = dir.join("killed.mcap");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_seatlab"))
        .args(["run", "--quiet", "--out"])
        .arg(dir.join("out"))
        .arg("--record")
        .arg(&mcap)
        .arg(&scene)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("{e}"));
    // Until the run ends the recording is written as `killed.mcap.partial` (so a failed run
    // never replaces an earlier `killed.mcap`); that is the file a killed run leaves.
    let partial = dir.join("killed.mcap.partial");
    let start = std::time::Instant::now();
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 3_000_000 {
        assert!(start.elapsed().as_secs() < 120, "recording did not grow");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap_or_else(|e| panic!("{e}"));
    let _ = child.wait();
    assert!(!mcap.exists(), "an unfinished recording does not take the final name");
    let rec = open(&partial);
    let r = rec.recovery().unwrap_or_else(|| panic!("a killed run has no summary"));
    assert!(r.messages > 100 && r.chunks >= 1, "{r}");
    assert!(rec.report_json().is_none());
    let f = rec.frame_at(rec.duration_s()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.bodies.len(), 20);
    let out = dir.join("fixed.mcap");
    let again = seatlab::record::recover_file(&partial, &out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.messages, r.messages);
    assert!(open(&out).recovery().is_none(), "the recovered file is a complete MCAP");
}
