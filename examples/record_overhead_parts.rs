//! Profiling aid: where the simulation thread spends the recording overhead (create, snapshots,
//! queueing, finish) on the default scene's crash phase.
use std::path::Path;
use std::time::{Duration, Instant};

use seatlab::record::{Recorder, RecordingInfo};
use seatlab::scene::Scene;
use seatlab::sim::World;

fn settled() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("scene");
    let mut w = World::new(&scene, &path).expect("world");
    w.settle(|_| {}).expect("settle");
    w
}

fn main() {
    for _ in 0..3 {
        let mut w = settled();
        let steps = (w.duration_s() / w.dt_s()).round() as u64;
        let t = Instant::now();
        for _ in 0..steps {
            w.step().expect("step");
        }
        let bare = t.elapsed();
        let mut w = settled();
        let chans: Vec<(String, String)> = w.channels().iter().map(|c| (c.name.clone(), c.unit.to_owned())).collect();
        let info = RecordingInfo { dt_s: w.dt_s(), duration_s: w.duration_s(), ..RecordingInfo::default() };
        let t0 = Instant::now();
        let mut r = Recorder::create(Path::new("/tmp/seatlab_parts.mcap"), info, w.statics(), &chans).expect("rec");
        let create = t0.elapsed();
        let (mut snap_t, mut step_t, mut send_t) = (Duration::ZERO, Duration::ZERO, Duration::ZERO);
        for k in 0..steps {
            let a = Instant::now();
            let s = w.snapshot();
            let b = Instant::now();
            w.step().expect("step");
            let c = Instant::now();
            r.step(k, s, Some(w.sample())).expect("send");
            let d = Instant::now();
            snap_t += b - a;
            step_t += c - b;
            send_t += d - c;
        }
        let t1 = Instant::now();
        r.step(steps, w.snapshot(), None).expect("send");
        r.finish(None).expect("finish");
        let finish = t1.elapsed();
        println!(
            "bare {bare:?} | recorded: create {create:?} snapshots {snap_t:?} steps {step_t:?} queue {send_t:?} finish {finish:?} total {:?}",
            t0.elapsed()
        );
    }
}
