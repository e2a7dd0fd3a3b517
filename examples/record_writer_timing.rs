//! Profiling aid: times the simulation, the snapshots and the recorder alone on the default scene.
use seatlab::record::{Recorder, RecordingInfo};
use seatlab::scene::Scene;
use seatlab::sim::World;
use std::path::Path;

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("scene");
    let mut w = World::new(&scene, &path).expect("world");
    w.settle(|_| {}).expect("settle");
    let steps = (w.duration_s() / w.dt_s()).round() as u64;
    let mut states = Vec::new();
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        let s = w.snapshot();
        w.step().expect("step");
        states.push((s, w.sample().to_vec()));
    }
    let sim = t0.elapsed();
    let t_snap = std::time::Instant::now();
    for _ in 0..steps {
        std::hint::black_box(w.snapshot());
    }
    let snap = t_snap.elapsed();
    let chans: Vec<(String, String)> = w.channels().iter().map(|c| (c.name.clone(), c.unit.to_owned())).collect();
    let info = RecordingInfo { dt_s: w.dt_s(), duration_s: w.duration_s(), ..RecordingInfo::default() };
    let t1 = std::time::Instant::now();
    let mut r = Recorder::create(Path::new("/tmp/seatlab_writer_timing.mcap"), info, w.statics(), &chans).expect("rec");
    let created = t1.elapsed();
    for (k, (s, x)) in states.into_iter().enumerate() {
        r.step(k as u64, s, Some(&x)).expect("step");
    }
    let sent = t1.elapsed();
    r.finish(None).expect("finish");
    println!("create {created:?} sent {sent:?}");
    println!("sim+snapshot {:?}, snapshot alone {:?}, writer {:?}", sim, snap, t1.elapsed());
}
