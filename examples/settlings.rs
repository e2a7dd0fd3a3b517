//! Profiling aid: how many settlings a sweep's runs need through the settle cache (run one after
//! another, in the sweep's order), and how long they take on one thread.
use seatlab::run::{RunOptions, settle_cache::SettleCache};

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| "scenes/studies/seed004_all.sweep.ron".to_owned());
    let plan = seatlab::sweep::Plan::load(std::path::Path::new(&path)).expect("sweep");
    let cache = SettleCache::default();
    let t = std::time::Instant::now();
    for run in &plan.runs {
        let scene = plan.scene_for(run).expect("scene");
        cache.run(&scene, &plan.base_path, &RunOptions::default()).expect("run");
    }
    println!(
        "{}: {} runs, {} settlings, {:.2} s on one thread",
        path,
        plan.runs.len(),
        cache.settlings(),
        t.elapsed().as_secs_f64()
    );
}
