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
    /// A round face (inner, outer radius, m), drawn as a ring in place of the rectangle.
    pub ring_m: Option<(f32, f32)>,
}

/// An airbag at one instant: its surface now (drawn translucent) and its gauge pressure.
#[derive(Clone, Debug, PartialEq)]
pub struct AirbagShape {
    /// Name.
    pub name: String,
    /// Centre, vehicle frame, m.
    pub center_m: [f32; 3],
    /// Orientation (vehicle from bag, x the unfolding axis), x, y, z, w.
    pub rotation_xyzw: [f32; 4],
    /// Semi-axes now, m.
    pub semi_axes_m: [f32; 3],
    /// Superellipsoid degree.
    pub exponent: f32,
    /// Gauge pressure, Pa.
    pub gauge_pa: f32,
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

/// What a piece of belt hardware is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HardwareKind {
    /// The retractor (spool housing) at the belt's retractor end.
    Retractor,
    /// A slip ring high on the pillar or the seat back (D-ring).
    DRing,
    /// A buckle or buckle tongue: a low fixed ring or a ring riding on a segment.
    Buckle,
    /// A fixed end (anchor plate).
    Anchor,
}

impl HardwareKind {
    /// Name in legends.
    pub fn label(self) -> &'static str {
        match self {
            Self::Retractor => "retractor",
            Self::DRing => "D-ring",
            Self::Buckle => "buckle",
            Self::Anchor => "anchor",
        }
    }
}

/// A piece of belt hardware at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Hardware {
    /// Kind.
    pub kind: HardwareKind,
    /// Position (the belt node), vehicle frame, m.
    pub point_m: [f32; 3],
    /// Unit direction of the webbing leaving it (towards the occupant).
    pub webbing_dir: [f32; 3],
}

/// A belt node that carries hardware: its belt part and its point in that part's polyline.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StaticHardware {
    /// Kind.
    pub kind: HardwareKind,
    /// Index into `FrameStatics::belt_parts`.
    pub part: usize,
    /// Index into that part's points.
    pub point: usize,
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
    /// Belt hardware (retractors, D-rings, buckles, anchors).
    pub hardware: Vec<Hardware>,
    /// Airbags out of their modules.
    pub airbags: Vec<AirbagShape>,
    /// Bodies drawn in another colour than their livery, by name (the app's segments coloured
    /// by their worst criterion margin).
    pub tints: Vec<(String, [f32; 4])>,
}

impl Frame {
    /// The colour body `name` is drawn in: its tint, else [`body_color`].
    pub fn color_of(&self, name: &str) -> [f32; 4] {
        self.tints.iter().find(|(n, _)| n == name).map_or_else(|| body_color(name), |(_, c)| *c)
    }

    /// This frame with `ghost`'s bodies added as `ref:NAME` (drawn in [`GHOST_COLOR`]) and a
    /// caption line naming `source`.
    pub fn with_ghost(mut self, ghost: &Frame, source: &str) -> Self {
        self.bodies.extend(ghost.bodies.iter().map(|b| BodyShape { name: format!("ref:{}", b.name), ..b.clone() }));
        self.caption.push(format!("ghost: {source}"));
        self
    }
}

/// The parts of a frame that do not change during a run: shapes, plates, belt part names.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameStatics {
    /// Bodies: name, semi-axes (m), superellipsoid degree; in the order of `Snapshot::poses`.
    pub bodies: Vec<StaticBody>,
    /// Plates, at the seat's design position for those on the seat.
    pub plates: Vec<StaticPlate>,
    /// Belt part names (`belt.part`), in the order of `Snapshot::belt_points`.
    pub belt_parts: Vec<String>,
    /// Whether the seat moves on a suspension (`Snapshot::seat_offset_m` moves its plates).
    #[serde(default)]
    pub seat_moves: bool,
    /// Belt hardware at belt nodes (absent from older recordings: none drawn).
    #[serde(default)]
    pub belt_hardware: Vec<StaticHardware>,
    /// Airbag names and surface degrees, in the order of `Snapshot::airbags`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub airbags: Vec<StaticAirbag>,
}

/// An airbag's fixed description.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticAirbag {
    /// Name.
    pub name: String,
    /// Superellipsoid degree.
    pub exponent: f64,
}

/// An airbag's moving state at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AirbagPose {
    /// Centre, vehicle frame, m.
    pub center_m: [f64; 3],
    /// Orientation x, y, z, w.
    pub rotation_xyzw: [f64; 4],
    /// Semi-axes now, m (zero while folded).
    pub semi_axes_m: [f64; 3],
    /// Gauge pressure, Pa.
    pub gauge_pa: f64,
}

/// A body's fixed shape.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticBody {
    /// Name.
    pub name: String,
    /// Semi-axes, m.
    pub semi_axes_m: [f64; 3],
    /// Superellipsoid degree.
    pub exponent: f64,
}

/// A plate, vehicle frame, m.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticPlate {
    /// Name.
    pub name: String,
    /// Face centre.
    pub center_m: [f64; 3],
    /// Outward unit normal.
    pub normal: [f64; 3],
    /// In-plane axis of the half length.
    pub u: [f64; 3],
    /// In-plane axis of the half width.
    pub w: [f64; 3],
    /// Half length.
    pub half_length_m: f64,
    /// Half width.
    pub half_width_m: f64,
    /// Thickness drawn behind the face.
    pub thickness_m: f64,
    /// Whether the plate belongs to the seat.
    #[serde(default)]
    pub on_seat: bool,
    /// The guided impactor whose face this is (index into `Snapshot::probe_travel_m`).
    #[serde(default)]
    pub probe: Option<usize>,
    /// A round face: inner and outer radius, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ring_m: Option<(f64, f64)>,
}

/// The moving parts of one instant, at full precision (what a recording stores per step).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    /// Crash time, s.
    pub time_s: f64,
    /// Body centre (m) and orientation (x, y, z, w; vehicle from body), vehicle frame.
    pub poses: Vec<([f64; 3], [f64; 4])>,
    /// Webbing polyline of each belt part, m.
    pub belt_points: Vec<Vec<[f64; 3]>>,
    /// Tension of each belt part, N (0 before the belts are fitted).
    pub belt_tensions_n: Vec<f64>,
    /// Contact arrows: application point (m) and force on the body (N).
    pub contacts: Vec<([f64; 3], [f64; 3])>,
    /// Displacement of the seat on its suspension from its design position, m.
    pub seat_offset_m: [f64; 3],
    /// Travel of each guided impactor's face from its start, m (live runs; recordings leave
    /// it empty and the faces are drawn at their start).
    pub probe_travel_m: Vec<[f64; 3]>,
    /// Each airbag's surface and pressure (in `FrameStatics::airbags` order).
    pub airbags: Vec<AirbagPose>,
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

impl FrameStatics {
    /// The renderer's frame for `snap` (no trail, no caption).
    pub fn frame(&self, snap: &Snapshot) -> Frame {
        let bodies = self
            .bodies
            .iter()
            .zip(&snap.poses)
            .map(|(b, (c, q))| BodyShape {
                name: b.name.clone(),
                center_m: f3(*c),
                rotation_xyzw: [q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32],
                semi_axes_m: f3(b.semi_axes_m),
                exponent: b.exponent as f32,
            })
            .collect();
        let plates = self
            .plates
            .iter()
            .map(|p| PlateShape {
                name: p.name.clone(),
                center_m: f3(match (p.on_seat, p.probe.and_then(|k| snap.probe_travel_m.get(k))) {
                    (true, _) => [0, 1, 2].map(|k| p.center_m[k] + snap.seat_offset_m[k]),
                    (false, Some(d)) => [0, 1, 2].map(|k| p.center_m[k] + d[k]),
                    (false, None) => p.center_m,
                }),
                normal: f3(p.normal),
                u: f3(p.u),
                w: f3(p.w),
                half_length_m: p.half_length_m as f32,
                half_width_m: p.half_width_m as f32,
                thickness_m: p.thickness_m.min(0.05) as f32,
                ring_m: p.ring_m.map(|(a, b)| (a as f32, b as f32)),
            })
            .collect();
        let airbags = self
            .airbags
            .iter()
            .zip(&snap.airbags)
            .filter(|(_, a)| a.semi_axes_m[0] > 0.0)
            .map(|(s, a)| AirbagShape {
                name: s.name.clone(),
                center_m: f3(a.center_m),
                rotation_xyzw: a.rotation_xyzw.map(|v| v as f32),
                semi_axes_m: f3(a.semi_axes_m),
                exponent: s.exponent as f32,
                gauge_pa: a.gauge_pa as f32,
            })
            .collect();
        let belts = self
            .belt_parts
            .iter()
            .zip(&snap.belt_points)
            .zip(&snap.belt_tensions_n)
            .map(|((name, pts), t)| BeltPartPath {
                name: name.clone(),
                points_m: pts.iter().map(|p| f3(*p)).collect(),
                tension_n: *t as f32,
            })
            .collect();
        let contacts = snap.contacts.iter().map(|(p, f)| ContactArrow { point_m: f3(*p), force_n: f3(*f) }).collect();
        let hardware = self
            .belt_hardware
            .iter()
            .filter_map(|h| {
                let pts = snap.belt_points.get(h.part)?;
                let p = *pts.get(h.point)?;
                // The webbing leaves towards the part's other points.
                let other = if h.point + 1 < pts.len() { pts[h.point + 1] } else { pts[h.point.checked_sub(1)?] };
                let d = [0, 1, 2].map(|k| other[k] - p[k]);
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
                Some(Hardware { kind: h.kind, point_m: f3(p), webbing_dir: f3(d.map(|v| v / n)) })
            })
            .collect();
        Frame {
            time_s: snap.time_s as f32,
            bodies,
            plates,
            belts,
            contacts,
            head_trail_m: Vec::new(),
            caption: Vec::new(),
            hardware,
            airbags,
            tints: Vec::new(),
        }
    }
}

/// The overlays a player adds to frames as a run goes: the head trail and the running peaks in
/// the caption. Fed the same way from a live run and from a recording, so both draw the same.
#[derive(Clone, Debug, Default)]
pub struct History {
    head_body: Option<usize>,
    head_acc_channel: Option<usize>,
    belt_channels: Vec<usize>,
    trail_m: Vec<[f32; 3]>,
    head_peak_m_per_s2: f64,
    belt_peak_n: f64,
    samples: usize,
}

impl History {
    /// A history for runs with these body and channel names.
    pub fn new<'a>(body_names: impl IntoIterator<Item = &'a str>, channel_names: &[&str]) -> Self {
        Self {
            // With several occupants, the first one's head (`name.head`).
            head_body: body_names.into_iter().position(|n| n == "head" || n.ends_with(".head")),
            head_acc_channel: {
                let head = crate::channels::Channel::AccRes { body: "head" }.to_string();
                let suffix = format!(".{head}");
                channel_names.iter().position(|c| *c == head || c.ends_with(&suffix))
            },
            belt_channels: channel_names
                .iter()
                .enumerate()
                .filter(|(_, c)| {
                    matches!(crate::channels::Channel::parse(c), Some(crate::channels::Channel::BeltTension { .. }))
                })
                .map(|(i, _)| i)
                .collect(),
            ..Self::default()
        }
    }

    /// Adds the pose of the next instant (call once per step, before its sample).
    pub fn push_frame(&mut self, frame: &Frame) {
        if let Some(h) = self.head_body.and_then(|h| frame.bodies.get(h)) {
            self.trail_m.push(h.center_m);
        }
    }

    /// Index of the body whose centre makes the trail (the first occupant's head).
    pub fn head_body(&self) -> Option<usize> {
        self.head_body
    }

    /// Adds the head centre of the next instant without a whole frame (what [`Self::push_frame`]
    /// takes from a frame: the same trail).
    pub fn push_head_center(&mut self, center_m: Option<[f32; 3]>) {
        if let (Some(_), Some(c)) = (self.head_body, center_m) {
            self.trail_m.push(c);
        }
    }

    /// Adds the sample of a step.
    pub fn push_sample(&mut self, sample: &[f64]) {
        if let Some(v) = self.head_acc_channel.and_then(|i| sample.get(i)) {
            self.head_peak_m_per_s2 = self.head_peak_m_per_s2.max(*v);
        }
        for v in self.belt_channels.iter().filter_map(|&i| sample.get(i)) {
            self.belt_peak_n = self.belt_peak_n.max(*v);
        }
        self.samples += 1;
    }

    /// `frame` with the trail so far and, after the first step, the running peaks.
    pub fn decorate(&self, frame: &Frame) -> Frame {
        let mut f = frame.clone();
        f.head_trail_m = self.trail_m.clone();
        if self.samples > 0 {
            f.caption.push(format!("head peak {:.1} g", self.head_peak_m_per_s2 / crate::units::G0));
            f.caption.push(format!("belt peak {:.2} kN", self.belt_peak_n * 1e-3));
        }
        f
    }
}

/// Signed power `sign(x)·|x|^e`.
fn spow(x: f32, e: f32) -> f32 {
    x.signum() * x.abs().powf(e)
}

/// A superellipsoid surface in its body frame: positions (m), unit normals (from the gradient of
/// the implicit surface) and triangle indices, on an `nu` × `nv` latitude–longitude grid.
pub fn superellipsoid_mesh(a: [f32; 3], n: f32, nu: usize, nv: usize) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let e = 2.0 / n;
    let (mut pos, mut nrm, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..=nu {
        let eta = -std::f32::consts::FRAC_PI_2 + std::f32::consts::PI * i as f32 / nu as f32;
        let (ce, se) = (eta.cos(), eta.sin());
        for j in 0..=nv {
            let om = -std::f32::consts::PI + 2.0 * std::f32::consts::PI * j as f32 / nv as f32;
            let (co, so) = (om.cos(), om.sin());
            let p = [a[0] * spow(ce, e) * spow(co, e), a[1] * spow(ce, e) * spow(so, e), a[2] * spow(se, e)];
            let g = [0, 1, 2].map(|k| spow(p[k] / a[k], n - 1.0) / a[k]);
            let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            let normal = if len > 1e-12 && len.is_finite() {
                g.map(|x| x / len)
            } else if se >= 0.0 {
                [0.0, 0.0, 1.0]
            } else {
                [0.0, 0.0, -1.0]
            };
            pos.push(p);
            nrm.push(normal);
        }
    }
    let at = |i: usize, j: usize| (i * (nv + 1) + j) as u32;
    for i in 0..nu {
        for j in 0..nv {
            idx.extend_from_slice(&[
                at(i, j),
                at(i, j + 1),
                at(i + 1, j + 1),
                at(i, j),
                at(i + 1, j + 1),
                at(i + 1, j),
            ]);
        }
    }
    (pos, nrm, idx)
}

/// Colour of a body by name, in a Hybrid III livery: the yellow head (the one yellow body, which
/// tests look for), black rubber neck and shoes, the dark chest jacket, skin-coloured vinyl limbs
/// and pelvis; bodies of a reference run (`ref:…`) in [`GHOST_COLOR`]; other rigid bodies orange.
pub fn body_color(name: &str) -> [f32; 4] {
    if name.starts_with("ref:") {
        return GHOST_COLOR;
    }
    // An occupant's segments are `name.segment` when there are several.
    let name = name.rsplit('.').next().unwrap_or(name);
    const SKIN: [f32; 4] = [0.62, 0.40, 0.27, 1.0];
    const SKIN_DARK: [f32; 4] = [0.50, 0.31, 0.20, 1.0];
    match name {
        "head" => HEAD_COLOR,
        "thorax" | "abdomen" => [0.10, 0.11, 0.13, 1.0],
        n if n.ends_with("clavicle") => [0.10, 0.11, 0.13, 1.0],
        "lower_neck" | "upper_neck" => [0.03, 0.03, 0.035, 1.0],
        n if n.ends_with("foot") => [0.03, 0.03, 0.035, 1.0],
        "pelvis" => SKIN_DARK,
        n if n.ends_with("thigh") || n.ends_with("forearm") => SKIN_DARK,
        n if n.ends_with("shank") || n.contains("arm") || n.ends_with("hand") => SKIN,
        _ => [0.75, 0.30, 0.05, 1.0],
    }
}

/// Colour of an airbag's fabric (drawn translucent).
pub const AIRBAG_COLOR: [f32; 4] = [0.92, 0.92, 0.88, 0.45];

/// Colour of a reference run's bodies (the ghost).
pub const GHOST_COLOR: [f32; 4] = [0.45, 0.62, 0.88, 1.0];

/// Colour of belt hardware (retractor housings, D-rings, buckles, anchor plates).
pub const HARDWARE_COLOR: [f32; 4] = [0.12, 0.12, 0.13, 1.0];

/// Colour of a plate by name: seat plates dark (an occupant's own headrest on a bench is
/// `name.headrest`), the interior light.
pub fn plate_color(name: &str) -> [f32; 4] {
    match name.rsplit('.').next().unwrap_or(name) {
        "cushion" | "backrest" => [0.32, 0.32, 0.34, 1.0],
        "headrest" => [0.42, 0.36, 0.32, 1.0],
        _ => [0.6, 0.6, 0.58, 1.0],
    }
}

/// The head's colour.
pub const HEAD_COLOR: [f32; 4] = [0.95, 0.78, 0.15, 1.0];

/// Tension at the top of the colour scale, N.
pub const TENSION_SCALE_N: f32 = 10_000.0;

/// [`tension_color`] as 8-bit sRGB (the legends drawn on images and in the app).
pub fn tension_color_srgb8(t: f32) -> [u8; 4] {
    let c = tension_color(t);
    let srgb = |v: f32| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0) as u8;
    [srgb(c[0]), srgb(c[1]), srgb(c[2]), 255]
}

/// Colour of the belt-tension scale at `t` = tension / [`TENSION_SCALE_N`] in [0, 1] (the
/// viewport, its legend and the recordings' line strips use this one scale): blue, cyan, green, yellow, red.
pub fn tension_color(t: f32) -> [f32; 4] {
    let stops = [[0.1, 0.2, 0.9], [0.0, 0.7, 0.9], [0.1, 0.8, 0.2], [0.95, 0.85, 0.1], [0.9, 0.1, 0.05]];
    let x = t.clamp(0.0, 1.0) * 4.0;
    let k = (x.floor() as usize).min(3);
    let f = x - k as f32;
    let (a, b) = (stops[k], stops[k + 1]);
    [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, 1.0]
}
