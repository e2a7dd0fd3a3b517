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
use seatlab::render::image::Image;
use seatlab::render::{Camera, Msaa, RenderOptions, Renderer, Supersample, View};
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

#[test]
fn supersampling_is_the_large_picture_filtered_down() {
    let r = renderer();
    let f = &default_frames(&[0.0])[0];
    let cam = Camera::fit(View::Side, f);
    let overlays =
        seatlab::render::mesh::Overlays { grid: false, contact_forces: false, head_trail: false, axes: false };
    let small = RenderOptions {
        width: 160,
        height: 90,
        labels: false,
        overlays,
        supersample: Supersample::X(2),
        ..RenderOptions::default()
    };
    let large = RenderOptions { width: 320, height: 180, supersample: Supersample::Off, ..small.clone() };
    let a = r.render(f, &cam, &small).unwrap_or_else(|e| panic!("{e}"));
    let b = r.render(f, &cam, &large).unwrap_or_else(|e| panic!("{e}")).downsample(2);
    assert_eq!((a.width, a.height), (160, 90));
    assert_eq!(a, b);
    // Without MSAA the default is x2: the same picture as asking for it.
    let auto = RenderOptions { supersample: Supersample::Auto, ..small.clone() };
    assert_eq!(r.render(f, &cam, &auto).unwrap_or_else(|e| panic!("{e}")), a);
    // Edges blend: more distinct colours than the aliased picture.
    let off =
        r.render(f, &cam, &RenderOptions { supersample: Supersample::Off, ..small }).unwrap_or_else(|e| panic!("{e}"));
    let colours =
        |img: &Image| img.rgba.chunks(4).map(|p| [p[0], p[1], p[2]]).collect::<std::collections::HashSet<_>>().len();
    assert!(colours(&a) > colours(&off) + 50, "{} vs {} colours", colours(&a), colours(&off));
}

#[test]
fn belt_hardware_sits_at_the_belt_nodes_and_the_seat_stands_on_the_floor() {
    use seatlab::frame::HardwareKind;
    let f = &default_frames(&[0.0])[0];
    // scenes/frontal_50m_3pt.ron: retractor, D-ring, buckle ring, outboard lap anchor (mm).
    let want = [
        (HardwareKind::Retractor, [-280.0, 240.0, 350.0]),
        (HardwareKind::DRing, [-250.0, 230.0, 950.0]),
        (HardwareKind::Buckle, [-20.0, -220.0, 330.0]),
        (HardwareKind::Anchor, [-60.0, 230.0, 300.0]),
    ];
    assert_eq!(f.hardware.len(), want.len(), "{:?}", f.hardware);
    for (kind, at_mm) in want {
        let h = f.hardware.iter().find(|h| h.kind == kind).unwrap_or_else(|| panic!("no {kind:?}"));
        for k in 0..3 {
            assert!((h.point_m[k] * 1e3 - at_mm[k]).abs() < 0.5, "{kind:?} at {:?} m, want {at_mm:?} mm", h.point_m);
        }
    }
    let g = seatlab::render::mesh::build(f, seatlab::render::mesh::Overlays::default());
    let frame_z: Vec<f32> =
        g.triangles.iter().filter(|v| v.color == seatlab::render::mesh::FRAME_COLOR).map(|v| v.pos[2]).collect();
    let lowest = frame_z.iter().copied().fold(f32::INFINITY, f32::min);
    // The floor's top face is z = 0 in the default scene; rails lie on it (within 10 mm).
    assert!(lowest.abs() < 0.01, "seat frame reaches z = {lowest} m");
    let cushion = f.plates.iter().find(|p| p.name == "cushion").expect("cushion");
    let highest = frame_z.iter().copied().filter(|z| *z < cushion.center_m[2]).fold(f32::NEG_INFINITY, f32::max);
    assert!(highest > cushion.center_m[2] - 0.2, "legs end at {highest} m, cushion face at {}", cushion.center_m[2]);
}

#[test]
fn figure_has_its_bands_a_true_scale_bar_and_a_golden() {
    use seatlab::render::figure;
    let r = renderer();
    let f = &default_frames(&[0.08])[0];
    let fig = seatlab::render::FigureText { title: "frontal_50m_3pt".into(), ghost: None };
    let opts = RenderOptions { width: 900, height: 600, figure: Some(fig.clone()), ..RenderOptions::default() };
    let cam = Camera::fit(View::Side, f);
    let img = r.render(f, &cam, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((img.width, img.height), (900, 600));
    let (top, bottom) = figure::bands_px(f, &fig, 900, 600);
    assert!(top > 40 && bottom > 20 && top + bottom < 300, "bands {top} / {bottom} px");
    // The scale bar is the longest dark horizontal run in the bottom band; its length is the
    // bar's round length at the picture's scale.
    let pic_h = 600 - top - bottom;
    let px_per_m = figure::pixels_per_m(&cam, 900, pic_h);
    let bar_m = figure::scale_bar_length_m(0.18 * 900.0 / px_per_m);
    let mut longest = 0u32;
    for y in (600 - bottom)..600 {
        let mut run = 0u32;
        for x in 0..450 {
            let p = img.pixel(x, y);
            run = if p[0] < 80 && p[1] < 80 && p[2] < 80 { run + 1 } else { 0 };
            longest = longest.max(run);
        }
    }
    assert!((longest as f32 - bar_m * px_per_m).abs() < 3.0, "bar {longest} px, want {} px", bar_m * px_per_m);
    assert_matches_snapshot("figure_frontal_080ms", &img);
}

#[test]
fn a_ghost_is_drawn_in_the_ghost_colour() {
    let r = renderer();
    let frames = default_frames(&[0.0, 0.08]);
    let with = frames[1].clone().with_ghost(&frames[0], "t0");
    let opts = RenderOptions { width: 320, height: 180, labels: false, ..RenderOptions::default() };
    let cam = Camera::fit(View::Side, &with);
    let plain = r.render(&frames[1], &cam, &opts).unwrap_or_else(|e| panic!("{e}"));
    let ghost = r.render(&with, &cam, &opts).unwrap_or_else(|e| panic!("{e}"));
    // Pixels the ghost changed, drawn blue (GHOST_COLOR: blue over red by 0.43 in linear light).
    let changed_blue = plain
        .rgba
        .chunks(4)
        .zip(ghost.rgba.chunks(4))
        .filter(|(a, b)| a != b && b[2] > b[0] + 40 && b[1] > b[0] && b[1] < b[2])
        .count();
    assert!(changed_blue > 1500, "{changed_blue} ghost pixels");
    assert!(with.caption.iter().any(|c| c == "ghost: t0"));
}
