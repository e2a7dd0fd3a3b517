//! CPU geometry for a `Frame`: superellipsoid meshes with normals from the implicit surface,
//! plate boxes, belt ribbons coloured by tension, and line overlays.

use glam::{Quat, Vec3};

use crate::frame::Frame;

/// One vertex: position, normal, colour (linear RGBA).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// Position, m.
    pub pos: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Linear colour.
    pub color: [f32; 4],
}

impl Vertex {
    /// Bytes of a vertex slice for upload.
    pub fn bytes(v: &[Vertex]) -> Vec<u8> {
        let mut out = Vec::with_capacity(v.len() * 40);
        for x in v {
            for f in x.pos.iter().chain(&x.normal).chain(&x.color) {
                out.extend_from_slice(&f.to_le_bytes());
            }
        }
        out
    }
}

/// Triangles and lines of one frame.
#[derive(Clone, Debug, Default)]
pub struct Geometry {
    /// Vertices of the lit triangles.
    pub triangles: Vec<Vertex>,
    /// Triangle list indices into `triangles`: the opaque ones, then the translucent ones.
    pub indices: Vec<u32>,
    /// How many of `indices` are opaque (the rest, airbags, are drawn after them without
    /// depth writes and cast no shadow).
    pub opaque_indices: u32,
    /// Line list (unlit).
    pub lines: Vec<Vertex>,
}

pub use crate::frame::{
    AIRBAG_COLOR, HARDWARE_COLOR, HEAD_COLOR, TENSION_SCALE_N, body_color, plate_color, tension_color,
};
use crate::frame::{HardwareKind, PlateShape};

/// Colour of the seat frame, rails and headrest posts (painted steel).
pub const FRAME_COLOR: [f32; 4] = [0.16, 0.17, 0.19, 1.0];

fn superellipsoid(g: &mut Geometry, c: Vec3, q: Quat, a: Vec3, n: f32, color: [f32; 4], target: bool) {
    let base = g.triangles.len() as u32;
    let (nu, nv) = if target { (64, 96) } else { (20, 32) };
    let (pos, nrm, idx) = crate::frame::superellipsoid_mesh(a.to_array(), n, nu, nv);
    for (p, nr) in pos.into_iter().zip(nrm) {
        let normal = q * Vec3::from(nr);
        let color = if target { head_target_color(Vec3::from(p), a).unwrap_or(color) } else { color };
        g.triangles.push(Vertex { pos: (c + q * Vec3::from(p)).to_array(), normal: normal.to_array(), color });
    }
    g.indices.extend(idx.into_iter().map(|i| base + i));
}

/// The quadrant target on each side of a Hybrid III head (black and white quarters about the
/// head's centre of gravity), which shows the head's rotation in a side view.
fn head_target_color(p: Vec3, a: Vec3) -> Option<[f32; 4]> {
    let (x, z) = (p.x / a.x, p.z / a.z);
    if p.y.abs() < 0.5 * a.y || x * x + z * z > 0.42 * 0.42 {
        return None;
    }
    Some(if (x > 0.0) == (z > 0.0) { [0.02, 0.02, 0.02, 1.0] } else { [0.95, 0.95, 0.95, 1.0] })
}

/// A square bar of half side `r` from `a` to `b`.
fn bar(g: &mut Geometry, a: Vec3, b: Vec3, r: f32, color: [f32; 4]) {
    let d = b - a;
    let len = d.length();
    if len < 1e-4 {
        return;
    }
    let ax = d / len;
    let side = ax.cross(if ax.z.abs() < 0.9 { Vec3::Z } else { Vec3::X }).normalize();
    let third = ax.cross(side);
    boxed(g, 0.5 * (a + b), [ax, side, third], Vec3::new(0.5 * len, r, r), color);
}

fn suffix(name: &str) -> &str {
    name.rsplit('.').next().unwrap_or(name)
}

/// Seat pan and back frames behind the foam, legs from the pan down to the floor, floor rails,
/// and the headrest posts into the top of the backrest.
fn seat_structure(g: &mut Geometry, plates: &[PlateShape]) {
    let v3 = |a: [f32; 3]| Vec3::from_array(a);
    let floor_z = plates.iter().find(|p| suffix(&p.name) == "floor").map_or(0.0, |p| p.center_m[2]);
    let back_of = |p: &PlateShape| v3(p.center_m) - v3(p.normal) * p.thickness_m;
    let backrests: Vec<&PlateShape> = plates.iter().filter(|p| suffix(&p.name) == "backrest").collect();
    for p in plates {
        let (c, n, u, w) = (back_of(p), v3(p.normal), v3(p.u), v3(p.w));
        match suffix(&p.name) {
            "cushion" => {
                let pan = c - n * 0.015;
                boxed(g, pan, [u, w, n], Vec3::new(p.half_length_m * 0.95, p.half_width_m * 0.95, 0.015), FRAME_COLOR);
                let mut xs = Vec::new();
                for su in [-0.85f32, 0.85] {
                    for sw in [-0.8f32, 0.8] {
                        let top = pan - n * 0.015 + u * p.half_length_m * su + w * p.half_width_m * sw;
                        if top.z > floor_z + 0.02 {
                            bar(g, top, Vec3::new(top.x, top.y, floor_z + 0.02), 0.014, FRAME_COLOR);
                            xs.push(top);
                        }
                    }
                }
                for sw in [-0.8f32, 0.8] {
                    let y = (pan + w * p.half_width_m * sw).y;
                    let on_side: Vec<f32> = xs.iter().filter(|t| (t.y - y).abs() < 0.05).map(|t| t.x).collect();
                    if let (Some(lo), Some(hi)) =
                        (on_side.iter().copied().reduce(f32::min), on_side.iter().copied().reduce(f32::max))
                    {
                        let z = floor_z + 0.01;
                        bar(g, Vec3::new(lo - 0.1, y, z), Vec3::new(hi + 0.1, y, z), 0.015, FRAME_COLOR);
                    }
                }
            }
            "backrest" => {
                let panel = c - n * 0.012;
                boxed(
                    g,
                    panel,
                    [u, w, n],
                    Vec3::new(p.half_length_m * 0.95, p.half_width_m * 0.95, 0.012),
                    FRAME_COLOR,
                );
            }
            "headrest" => {
                let Some(back) = backrests.iter().min_by(|a, b| {
                    let d = |x: &PlateShape| (v3(x.center_m) - v3(p.center_m)).length();
                    d(a).total_cmp(&d(b))
                }) else {
                    continue;
                };
                let mid = v3(p.center_m) - n * (0.5 * p.thickness_m);
                let bottom = [mid + u * p.half_length_m, mid - u * p.half_length_m]
                    .into_iter()
                    .min_by(|a, b| a.z.total_cmp(&b.z))
                    .unwrap_or(mid);
                let bmid = v3(back.center_m) - v3(back.normal) * (0.5 * back.thickness_m);
                let bu = v3(back.u) * back.half_length_m;
                let top = if (bmid + bu).z > (bmid - bu).z { bmid + bu } else { bmid - bu };
                if bottom.z <= top.z {
                    continue;
                }
                for sw in [-0.35f32, 0.35] {
                    let lat = w * p.half_width_m * sw;
                    bar(g, bottom + lat + (top - bottom) * -0.1, top + lat + (top - bottom) * 0.25, 0.006, FRAME_COLOR);
                }
            }
            _ => {}
        }
    }
}

/// Retractor housings, D-rings, buckles and anchor plates at the belt nodes.
fn belt_hardware(g: &mut Geometry, frame: &Frame) {
    for h in &frame.hardware {
        let p = Vec3::from_array(h.point_m);
        let d = Vec3::from_array(h.webbing_dir).normalize_or(Vec3::Z);
        match h.kind {
            HardwareKind::Retractor => {
                boxed(g, p - d * 0.04, [Vec3::X, Vec3::Y, Vec3::Z], Vec3::new(0.035, 0.03, 0.05), HARDWARE_COLOR);
            }
            HardwareKind::DRing => {
                bar(g, p - Vec3::Y * 0.03, p + Vec3::Y * 0.03, 0.007, HARDWARE_COLOR);
                boxed(g, p - d * 0.02, [Vec3::X, Vec3::Y, Vec3::Z], Vec3::new(0.008, 0.035, 0.02), HARDWARE_COLOR);
            }
            HardwareKind::Buckle => bar(g, p, p - d * 0.07, 0.016, HARDWARE_COLOR),
            HardwareKind::Anchor => {
                boxed(g, p - d * 0.01, [Vec3::X, Vec3::Y, Vec3::Z], Vec3::new(0.022, 0.022, 0.022), HARDWARE_COLOR);
            }
        }
    }
}

/// A round face (a hub disc or a rim ring) as 24 boxes around the centre.
fn ring(g: &mut Geometry, c: Vec3, axes: [Vec3; 3], (inner, outer): (f32, f32), half_t: f32, color: [f32; 4]) {
    const N: usize = 24;
    let mid = 0.5 * (inner + outer);
    let half_arc = (std::f32::consts::PI * outer / N as f32).max(1e-4);
    for k in 0..N {
        let a = 2.0 * std::f32::consts::PI * k as f32 / N as f32;
        let radial = axes[0] * a.cos() + axes[1] * a.sin();
        let tangent = axes[2].cross(radial);
        boxed(
            g,
            c + radial * mid,
            [radial, tangent, axes[2]],
            Vec3::new(0.5 * (outer - inner), half_arc, half_t),
            color,
        );
    }
}

fn quad(g: &mut Geometry, p: [Vec3; 4], normal: Vec3, color: [f32; 4]) {
    let base = g.triangles.len() as u32;
    for x in p {
        g.triangles.push(Vertex { pos: x.to_array(), normal: normal.to_array(), color });
    }
    g.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
}

fn boxed(out: &mut Geometry, c: Vec3, axes: [Vec3; 3], half: Vec3, color: [f32; 4]) {
    let corner = |sx: f32, sy: f32, sz: f32| c + axes[0] * half.x * sx + axes[1] * half.y * sy + axes[2] * half.z * sz;
    for (k, s) in [(0usize, 1.0f32), (0, -1.0), (1, 1.0), (1, -1.0), (2, 1.0), (2, -1.0)] {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let mut pts = [Vec3::ZERO; 4];
        for (m, (a, b)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].into_iter().enumerate() {
            let mut sv = [0.0f32; 3];
            sv[k] = s;
            sv[i] = a;
            sv[j] = b;
            pts[m] = corner(sv[0], sv[1], sv[2]);
        }
        quad(out, pts, axes[k] * s, color);
    }
}

fn line(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, color: [f32; 4]) {
    let v = |x: Vec3| Vertex { pos: x.to_array(), normal: [0.0, 0.0, 1.0], color };
    out.push(v(a));
    out.push(v(b));
}

/// Which overlays to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overlays {
    /// Floor grid.
    pub grid: bool,
    /// Contact-force arrows.
    pub contact_forces: bool,
    /// Head trail.
    pub head_trail: bool,
    /// Vehicle axes at the origin.
    pub axes: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Self { grid: true, contact_forces: true, head_trail: true, axes: false }
    }
}

/// Builds the geometry of `frame`.
pub fn build(frame: &Frame, overlays: Overlays) -> Geometry {
    let mut g = Geometry::default();
    let v3 = |a: [f32; 3]| Vec3::from_array(a);
    for b in &frame.bodies {
        let [x, y, z, w] = b.rotation_xyzw;
        let q = Quat::from_xyzw(x, y, z, w).normalize();
        let target = b.name == "head" || b.name.ends_with(".head");
        superellipsoid(
            &mut g,
            v3(b.center_m),
            q,
            v3(b.semi_axes_m),
            b.exponent.max(2.0),
            frame.color_of(&b.name),
            target,
        );
    }
    seat_structure(&mut g, &frame.plates);
    belt_hardware(&mut g, frame);
    for p in &frame.plates {
        let n = v3(p.normal);
        let c = v3(p.center_m) - n * (0.5 * p.thickness_m);
        let color = plate_color(&p.name);
        if let Some((inner, outer)) = p.ring_m {
            ring(&mut g, c, [v3(p.u), v3(p.w), n], (inner, outer), 0.5 * p.thickness_m, color);
            continue;
        }
        boxed(&mut g, c, [v3(p.u), v3(p.w), n], Vec3::new(p.half_length_m, p.half_width_m, 0.5 * p.thickness_m), color);
    }
    for part in &frame.belts {
        let color = tension_color(part.tension_n / TENSION_SCALE_N);
        let half_width = 0.024;
        for s in part.points_m.windows(2) {
            let (a, b) = (v3(s[0]), v3(s[1]));
            let dir = (b - a).normalize_or_zero();
            let side = dir.cross(Vec3::Y).try_normalize().unwrap_or(Vec3::Z) * half_width;
            let normal = dir.cross(side).normalize_or_zero();
            quad(&mut g, [a - side, b - side, b + side, a + side], normal, color);
        }
    }
    g.opaque_indices = g.indices.len() as u32;
    for a in &frame.airbags {
        let [x, y, z, w] = a.rotation_xyzw;
        let q = Quat::from_xyzw(x, y, z, w).normalize();
        superellipsoid(&mut g, v3(a.center_m), q, v3(a.semi_axes_m), a.exponent.max(2.0), AIRBAG_COLOR, false);
    }
    if overlays.grid {
        let c = [0.55, 0.55, 0.55, 1.0];
        for k in -10..=20 {
            let x = k as f32 * 0.1;
            line(&mut g.lines, Vec3::new(x, -0.6, 0.0), Vec3::new(x, 0.6, 0.0), c);
        }
        for k in -6..=6 {
            let y = k as f32 * 0.1;
            line(&mut g.lines, Vec3::new(-1.0, y, 0.0), Vec3::new(2.0, y, 0.0), c);
        }
    }
    if overlays.axes {
        line(&mut g.lines, Vec3::ZERO, Vec3::X * 0.2, [1.0, 0.0, 0.0, 1.0]);
        line(&mut g.lines, Vec3::ZERO, Vec3::Y * 0.2, [0.0, 1.0, 0.0, 1.0]);
        line(&mut g.lines, Vec3::ZERO, Vec3::Z * 0.2, [0.0, 0.0, 1.0, 1.0]);
    }
    if overlays.contact_forces {
        for c in &frame.contacts {
            let p = v3(c.point_m);
            // 1 mm per 10 N.
            line(&mut g.lines, p, p + v3(c.force_n) * 1e-4, [0.85, 0.1, 0.1, 1.0]);
        }
    }
    if overlays.head_trail {
        for s in frame.head_trail_m.windows(2) {
            line(&mut g.lines, v3(s[0]), v3(s[1]), [0.9, 0.6, 0.0, 1.0]);
        }
    }
    g
}

/// Axis-aligned bounds of the bodies and plates of a frame.
pub fn bounds(frame: &Frame) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for b in &frame.bodies {
        let c = Vec3::from_array(b.center_m);
        let r = Vec3::splat(Vec3::from_array(b.semi_axes_m).max_element());
        lo = lo.min(c - r);
        hi = hi.max(c + r);
    }
    for p in &frame.plates {
        for (su, sw) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let x = Vec3::from_array(p.center_m)
                + Vec3::from_array(p.u) * p.half_length_m * su
                + Vec3::from_array(p.w) * p.half_width_m * sw;
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    if !lo.is_finite() {
        return (Vec3::splat(-0.5), Vec3::splat(0.5));
    }
    (lo, hi)
}
