//! Off-screen rendering: golden images through one tolerance helper, and picture semantics
//! (the head moves forward in the side view; a belt under higher tension is drawn redder).
//!
//! Update the references with `UPDATE_SNAPSHOTS=1 cargo test --release --test render`; a mismatch
//! writes `tests/snapshots/NAME.new.png` and `NAME.diff.png`.
#![cfg(feature = "gui")]

mod common;

use std::path::PathBuf;

use common::root;
use seatlab::frame::{BeltPartPath, Frame};
use seatlab::render::text::Image;
use seatlab::render::{Camera, Msaa, RenderOptions, Renderer, View};
use seatlab::run::driver::frames_at;
use seatlab::scene::Scene;

/// The one renderer configuration tests use: GL backend (Mesa llvmpipe here), no MSAA.
fn renderer() -> Renderer {
    Renderer::new_headless_on(wgpu::Backends::GL, Msaa::Off).unwrap_or_else(|e| panic!("{e}"))
}

/// The one tolerance helper: at most 1 % of pixels may differ by more than 24 in any channel.
fn assert_matches_snapshot(name: &str, img: &Image) {
    let dir = root().join("tests/snapshots");
    let reference = dir.join(format!("{name}.png"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        img.write_png(&reference).expect("write snapshot");
        return;
    }
    let want = Image::read_png(&reference).unwrap_or_else(|e| panic!("{e} (run with UPDATE_SNAPSHOTS=1 to create it)"));
    let mut diff = Image::new(img.width, img.height, [0, 0, 0, 255]);
    let mut bad = 0usize;
    if (want.width, want.height) == (img.width, img.height) {
        for y in 0..img.height {
            for x in 0..img.width {
                let (a, b) = (img.pixel(x, y), want.pixel(x, y));
                let d = (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0);
                if d > 24 {
                    bad += 1;
                    diff.put(i64::from(x), i64::from(y), [255, 0, 0, 255]);
                }
            }
        }
    } else {
        bad = usize::MAX;
    }
    let total = (img.width * img.height) as usize;
    if bad > total / 100 {
        let new: PathBuf = dir.join(format!("{name}.new.png"));
        img.write_png(&new).expect("write new");
        diff.write_png(&dir.join(format!("{name}.diff.png"))).expect("write diff");
        panic!("{name}: {bad} of {total} pixels differ; see {}", new.display());
    }
}

fn default_frames(times: &[f64]) -> Vec<Frame> {
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    frames_at(&scene, &path, times).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn golden_side_views_of_the_default_scene() {
    let r = renderer();
    let frames = default_frames(&[0.0, 0.08]);
    let opts = RenderOptions { width: 320, height: 180, ..RenderOptions::default() };
    for (f, name) in frames.iter().zip(["frontal_side_000ms", "frontal_side_080ms"]) {
        let img = r.render(f, &Camera::fit(View::Side, f), &opts).unwrap_or_else(|e| panic!("{e}"));
        assert_matches_snapshot(name, &img);
    }
}

fn head_centroid_x(img: &Image) -> f64 {
    // The head is the one yellow body: red and green high, blue low.
    let (mut sx, mut n) = (0.0, 0usize);
    for y in 0..img.height {
        for x in 0..img.width {
            let [r, g, b, _] = img.pixel(x, y);
            if r > 150 && g > 110 && b < 90 && r > b + 100 {
                sx += f64::from(x);
                n += 1;
            }
        }
    }
    assert!(n > 50, "head visible ({n} px)");
    sx / n as f64
}

#[test]
fn side_view_head_moves_forward_to_peak_excursion() {
    let r = renderer();
    // Time of peak head excursion from the run's report.
    let path = root().join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let report = seatlab::run::run_scene(&scene, &path, &seatlab::run::RunOptions::default(), |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    let t_peak = report
        .criteria
        .as_ref()
        .and_then(|c| c.rows.iter().find(|r| r.criterion == "head_excursion_forward"))
        .and_then(|r| r.t_s)
        .expect("head excursion in the report");
    let frames = default_frames(&[0.0, t_peak]);
    let mut cam = Camera::fit(View::Side, &frames[0]);
    cam.include(&frames[1]);
    let opts = RenderOptions { width: 480, height: 270, labels: false, ..RenderOptions::default() };
    let x0 = head_centroid_x(&r.render(&frames[0], &cam, &opts).unwrap_or_else(|e| panic!("{e}")));
    let x1 = head_centroid_x(&r.render(&frames[1], &cam, &opts).unwrap_or_else(|e| panic!("{e}")));
    assert!(x1 > x0 + 20.0, "head at {x0} px then {x1} px: forward is to the right in the side view");
}

#[test]
fn belt_under_higher_tension_is_drawn_redder() {
    let r = renderer();
    let part = |name: &str, z: f32, tension_n: f32| BeltPartPath {
        name: name.into(),
        points_m: vec![[-0.4, 0.0, z], [0.4, 0.0, z]],
        tension_n,
    };
    let frame = Frame { belts: vec![part("low", 0.2, 1000.0), part("high", 0.6, 8000.0)], ..Frame::default() };
    let mut cam = Camera::fit(View::Side, &frame);
    cam.lo = glam::Vec3::new(-0.5, -0.1, 0.0);
    cam.hi = glam::Vec3::new(0.5, 0.1, 0.8);
    let opts = RenderOptions { width: 320, height: 240, labels: false, ..RenderOptions::default() };
    let img = r.render(&frame, &cam, &opts).unwrap_or_else(|e| panic!("{e}"));
    let sample = |z: f32| {
        let (x, y) = cam.project(glam::Vec3::new(0.0, 0.0, z), img.width, img.height);
        img.pixel(x as u32, y as u32)
    };
    let (low, high) = (sample(0.2), sample(0.6));
    let redness = |p: [u8; 4]| i32::from(p[0]) - i32::from(p[2]);
    assert!(redness(high) > redness(low) + 60, "8 kN {high:?} vs 1 kN {low:?}");
}

#[test]
fn camera_zoom_orbit_and_pan() {
    let frame = Frame::default();
    let mut cam = Camera::fit(View::Side, &frame);
    cam.lo = glam::Vec3::splat(-0.5);
    cam.hi = glam::Vec3::splat(0.5);
    let (w, h) = (400, 300);
    let d = |c: &Camera| {
        let (a, _) = c.project(glam::Vec3::new(-0.2, 0.0, 0.0), w, h);
        let (b, _) = c.project(glam::Vec3::new(0.2, 0.0, 0.0), w, h);
        b - a
    };
    let d1 = d(&cam);
    assert!(d1 > 0.0, "side view: +x to the right");
    let mut z = cam;
    z.zoom_by(2.0);
    assert!((d(&z) - 2.0 * d1).abs() < 1e-3 * d1.abs());
    let mut o = cam;
    o.orbit(std::f32::consts::PI, 0.0);
    assert!((d(&o) + d1).abs() < 1e-3 * d1.abs(), "half an orbit mirrors x");
    let mut p = cam;
    p.pan_by(0.5, 0.0);
    let (x0, _) = cam.project(glam::Vec3::ZERO, w, h);
    let (x1, _) = p.project(glam::Vec3::ZERO, w, h);
    assert!(x1 < x0, "panning right moves the scene left");
}
