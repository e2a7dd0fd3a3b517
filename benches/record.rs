//! Benchmarks: recording overhead on the default scene (crash phase and whole run), a whole run
//! with `seatlab run`'s outputs, bytes per simulated second, and seek latency in a 60 s recording.

// criterion_group! generates undocumented public functions.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use seatlab::frame::Snapshot;
use seatlab::record::{ChunkCompression, Recorder, Recording, RecordingInfo};
use seatlab::run::{RunOptions, run_scene};
use seatlab::scene::Scene;
use seatlab::sim::World;

fn scene() -> (Scene, PathBuf) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    (Scene::load(&path).expect("default scene"), path)
}

fn settled() -> World {
    let (s, p) = scene();
    let mut w = World::new(&s, &p).expect("world");
    w.settle(|_| {}).expect("settles");
    w
}

fn info(w: &World, dt_s: f64, duration_s: f64, compression: ChunkCompression) -> RecordingInfo {
    RecordingInfo {
        scene_name: "bench".into(),
        scene_ron: scene().0.to_ron_string(),
        dt_s,
        duration_s,
        settled_kinetic_energy_j: w.kinetic_energy_j(),
        compression,
        ..RecordingInfo::default()
    }
}

/// Keeps one core busy (a spinning thread) until dropped: what a sweep on every core leaves the
/// recorder's writer thread.
struct OtherCoreBusy {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl OtherCoreBusy {
    fn start() -> Self {
        use std::sync::atomic::{AtomicBool, Ordering};
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut x = 1u64;
            while !flag.load(Ordering::Relaxed) {
                for _ in 0..10_000 {
                    x = std::hint::black_box(x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1));
                }
            }
        });
        Self { stop, thread: Some(thread) }
    }
}

impl Drop for OtherCoreBusy {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn channels(w: &World) -> Vec<(String, String)> {
    w.channels().iter().map(|c| (c.name.clone(), c.unit.to_owned())).collect()
}

/// The crash phase, recorded to `out` with this compression when given.
fn crash(mut w: World, out: Option<(&Path, ChunkCompression)>) -> World {
    let steps = (w.duration_s() / w.dt_s()).round() as u64;
    let mut rec = out.map(|(p, c)| {
        Recorder::create(p, info(&w, w.dt_s(), w.duration_s(), c), w.statics(), &channels(&w)).expect("recorder")
    });
    // As `seatlab run --record` does it: each state into a snapshot the recorder hands round.
    for k in 0..steps {
        let snap = rec.as_mut().map(|r| {
            let mut s = r.snapshot_slot();
            w.snapshot_into(&mut s);
            s
        });
        w.step().expect("step");
        if let (Some(r), Some(s)) = (&mut rec, snap) {
            r.step(k, s, Some(w.sample())).expect("record");
        }
    }
    if let Some(mut r) = rec {
        let mut s = r.snapshot_slot();
        w.snapshot_into(&mut s);
        r.step(steps, s, None).expect("record");
        r.finish(None).expect("finish");
    }
    w
}

fn benches(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("seatlab-bench-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let file = dir.join("crash.mcap");
    let mut g = c.benchmark_group("record");
    g.sample_size(10);
    g.bench_function("crash_150ms_unrecorded", |b| {
        b.iter_batched(settled, |w| crash(w, None), BatchSize::PerIteration)
    });
    g.bench_function("crash_150ms_recorded", |b| {
        b.iter_batched(settled, |w| crash(w, Some((&file, ChunkCompression::default()))), BatchSize::PerIteration)
    });
    // The same with a spinning thread on the other core, started before and stopped after each
    // measured crash phase (the settling is not timed), for each compression the recorder offers.
    g.bench_function("crash_150ms_unrecorded_other_core_busy", |b| {
        b.iter_batched(
            || (settled(), OtherCoreBusy::start()),
            |(w, busy)| {
                let w = crash(w, None);
                drop(busy);
                w
            },
            BatchSize::PerIteration,
        )
    });
    let compressions =
        [("none", ChunkCompression::None), ("lz4", ChunkCompression::Lz4), ("zstd1", ChunkCompression::Zstd(1))];
    for (name, c) in compressions {
        g.bench_function(format!("crash_150ms_recorded_{name}_other_core_busy"), |b| {
            b.iter_batched(
                || (settled(), OtherCoreBusy::start()),
                |(w, busy)| {
                    let w = crash(w, Some((&file, c)));
                    drop(busy);
                    w
                },
                BatchSize::PerIteration,
            )
        });
    }
    let (s, p) = scene();
    g.bench_function("run_default_scene_unrecorded", |b| {
        b.iter(|| run_scene(&s, &p, &RunOptions::default(), |_, _| {}).expect("run"))
    });
    g.bench_function("run_default_scene_recorded", |b| {
        let opts = RunOptions { record: Some(&file), ..RunOptions::default() };
        b.iter(|| run_scene(&s, &p, &opts, |_, _| {}).expect("run"))
    });
    // What `seatlab run` does: the run and its outputs, channels.csv (every channel at every
    // sample), channels_index.csv and report.json.
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).expect("tmp");
    g.bench_function("run_default_scene_with_outputs", |b| {
        let opts = RunOptions { out_dir: Some(&out_dir), ..RunOptions::default() };
        b.iter(|| run_scene(&s, &p, &opts, |_, _| {}).expect("run"))
    });
    g.finish();
    let bytes = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0);
    let w = settled();
    eprintln!(
        "recording of the default scene: {bytes} bytes for {:.3} s simulated = {:.1} MB per simulated second",
        w.duration_s(),
        bytes as f64 / w.duration_s() / 1e6
    );

    // A 60 s recording at 1 kHz: the default scene's 150 ms of real states and samples, cycled.
    let mut w = settled();
    let steps = (w.duration_s() / w.dt_s()).round() as usize;
    let mut states: Vec<(Snapshot, Vec<f64>)> = Vec::with_capacity(steps);
    for _ in 0..steps {
        let snap = w.snapshot();
        w.step().expect("step");
        states.push((snap, w.sample().to_vec()));
    }
    let long = dir.join("long.mcap");
    let n = 60_000u64;
    let mut rec =
        Recorder::create(&long, info(&w, 1e-3, 60.0, ChunkCompression::default()), w.statics(), &channels(&w))
            .expect("recorder");
    for k in 0..=n {
        let (mut snap, sample) = states[k as usize % states.len()].clone();
        snap.time_s = k as f64 * 1e-3;
        rec.step(k, snap, (k < n).then_some(sample.as_slice())).expect("record");
    }
    rec.finish(None).expect("finish");
    let r = Recording::open(&long).expect("open");
    eprintln!(
        "60 s recording: {} bytes, {:.1} s, {} topics",
        std::fs::metadata(&long).map(|m| m.len()).unwrap_or(0),
        r.duration_s(),
        r.topics().len()
    );
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next_t = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % 60_000) as f64 * 1e-3
    };
    let mut g = c.benchmark_group("seek_60s");
    g.bench_function("frame_at_random_time", |b| b.iter(|| r.frame_at(next_t()).expect("frame")));
    g.bench_function("sample_at_random_time", |b| b.iter(|| r.sample_at(next_t()).expect("sample")));
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(record_benches, benches);
criterion_main!(record_benches);
