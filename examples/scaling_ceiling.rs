//! Profiling aid: how well two fully independent simulations scale from one thread to two on this
//! machine (each thread settles and runs its own default scene, nothing shared) — the ceiling any
//! sweep's thread scaling can reach here.
use std::path::Path;
use std::time::Instant;

fn run_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = seatlab::scene::Scene::load(&path).expect("scene");
    let mut w = seatlab::sim::World::new(&scene, &path).expect("world");
    w.settle(|_| {}).expect("settles");
    for _ in 0..(w.duration_s() / w.dt_s()).round() as usize {
        w.step().expect("step");
    }
}

fn main() {
    let runs = 24;
    for round in 0..3 {
        let t = Instant::now();
        for _ in 0..runs {
            run_one();
        }
        let one = t.elapsed().as_secs_f64();
        let t = Instant::now();
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| (0..runs / 2).for_each(|_| run_one()));
            }
        });
        let two = t.elapsed().as_secs_f64();
        println!("round {round}: {runs} runs, 1 thread {one:.2} s, 2 threads {two:.2} s, scaling {:.2}x", one / two);
    }
}
