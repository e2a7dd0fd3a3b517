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
    /// Triangle list indices into `triangles`.
    pub indices: Vec<u32>,
    /// Line list (unlit).
    pub lines: Vec<Vertex>,
}

pub use crate::frame::{HEAD_COLOR, TENSION_SCALE_N, body_color, plate_color, tension_color};

fn superellipsoid(g: &mut Geometry, c: Vec3, q: Quat, a: Vec3, n: f32, color: [f32; 4]) {
    let base = g.triangles.len() as u32;
    let (pos, nrm, idx) = crate::frame::superellipsoid_mesh(a.to_array(), n, 20, 32);
    for (p, nr) in pos.into_iter().zip(nrm) {
        let normal = q * Vec3::from(nr);
        g.triangles.push(Vertex { pos: (c + q * Vec3::from(p)).to_array(), normal: normal.to_array(), color });
    }
    g.indices.extend(idx.into_iter().map(|i| base + i));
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
        superellipsoid(&mut g, v3(b.center_m), q, v3(b.semi_axes_m), b.exponent.max(2.0), body_color(&b.name));
    }
    for p in &frame.plates {
        let n = v3(p.normal);
        let c = v3(p.center_m) - n * (0.5 * p.thickness_m);
        let color = plate_color(&p.name);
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
