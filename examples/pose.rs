//! Prints the positioned and settled pose of a scene (developer aid).
fn main() {
    let path = std::path::PathBuf::from(std::env::args().nth(1).expect("scene path"));
    let scene = seatlab::scene::Scene::load(&path).expect("scene");
    let mut w = seatlab::sim::World::new(&scene, &path).expect("world");
    for (n, p, q, _, _) in w.body_poses() {
        println!(
            "{n:12} {:8.1} {:8.1} {:8.1}  pitch {:6.1}",
            p.x * 1e3,
            p.y * 1e3,
            p.z * 1e3,
            q.to_euler(glam::EulerRot::YXZ).0.to_degrees()
        );
    }
    let t = std::time::Instant::now();
    let r = w.settle(|_| {});
    println!("settle {:?} in {:?}", r, t.elapsed());
    for (n, p, q, _, _) in w.body_poses() {
        println!(
            "{n:12} {:8.1} {:8.1} {:8.1}  pitch {:6.1}",
            p.x * 1e3,
            p.y * 1e3,
            p.z * 1e3,
            q.to_euler(glam::EulerRot::YXZ).0.to_degrees()
        );
    }
}
