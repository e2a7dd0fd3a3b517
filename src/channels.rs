//! Channel identifiers, defined once: the sensors name every channel through [`Channel`] and every consumer (criteria, plots, headline, events, ISO-MME) builds or parses names through it, so producer and consumers cannot drift apart.
//!
//! A channel's name is its [`Channel`] displayed; an occupant's channels on a bench carry the
//! occupant's `name.` in front ([`prefixed`]). Frames: `vehicle` is the sled frame (ISO: x
//! forward, y left, z up); `sae` the dummy's SAE J211-1 / J1733 axes of a segment (x forward, y
//! right, z down: the segment frame turned 180° about x), used by every transducer channel
//! (segment accelerations, head angular velocity, load cells) with the J211 polarities; `local`
//! (joint loads of every joint) the segment frame in ISO orientation (x forward, y left, z up).

use std::fmt;

/// A Cartesian axis of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// x, y, z.
    pub const ALL: [Self; 3] = [Self::X, Self::Y, Self::Z];

    /// "x", "y" or "z".
    pub fn as_str(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Z => "z",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "x" => Some(Self::X),
            "y" => Some(Self::Y),
            "z" => Some(Self::Z),
            _ => None,
        }
    }
}

/// The frame a vector channel is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// The body's own segment frame.
    Local,
    /// The vehicle (sled) frame.
    Vehicle,
    /// The segment's SAE J211 axes (x forward, y right, z down).
    Sae,
}

impl Frame {
    /// "local" or "vehicle".
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Local => "local",
            Self::Vehicle => "vehicle",
            Self::Sae => "sae",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "local" => Some(Self::Local),
            "vehicle" => Some(Self::Vehicle),
            "sae" => Some(Self::Sae),
            _ => None,
        }
    }
}

/// A channel of a guided impactor (certification probe), along its direction of travel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeQuantity {
    /// Force of the struck bodies on the face, positive against the travel, N.
    Force,
    /// Acceleration along the travel, inertial, m/s².
    Acc,
    /// Travel from the start, m.
    Disp,
    /// Speed along the travel, m/s.
    Vel,
    /// Deepest penetration of the face into a struck body (the struck part's deflection), m.
    Depth,
}

impl ProbeQuantity {
    /// Every quantity, in channel order.
    pub const ALL: [Self; 5] = [Self::Force, Self::Acc, Self::Disp, Self::Vel, Self::Depth];

    /// Its name in channel names.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Force => "force",
            Self::Acc => "acc",
            Self::Disp => "disp",
            Self::Vel => "vel",
            Self::Depth => "depth",
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Force => "N",
            Self::Acc => "m/s^2",
            Self::Disp | Self::Depth => "m",
            Self::Vel => "m/s",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|q| q.as_str() == s)
    }
}

/// A scalar channel of an airbag.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AirbagQuantity {
    /// Gauge pressure (absolute less ambient), Pa.
    Pressure,
    /// Gas temperature, K.
    Temperature,
    /// Gas volume, m³.
    Volume,
    /// Gas mass, kg.
    Mass,
    /// Inflator mass flow, kg/s.
    Inflow,
    /// Mass flow out through the vents, kg/s.
    VentFlow,
    /// Mass flow out through the fabric, kg/s.
    LeakFlow,
    /// State code: 0 folded, 1 unfolding, 2 deployed.
    State,
    /// 1 once every vent has opened (pressure vents at their pressure), else 0.
    VentOpen,
}

impl AirbagQuantity {
    /// Every quantity, in channel order.
    pub const ALL: [Self; 9] = [
        Self::Pressure,
        Self::Temperature,
        Self::Volume,
        Self::Mass,
        Self::Inflow,
        Self::VentFlow,
        Self::LeakFlow,
        Self::State,
        Self::VentOpen,
    ];

    /// Its name in channel names.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Pressure => "pressure",
            Self::Temperature => "temperature",
            Self::Volume => "volume",
            Self::Mass => "mass",
            Self::Inflow => "inflow",
            Self::VentFlow => "vent_flow",
            Self::LeakFlow => "leak_flow",
            Self::State => "state",
            Self::VentOpen => "vent_open",
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Pressure => "Pa",
            Self::Temperature => "K",
            Self::Volume => "m^3",
            Self::Mass => "kg",
            Self::Inflow | Self::VentFlow | Self::LeakFlow => "kg/s",
            Self::State | Self::VentOpen => "code",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|q| q.as_str() == s)
    }
}

/// A suspension channel of the seat.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suspension {
    /// Displacement along the guide, m.
    Disp,
    /// Velocity along the guide, m/s.
    Vel,
    /// Spring, damper and stop force on the seat, N.
    Force,
}

/// What a load cell channel measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// Force, N.
    Force,
    /// Moment, N·m.
    Moment,
}

impl Load {
    fn as_str(self) -> &'static str {
        match self {
            Self::Force => "force",
            Self::Moment => "moment",
        }
    }
}

/// Which contact force.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactForce {
    /// Normal force, N.
    Normal,
    /// Friction force magnitude, N.
    Friction,
}

/// One channel (without an occupant prefix).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel<'a> {
    /// Pulse deceleration, g.
    VehicleDecel,
    /// Acceleration of a body (or a body point such as `t1`), m/s².
    Acc {
        /// Body or point.
        body: &'a str,
        /// Frame.
        frame: Frame,
        /// Axis.
        axis: Axis,
    },
    /// Resultant acceleration of a body in the vehicle frame, m/s².
    AccRes {
        /// Body.
        body: &'a str,
    },
    /// Angular velocity in the body's SAE J211 axes, rad/s.
    AngVel {
        /// Body.
        body: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Displacement from t = 0 in the vehicle frame, m.
    Disp {
        /// Body.
        body: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Rotation vector of the head relative to the thorax (from t = 0), thorax axes, rad.
    HeadRotRelThorax(Axis),
    /// Force the parent exerts on the child at a joint, child frame, N.
    JointForce {
        /// Joint.
        joint: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Rotation of a joint from its seated (positioned) posture: the rotation vector of the child
    /// relative to the parent, parent frame, rad; the angles the joint's resistance and stops act on.
    JointAngle {
        /// Joint.
        joint: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Moment about the joint centre the parent exerts on the child, child frame, N·m.
    JointMoment {
        /// Joint.
        joint: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// A Hybrid III load cell in SAE J211-1 polarity: the load the part below (proximal) exerts
    /// on the part above (distal) across the cell, in the upper part's SAE axes (x forward, y
    /// right, z down). Upper neck (head on the neck, at the occipital condyles) and lower neck
    /// (neck on the thorax, C7/T1): Fz > 0 tension, My > 0 flexion, Fx > 0 when the head is
    /// pushed rearward relative to the torso. Femur and tibia (mid-shaft section): Fz only, along
    /// the bone, < 0 in compression.
    LoadCell {
        /// Cell: [`UPPER_NECK_CELL`], [`LOWER_NECK_CELL`], `L_femur`, `R_femur`, `L_tibia`, `R_tibia`.
        cell: &'a str,
        /// Force or moment.
        load: Load,
        /// Axis.
        axis: Axis,
    },
    /// Position of a plain rigid body, vehicle frame, m.
    Pos {
        /// Body.
        body: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Velocity of a plain rigid body, vehicle frame, m/s.
    Vel {
        /// Body.
        body: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Tension of a belt part, N.
    BeltTension {
        /// Belt.
        belt: &'a str,
        /// Part.
        part: &'a str,
    },
    /// Length of a belt part, m.
    BeltLength {
        /// Belt.
        belt: &'a str,
        /// Part.
        part: &'a str,
    },
    /// Retractor payout, m.
    BeltPayout(&'a str),
    /// Retractor state code (0 unlocked, 1 locked, 2 limiting, 3 pretensioning, 4 constant force).
    BeltRetractorState(&'a str),
    /// Pretensioner stroke, m.
    BeltPretensionerStroke(&'a str),
    /// Belt force on a segment, N.
    BeltForce {
        /// Belt.
        belt: &'a str,
        /// Segment.
        segment: &'a str,
    },
    /// Load of the occupants on the seat, vehicle frame, N.
    SeatLoad(Axis),
    /// Total contact force on a seat plate, vehicle frame, N.
    PlateTotal {
        /// Plate.
        plate: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Seat suspension state.
    SeatSuspension(Suspension),
    /// Seat acceleration, vehicle frame, m/s².
    SeatAcc(Axis),
    /// Force the guide carries across the suspension axis, vehicle frame, N.
    SeatGuideForce(Axis),
    /// Resultant guide force, N.
    SeatGuideForceRes,
    /// Tension of a tether, N.
    TetherTension(&'a str),
    /// A guided impactor's channel.
    Impactor {
        /// Impactor name.
        name: &'a str,
        /// Which quantity.
        quantity: ProbeQuantity,
    },
    /// Contact force between a plate and a segment, N.
    Contact {
        /// Plate.
        plate: &'a str,
        /// Segment.
        segment: &'a str,
        /// Normal or friction.
        force: ContactForce,
    },
    /// Normal force between two segments, N.
    PairNormal {
        /// First body.
        a: &'a str,
        /// Second body.
        b: &'a str,
    },
    /// The chest potentiometer: the sternum's displacement relative to the spine along the
    /// thorax's x axis (J211: negative in compression, the sternum moving rearward), m.
    ChestDeflection,
    /// Load through the sternum (rib-cage spring plus damper), compression positive, N.
    SternumForce,
    /// An airbag's gas state, flows and state codes.
    Airbag {
        /// Airbag name.
        name: &'a str,
        /// Which quantity.
        quantity: AirbagQuantity,
    },
    /// Force of an airbag on its mount (the reaction of its contacts), vehicle frame, N.
    AirbagMountForce {
        /// Airbag name.
        name: &'a str,
        /// Axis.
        axis: Axis,
    },
    /// Force of an airbag on a body (pressure over the contact area plus bottoming), N.
    AirbagForce {
        /// Airbag name.
        name: &'a str,
        /// Segment or rigid body.
        body: &'a str,
    },
    /// Kinetic energy of the world, J.
    KineticEnergy,
}

impl fmt::Display for Channel<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::VehicleDecel => write!(f, "vehicle.decel"),
            Self::Acc { body, frame, axis } => write!(f, "{body}.acc.{}.{}", frame.as_str(), axis.as_str()),
            Self::AccRes { body } => write!(f, "{body}.acc.vehicle.res"),
            Self::AngVel { body, axis } => write!(f, "{body}.angvel.sae.{}", axis.as_str()),
            Self::Disp { body, axis } => write!(f, "{body}.disp.vehicle.{}", axis.as_str()),
            Self::HeadRotRelThorax(axis) => write!(f, "head.rot_rel_thorax.{}", axis.as_str()),
            Self::JointForce { joint, axis } => write!(f, "joint.{joint}.force.local.{}", axis.as_str()),
            Self::JointMoment { joint, axis } => write!(f, "joint.{joint}.moment.local.{}", axis.as_str()),
            Self::JointAngle { joint, axis } => write!(f, "joint.{joint}.angle.local.{}", axis.as_str()),
            Self::LoadCell { cell, load, axis } => write!(f, "loadcell.{cell}.{}.{}", load.as_str(), axis.as_str()),
            Self::Pos { body, axis } => write!(f, "{body}.pos.vehicle.{}", axis.as_str()),
            Self::Vel { body, axis } => write!(f, "{body}.vel.vehicle.{}", axis.as_str()),
            Self::BeltTension { belt, part } => write!(f, "belt.{belt}.{part}.tension"),
            Self::BeltLength { belt, part } => write!(f, "belt.{belt}.{part}.length"),
            Self::BeltPayout(belt) => write!(f, "belt.{belt}.payout"),
            Self::BeltRetractorState(belt) => write!(f, "belt.{belt}.retractor_state"),
            Self::BeltPretensionerStroke(belt) => write!(f, "belt.{belt}.pretensioner_stroke"),
            Self::BeltForce { belt, segment } => write!(f, "belt.{belt}.force.{segment}"),
            Self::SeatLoad(axis) => write!(f, "seat.load.vehicle.{}", axis.as_str()),
            Self::PlateTotal { plate, axis } => write!(f, "contact.{plate}.total.vehicle.{}", axis.as_str()),
            Self::SeatSuspension(s) => write!(
                f,
                "seat.suspension.{}",
                match s {
                    Suspension::Disp => "disp",
                    Suspension::Vel => "vel",
                    Suspension::Force => "force",
                }
            ),
            Self::SeatAcc(axis) => write!(f, "seat.acc.vehicle.{}", axis.as_str()),
            Self::SeatGuideForce(axis) => write!(f, "seat.guide.force.vehicle.{}", axis.as_str()),
            Self::SeatGuideForceRes => write!(f, "seat.guide.force.res"),
            Self::TetherTension(t) => write!(f, "tether.{t}.tension"),
            Self::Impactor { name, quantity } => write!(f, "impactor.{name}.{}", quantity.as_str()),
            Self::Contact { plate, segment, force } => write!(
                f,
                "contact.{plate}.{segment}.{}",
                match force {
                    ContactForce::Normal => "normal",
                    ContactForce::Friction => "friction",
                }
            ),
            Self::PairNormal { a, b } => write!(f, "pair.{a}-{b}.normal"),
            Self::ChestDeflection => write!(f, "chest.deflection.sae.x"),
            Self::SternumForce => write!(f, "chest.sternum_force"),
            Self::Airbag { name, quantity } => write!(f, "airbag.{name}.{}", quantity.as_str()),
            Self::AirbagMountForce { name, axis } => write!(f, "airbag.{name}.mount_force.vehicle.{}", axis.as_str()),
            Self::AirbagForce { name, body } => write!(f, "airbag.{name}.force.{body}"),
            Self::KineticEnergy => write!(f, "energy.kinetic"),
        }
    }
}

impl<'a> Channel<'a> {
    /// The channel a name (without an occupant prefix) denotes, if it is one of SeatLab's.
    pub fn parse(name: &'a str) -> Option<Self> {
        let p: Vec<&'a str> = name.split('.').collect();
        let ax = |s: &str| Axis::parse(s);
        // A belt's force on a bench occupant's segment names the body with its prefix
        // (`belt.B.force.rear_left.thorax`).
        if let ["belt", belt, "force", _, _, ..] = p[..] {
            let segment = &name["belt.".len() + belt.len() + ".force.".len()..];
            return Some(Self::BeltForce { belt, segment });
        }
        // Segment pairs of a bench name their bodies with prefixes (`pair.rear_left.pelvis-…`).
        if let Some(ab) = name.strip_prefix("pair.").and_then(|r| r.strip_suffix(".normal")) {
            let (a, b) = ab.split_once('-')?;
            return Some(Self::PairNormal { a, b });
        }
        // And a bench occupant's own headrest is the plate `rear_left.headrest`.
        if let ["contact", _, _, .., "total", "vehicle", a] = p[..] {
            let plate = &name["contact.".len()..name.len() - ".total.vehicle.".len() - a.len()];
            return Some(Self::PlateTotal { plate, axis: ax(a)? });
        }
        Some(match p[..] {
            ["vehicle", "decel"] => Self::VehicleDecel,
            ["energy", "kinetic"] => Self::KineticEnergy,
            ["chest", "deflection", "sae", "x"] => Self::ChestDeflection,
            ["chest", "sternum_force"] => Self::SternumForce,
            ["seat", "load", "vehicle", a] => Self::SeatLoad(ax(a)?),
            ["seat", "acc", "vehicle", a] => Self::SeatAcc(ax(a)?),
            ["seat", "guide", "force", "vehicle", a] => Self::SeatGuideForce(ax(a)?),
            ["seat", "guide", "force", "res"] => Self::SeatGuideForceRes,
            ["seat", "suspension", s] => Self::SeatSuspension(match s {
                "disp" => Suspension::Disp,
                "vel" => Suspension::Vel,
                "force" => Suspension::Force,
                _ => return None,
            }),
            ["head", "rot_rel_thorax", a] => Self::HeadRotRelThorax(ax(a)?),
            ["joint", joint, "force", "local", a] => Self::JointForce { joint, axis: ax(a)? },
            ["joint", joint, "moment", "local", a] => Self::JointMoment { joint, axis: ax(a)? },
            ["joint", joint, "angle", "local", a] => Self::JointAngle { joint, axis: ax(a)? },
            ["contact", plate, "total", "vehicle", a] => Self::PlateTotal { plate, axis: ax(a)? },
            ["contact", plate, segment, "normal"] => Self::Contact { plate, segment, force: ContactForce::Normal },
            ["contact", plate, segment, "friction"] => Self::Contact { plate, segment, force: ContactForce::Friction },
            ["tether", t, "tension"] => Self::TetherTension(t),
            ["impactor", name, q] => Self::Impactor { name, quantity: ProbeQuantity::parse(q)? },
            ["airbag", name, "mount_force", "vehicle", a] => Self::AirbagMountForce { name, axis: ax(a)? },
            ["airbag", name, "force", body] => Self::AirbagForce { name, body },
            ["airbag", name, q] => Self::Airbag { name, quantity: AirbagQuantity::parse(q)? },
            ["belt", belt, "payout"] => Self::BeltPayout(belt),
            ["belt", belt, "retractor_state"] => Self::BeltRetractorState(belt),
            ["belt", belt, "pretensioner_stroke"] => Self::BeltPretensionerStroke(belt),
            ["belt", belt, "force", segment] => Self::BeltForce { belt, segment },
            ["belt", belt, part, "tension"] => Self::BeltTension { belt, part },
            ["belt", belt, part, "length"] => Self::BeltLength { belt, part },
            ["pair", ab, "normal"] => {
                let (a, b) = ab.split_once('-')?;
                Self::PairNormal { a, b }
            }
            [body, "acc", "vehicle", "res"] => Self::AccRes { body },
            [body, "acc", frame, a] => Self::Acc { body, frame: Frame::parse(frame)?, axis: ax(a)? },
            [body, "angvel", "sae", a] => Self::AngVel { body, axis: ax(a)? },
            [body, "disp", "vehicle", a] => Self::Disp { body, axis: ax(a)? },
            [body, "pos", "vehicle", a] => Self::Pos { body, axis: ax(a)? },
            [body, "vel", "vehicle", a] => Self::Vel { body, axis: ax(a)? },
            ["loadcell", cell, "force", a] => Self::LoadCell { cell, load: Load::Force, axis: ax(a)? },
            ["loadcell", cell, "moment", a] => Self::LoadCell { cell, load: Load::Moment, axis: ax(a)? },
            _ => return None,
        })
    }
}

impl Channel<'_> {
    /// The channel's unit, as the sensors write it.
    pub fn unit(&self) -> &'static str {
        match *self {
            Self::VehicleDecel => "g",
            Self::Acc { .. } | Self::AccRes { .. } | Self::SeatAcc(_) => "m/s^2",
            Self::AngVel { .. } => "rad/s",
            Self::HeadRotRelThorax(_) | Self::JointAngle { .. } => "rad",
            Self::Disp { .. }
            | Self::Pos { .. }
            | Self::BeltLength { .. }
            | Self::BeltPayout(_)
            | Self::BeltPretensionerStroke(_)
            | Self::ChestDeflection => "m",
            Self::Vel { .. } => "m/s",
            Self::JointMoment { .. } | Self::LoadCell { load: Load::Moment, .. } => "N*m",
            Self::JointForce { .. }
            | Self::LoadCell { load: Load::Force, .. }
            | Self::BeltTension { .. }
            | Self::BeltForce { .. }
            | Self::SeatLoad(_)
            | Self::PlateTotal { .. }
            | Self::SeatGuideForce(_)
            | Self::SeatGuideForceRes
            | Self::TetherTension(_)
            | Self::Contact { .. }
            | Self::PairNormal { .. }
            | Self::SternumForce
            | Self::AirbagMountForce { .. }
            | Self::AirbagForce { .. } => "N",
            Self::BeltRetractorState(_) => "code",
            Self::SeatSuspension(q) => match q {
                Suspension::Disp => "m",
                Suspension::Vel => "m/s",
                Suspension::Force => "N",
            },
            Self::Impactor { quantity, .. } => quantity.unit(),
            Self::Airbag { quantity, .. } => quantity.unit(),
            Self::KineticEnergy => "J",
        }
    }
}

/// The unit of a channel by its name (with or without an occupant's `name.` prefix); "" for a
/// name that is not one of SeatLab's.
pub fn unit_of(name: &str) -> &'static str {
    Channel::parse(name)
        .or_else(|| name.split_once('.').and_then(|(_, rest)| Channel::parse(rest)))
        .map_or("", |c| c.unit())
}

/// An occupant's channel name: `prefix` is `""` for a lone occupant, `"name."` on a bench.
pub fn prefixed(prefix: &str, channel: Channel<'_>) -> String {
    format!("{prefix}{channel}")
}

/// The upper-neck load cell's name in [`Channel::LoadCell`].
pub const UPPER_NECK_CELL: &str = "upper_neck";

/// The lower-neck load cell's name in [`Channel::LoadCell`].
pub const LOWER_NECK_CELL: &str = "lower_neck";

/// A vector in a segment's ISO axes (x forward, y left, z up) in its SAE J211 axes (x forward,
/// y right, z down): the 180° turn about x, for forces, moments, accelerations and rates alike.
pub fn iso_to_sae(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

/// The upper-neck load cell: the atlanto-occipital joint (on the head).
pub const UPPER_NECK_JOINT: &str = "atlanto_occipital_OC";

/// The lower-neck load cell: the C7/T1 joint (on the lower neck).
pub const LOWER_NECK_JOINT: &str = "cervicothoracic_C7T1";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_round_trips_through_its_name() {
        let all = [
            Channel::VehicleDecel,
            Channel::Acc { body: "t1", frame: Frame::Sae, axis: Axis::Z },
            Channel::AccRes { body: "thorax" },
            Channel::AngVel { body: "head", axis: Axis::Y },
            Channel::Disp { body: "head", axis: Axis::X },
            Channel::HeadRotRelThorax(Axis::Y),
            Channel::JointForce { joint: UPPER_NECK_JOINT, axis: Axis::Z },
            Channel::JointMoment { joint: LOWER_NECK_JOINT, axis: Axis::Y },
            Channel::LoadCell { cell: "L_femur", load: Load::Force, axis: Axis::Z },
            Channel::LoadCell { cell: UPPER_NECK_CELL, load: Load::Moment, axis: Axis::Y },
            Channel::Acc { body: "head", frame: Frame::Sae, axis: Axis::Y },
            Channel::Pos { body: "pebble", axis: Axis::Z },
            Channel::Vel { body: "pebble", axis: Axis::X },
            Channel::BeltTension { belt: "belt", part: "shoulder" },
            Channel::BeltLength { belt: "belt", part: "lap" },
            Channel::BeltPayout("belt"),
            Channel::BeltRetractorState("belt"),
            Channel::BeltPretensionerStroke("belt"),
            Channel::BeltForce { belt: "belt", segment: "thorax" },
            Channel::BeltForce { belt: "belt_left", segment: "rear_left.thorax" },
            Channel::SeatLoad(Axis::Z),
            Channel::PlateTotal { plate: "cushion", axis: Axis::X },
            Channel::PlateTotal { plate: "rear_left.headrest", axis: Axis::Z },
            Channel::SeatSuspension(Suspension::Force),
            Channel::SeatAcc(Axis::Z),
            Channel::SeatGuideForce(Axis::Y),
            Channel::SeatGuideForceRes,
            Channel::TetherTension("t"),
            Channel::Impactor { name: "probe", quantity: ProbeQuantity::Depth },
            Channel::Contact { plate: "headrest", segment: "head", force: ContactForce::Normal },
            Channel::Contact { plate: "cushion", segment: "pelvis", force: ContactForce::Friction },
            Channel::PairNormal { a: "L_hand", b: "L_thigh" },
            Channel::PairNormal { a: "rear_left.head", b: "rear_right.head" },
            Channel::Airbag { name: "driver", quantity: AirbagQuantity::VentFlow },
            Channel::AirbagMountForce { name: "driver", axis: Axis::X },
            Channel::AirbagForce { name: "driver", body: "head" },
            Channel::KineticEnergy,
        ];
        for c in all {
            let name = c.to_string();
            assert_eq!(Channel::parse(&name), Some(c), "{name}");
        }
        assert_eq!(
            Channel::Acc { body: "head", frame: Frame::Vehicle, axis: Axis::Z }.to_string(),
            "head.acc.vehicle.z"
        );
        assert_eq!(Channel::parse("nonsense"), None);
    }
}
