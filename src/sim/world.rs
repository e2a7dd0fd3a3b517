//! `World`: builds the rapier world from a scene, settles it, steps the crash and fills the sensor sample.

use std::path::Path;

use glam::{DMat3, DQuat, DVec3, Vec3};
use rapier3d::prelude::*;

use super::belt::{Belt, NodeKind};
use super::contact::{
    CapGeometry, ContactState, ENTRY_SLACK_M, Plate, cap_geometry, friction_force_n, normal_force_n, pair_penetration,
};
use super::positioning;
use super::pulse::Pulse;
use super::superellipsoid::Superellipsoid;
use crate::anthropometry::{AssetError, JointResistance, OccupantModel, SEGMENT_NAMES, segment_index};
use crate::scene::{AnchorPoint, BeltNodeDesc, ContactLaw, FrictionDesc, Scene, SceneError};

/// Why a world could not be built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Bad scene input.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Bad asset table.
    #[error(transparent)]
    Asset(#[from] AssetError),
    /// The state went non-finite or blew up.
    #[error("simulation diverged at t = {time_s:.5} s ({phase}): body `{body}`: {what}")]
    Diverged {
        /// Time of the step (crash time; settling time during settling).
        time_s: f64,
        /// Phase name.
        phase: &'static str,
        /// Body name.
        body: String,
        /// What was found.
        what: String,
    },
    /// Settling did not bring the kinetic energy under the threshold.
    #[error(
        "occupant did not settle within {max_s} s: kinetic energy {energy_j:.4} J > threshold {threshold_j} J \
         (raise simulation.settling.max_duration_ms or check the seat position)"
    )]
    NotSettled {
        /// Limit.
        max_s: f64,
        /// Energy reached.
        energy_j: f64,
        /// Threshold.
        threshold_j: f64,
    },
    /// A belt point lies outside its segment's cross-section.
    #[error(
        "{file}: field `belts[{belt}].path[{point}]`: point (y, z) = ({y_mm}, {z_mm}) mm lies outside segment `{segment}`"
    )]
    BeltPoint {
        /// Scene file.
        file: std::path::PathBuf,
        /// Belt index.
        belt: usize,
        /// Point index.
        point: usize,
        /// Segment.
        segment: String,
        /// Offsets.
        y_mm: f64,
        /// Offsets.
        z_mm: f64,
    },
}

/// A sensor channel: name and SI unit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelDesc {
    /// Name, e.g. `head.acc.vehicle.x`.
    pub name: String,
    /// Unit, e.g. `m/s^2`.
    pub unit: &'static str,
}

/// Simulation phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Gravity only, before t = 0.
    Settling,
    /// Pulse applied, belts fitted.
    Crash,
}

/// What settling achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct SettleReport {
    /// Settling time.
    pub duration_s: f64,
    /// Kinetic energy at the end.
    pub kinetic_energy_j: f64,
    /// Deepest penetration of any body into any plate at the end: (plate, body, depth m).
    pub max_penetration: Option<(String, String, f64)>,
}

#[derive(Clone)]
struct Body {
    name: String,
    /// Segment name without the occupant prefix (the body name for rigid bodies).
    segment: String,
    handle: RigidBodyHandle,
    mass_kg: f64,
    inertia_local: DVec3,
    shape: Superellipsoid,
    parent: Option<usize>,
    joint_in_child_m: DVec3,
    pos: DVec3,
    rot: DQuat,
    /// `rot` as a matrix (vehicle from body), refreshed with the state.
    rot_m: DMat3,
    /// Bounding-sphere radius of the shape (largest semi-axis).
    radius_m: f64,
    vel: DVec3,
    angvel: DVec3,
    f_ext: DVec3,
    m_ext: DVec3,
    f_ext_distal: DVec3,
    acc: DVec3,
    angacc: DVec3,
}

impl Body {
    /// Whether `plate` contacts this body (its list names the body or its segment, or is empty).
    fn touches(&self, plate: &Plate) -> bool {
        plate.applies_to(&self.name) || plate.applies_to(&self.segment)
    }

    fn point_velocity(&self, p: DVec3) -> DVec3 {
        self.vel + self.angvel.cross(p - self.pos)
    }

    fn apply(&mut self, force: DVec3, at: DVec3) {
        self.f_ext += force;
        self.m_ext += (at - self.pos).cross(force);
        if (self.rot.inverse() * (at - self.pos)).z < 0.0 {
            self.f_ext_distal += force;
        }
    }

    fn kinetic_energy_j(&self) -> f64 {
        let w_local = self.rot.inverse() * self.angvel;
        0.5 * self.mass_kg * self.vel.length_squared() + 0.5 * (self.inertia_local * w_local * w_local).element_sum()
    }
}

#[derive(Clone)]
struct JointElem {
    child: usize,
    parent: usize,
    neutral: DQuat,
    resistance: JointResistance,
    torque_world: DVec3,
}

#[derive(Clone)]
struct Tether {
    name: String,
    body: usize,
    anchor_m: DVec3,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    rest_length_m: f64,
    tension_n: f64,
}

/// The seat on its suspension: one degree of freedom along `axis`, integrated by SeatLab
/// (semi-implicit Euler, the same step as the bodies), loaded by the reactions of the seat's
/// contacts and seat-fixed belt points.
#[derive(Clone)]
struct SeatSuspension {
    axis: DVec3,
    mass_kg: f64,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    preload_n: f64,
    /// Preload still to be set at the end of settling (the seat is held until then).
    auto_preload: bool,
    /// Allowed travel: (−s_min, s_max), both ≥ 0.
    stroke_m: (f64, f64),
    stop_stiffness_n_per_m: f64,
    /// Displacement along the axis from the design position, and its rate.
    s_m: f64,
    v_m_per_s: f64,
    /// Acceleration along the axis relative to the vehicle, latest step.
    a_rel_m_per_s2: f64,
    /// Held at the design position (settling with an automatic preload).
    held: bool,
    /// Design centres of the seat plates: (plate, centre).
    plate_centres: Vec<(usize, DVec3)>,
    /// Spring + damper + bump-stop force on the seat along the axis, latest step.
    axial_n: f64,
    /// Force of the guide on the seat (across the axis), latest step.
    guide_n: DVec3,
    /// Running sum and count of the static load along the axis while the preload is measured.
    preload_sum: Option<(f64, usize)>,
}

impl SeatSuspension {
    fn kinetic_energy_j(&self) -> f64 {
        0.5 * self.mass_kg * self.v_m_per_s * self.v_m_per_s
    }

    fn offset_m(&self) -> DVec3 {
        self.axis * self.s_m
    }

    /// Spring, damper and bump stops: force on the seat along the axis.
    fn axial_force_n(&self) -> f64 {
        let (lo, hi) = (-self.stroke_m.0, self.stroke_m.1);
        let stop = if self.s_m > hi {
            -self.stop_stiffness_n_per_m * (self.s_m - hi)
        } else if self.s_m < lo {
            self.stop_stiffness_n_per_m * (lo - self.s_m)
        } else {
            0.0
        };
        self.preload_n - self.stiffness_n_per_m * self.s_m - self.damping_n_s_per_m * self.v_m_per_s + stop
    }
}

#[derive(Clone)]
struct PairElem {
    a: usize,
    b: usize,
    law: ContactLaw,
    friction: FrictionDesc,
    state: ContactState,
    normal_n: f64,
}

/// Segment–segment pairs that meet in a seated occupant (adjacent segments are excluded).
const SEGMENT_PAIRS: [(&str, &str); 7] = [
    ("L_hand", "L_thigh"),
    ("R_hand", "R_thigh"),
    ("L_forearm", "L_thigh"),
    ("R_forearm", "R_thigh"),
    ("L_upper_arm", "thorax"),
    ("R_upper_arm", "thorax"),
    ("L_shank", "R_shank"),
];

/// Segments of one occupant that can meet its neighbour on a bench (`{side}`: the facing side).
const NEIGHBOUR_SEGMENTS: [&str; 5] = ["{side}_upper_arm", "{side}_forearm", "{side}_hand", "thorax", "head"];

/// Belt fitting: segments into which the webbing between two points on one segment is laid.
const SURFACE_POINTS: usize = 4;

/// Kinetic energy must stay under the settling threshold this long.
const SETTLE_WINDOW_S: f64 = 0.05;

/// Gravity-only time at the crash step that ends settling.
const PRE_ROLL_S: f64 = 0.02;

/// The simulated world.
pub struct World {
    physics: PhysicsWorld,
    bodies: Vec<Body>,
    /// The occupants; their segments come first in `bodies`, 20 each, in scene order.
    occupants: Vec<OccupantSlot>,
    /// Number of occupant segments at the start of `bodies`.
    occupant_segments: usize,
    joints: Vec<JointElem>,
    plates: Vec<Plate>,
    contact_state: Vec<Vec<ContactState>>,
    contact_out: Vec<Vec<(f64, f64)>>,
    pairs: Vec<PairElem>,
    belts: Vec<Belt>,
    /// Fixed node positions per belt (None for body nodes).
    belt_fixed: Vec<Vec<Option<DVec3>>>,
    /// Per belt: (body, |force|) for each body node, latest step.
    belt_body_force: Vec<Vec<(usize, f64)>>,
    tethers: Vec<Tether>,
    /// Seat suspension, if the seat has one.
    suspension: Option<SeatSuspension>,
    /// Force of the occupants on the seat (seat contacts and seat-fixed belt points), latest step.
    seat_load_n: DVec3,
    /// Webbing forces on the seat-fixed belt points (in `seat_belt_nodes` order), latest step.
    seat_belt_forces_n: Vec<DVec3>,
    /// Whether there is a seat (its load channels are written).
    has_seat: bool,
    /// Whether a step has been taken (contacts present at the first step count, however deep).
    stepped: bool,
    /// Whether a headrest carried load during settling.
    headrest_loaded_settling: bool,
    /// Seat-fixed belt nodes: (belt, node, design position).
    seat_belt_nodes: Vec<(usize, usize, DVec3)>,
    /// Total contact force of each plate on the bodies, latest step.
    plate_force_n: Vec<DVec3>,
    pulse: Pulse,
    gravity: DVec3,
    g_eff: DVec3,
    dt_crash_s: f64,
    dt_settle_s: f64,
    duration_s: f64,
    settle: crate::scene::SettlingDesc,
    phase: Phase,
    time_s: f64,
    channels: Vec<ChannelDesc>,
    sample: Vec<f64>,
    joint_force: Vec<DVec3>,
    joint_moment: Vec<DVec3>,
    scratch_torque: Vec<DVec3>,
}

/// One occupant's place in the world.
#[derive(Clone)]
struct OccupantSlot {
    /// Prefix of its body and channel names (`name.` with several occupants, else empty).
    prefix: String,
    /// Index of its first segment in `bodies`.
    first: usize,
    /// Lateral position of its mid-sagittal plane.
    y_m: f64,
    /// Head position and head-to-thorax rotation at t = 0.
    head_pos0: DVec3,
    head_rel_rot0: DQuat,
}

fn v3(t: (f64, f64, f64)) -> DVec3 {
    DVec3::new(t.0, t.1, t.2)
}

fn to_f32(v: DVec3) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

fn to_f64(v: Vec3) -> DVec3 {
    DVec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

impl World {
    /// Builds the world: positions the occupant, creates bodies and joints, plates, belts.
    pub fn new(scene: &Scene, scene_path: &Path) -> Result<Self, SimError> {
        let sim = &scene.simulation;
        let gravity = DVec3::new(0.0, 0.0, -sim.gravity_m_per_s2);
        let mut physics = PhysicsWorld::new();
        physics.integration_parameters.num_solver_iterations = 1;
        physics.integration_parameters.normalized_max_linear_velocity = f32::MAX;
        physics.gravity = to_f32(gravity);

        let mut plates: Vec<Plate> = Vec::new();
        let mut bodies: Vec<Body> = Vec::new();
        let mut joints = Vec::new();
        let mut occupants: Vec<OccupantSlot> = Vec::new();

        let interior = &scene.interior;
        for (name, p) in [
            ("floor", &interior.floor),
            ("foot_stop", &interior.foot_stop),
            ("knee_bolster", &interior.knee_bolster),
            ("dashboard", &interior.dashboard),
            ("front_seatback", &interior.front_seatback),
        ] {
            if let Some(p) = p {
                plates.push(Plate::from_desc(name, p));
            }
        }
        for (k, p) in scene.plates.iter().enumerate() {
            plates.push(Plate::from_desc(&format!("plate{k}"), p));
        }

        if let Some(seat) = &scene.seat {
            // A bench is centred between its occupants.
            let n_occ = scene.occupants.len().max(1) as f64;
            let y_m = scene.occupants.iter().map(|o| o.y_mm * 1e-3).sum::<f64>() / n_occ;
            let bight = DVec3::new(seat.bight_mm.0 * 1e-3, y_m, seat.bight_mm.1 * 1e-3);
            let (ca, ba) = (seat.cushion_angle_deg.to_radians(), seat.backrest_angle_deg.to_radians());
            let corner = 0.03;
            let u_c = DVec3::new(ca.cos(), 0.0, ca.sin());
            let n_c = DVec3::new(-ca.sin(), 0.0, ca.cos());
            let l_c = seat.cushion_length_mm * 1e-3;
            let cushion = Plate::new(
                "cushion".into(),
                bight + u_c * (0.5 * l_c - corner),
                n_c,
                0.5 * l_c + corner,
                0.5 * seat.width_mm * 1e-3,
                seat.foam_thickness_mm * 1e-3,
                seat.cushion_law.clone(),
                seat.friction.clone(),
                Vec::new(),
            );
            let u_b = DVec3::new(-ba.sin(), 0.0, ba.cos());
            let n_b = DVec3::new(ba.cos(), 0.0, ba.sin());
            let h_b = seat.backrest_height_mm * 1e-3;
            let backrest = Plate::new(
                "backrest".into(),
                bight + u_b * (0.5 * h_b - corner),
                n_b,
                0.5 * h_b + corner,
                0.5 * seat.width_mm * 1e-3,
                seat.foam_thickness_mm * 1e-3,
                seat.backrest_law.clone(),
                seat.friction.clone(),
                Vec::new(),
            );
            let multi = scene.occupants.len() > 1;
            for occ in &scene.occupants {
                let base = bodies.len();
                let prefix = if multi { format!("{}.", occ.name) } else { String::new() };
                let model = OccupantModel::load(occ.size, occ.stature_mm.map(|h| h * 1e-3), occ.mass_kg)?;
                let floor = plates.iter().find(|p| p.name == "floor");
                let planes = positioning::SeatPlanes {
                    cushion: &cushion,
                    cushion_angle_deg: seat.cushion_angle_deg,
                    backrest: &backrest,
                    backrest_angle_deg: seat.backrest_angle_deg,
                    floor,
                };
                let pose = positioning::position(&model, &occ.posture, &planes, occ.y_mm * 1e-3);
                let head = segment_index("head").unwrap_or(5);
                if let Some(h) = &seat.headrest {
                    let hs = positioning::shape(&model, head);
                    let r = DMat3::from_quat(pose.rotations[head]);
                    let back = pose.centers_m[head] + r * hs.support_point(r.transpose() * -DVec3::X);
                    let top_z = pose.centers_m[head].z + hs.support(r.transpose() * DVec3::Z);
                    let tilt = h.tilt_deg.to_radians();
                    let face_top = top_z + h.height_mm * 1e-3;
                    let zc = face_top - 0.5 * h.face_height_mm * 1e-3;
                    let xc = back.x - h.backset_mm * 1e-3 + (zc - back.z) * tilt.tan();
                    // With several occupants each headrest is the occupant's own.
                    let only: Vec<String> =
                        if multi { SEGMENT_NAMES.iter().map(|n| format!("{prefix}{n}")).collect() } else { Vec::new() };
                    plates.push(Plate::new(
                        format!("{prefix}headrest"),
                        DVec3::new(xc, occ.y_mm * 1e-3, zc),
                        DVec3::new(tilt.cos(), 0.0, -tilt.sin()),
                        0.5 * h.face_height_mm * 1e-3,
                        0.5 * h.width_mm * 1e-3,
                        h.thickness_mm * 1e-3,
                        h.law.clone(),
                        h.friction.clone(),
                        only,
                    ));
                    if let Some(h) = plates.last_mut() {
                        h.on_seat = true;
                    }
                }

                for (i, seg) in model.segments.iter().enumerate() {
                    let rot = pose.rotations[i];
                    let rb = RigidBodyBuilder::dynamic()
                        .pose(Pose::from_parts(to_f32(pose.centers_m[i]), rot.as_quat()))
                        .additional_mass_properties(MassProperties::new(
                            Vec3::ZERO,
                            seg.mass_kg as f32,
                            to_f32(seg.inertia_kg_m2),
                        ))
                        .can_sleep(false)
                        .build();
                    let handle = physics.bodies.insert(rb);
                    bodies.push(Body {
                        name: format!("{prefix}{}", seg.name),
                        segment: seg.name.clone(),
                        handle,
                        mass_kg: seg.mass_kg,
                        inertia_local: seg.inertia_kg_m2,
                        shape: positioning::shape(&model, i),
                        parent: seg.parent.map(|p| p + base),
                        joint_in_child_m: seg.joint_in_child_m,
                        pos: pose.centers_m[i],
                        rot,
                        rot_m: DMat3::from_quat(rot),
                        radius_m: seg.semi_axes_m.max_element(),
                        vel: DVec3::ZERO,
                        angvel: DVec3::ZERO,
                        f_ext: DVec3::ZERO,
                        m_ext: DVec3::ZERO,
                        f_ext_distal: DVec3::ZERO,
                        acc: DVec3::ZERO,
                        angacc: DVec3::ZERO,
                    });
                    if let Some(p) = seg.parent {
                        let res = model.joints[i].clone();
                        let mut sj = SphericalJointBuilder::new()
                            .local_anchor1(to_f32(seg.joint_in_parent_m))
                            .local_anchor2(to_f32(seg.joint_in_child_m))
                            .contacts_enabled(false);
                        for (k, axis) in [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ].into_iter().enumerate() {
                            sj = sj.motor_model(axis, MotorModel::ForceBased).motor_velocity(
                                axis,
                                0.0,
                                res.axes[k].damping_nms_per_rad as f32,
                            );
                        }
                        let (h1, h2) = (bodies[base + p].handle, handle);
                        physics.impulse_joints.insert(h1, h2, sj.build(), true);
                        joints.push(JointElem {
                            child: base + i,
                            parent: base + p,
                            neutral: pose.rotations[p].inverse() * rot,
                            resistance: res,
                            torque_world: DVec3::ZERO,
                        });
                    }
                }
                occupants.push(OccupantSlot {
                    prefix,
                    first: base,
                    y_m: occ.y_mm * 1e-3,
                    head_pos0: DVec3::ZERO,
                    head_rel_rot0: DQuat::IDENTITY,
                });
            }
            let (mut cushion, mut backrest) = (cushion, backrest);
            cushion.on_seat = true;
            backrest.on_seat = true;
            plates.insert(0, backrest);
            plates.insert(0, cushion);
        }

        for rbd in &scene.rigid_bodies {
            let shape = Superellipsoid { semi_axes_m: v3(rbd.semi_axes_mm) * 1e-3, exponent: rbd.exponent };
            let inertia = rbd.inertia_kg_m2.map_or_else(|| shape.solid_inertia_kg_m2(rbd.mass_kg), v3);
            let (rx, ry, rz) = rbd.rotation_deg;
            let rot = DQuat::from_euler(glam::EulerRot::ZYX, rz.to_radians(), ry.to_radians(), rx.to_radians());
            let pos = v3(rbd.position_mm) * 1e-3;
            let vel = v3(rbd.velocity_m_per_s);
            let rb = RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(to_f32(pos), rot.as_quat()))
                .additional_mass_properties(MassProperties::new(Vec3::ZERO, rbd.mass_kg as f32, to_f32(inertia)))
                .linvel(to_f32(vel))
                .can_sleep(false)
                .build();
            let handle = physics.bodies.insert(rb);
            bodies.push(Body {
                name: rbd.name.clone(),
                segment: rbd.name.clone(),
                handle,
                mass_kg: rbd.mass_kg,
                inertia_local: inertia,
                shape,
                parent: None,
                joint_in_child_m: DVec3::ZERO,
                pos,
                rot,
                rot_m: DMat3::from_quat(rot),
                radius_m: shape.semi_axes_m.max_element(),
                vel,
                angvel: DVec3::ZERO,
                f_ext: DVec3::ZERO,
                m_ext: DVec3::ZERO,
                f_ext_distal: DVec3::ZERO,
                acc: DVec3::ZERO,
                angacc: DVec3::ZERO,
            });
        }

        let body_index = |name: &str| bodies.iter().position(|b| b.name == name);
        // Segment pairs within each occupant, and between neighbours: the facing side of the
        // occupant further left (+y) against the facing side of the one to its right.
        let mut pair_names: Vec<(String, String)> = Vec::new();
        for o in &occupants {
            pair_names
                .extend(SEGMENT_PAIRS.iter().map(|(a, b)| (format!("{}{a}", o.prefix), format!("{}{b}", o.prefix))));
        }
        for (i, a) in occupants.iter().enumerate() {
            for b in &occupants[i + 1..] {
                let (left, right) = if a.y_m >= b.y_m { (a, b) } else { (b, a) };
                for l in NEIGHBOUR_SEGMENTS.map(|s| s.replace("{side}", "R")) {
                    for r in NEIGHBOUR_SEGMENTS.map(|s| s.replace("{side}", "L")) {
                        pair_names.push((format!("{}{l}", left.prefix), format!("{}{r}", right.prefix)));
                    }
                }
            }
        }
        let pairs: Vec<PairElem> = pair_names
            .iter()
            .filter_map(|(a, b)| {
                Some(PairElem {
                    a: body_index(a)?,
                    b: body_index(b)?,
                    law: ContactLaw::Linear { stiffness_n_per_m: 3.0e4, damping_n_s_per_m: 100.0 },
                    friction: FrictionDesc { mu: 0.3, v0_m_per_s: 0.01 },
                    state: ContactState::default(),
                    normal_n: 0.0,
                })
            })
            .collect();

        let BeltSetup { belts, belt_fixed, seat_belt_nodes, belt_body_force } =
            build_belts(scene, scene_path, &bodies, &occupants)?;

        let tethers = scene
            .tethers
            .iter()
            .map(|t| {
                let body = body_index(&t.body).unwrap_or(0);
                let anchor = v3(t.anchor_mm) * 1e-3;
                Tether {
                    name: t.name.clone(),
                    body,
                    anchor_m: anchor,
                    stiffness_n_per_m: t.stiffness_n_per_m,
                    damping_n_s_per_m: t.damping_n_s_per_m,
                    rest_length_m: t.rest_length_mm.map_or_else(|| (bodies[body].pos - anchor).length(), |l| l * 1e-3),
                    tension_n: 0.0,
                }
            })
            .collect();

        let suspension = scene.seat.as_ref().and_then(|st| st.suspension.as_ref()).map(|sp| SeatSuspension {
            axis: v3(sp.axis).normalize_or_zero(),
            mass_kg: sp.seat_mass_kg,
            stiffness_n_per_m: sp.stiffness_n_per_m,
            damping_n_s_per_m: sp.damping_n_s_per_m,
            preload_n: sp.preload_n.unwrap_or(0.0),
            auto_preload: sp.preload_n.is_none(),
            stroke_m: (sp.stroke_mm.0 * 1e-3, sp.stroke_mm.1 * 1e-3),
            stop_stiffness_n_per_m: sp.stop_stiffness_n_per_m,
            s_m: 0.0,
            v_m_per_s: 0.0,
            a_rel_m_per_s2: 0.0,
            held: sp.preload_n.is_none(),
            plate_centres: plates.iter().enumerate().filter(|(_, p)| p.on_seat).map(|(i, p)| (i, p.center_m)).collect(),
            axial_n: 0.0,
            guide_n: DVec3::ZERO,
            preload_sum: None,
        });
        let has_seat = scene.seat.is_some();
        let n_plates = plates.len();
        let contact_state = plates.iter().map(|_| vec![ContactState::default(); bodies.len()]).collect();
        let contact_out = plates.iter().map(|_| vec![(0.0, 0.0); bodies.len()]).collect();
        let n = bodies.len();
        let mut world = Self {
            physics,
            bodies,
            occupant_segments: occupants.len() * SEGMENT_NAMES.len(),
            occupants,
            joints,
            plates,
            contact_state,
            contact_out,
            pairs,
            belts,
            belt_fixed,
            belt_body_force,
            tethers,
            suspension,
            seat_load_n: DVec3::ZERO,
            seat_belt_forces_n: Vec::new(),
            has_seat,
            stepped: false,
            headrest_loaded_settling: false,
            seat_belt_nodes,
            plate_force_n: vec![DVec3::ZERO; n_plates],
            pulse: Pulse::from_desc(&scene.pulse)?,
            gravity,
            g_eff: gravity,
            dt_crash_s: sim.dt_ms * 1e-3,
            dt_settle_s: sim.settling.dt_ms * 1e-3,
            duration_s: sim.duration_ms * 1e-3,
            settle: sim.settling.clone(),
            phase: Phase::Settling,
            time_s: 0.0,
            channels: Vec::new(),
            sample: Vec::new(),
            joint_force: vec![DVec3::ZERO; n],
            joint_moment: vec![DVec3::ZERO; n],
            scratch_torque: Vec::with_capacity(n),
        };
        world.read_state();
        world.fill_sample(true);
        Ok(world)
    }

    /// An independent copy of this world in its current state (rapier's bodies, joints and
    /// islands cloned; its pipelines, which are workspace, new). Stepping the copy gives the
    /// same bits as stepping the original (`tests/settle_cache.rs`).
    pub fn duplicate(&self) -> Self {
        let p = &self.physics;
        let physics = PhysicsWorld {
            gravity: p.gravity,
            integration_parameters: p.integration_parameters,
            physics_pipeline: PhysicsPipeline::new(),
            collision_pipeline: CollisionPipeline::new(),
            islands: p.islands.clone(),
            broad_phase: p.broad_phase.clone(),
            narrow_phase: p.narrow_phase.clone(),
            bodies: p.bodies.clone(),
            colliders: p.colliders.clone(),
            impulse_joints: p.impulse_joints.clone(),
            multibody_joints: p.multibody_joints.clone(),
            soft_bodies: p.soft_bodies.clone(),
            ccd_solver: p.ccd_solver.clone(),
        };
        Self {
            physics,
            bodies: self.bodies.clone(),
            occupants: self.occupants.clone(),
            occupant_segments: self.occupant_segments,
            joints: self.joints.clone(),
            plates: self.plates.clone(),
            contact_state: self.contact_state.clone(),
            contact_out: self.contact_out.clone(),
            pairs: self.pairs.clone(),
            belts: self.belts.clone(),
            belt_fixed: self.belt_fixed.clone(),
            belt_body_force: self.belt_body_force.clone(),
            tethers: self.tethers.clone(),
            suspension: self.suspension.clone(),
            seat_load_n: self.seat_load_n,
            seat_belt_forces_n: self.seat_belt_forces_n.clone(),
            has_seat: self.has_seat,
            stepped: self.stepped,
            headrest_loaded_settling: self.headrest_loaded_settling,
            seat_belt_nodes: self.seat_belt_nodes.clone(),
            plate_force_n: self.plate_force_n.clone(),
            pulse: self.pulse.clone(),
            gravity: self.gravity,
            g_eff: self.g_eff,
            dt_crash_s: self.dt_crash_s,
            dt_settle_s: self.dt_settle_s,
            duration_s: self.duration_s,
            settle: self.settle.clone(),
            phase: self.phase,
            time_s: self.time_s,
            channels: self.channels.clone(),
            sample: self.sample.clone(),
            joint_force: self.joint_force.clone(),
            joint_moment: self.joint_moment.clone(),
            scratch_torque: Vec::with_capacity(self.bodies.len()),
        }
    }

    /// Takes a settled world's crash-only settings from `scene`: pulse, belts, headrest law,
    /// suspension spring and damper (when the preload is automatic), duration. `scene` must equal
    /// the world's own scene in everything [`settling_key`] keeps; the crash that follows then has
    /// the bits of a world built and settled from `scene` itself.
    pub fn apply_crash_settings(&mut self, scene: &Scene, scene_path: &Path) -> Result<(), SimError> {
        let BeltSetup { belts, belt_fixed, seat_belt_nodes, belt_body_force } =
            build_belts(scene, scene_path, &self.bodies, &self.occupants)?;
        self.belts = belts;
        self.belt_fixed = belt_fixed;
        self.seat_belt_nodes = seat_belt_nodes;
        self.belt_body_force = belt_body_force;
        self.pulse = Pulse::from_desc(&scene.pulse)?;
        self.duration_s = scene.simulation.duration_ms * 1e-3;
        if let Some(seat) = &scene.seat {
            if let Some(h) = &seat.headrest {
                for p in self.plates.iter_mut().filter(|p| p.on_seat && p.name.ends_with("headrest")) {
                    p.law = h.law.clone();
                    p.friction = h.friction.clone();
                }
            }
            if let (Some(sp), Some(d)) = (self.suspension.as_mut(), &seat.suspension) {
                sp.stiffness_n_per_m = d.stiffness_n_per_m;
                sp.damping_n_s_per_m = d.damping_n_s_per_m;
            }
        }
        self.place_seat();
        if self.phase == Phase::Crash {
            // Settling is over: fit the new belts as `start_crash` fits them.
            for bi in 0..self.belts.len() {
                let pos = self.belt_node_positions(bi);
                self.belts[bi].fit(&pos);
            }
        }
        self.fill_sample(true);
        Ok(())
    }

    /// Whether any headrest carried load during settling (then its law shaped the settled state).
    pub fn headrest_loaded_while_settling(&self) -> bool {
        self.headrest_loaded_settling
    }

    /// Gives up the rapier world: the same bodies and joints without SeatLab's force elements
    /// (for the overhead benchmark).
    pub fn into_physics(self) -> PhysicsWorld {
        self.physics
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Crash time (settling time while settling).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Crash-phase duration from the scene.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Crash-phase time step.
    pub fn dt_s(&self) -> f64 {
        self.dt_crash_s
    }

    /// The pulse.
    pub fn pulse(&self) -> &Pulse {
        &self.pulse
    }

    /// Sensor channels, in sample order.
    pub fn channels(&self) -> &[ChannelDesc] {
        &self.channels
    }

    /// The latest sample (valid after a crash step; values at the start of that step's interval).
    pub fn sample(&self) -> &[f64] {
        &self.sample
    }

    /// Body names, occupant segments first.
    pub fn body_names(&self) -> Vec<&str> {
        self.bodies.iter().map(|b| b.name.as_str()).collect()
    }

    /// Pose of each body: (name, centre m, orientation, semi-axes m, exponent).
    pub fn body_poses(&self) -> Vec<(String, DVec3, DQuat, DVec3, f64)> {
        self.bodies.iter().map(|b| (b.name.clone(), b.pos, b.rot, b.shape.semi_axes_m, b.shape.exponent)).collect()
    }

    /// The current instant as plain data for the renderer.
    pub fn frame(&self) -> crate::frame::Frame {
        self.statics().frame(&self.snapshot())
    }

    /// What does not change during the run: shapes, plates, belt part names.
    pub fn statics(&self) -> crate::frame::FrameStatics {
        use crate::frame::{FrameStatics, StaticBody, StaticPlate};
        FrameStatics {
            bodies: self
                .bodies
                .iter()
                .map(|b| StaticBody {
                    name: b.name.clone(),
                    semi_axes_m: b.shape.semi_axes_m.to_array(),
                    exponent: b.shape.exponent,
                })
                .collect(),
            plates: self
                .plates
                .iter()
                .enumerate()
                .map(|(i, p)| StaticPlate {
                    name: p.name.clone(),
                    center_m: self.design_centre_m(i).to_array(),
                    on_seat: p.on_seat,
                    normal: p.normal.to_array(),
                    u: p.u.to_array(),
                    w: p.w.to_array(),
                    half_length_m: p.half_length_m,
                    half_width_m: p.half_width_m,
                    thickness_m: p.thickness_m,
                })
                .collect(),
            belt_parts: self
                .belts
                .iter()
                .flat_map(|b| b.parts.iter().map(move |p| format!("{}.{}", b.name, p.name)))
                .collect(),
            seat_moves: self.suspension.is_some(),
        }
    }

    /// The moving state of this instant at full precision: poses, webbing, contact forces.
    pub fn snapshot(&self) -> crate::frame::Snapshot {
        let mut snap = crate::frame::Snapshot {
            time_s: self.time_s,
            seat_offset_m: self.seat_offset_m().to_array(),
            ..Default::default()
        };
        snap.poses = self.bodies.iter().map(|b| (b.pos.to_array(), b.rot.to_array())).collect();
        for (bi, belt) in self.belts.iter().enumerate() {
            let pos = self.belt_node_positions(bi);
            for part in &belt.parts {
                snap.belt_points.push(pos[part.first..=part.last].iter().map(|p| p.to_array()).collect());
                snap.belt_tensions_n.push(if belt.fitted() { part.tension_n } else { 0.0 });
            }
        }
        for (pi, plate) in self.plates.iter().enumerate() {
            for (bi, b) in self.bodies.iter().enumerate() {
                let (fn_, _) = self.contact_out[pi][bi];
                if fn_ > 0.0 {
                    if let Some((depth, p)) = plate.penetration(&b.shape, &b.rot_m, b.pos) {
                        snap.contacts.push(((p + depth * plate.normal).to_array(), (fn_ * plate.normal).to_array()));
                    }
                }
            }
        }
        snap
    }

    /// A plate's centre with the seat at its design position.
    fn design_centre_m(&self, plate: usize) -> DVec3 {
        self.suspension
            .as_ref()
            .and_then(|sp| sp.plate_centres.iter().find(|(i, _)| *i == plate))
            .map_or(self.plates[plate].center_m, |(_, c)| *c)
    }

    /// Displacement of the seat on its suspension from the design position (zero without one).
    pub fn seat_offset_m(&self) -> DVec3 {
        self.suspension.as_ref().map_or(DVec3::ZERO, SeatSuspension::offset_m)
    }

    /// The contact plates (seat parts, interior, scene plates).
    pub fn plates(&self) -> &[Plate] {
        &self.plates
    }

    /// Kinetic energy relative to the vehicle.
    pub fn kinetic_energy_j(&self) -> f64 {
        let seat = self.suspension.as_ref().map_or(0.0, SeatSuspension::kinetic_energy_j);
        self.bodies.iter().map(Body::kinetic_energy_j).sum::<f64>() + seat
    }

    /// What settling must bring under its threshold: the largest kinetic energy of any one
    /// occupant, and of everything else (rigid bodies, a free seat) together.
    fn settling_energy_j(&self) -> f64 {
        let n = self.occupant_segments;
        let per_occupant = self
            .occupants
            .iter()
            .map(|o| {
                self.bodies[o.first..o.first + SEGMENT_NAMES.len()].iter().map(Body::kinetic_energy_j).sum::<f64>()
            })
            .fold(0.0, f64::max);
        let seat = self.suspension.as_ref().map_or(0.0, SeatSuspension::kinetic_energy_j);
        let rest = self.bodies[n..].iter().map(Body::kinetic_energy_j).sum::<f64>() + seat;
        per_occupant.max(rest)
    }

    /// Runs the settling phase (if enabled), then fits belts and sets t = 0.
    pub fn settle(&mut self, mut progress: impl FnMut(f64)) -> Result<SettleReport, SimError> {
        let st = self.settle.clone();
        if st.enabled {
            let (min_s, max_s) = (st.min_duration_ms * 1e-3, st.max_duration_ms * 1e-3);
            // Settled when the kinetic energy stays under the threshold for a whole window
            // (an oscillation passes through zero kinetic energy at every turning point).
            let mut quiet_since: Option<f64> = None;
            loop {
                self.advance(self.dt_settle_s)?;
                let ke = self.settling_energy_j();
                if ke < st.kinetic_energy_threshold_j {
                    let since = *quiet_since.get_or_insert(self.time_s);
                    if self.time_s >= min_s && self.time_s - since >= SETTLE_WINDOW_S {
                        break;
                    }
                } else {
                    quiet_since = None;
                }
                if self.time_s >= max_s {
                    return Err(SimError::NotSettled {
                        max_s,
                        energy_j: ke,
                        threshold_j: st.kinetic_energy_threshold_j,
                    });
                }
                progress(self.time_s / max_s);
            }
            // Pre-roll at the crash step so the switch of step size (rapier's constraint
            // stabilisation scales with 1/dt) does not show as a spike at t = 0.
            let pre_roll_steps = (PRE_ROLL_S / self.dt_crash_s).ceil() as usize;
            // An automatic suspension preload is the static seat load averaged over the pre-roll.
            if let Some(sp) = self.suspension.as_mut().filter(|sp| sp.auto_preload) {
                sp.preload_sum = Some((0.0, 0));
            }
            for _ in 0..pre_roll_steps {
                self.advance(self.dt_crash_s)?;
            }
        }
        let report = SettleReport {
            duration_s: self.time_s,
            kinetic_energy_j: self.kinetic_energy_j(),
            max_penetration: self.max_penetration(),
        };
        self.start_crash();
        Ok(report)
    }

    fn max_penetration(&self) -> Option<(String, String, f64)> {
        let mut best: Option<(String, String, f64)> = None;
        for plate in &self.plates {
            for b in &self.bodies {
                if !b.touches(plate) {
                    continue;
                }
                if let Some((d, _)) = plate.penetration(&b.shape, &DMat3::from_quat(b.rot), b.pos) {
                    if best.as_ref().is_none_or(|x| d > x.2) {
                        best = Some((plate.name.clone(), b.name.clone(), d));
                    }
                }
            }
        }
        best
    }

    /// Ends settling: fits belts at their current lengths plus slack, zeroes the clock.
    pub fn start_crash(&mut self) {
        self.read_state();
        let gravity = self.gravity;
        if let Some(sp) = self.suspension.as_mut().filter(|sp| sp.auto_preload) {
            sp.preload_n = match sp.preload_sum {
                Some((sum, n)) if n > 0 => -sum / n as f64,
                _ => -sp.mass_kg * gravity.dot(sp.axis),
            };
            sp.auto_preload = false;
            sp.held = false;
            sp.preload_sum = None;
        }
        for bi in 0..self.belts.len() {
            let pos = self.belt_node_positions(bi);
            self.belts[bi].fit(&pos);
        }
        self.phase = Phase::Crash;
        self.time_s = 0.0;
        for k in 0..self.occupants.len() {
            let first = self.occupants[k].first;
            let head_pos = self.bodies[first + seg("head")].pos;
            let rel = self.head_rel_rot(first);
            let o = &mut self.occupants[k];
            o.head_pos0 = head_pos;
            o.head_rel_rot0 = rel;
        }
    }

    /// Head orientation relative to the thorax of the occupant whose segments start at `first`.
    fn head_rel_rot(&self, first: usize) -> DQuat {
        self.bodies[first + seg("thorax")].rot.inverse() * self.bodies[first + seg("head")].rot
    }

    /// One crash step of `dt`: forces at t, rapier step, sensors; the sample is stamped t.
    pub fn step(&mut self) -> Result<(), SimError> {
        if self.phase == Phase::Settling {
            self.start_crash();
        }
        self.advance(self.dt_crash_s)?;
        Ok(())
    }

    fn read_state(&mut self) {
        for b in &mut self.bodies {
            let rb = &self.physics.bodies[b.handle];
            b.pos = to_f64(rb.translation());
            let q = rb.rotation();
            b.rot = DQuat::from_xyzw(f64::from(q.x), f64::from(q.y), f64::from(q.z), f64::from(q.w)).normalize();
            b.rot_m = DMat3::from_quat(b.rot);
            b.vel = to_f64(rb.linvel());
            b.angvel = to_f64(rb.angvel());
        }
    }

    fn advance(&mut self, dt: f64) -> Result<(), SimError> {
        self.read_state();
        self.place_seat();
        let crash = self.phase == Phase::Crash;
        let a_vehicle = if crash { self.pulse.vehicle_acc_m_per_s2(self.time_s) } else { DVec3::ZERO };
        self.g_eff = self.gravity - a_vehicle;
        self.compute_forces(crash, dt);
        self.seat_forces();
        let joint_torque = &mut self.scratch_torque;
        joint_torque.clear();
        joint_torque.resize(self.bodies.len(), DVec3::ZERO);
        for j in &self.joints {
            joint_torque[j.child] += j.torque_world;
            joint_torque[j.parent] -= j.torque_world;
        }
        for (i, b) in self.bodies.iter().enumerate() {
            let rb = &mut self.physics.bodies[b.handle];
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(to_f32(b.f_ext), false);
            rb.add_torque(to_f32(b.m_ext + joint_torque[i]), false);
        }
        self.physics.gravity = to_f32(self.g_eff);
        self.physics.integration_parameters.dt = dt as f32;
        self.physics.step();

        let inv_dt = 1.0 / dt;
        let phase = if crash { "crash" } else { "settling" };
        for b in &mut self.bodies {
            let rb = &self.physics.bodies[b.handle];
            let (p, v, w) = (to_f64(rb.translation()), to_f64(rb.linvel()), to_f64(rb.angvel()));
            let bad = |what: String| SimError::Diverged { time_s: self.time_s, phase, body: b.name.clone(), what };
            if !(p.is_finite() && v.is_finite() && w.is_finite()) {
                return Err(bad("non-finite position or velocity".to_owned()));
            }
            if v.length() > 200.0 || w.length() > 2000.0 {
                return Err(bad(format!(
                    "speed {:.1} m/s, angular speed {:.1} rad/s relative to the vehicle (limits 200 m/s, 2000 rad/s)",
                    v.length(),
                    w.length()
                )));
            }
            b.acc = (v - b.vel) * inv_dt + a_vehicle;
            b.angacc = (w - b.angvel) * inv_dt;
        }
        if crash {
            self.fill_sample(false);
        }
        self.integrate_seat(dt)?;
        self.place_seat();
        self.stepped = true;
        self.time_s += dt;
        Ok(())
    }

    /// Moves the seat plates and seat-fixed belt points to the seat's displacement.
    fn place_seat(&mut self) {
        let Some(sp) = &self.suspension else { return };
        let (offset, vel) = (sp.offset_m(), sp.axis * sp.v_m_per_s);
        for &(pi, c) in &sp.plate_centres {
            self.plates[pi].center_m = c + offset;
            self.plates[pi].velocity_m_per_s = vel;
        }
        for &(bi, node, p) in &self.seat_belt_nodes {
            self.belt_fixed[bi][node] = Some(p + offset);
        }
    }

    /// The seat load (contacts and belt points), the suspension's axial force, the guide force and
    /// the seat's acceleration along the axis, from the forces of this step.
    fn seat_forces(&mut self) {
        let mut load = DVec3::ZERO;
        for (pi, plate) in self.plates.iter().enumerate() {
            if plate.on_seat {
                load -= self.plate_force_n[pi];
            }
        }
        for f in &self.seat_belt_forces_n {
            load += *f;
        }
        self.seat_load_n = load;
        let g_eff = self.g_eff;
        let Some(sp) = self.suspension.as_mut() else { return };
        let applied = load + sp.mass_kg * g_eff;
        if let Some((sum, n)) = sp.preload_sum.as_mut() {
            *sum += applied.dot(sp.axis);
            *n += 1;
        }
        let along = applied.dot(sp.axis);
        sp.guide_n = -(applied - along * sp.axis);
        // Held: the suspension carries the load along the axis and the seat does not move.
        sp.axial_n = if sp.held { -along } else { sp.axial_force_n() };
        sp.a_rel_m_per_s2 = if sp.held { 0.0 } else { (along + sp.axial_n) / sp.mass_kg };
    }

    /// Semi-implicit Euler step of the seat along its axis.
    fn integrate_seat(&mut self, dt: f64) -> Result<(), SimError> {
        let phase = if self.phase == Phase::Crash { "crash" } else { "settling" };
        let time_s = self.time_s;
        let Some(sp) = self.suspension.as_mut() else { return Ok(()) };
        if sp.held {
            return Ok(());
        }
        sp.v_m_per_s += sp.a_rel_m_per_s2 * dt;
        sp.s_m += sp.v_m_per_s * dt;
        if !(sp.s_m.is_finite() && sp.v_m_per_s.is_finite()) || sp.v_m_per_s.abs() > 200.0 {
            return Err(SimError::Diverged {
                time_s,
                phase,
                body: "seat".to_owned(),
                what: format!(
                    "seat on its suspension: displacement {:.3} m, speed {:.1} m/s (limit 200 m/s)",
                    sp.s_m, sp.v_m_per_s
                ),
            });
        }
        Ok(())
    }

    fn compute_forces(&mut self, crash: bool, dt: f64) {
        self.seat_belt_forces_n.clear();
        for b in &mut self.bodies {
            b.f_ext = DVec3::ZERO;
            b.m_ext = DVec3::ZERO;
            b.f_ext_distal = DVec3::ZERO;
        }
        // Plates.
        for (pi, plate) in self.plates.iter().enumerate() {
            let total = &mut self.plate_force_n[pi];
            *total = DVec3::ZERO;
            for (bi, b) in self.bodies.iter_mut().enumerate() {
                self.contact_out[pi][bi] = (0.0, 0.0);
                if !b.touches(plate) {
                    continue;
                }
                let r = b.rot_m;
                let height = plate.normal.dot(b.pos - plate.center_m);
                if height > b.radius_m || height < -(b.radius_m + plate.thickness_m) {
                    self.contact_state[pi][bi] = ContactState::default();
                    continue;
                }
                let Some((depth, deepest)) = plate.penetration(&b.shape, &r, b.pos) else {
                    self.contact_state[pi][bi] = ContactState::default();
                    continue;
                };
                let at = deepest + 0.5 * depth * plate.normal;
                let v = b.point_velocity(at) - plate.velocity_m_per_s;
                let rate = -plate.normal.dot(v);
                let geom = if matches!(plate.law, ContactLaw::Polytropic { .. }) {
                    cap_geometry(&b.shape, &r, plate.normal)
                } else {
                    CapGeometry::default()
                };
                let state = &mut self.contact_state[pi][bi];
                if !state.touching && self.stepped && depth > ENTRY_SLACK_M + 2.0 * rate.max(0.0) * dt {
                    continue;
                }
                state.touching = true;
                let fn_ = normal_force_n(&plate.law, depth, rate, &geom, state);
                let v_t = v - v.dot(plate.normal) * plate.normal;
                let ft = friction_force_n(&plate.friction, fn_, v_t);
                b.apply(fn_ * plate.normal + ft, at);
                *total += fn_ * plate.normal + ft;
                if !crash && fn_ > 0.0 && plate.on_seat && plate.name.ends_with("headrest") {
                    self.headrest_loaded_settling = true;
                }
                self.contact_out[pi][bi] = (fn_, ft.length());
            }
        }
        // Segment pairs.
        for pair in &mut self.pairs {
            let (a, b) = (&self.bodies[pair.a], &self.bodies[pair.b]);
            pair.normal_n = 0.0;
            if (b.pos - a.pos).length() > a.radius_m + b.radius_m {
                pair.state = ContactState::default();
                continue;
            }
            let (depth, n, at) = pair_penetration((&a.shape, &a.rot_m, a.pos), (&b.shape, &b.rot_m, b.pos));
            if depth <= 0.0 {
                pair.state = ContactState::default();
                continue;
            }
            let v_rel = b.point_velocity(at) - a.point_velocity(at);
            let rate = -n.dot(v_rel);
            let fn_ = normal_force_n(&pair.law, depth, rate, &CapGeometry::default(), &mut pair.state);
            let v_t = v_rel - v_rel.dot(n) * n;
            let f_on_b = fn_ * n + friction_force_n(&pair.friction, fn_, v_t);
            pair.normal_n = fn_;
            self.bodies[pair.b].apply(f_on_b, at);
            self.bodies[pair.a].apply(-f_on_b, at);
        }
        // Belts (fitted at t = 0).
        if crash {
            let decel = self.pulse.decel_g(self.time_s);
            for bi in 0..self.belts.len() {
                let pos = self.belt_node_positions(bi);
                self.belts[bi].update(self.time_s, self.dt_crash_s, decel, &pos);
                let forces = self.belts[bi].node_forces(&pos);
                if self.seat_belt_nodes.iter().any(|n| n.0 == bi) {
                    for (node, f) in self.belts[bi].fixed_node_forces(&pos) {
                        if self.seat_belt_nodes.iter().any(|n| n.0 == bi && n.1 == node) {
                            self.seat_belt_forces_n.push(f);
                        }
                    }
                }
                for slot in &mut self.belt_body_force[bi] {
                    slot.1 = 0.0;
                }
                for (node, force) in forces {
                    if let NodeKind::Body { body, .. } | NodeKind::Ring(_, Some((body, _))) = self.belts[bi].nodes[node]
                    {
                        self.bodies[body].apply(force, pos[node]);
                        if let Some(slot) = self.belt_body_force[bi].iter_mut().find(|s| s.0 == body) {
                            slot.1 += force.length();
                        }
                    }
                }
            }
        }
        // Tethers (always active).
        for t in &mut self.tethers {
            let b = &mut self.bodies[t.body];
            let d = b.pos - t.anchor_m;
            let len = d.length();
            let u = d.normalize_or_zero();
            let stretch = len - t.rest_length_m;
            let tension = if stretch > 0.0 {
                (t.stiffness_n_per_m * stretch + t.damping_n_s_per_m * u.dot(b.vel)).max(0.0)
            } else {
                0.0
            };
            t.tension_n = tension;
            let at = b.pos;
            b.apply(-tension * u, at);
        }
        // Joint resistance (internal torques, explicit).
        for j in &mut self.joints {
            let qp = self.bodies[j.parent].rot;
            let qc = self.bodies[j.child].rot;
            let dev = (qp.inverse() * qc) * j.neutral.inverse();
            let mut theta = dev.to_scaled_axis();
            if theta.length() > std::f64::consts::PI {
                theta = (-dev).to_scaled_axis();
            }
            let tau_parent = DVec3::new(
                j.resistance.axes[0].torque_nm(theta.x),
                j.resistance.axes[1].torque_nm(theta.y),
                j.resistance.axes[2].torque_nm(theta.z),
            );
            j.torque_world = qp * tau_parent;
        }
    }

    /// World positions of a belt's nodes.
    fn belt_node_positions(&self, bi: usize) -> Vec<DVec3> {
        self.belts[bi]
            .nodes
            .iter()
            .zip(&self.belt_fixed[bi])
            .map(|(n, fixed)| match (n, fixed) {
                (NodeKind::Body { body, local_m } | NodeKind::Ring(_, Some((body, local_m))), _) => {
                    let b = &self.bodies[*body];
                    b.pos + b.rot * *local_m
                }
                (_, Some(p)) => *p,
                (_, None) => DVec3::ZERO,
            })
            .collect()
    }

    /// Joint loads by free-body balance, leaves to root: force and moment (about the joint centre)
    /// that the parent exerts on each child, vehicle frame.
    fn joint_loads(&mut self) {
        for first in self.occupants.iter().map(|o| o.first).collect::<Vec<_>>() {
            self.occupant_joint_loads(first);
        }
    }

    fn occupant_joint_loads(&mut self, first: usize) {
        let mut sum_f = [DVec3::ZERO; SEGMENT_NAMES.len()];
        let mut sum_m = [DVec3::ZERO; SEGMENT_NAMES.len()];
        for local in (0..SEGMENT_NAMES.len()).rev() {
            let i = first + local;
            let b = &self.bodies[i];
            let resid_f = b.mass_kg * (b.acc - (self.g_eff + self.pulse_acc_now())) - b.f_ext;
            let r = b.rot_m;
            let iw = r * DMat3::from_diagonal(b.inertia_local) * r.transpose();
            let resid_m = iw * b.angacc + b.angvel.cross(iw * b.angvel) - b.m_ext;
            let f = resid_f + sum_f[local];
            let joint_pt = b.pos + b.rot * b.joint_in_child_m;
            let m = resid_m - (joint_pt - b.pos).cross(f) + sum_m[local];
            self.joint_force[i] = f;
            self.joint_moment[i] = m;
            if let Some(p) = b.parent {
                sum_f[p - first] += f;
                sum_m[p - first] += m + (joint_pt - self.bodies[p].pos).cross(f);
            }
        }
    }

    /// Vehicle acceleration at the current step (acc channels are inertial: relative + vehicle).
    fn pulse_acc_now(&self) -> DVec3 {
        if self.phase == Phase::Crash { self.pulse.vehicle_acc_m_per_s2(self.time_s) } else { DVec3::ZERO }
    }

    /// Fills the sample; with `layout` also (re)builds the channel list.
    fn fill_sample(&mut self, layout: bool) {
        if self.occupant_segments > 0 {
            self.joint_loads();
        }
        let mut s = Sink { layout, names: Vec::new(), values: std::mem::take(&mut self.sample) };
        s.values.clear();
        let t = self.time_s;
        s.push(|| "vehicle.decel".into(), "g", self.pulse.decel_g(t));
        for o in &self.occupants {
            let (first, p) = (o.first, o.prefix.as_str());
            for name in ["head", "thorax", "pelvis"] {
                let b = &self.bodies[first + seg(name)];
                let a = b.acc;
                for (ax, v) in ["x", "y", "z"].iter().zip(a.to_array()) {
                    s.push(|| format!("{p}{name}.acc.vehicle.{ax}"), "m/s^2", v);
                }
                s.push(|| format!("{p}{name}.acc.vehicle.res"), "m/s^2", a.length());
                let al = b.rot.inverse() * a;
                for (ax, v) in ["x", "y", "z"].iter().zip(al.to_array()) {
                    s.push(|| format!("{p}{name}.acc.local.{ax}"), "m/s^2", v);
                }
            }
            let head = first + seg("head");
            let hb = &self.bodies[head];
            let w_local = hb.rot.inverse() * hb.angvel;
            for (ax, v) in ["x", "y", "z"].iter().zip(w_local.to_array()) {
                s.push(|| format!("{p}head.angvel.local.{ax}"), "rad/s", v);
            }
            // T1: the thorax point at the C7/T1 joint, a = a_cg + α × r + ω × (ω × r), thorax frame.
            let ln = first + seg("lower_neck");
            let th = &self.bodies[first + seg("thorax")];
            let r = self.bodies[ln].pos + self.bodies[ln].rot * self.bodies[ln].joint_in_child_m - th.pos;
            let a_t1 = th.acc + th.angacc.cross(r) + th.angvel.cross(th.angvel.cross(r));
            for (ax, v) in ["x", "y", "z"].iter().zip((th.rot.inverse() * a_t1).to_array()) {
                s.push(|| format!("{p}t1.acc.local.{ax}"), "m/s^2", v);
            }
            let d = self.bodies[head].pos - o.head_pos0;
            for (ax, v) in ["x", "y", "z"].iter().zip(d.to_array()) {
                s.push(|| format!("{p}head.disp.vehicle.{ax}"), "m", v);
            }
            let rel = self.head_rel_rot(first) * o.head_rel_rot0.inverse();
            let th = rel.to_scaled_axis();
            for (ax, v) in ["x", "y", "z"].iter().zip(th.to_array()) {
                s.push(|| format!("{p}head.rot_rel_thorax.{ax}"), "rad", v);
            }
            for (local, joint) in SEGMENT_JOINTS.iter().enumerate().skip(1) {
                let i = first + local;
                let b = &self.bodies[i];
                let fl = b.rot.inverse() * self.joint_force[i];
                let ml = b.rot.inverse() * self.joint_moment[i];
                for (ax, v) in ["x", "y", "z"].iter().zip(fl.to_array()) {
                    s.push(|| format!("{p}joint.{joint}.force.local.{ax}"), "N", v);
                }
                for (ax, v) in ["x", "y", "z"].iter().zip(ml.to_array()) {
                    s.push(|| format!("{p}joint.{joint}.moment.local.{ax}"), "N*m", v);
                }
            }
            for (bone, thigh, distal) in [
                ("L_femur", "L_thigh", "L_shank"),
                ("R_femur", "R_thigh", "R_shank"),
                ("L_tibia", "L_shank", "L_foot"),
                ("R_tibia", "R_shank", "R_foot"),
            ] {
                let (i, k) = (first + seg(thigh), first + seg(distal));
                let b = &self.bodies[i];
                let f_mid = 0.5 * b.mass_kg * (b.acc - (self.g_eff + self.pulse_acc_now())) - b.f_ext_distal
                    + self.joint_force[k];
                let axis = b.rot * DVec3::Z;
                s.push(|| format!("{p}{bone}.axial"), "N", f_mid.dot(axis));
            }
        }
        for b in self.bodies.iter().skip(self.occupant_segments) {
            let name = &b.name;
            for (ax, v) in ["x", "y", "z"].iter().zip(b.pos.to_array()) {
                s.push(|| format!("{name}.pos.vehicle.{ax}"), "m", v);
            }
            for (ax, v) in ["x", "y", "z"].iter().zip(b.vel.to_array()) {
                s.push(|| format!("{name}.vel.vehicle.{ax}"), "m/s", v);
            }
            for (ax, v) in ["x", "y", "z"].iter().zip(b.acc.to_array()) {
                s.push(|| format!("{name}.acc.vehicle.{ax}"), "m/s^2", v);
            }
        }
        for (bi, belt) in self.belts.iter().enumerate() {
            let bn = &belt.name;
            for part in &belt.parts {
                let pn = &part.name;
                s.push(|| format!("belt.{bn}.{pn}.tension"), "N", part.tension_n);
                s.push(|| format!("belt.{bn}.{pn}.length"), "m", part.length_m);
            }
            if let Some(r) = &belt.retractor {
                s.push(|| format!("belt.{bn}.payout"), "m", r.payout_m);
                s.push(|| format!("belt.{bn}.retractor_state"), "code", r.state.code());
                s.push(|| format!("belt.{bn}.pretensioner_stroke"), "m", r.stroke_m);
            }
            for &(body, f) in &self.belt_body_force[bi] {
                let seg = &self.bodies[body].name;
                s.push(|| format!("belt.{bn}.force.{seg}"), "N", f);
            }
        }
        if self.has_seat {
            for (ax, v) in ["x", "y", "z"].iter().zip(self.seat_load_n.to_array()) {
                s.push(|| format!("seat.load.vehicle.{ax}"), "N", v);
            }
            for (pi, plate) in self.plates.iter().enumerate().filter(|(_, p)| p.on_seat) {
                let pn = &plate.name;
                for (ax, v) in ["x", "y", "z"].iter().zip(self.plate_force_n[pi].to_array()) {
                    s.push(|| format!("contact.{pn}.total.vehicle.{ax}"), "N", v);
                }
            }
        }
        if let Some(sp) = &self.suspension {
            s.push(|| "seat.suspension.disp".into(), "m", sp.s_m);
            s.push(|| "seat.suspension.vel".into(), "m/s", sp.v_m_per_s);
            s.push(|| "seat.suspension.force".into(), "N", sp.axial_n);
            let a = sp.axis * sp.a_rel_m_per_s2 + self.pulse_acc_now();
            for (ax, v) in ["x", "y", "z"].iter().zip(a.to_array()) {
                s.push(|| format!("seat.acc.vehicle.{ax}"), "m/s^2", v);
            }
            for (ax, v) in ["x", "y", "z"].iter().zip(sp.guide_n.to_array()) {
                s.push(|| format!("seat.guide.force.vehicle.{ax}"), "N", v);
            }
            s.push(|| "seat.guide.force.res".into(), "N", sp.guide_n.length());
        }
        for t in &self.tethers {
            let tn = &t.name;
            s.push(|| format!("tether.{tn}.tension"), "N", t.tension_n);
        }
        for (pi, plate) in self.plates.iter().enumerate() {
            for (bi, b) in self.bodies.iter().enumerate() {
                if !b.touches(plate) {
                    continue;
                }
                let (fn_, ft) = self.contact_out[pi][bi];
                // An occupant's contacts carry its prefix in front: `rear_left.contact.cushion.pelvis.normal`.
                let p = b.name.strip_suffix(b.segment.as_str()).unwrap_or("");
                let (pn, bn) = (plate.name.strip_prefix(p).unwrap_or(&plate.name), &b.segment);
                s.push(|| format!("{p}contact.{pn}.{bn}.normal"), "N", fn_);
                s.push(|| format!("{p}contact.{pn}.{bn}.friction"), "N", ft);
            }
        }
        for pair in &self.pairs {
            let (a, b) = (&self.bodies[pair.a].name, &self.bodies[pair.b].name);
            s.push(|| format!("pair.{a}-{b}.normal"), "N", pair.normal_n);
        }
        s.push(|| "energy.kinetic".into(), "J", self.kinetic_energy_j());
        if layout {
            self.channels = s.names;
        }
        self.sample = s.values;
    }
}

/// What the settled state of a scene depends on, as text: the scene without the settings that
/// act only after t = 0 (name, pulse, belts, crash duration, headrest law and friction, and the
/// suspension's spring and damper when its preload is automatic: the seat is held while settling).
/// Scenes with equal keys settle to the same bits, unless a headrest carried load while settling.
pub fn settling_key(scene: &Scene) -> String {
    let mut s = scene.clone();
    s.name = String::new();
    s.pulse = crate::scene::PulseDesc { direction: (1.0, 0.0, 0.0), shape: crate::scene::PulseShape::None };
    s.belts.clear();
    s.simulation.duration_ms = 0.0;
    if let Some(seat) = s.seat.as_mut() {
        if let Some(h) = seat.headrest.as_mut() {
            h.law = ContactLaw::Linear { stiffness_n_per_m: 0.0, damping_n_s_per_m: 0.0 };
            h.friction = FrictionDesc::default();
        }
        if let Some(sp) = seat.suspension.as_mut().filter(|sp| sp.preload_n.is_none()) {
            sp.stiffness_n_per_m = 0.0;
            sp.damping_n_s_per_m = 0.0;
        }
    }
    serde_json::to_string(&s).unwrap_or_default()
}

/// A scene's belts built on the world's bodies (points on segments in their body frames).
struct BeltSetup {
    belts: Vec<Belt>,
    belt_fixed: Vec<Vec<Option<DVec3>>>,
    seat_belt_nodes: Vec<(usize, usize, DVec3)>,
    belt_body_force: Vec<Vec<(usize, f64)>>,
}

fn build_belts(
    scene: &Scene,
    scene_path: &Path,
    bodies: &[Body],
    occupants: &[OccupantSlot],
) -> Result<BeltSetup, SimError> {
    let body_index = |name: &str| bodies.iter().position(|b| b.name == name);
    let mut belts = Vec::new();
    let mut belt_fixed = Vec::new();
    let mut seat_belt_nodes: Vec<(usize, usize, DVec3)> = Vec::new();
    for (bi, b) in scene.belts.iter().enumerate() {
        // Seat points are relative to the bight in the plane of the belt's occupant.
        let seat_origin = scene.seat.as_ref().map_or(DVec3::ZERO, |st| {
            let y = scene.occupants.get(b.occupant).map_or(0.0, |o| o.y_mm);
            DVec3::new(st.bight_mm.0, y, st.bight_mm.1) * 1e-3
        });
        let fixed = |a: &AnchorPoint| match a {
            AnchorPoint::Vehicle(p) => v3(*p) * 1e-3,
            AnchorPoint::Seat(p) => seat_origin + v3(*p) * 1e-3,
        };
        let prefix = occupants.get(b.occupant).map_or("", |o| o.prefix.as_str());
        let mut nodes: Vec<NodeKind> = Vec::new();
        let mut fixed_pos: Vec<Option<DVec3>> = Vec::new();
        let surface_point = |qi: usize, segment: &str, y_mm: f64, z_mm: f64| {
            let body = body_index(&format!("{prefix}{segment}")).or_else(|| body_index(segment));
            let (y, z) = (y_mm * 1e-3, z_mm * 1e-3);
            let point = body.and_then(|b| Some((b, bodies[b].shape.front_x(y, z)?)));
            point.map(|(b, x)| (b, DVec3::new(x, y, z))).ok_or_else(|| SimError::BeltPoint {
                file: scene_path.to_owned(),
                belt: bi,
                point: qi,
                segment: segment.to_owned(),
                y_mm,
                z_mm,
            })
        };
        let mut prev_body_point: Option<(usize, f64, f64)> = None;
        for (qi, node) in b.path.iter().enumerate() {
            if let BeltNodeDesc::Anchor(a @ AnchorPoint::Seat(_))
            | BeltNodeDesc::Retractor(a @ AnchorPoint::Seat(_))
            | BeltNodeDesc::Ring { at: a @ AnchorPoint::Seat(_), .. } = node
            {
                seat_belt_nodes.push((bi, nodes.len(), fixed(a)));
            }
            let (kind, pos) = match node {
                BeltNodeDesc::Anchor(a) | BeltNodeDesc::Retractor(a) => (NodeKind::Fixed, Some(fixed(a))),
                BeltNodeDesc::Ring { at, friction } => (NodeKind::Ring(*friction, None), Some(fixed(at))),
                BeltNodeDesc::BodyRing { segment, y_mm, z_mm, friction } => {
                    let (body, local) = surface_point(qi, segment, *y_mm, *z_mm)?;
                    (NodeKind::Ring(*friction, Some((body, local))), None)
                }
                BeltNodeDesc::Body { segment, y_mm, z_mm } => {
                    let (body, local) = surface_point(qi, segment, *y_mm, *z_mm)?;
                    // Belt fitting: between two points on the same segment the webbing is laid
                    // on the surface through intermediate surface points.
                    if let Some((_, py, pz)) = prev_body_point.filter(|p| p.0 == body) {
                        for s in 1..SURFACE_POINTS {
                            let f = s as f64 / SURFACE_POINTS as f64;
                            let (y, z) = (py + f * (y_mm - py), pz + f * (z_mm - pz));
                            if let Ok((_, l)) = surface_point(qi, segment, y, z) {
                                nodes.push(NodeKind::Body { body, local_m: l });
                                fixed_pos.push(None);
                            }
                        }
                    }
                    prev_body_point = Some((body, *y_mm, *z_mm));
                    nodes.push(NodeKind::Body { body, local_m: local });
                    fixed_pos.push(None);
                    continue;
                }
            };
            prev_body_point = None;
            nodes.push(kind);
            fixed_pos.push(pos);
        }
        belts.push(Belt::new(b, nodes));
        belt_fixed.push(fixed_pos);
    }
    let belt_body_force = belts
        .iter()
        .map(|b| {
            b.nodes
                .iter()
                .filter_map(|n| match n {
                    NodeKind::Body { body, .. } | NodeKind::Ring(_, Some((body, _))) => Some((*body, 0.0)),
                    _ => None,
                })
                .fold(Vec::new(), |mut acc: Vec<(usize, f64)>, e| {
                    if !acc.iter().any(|a| a.0 == e.0) {
                        acc.push(e);
                    }
                    acc
                })
        })
        .collect();
    Ok(BeltSetup { belts, belt_fixed, seat_belt_nodes, belt_body_force })
}

/// Joint name of each segment's parent joint, in [`SEGMENT_NAMES`] order.
const SEGMENT_JOINTS: [&str; 20] = [
    "",
    "pelvis_abdomen",
    "abdomen_thorax",
    "cervicothoracic_C7T1",
    "midcervical",
    "atlanto_occipital_OC",
    "L_sternoclavicular",
    "L_shoulder",
    "L_elbow",
    "L_wrist",
    "L_hip",
    "L_knee",
    "L_ankle",
    "R_sternoclavicular",
    "R_shoulder",
    "R_elbow",
    "R_wrist",
    "R_hip",
    "R_knee",
    "R_ankle",
];

const _: () = assert!(SEGMENT_JOINTS.len() == SEGMENT_NAMES.len());

/// Index of a segment within an occupant (the names are SeatLab's own constants).
fn seg(name: &str) -> usize {
    segment_index(name).unwrap_or(0)
}

struct Sink {
    layout: bool,
    names: Vec<ChannelDesc>,
    values: Vec<f64>,
}

impl Sink {
    fn push(&mut self, name: impl FnOnce() -> String, unit: &'static str, value: f64) {
        if self.layout {
            self.names.push(ChannelDesc { name: name(), unit });
        }
        self.values.push(value);
    }
}
