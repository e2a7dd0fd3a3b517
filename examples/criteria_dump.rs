//! Prints every shipped scene's criteria report as JSON (full precision), to compare two builds bit for bit.

use std::path::Path;

use seatlab::criteria::{ChannelTable, Dummy, Impact, LimitSets, evaluate};
use seatlab::scene::Scene;
use seatlab::sim::World;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut paths: Vec<_> =
        std::fs::read_dir(&root).expect("scenes").filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.retain(|p| p.extension().is_some_and(|x| x == "ron"));
    paths.sort();
    let limits = LimitSets::shipped();
    for path in paths {
        let scene = Scene::load(&path).expect("scene");
        let mut w = World::new(&scene, &path).expect("world");
        w.settle(|_| {}).expect("settles");
        let mut columns = vec![Vec::new(); w.channels().len()];
        for _ in 0..(w.duration_s() / w.dt_s()).round() as usize {
            w.step().expect("step");
            for (c, &v) in columns.iter_mut().zip(w.sample()) {
                c.push(v);
            }
        }
        let table = ChannelTable {
            dt_s: w.dt_s(),
            t0_s: 0.0,
            names: w.channels().iter().map(|c| c.name.clone()).collect(),
            columns,
        };
        for (dummy, impact) in [(Dummy::M50, Impact::Frontal), (Dummy::F05, Impact::Rear)] {
            let r = evaluate(&table, dummy, impact, &limits);
            println!("{} {}", path.display(), serde_json::to_string(&r).expect("json"));
        }
    }
}
