//! `World`: the simulated sled — its state, settling and stepping; building (`build.rs`), force elements (`forces.rs`), sensors (`sensors.rs`) and the seat suspension (`suspension.rs`) live beside it.

mod airbags;
mod build;
mod forces;
mod impactor;
mod sensors;
mod suspension;

pub use build::{settling_key, settling_key_with_headrest_place};
use impactor::Impactor;
use sensors::{HEAD, THORAX};
use suspension::SeatSuspension;

use std::path::Path;

use glam::{DMat3, DQuat, DVec3, Vec3};
use rapier3d::prelude::*;

use super::belt::{Belt, NodeKind};
use super::chest::Chest;
use super::contact::{
    CapGeometry, ContactState, ENTRY_SLACK_M, Plate, PlateKind, SeparatingAxisHint, cap_geometry, friction_force_n,
    normal_force_n, pair_depth_beyond, pair_penetration,
};
use super::positioning;
use super::pulse::Pulse;
use super::superellipsoid::Superellipsoid;
use crate::anthropometry::{AssetError, JointResistance, OccupantModel, SEGMENT_NAMES, segment_index};
use crate::scene::{AnchorPoint, BeltNodeDesc, ContactLaw, FrictionDesc, InteriorPlate, Scene, SceneError};

/// Why a world could not be built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The run was stopped from outside ([`World::set_cancel`]), e.g. superseded by a newer edit.
    #[error("run cancelled at t = {time_s:.4} s (superseded)")]
    Cancelled {
        /// Time of the step it stopped before (settling time during settling).
        time_s: f64,
    },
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
    /// Welded to the vehicle (a rig's `fixed_segments`): it does not move, whatever acts on it.
    fixed: bool,
    /// [`inverse_inertia_about_joint`] of this body (body axes; zero for a fixed body or one
    /// without a parent joint): what a joint's friction spring turns on the child's side.
    inverse_inertia_about_joint_local: DMat3,
    shape: Superellipsoid,
    parent: Option<usize>,
    joint_in_child_m: DVec3,
    pos: DVec3,
    rot: DQuat,
    /// `rot` as a matrix (vehicle from body), refreshed with the state.
    rot_m: DMat3,
    /// Bounding-sphere radius of the shape about its centre ([`Superellipsoid::bounding_radius_m`]:
    /// beyond the largest semi-axis where the degree is above 2).
    radius_m: f64,
    vel: DVec3,
    angvel: DVec3,
    f_ext: DVec3,
    m_ext: DVec3,
    f_ext_distal: DVec3,
    acc: DVec3,
    angacc: DVec3,
}

/// Per plate, the indices of the bodies it can contact, in body order.
fn plate_bodies(plates: &[Plate], bodies: &[Body]) -> Vec<Vec<usize>> {
    plates.iter().map(|p| bodies.iter().enumerate().filter(|(_, b)| b.touches(p)).map(|(i, _)| i).collect()).collect()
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

/// The inverse of a segment's inertia tensor about the joint to its parent (the centre of mass's
/// principal inertia and the parallel-axis term of the joint's offset), body axes, 1/(kg·m²); zero
/// for a fixed segment, which nothing turns.
pub(super) fn inverse_inertia_about_joint(inertia_kg_m2: DVec3, mass_kg: f64, joint_m: DVec3, fixed: bool) -> DMat3 {
    if fixed {
        return DMat3::ZERO;
    }
    let outer = DMat3::from_cols(joint_m * joint_m.x, joint_m * joint_m.y, joint_m * joint_m.z);
    let parallel = (DMat3::IDENTITY * joint_m.length_squared() - outer) * mass_kg;
    (DMat3::from_diagonal(inertia_kg_m2) + parallel).inverse()
}

/// A joint friction spring's stiffness as a share of I/dt² (I the inertia it turns): its natural
/// frequency times the step is √0.09 = 0.3, far inside the explicit step's stability limit of 2, with
/// room for the joints either side of a segment acting on it at once.
const JOINT_FRICTION_SPRING_SHARE: f64 = 0.09;

/// A joint friction spring's damping as a share of I/dt: a damping ratio of 0.3 / (2 × 0.3) = 0.5.
const JOINT_FRICTION_DAMPING_SHARE: f64 = 0.3;

/// One step of a joint axis' friction spring: the spring torque `spring_nm` (its state, within
/// ± `limit_nm`) follows the relative rotation at `rate_rad_per_s` over `dt`, with stiffness and
/// damping scaled to the `inertia_kg_m2` it turns; returns the friction torque, N·m (within
/// ± `limit_nm`: sticking below it, slipping at it).
fn friction_spring_torque_nm(
    spring_nm: &mut f64,
    limit_nm: f64,
    inertia_kg_m2: f64,
    rate_rad_per_s: f64,
    dt: f64,
) -> f64 {
    let stiffness = JOINT_FRICTION_SPRING_SHARE * inertia_kg_m2 / (dt * dt);
    let damping = JOINT_FRICTION_DAMPING_SHARE * inertia_kg_m2 / dt;
    *spring_nm = (*spring_nm - stiffness * rate_rad_per_s * dt).clamp(-limit_nm, limit_nm);
    (*spring_nm - damping * rate_rad_per_s).clamp(-limit_nm, limit_nm)
}

#[derive(Clone)]
struct JointElem {
    child: usize,
    parent: usize,
    neutral: DQuat,
    resistance: JointResistance,
    torque_world: DVec3,
    /// [`JointElem::angle_rad`] of this step's poses, kept from the joint resistance for the sensors.
    angle_now_rad: DVec3,
    /// Each axis' friction spring torque (parent frame), N·m, within ± its friction: the state
    /// that lets a sticking joint hold a steady load.
    friction_spring_nm: DVec3,
}

impl JointElem {
    /// The joint's rotation from its positioned posture: the child's rotation vector relative to
    /// the parent, parent frame, rad (the shorter way round).
    fn angle_rad(&self, bodies: &[Body]) -> DVec3 {
        let qp = bodies[self.parent].rot;
        let qc = bodies[self.child].rot;
        let dev = (qp.inverse() * qc) * self.neutral.inverse();
        let theta = dev.to_scaled_axis();
        if theta.length() > std::f64::consts::PI { (-dev).to_scaled_axis() } else { theta }
    }
}

/// One joint's rotation from its positioned posture and the free range its resistance allows.
#[derive(Clone, Debug)]
pub struct JointAngleReading {
    /// Body name of the child segment (occupant prefix on a bench).
    pub child: String,
    /// Joint name.
    pub joint: String,
    /// Rotation vector relative to the parent, parent frame (x roll, y pitch, z twist), rad.
    pub angle_rad: DVec3,
    /// Free range per axis (min, max), rad.
    pub free_range_rad: [(f64, f64); 3],
    /// How far past the free range each axis's end stop lets it go, rad: the free range widened
    /// by it is the joint's range of motion.
    pub stop_travel_rad: [f64; 3],
}

impl JointAngleReading {
    /// How far, rad, the joint is beyond its range of motion (the free range and its stop's
    /// travel) on its worst axis (negative: that far inside it), and the axis (0 x, 1 y, 2 z).
    pub fn beyond_range_of_motion_rad(&self) -> (f64, usize) {
        let mut worst = (f64::NEG_INFINITY, 0);
        for k in 0..3 {
            let (lo, hi) = self.free_range_rad[k];
            let v = self.angle_rad[k];
            let e = (lo - v).max(v - hi) - self.stop_travel_rad[k];
            if e > worst.0 {
                worst = (e, k);
            }
        }
        worst
    }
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

#[derive(Clone)]
struct PairElem {
    a: usize,
    b: usize,
    /// Overlap of the two surfaces in the positioned pose (flesh already in contact at rest), m:
    /// the contact acts on the penetration beyond it.
    allowance_m: f64,
    /// Where only part of `b` makes the contact (the chin of the head against the chest): that
    /// part's surface and its centre in `b`'s frame; None: all of `b`.
    b_part: Option<(Superellipsoid, DVec3)>,
    /// Centre distance beyond which the two cannot touch: the sum of the bounding radii (of
    /// `b`'s part, about `b`'s centre, where only a part makes the contact), m.
    reach_m: f64,
    law: ContactLaw,
    friction: FrictionDesc,
    state: ContactState,
    /// The direction that separated the pair at its last search (speed only).
    hint: SeparatingAxisHint,
    normal_n: f64,
    /// Where the latest step's contact acted and its normal (towards `b`).
    point_m: DVec3,
    normal: DVec3,
}

/// A segment–segment contact pair, as [`World::contact_pairs`] lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactPair {
    /// First body.
    pub a: String,
    /// Second body.
    pub b: String,
    /// Overlap in the positioned pose, m.
    pub allowance_m: f64,
    /// The part of `b` that makes the contact: semi-axes (m), degree, centre in `b`'s frame (m).
    pub b_part: Option<(DVec3, f64, DVec3)>,
}

/// Segment pairs that get no contact although not joined: the neck links and the shoulder
/// girdle sit inside the thorax ellipsoid by construction (the C7/T1 and shoulder complexes are
/// rigid there on the Hybrid III), and the two neck links against the head and each other.
const UNCONTACTED_PAIRS: [(&str, &str); 9] = [
    ("thorax", "lower_neck"),
    ("thorax", "upper_neck"),
    ("thorax", "L_clavicle"),
    ("thorax", "R_clavicle"),
    ("lower_neck", "head"),
    ("lower_neck", "L_clavicle"),
    ("lower_neck", "R_clavicle"),
    ("abdomen", "thorax"),
    ("pelvis", "abdomen"),
];

/// Segments of one occupant that can meet its neighbour on a bench (`{side}`: the facing side).
const NEIGHBOUR_SEGMENTS: [&str; 5] = ["{side}_upper_arm", "{side}_forearm", "{side}_hand", "thorax", "head"];

/// Belt fitting: segments into which the webbing between two points on one segment is laid.
const SURFACE_POINTS: usize = 4;

/// Kinetic energy must stay under the settling threshold this long.
const SETTLE_WINDOW_S: f64 = 0.05;

/// Gravity-only time at the crash step that ends settling.
const PRE_ROLL_S: f64 = 0.01;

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
    /// Per plate and body, this step's contact: normal force (N), friction force (N), and the
    /// point of the plate's face the body reaches (world, m; meaningful where the normal force is
    /// positive).
    contact_out: Vec<Vec<(f64, f64, DVec3)>>,
    /// Per plate, the bodies it can contact ([`Body::touches`]), in body order.
    plate_bodies: Vec<Vec<usize>>,
    pairs: Vec<PairElem>,
    belts: Vec<Belt>,
    /// Fixed node positions per belt (None for body nodes).
    belt_fixed: Vec<Vec<Option<DVec3>>>,
    /// Per belt: (body, |force|) for each body node, latest step.
    belt_body_force: Vec<Vec<(usize, f64)>>,
    tethers: Vec<Tether>,
    /// Seat suspension, if the seat has one.
    suspension: Option<SeatSuspension>,
    /// Guided impactors (certification probes).
    impactors: Vec<Impactor>,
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
    /// Whether any body reached into a headrest during settling (loaded or not).
    headrest_touched_settling: bool,
    /// The headrest the world was built and settled with.
    settled_headrest: Option<crate::scene::HeadrestDesc>,
    /// Per body, the box its posed bounding box swept during settling (min, max corners; empty
    /// before the first settling step): what a headrest must stay clear of to leave the settling
    /// unchanged.
    swept_m: Vec<(DVec3, DVec3)>,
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
    /// Set by another thread to stop the run at the next step (a superseded run in the app).
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Belt hardware for frames (kinds fixed when the belts are built).
    belt_hardware: Vec<crate::frame::StaticHardware>,
    /// This step's contacts on the chests' fronts (workspace).
    chest_contacts: Vec<ChestContact>,
    /// Airbags.
    airbags: Vec<super::airbag::Airbag>,
    /// Per airbag: the bodies it contacts, and this step's contact with each.
    airbag_bodies: Vec<Vec<usize>>,
    airbag_contacts: Vec<Vec<Option<super::airbag::BagContact>>>,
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
    /// Its segments meet each other and a neighbour's (the scene's `segment_contacts`).
    segment_contacts: bool,
    /// Where its headrest is placed from (the head as positioned).
    headrest_anchor: build::HeadrestAnchor,
    /// Head position and head-to-thorax rotation at t = 0.
    head_pos0: DVec3,
    head_rel_rot0: DQuat,
    /// The sternum on its thorax.
    chest: Chest,
    /// Rearward push of the belt webbing on the chest's nodes, latest step, N, and the webbing's
    /// stiffness against further deflection, N/m.
    chest_belt_n: f64,
    chest_belt_k: f64,
}

impl OccupantSlot {
    /// Index of its thorax in `bodies`.
    fn thorax(&self) -> usize {
        self.first + THORAX
    }
}

/// A contact on the front of a chest, held back until the sternum is solved with it: a plate's
/// (`plate`, `body`), a segment pair's (`pair`) or an airbag's (`bag`).
#[derive(Clone, Copy)]
struct ChestContact {
    pair: Option<usize>,
    /// An airbag's pressure on the chest: (airbag, index in its body list, gauge pressure Pa).
    bag: Option<(usize, usize, f64)>,
    plate: usize,
    body: usize,
    occupant: usize,
    /// Penetration into the undeflected surface and its closing rate.
    depth_m: f64,
    rate_m_per_s: f64,
    /// Its share of the sternum: the rib cage's share at the point ([`Chest::share`]) times the
    /// cosine between the push and the thorax's −x; the depth falls by it × the deflection.
    cos: f64,
    at: DVec3,
    /// A plate's: the point of its face the body reaches (the recording's contact marker); zero
    /// for pairs and airbags.
    surface_m: DVec3,
    /// Direction of the force on the body (plate) or on the pair's `b`.
    normal: DVec3,
    /// Velocity of the body (plate: relative to the plate; pair: `b` relative to `a`) at `at`.
    v_m_per_s: DVec3,
    geom: CapGeometry,
}

fn v3(t: (f64, f64, f64)) -> DVec3 {
    DVec3::new(t.0, t.1, t.2)
}

fn to_f32(v: DVec3) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

/// A rapier body's centre and orientation as the world's bodies hold them.
fn rapier_pose(rb: &rapier3d::dynamics::RigidBody) -> (DVec3, DQuat) {
    let q = rb.rotation();
    (
        to_f64(rb.translation()),
        DQuat::from_xyzw(f64::from(q.x), f64::from(q.y), f64::from(q.z), f64::from(q.w)).normalize(),
    )
}

fn to_f64(v: Vec3) -> DVec3 {
    DVec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

impl World {
    /// Stops settling or the crash at the next step once `flag` is set (from any thread); the
    /// step then fails with [`SimError::Cancelled`]. Results are unchanged while it is unset.
    pub fn set_cancel(&mut self, flag: std::sync::Arc<std::sync::atomic::AtomicBool>) {
        self.cancel = Some(flag);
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

    /// The segment–segment contact pairs: the two bodies, the overlap their surfaces had in the
    /// positioned pose (each contact acts beyond it), and the part of `b` that makes the contact
    /// where it is not all of `b`.
    pub fn contact_pairs(&self) -> Vec<ContactPair> {
        self.pairs
            .iter()
            .map(|p| ContactPair {
                a: self.bodies[p.a].name.clone(),
                b: self.bodies[p.b].name.clone(),
                allowance_m: p.allowance_m,
                b_part: p.b_part.map(|(s, c)| (s.semi_axes_m, s.exponent, c)),
            })
            .collect()
    }

    /// Every joint's rotation from its positioned posture, with its free range.
    pub fn joint_angles(&self) -> Vec<JointAngleReading> {
        self.joints
            .iter()
            .map(|j| JointAngleReading {
                child: self.bodies[j.child].name.clone(),
                joint: j.resistance.joint.clone(),
                angle_rad: j.angle_rad(&self.bodies),
                free_range_rad: j.resistance.axes.map(|a| (a.free_min_rad, a.free_max_rad)),
                stop_travel_rad: j.resistance.axes.map(|a| a.stop_travel_rad),
            })
            .collect()
    }

    /// Centre of body `i` at [`World::time_s`] as the frames store it (f32, vehicle frame, m).
    pub fn body_center_f32(&self, i: usize) -> Option<[f32; 3]> {
        self.bodies.get(i).map(|b| {
            let t = self.physics.bodies[b.handle].translation();
            [t.x, t.y, t.z]
        })
    }

    /// A body's pose at [`World::time_s`]: after a step the bodies' own fields still hold the
    /// pose the step started from (the instant of its forces and of [`World::sample`]), rapier
    /// the one it ended at.
    fn pose_now(&self, b: &Body) -> (DVec3, DQuat) {
        rapier_pose(&self.physics.bodies[b.handle])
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
                    probe: self.impactors.iter().position(|im| im.plate == i),
                    normal: p.normal.to_array(),
                    u: p.u.to_array(),
                    w: p.w.to_array(),
                    half_length_m: p.half_length_m,
                    half_width_m: p.half_width_m,
                    thickness_m: p.thickness_m,
                    ring_m: p.ring_m,
                })
                .collect(),
            belt_parts: self
                .belts
                .iter()
                .flat_map(|b| b.parts.iter().map(move |p| format!("{}.{}", b.name, p.name)))
                .collect(),
            seat_moves: self.suspension.is_some(),
            belt_hardware: self.belt_hardware.clone(),
            airbags: self
                .airbags
                .iter()
                .map(|a| crate::frame::StaticAirbag { name: a.name.clone(), exponent: a.exponent() })
                .collect(),
        }
    }

    /// Retractors, D-rings, buckles and anchors at the belt nodes, by part and point. A fixed
    /// ring above the belt's body points is a D-ring, one below them (or one riding on a body) a
    /// buckle.
    pub(super) fn compute_belt_hardware(&self) -> Vec<crate::frame::StaticHardware> {
        use crate::frame::{HardwareKind, StaticHardware};
        use crate::sim::belt::NodeKind;
        let mut out = Vec::new();
        let mut part_base = 0;
        for (bi, belt) in self.belts.iter().enumerate() {
            let pos = self.belt_node_positions(bi);
            let body_z: Vec<f64> = belt
                .nodes
                .iter()
                .zip(&pos)
                .filter(|(n, _)| matches!(n, NodeKind::Body { .. }))
                .map(|(_, p)| p.z)
                .collect();
            let mean_body_z = body_z.iter().sum::<f64>() / body_z.len().max(1) as f64;
            let last = belt.nodes.len().saturating_sub(1);
            for (j, node) in belt.nodes.iter().enumerate() {
                let kind = match node {
                    NodeKind::Fixed => {
                        let retractor_here = belt.retractor.as_ref().is_some_and(|r| r.at_start == (j == 0));
                        if retractor_here && (j == 0 || j == last) {
                            HardwareKind::Retractor
                        } else {
                            HardwareKind::Anchor
                        }
                    }
                    NodeKind::Ring(_, Some(_)) => HardwareKind::Buckle,
                    NodeKind::Ring(_, None) if !body_z.is_empty() && pos[j].z > mean_body_z => HardwareKind::DRing,
                    NodeKind::Ring(_, None) => HardwareKind::Buckle,
                    NodeKind::Body { .. } => continue,
                };
                // The part that starts here (the last part for the path's end).
                let Some((pi, part)) = belt
                    .parts
                    .iter()
                    .enumerate()
                    .find(|(_, p)| p.first == j)
                    .or_else(|| belt.parts.iter().enumerate().find(|(_, p)| p.first <= j && j <= p.last))
                else {
                    continue;
                };
                out.push(StaticHardware { kind, part: part_base + pi, point: j - part.first });
            }
            part_base += belt.parts.len();
        }
        out
    }

    /// The moving state of this instant at full precision: poses, webbing, contact forces.
    pub fn snapshot(&self) -> crate::frame::Snapshot {
        let mut snap = crate::frame::Snapshot::default();
        self.snapshot_into(&mut snap);
        snap
    }

    /// [`World::snapshot`] written into `snap`, reusing its vectors' memory (a recorder hands
    /// the same snapshots round: no allocation per step once they have grown).
    pub fn snapshot_into(&self, snap: &mut crate::frame::Snapshot) {
        snap.time_s = self.time_s;
        snap.seat_offset_m = self.seat_offset_m().to_array();
        snap.poses.clear();
        // At `time_s`, as the seat and the probes are (see `pose_now`).
        snap.poses.extend(self.bodies.iter().map(|b| {
            let (pos, rot) = self.pose_now(b);
            (pos.to_array(), rot.to_array())
        }));
        snap.probe_travel_m.clear();
        snap.probe_travel_m.extend(self.impactors.iter().map(|im| (im.axis * im.s_m).to_array()));
        snap.belt_tensions_n.clear();
        let mut parts = 0;
        for (bi, belt) in self.belts.iter().enumerate() {
            let pos = self.belt_node_positions_with(bi, |b| self.pose_now(b));
            for part in &belt.parts {
                let points = pos[part.first..=part.last].iter().map(|p| p.to_array());
                match snap.belt_points.get_mut(parts) {
                    Some(v) => {
                        v.clear();
                        v.extend(points);
                    }
                    None => snap.belt_points.push(points.collect()),
                }
                parts += 1;
                snap.belt_tensions_n.push(if belt.fitted() { part.tension_n } else { 0.0 });
            }
        }
        snap.belt_points.truncate(parts);
        snap.contacts.clear();
        for (plate, out) in self.plates.iter().zip(&self.contact_out) {
            for &(fn_, _, surface_m) in out {
                if fn_ > 0.0 {
                    snap.contacts.push((surface_m.to_array(), (fn_ * plate.normal).to_array()));
                }
            }
        }
        for pair in self.pairs.iter().filter(|p| p.normal_n > 0.0) {
            snap.contacts.push((pair.point_m.to_array(), (pair.normal_n * pair.normal).to_array()));
        }
        snap.airbags.clear();
        for (bag, contacts) in self.airbags.iter().zip(&self.airbag_contacts) {
            snap.airbags.push(bag.pose());
            for c in contacts.iter().flatten().filter(|c| c.force_n != DVec3::ZERO) {
                snap.contacts.push((c.point_m.to_array(), c.force_n.to_array()));
            }
        }
    }

    /// A plate's centre with the seat at its design position.
    fn design_centre_m(&self, plate: usize) -> DVec3 {
        if let Some(im) = self.impactors.iter().find(|im| im.plate == plate) {
            return im.center0_m;
        }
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
        let probes = self.impactors.iter().map(|im| 0.5 * im.mass_kg * im.v_m_per_s * im.v_m_per_s).sum::<f64>();
        self.bodies.iter().map(Body::kinetic_energy_j).sum::<f64>() + seat + probes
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
            // (an oscillation passes through zero kinetic energy at every turning point) and is
            // still under it after the pre-roll at the crash step; else settling goes on.
            loop {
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
                if self.kinetic_energy_j() < st.kinetic_energy_threshold_j || self.time_s >= max_s {
                    break;
                }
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
        self.launch_impactors();
        for k in 0..self.occupants.len() {
            let first = self.occupants[k].first;
            let head_pos = self.bodies[first + HEAD].pos;
            let rel = self.head_rel_rot(first);
            let o = &mut self.occupants[k];
            o.head_pos0 = head_pos;
            o.head_rel_rot0 = rel;
        }
    }

    /// Head orientation relative to the thorax of the occupant whose segments start at `first`.
    fn head_rel_rot(&self, first: usize) -> DQuat {
        self.bodies[first + THORAX].rot.inverse() * self.bodies[first + HEAD].rot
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
            (b.pos, b.rot) = rapier_pose(rb);
            b.rot_m = DMat3::from_quat(b.rot);
            b.vel = to_f64(rb.linvel());
            b.angvel = to_f64(rb.angvel());
        }
    }

    fn advance(&mut self, dt: f64) -> Result<(), SimError> {
        if self.cancel.as_ref().is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
            return Err(SimError::Cancelled { time_s: self.time_s });
        }
        self.read_state();
        self.place_seat();
        self.place_impactors();
        let crash = self.phase == Phase::Crash;
        if !crash {
            for (b, s) in self.bodies.iter().zip(&mut self.swept_m) {
                let r = b.shape.aabb_half_extents_m(&b.rot_m);
                *s = (s.0.min(b.pos - r), s.1.max(b.pos + r));
            }
        }
        let a_vehicle = if crash { self.pulse.vehicle_acc_m_per_s2(self.time_s) } else { DVec3::ZERO };
        self.g_eff = self.gravity - a_vehicle;
        self.compute_forces(crash, dt);
        self.seat_forces();
        self.impactor_forces();
        let joint_torque = &mut self.scratch_torque;
        joint_torque.clear();
        joint_torque.resize(self.bodies.len(), DVec3::ZERO);
        for j in &self.joints {
            joint_torque[j.child] += j.torque_world;
            joint_torque[j.parent] -= j.torque_world;
        }
        for (i, b) in self.bodies.iter().enumerate() {
            // Untracked: a tracked write would make rapier rebuild its joint assembly each step.
            self.physics.bodies.set_user_force_and_torque_untracked(
                b.handle,
                to_f32(b.f_ext),
                to_f32(b.m_ext + joint_torque[i]),
            );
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
        self.integrate_impactors(dt)?;
        self.place_seat();
        self.place_impactors();
        self.stepped = true;
        self.time_s += dt;
        Ok(())
    }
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
