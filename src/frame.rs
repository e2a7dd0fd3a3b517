//! `Frame`: plain data describing one instant for the renderer (poses with shape parameters,
//! plates, belt paths with tensions, contact forces, time) — from a live run or a recording.

/// A superellipsoid body at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyShape {
    /// Name (segment or rigid body).
    pub name: String,
    /// Centre, vehicle frame, m.
    pub center_m: [f32; 3],
    /// Orientation (vehicle from body) as a unit quaternion x, y, z, w.
    pub rotation_xyzw: [f32; 4],
    /// Semi-axes, m.
    pub semi_axes_m: [f32; 3],
    /// Superellipsoid degree.
    pub exponent: f32,
}

/// A rectangular contact plate (seat part or interior).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateShape {
    /// Name.
    pub name: String,
    /// Face centre, m.
    pub center_m: [f32; 3],
    /// Outward unit normal.
    pub normal: [f32; 3],
    /// In-plane axis of the half length.
    pub u: [f32; 3],
    /// In-plane axis of the half width.
    pub w: [f32; 3],
    /// Half length, m.
    pub half_length_m: f32,
    /// Half width, m.
    pub half_width_m: f32,
    /// Thickness drawn behind the face, m.
    pub thickness_m: f32,
}

/// One webbing part: its polyline and tension.
#[derive(Clone, Debug, PartialEq)]
pub struct BeltPartPath {
    /// Belt and part name.
    pub name: String,
    /// Points along the webbing, m.
    pub points_m: Vec<[f32; 3]>,
    /// Tension, N.
    pub tension_n: f32,
}

/// A contact force arrow.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactArrow {
    /// Application point, m.
    pub point_m: [f32; 3],
    /// Force on the body, N.
    pub force_n: [f32; 3],
}

/// Everything the renderer draws for one instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Crash time, s.
    pub time_s: f32,
    /// Bodies.
    pub bodies: Vec<BodyShape>,
    /// Plates.
    pub plates: Vec<PlateShape>,
    /// Belt parts.
    pub belts: Vec<BeltPartPath>,
    /// Contact forces.
    pub contacts: Vec<ContactArrow>,
    /// Head centre positions so far (trail), m.
    pub head_trail_m: Vec<[f32; 3]>,
    /// Label lines drawn under the time (criteria so far, a run name).
    pub caption: Vec<String>,
}
