//! Airbags and the steering wheel as scene data: mount, bag shape, trigger, inflator tank-test table, vents, fabric leakage, bottoming.

use serde::{Deserialize, Serialize};

/// A uniform-pressure airbag (the control-volume model of LS-DYNA's
/// `*AIRBAG_SIMPLE_AIRBAG_MODEL` and MADYMO's uniform-pressure bag): a superellipsoid bag
/// unfolding from its mount along its axis, filled by an inflator, emptied by vents and fabric
/// leakage; every body it meets is pushed by the gauge pressure over the contact area.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirbagDesc {
    /// Name, used in channels (`airbag.NAME.*`).
    pub name: String,
    /// Centre of the module face the bag unfolds from (the hub of a steering wheel, the
    /// dashboard's module door), vehicle frame.
    pub mount_mm: (f64, f64, f64),
    /// Direction the bag unfolds (towards the occupant; normalised on load).
    pub direction: (f64, f64, f64),
    /// Semi-axes of the deployed bag: along `direction` (half the deployed depth), across it
    /// horizontally, and across it in the third direction. The deployed bag's rear pole is at the mount.
    pub semi_axes_mm: (f64, f64, f64),
    /// Superellipsoid degree of the bag surface (2: an ellipsoid).
    #[serde(default = "default_exponent")]
    pub exponent: f64,
    /// When the inflator fires.
    pub trigger: AirbagTrigger,
    /// Unfolding time: the bag's depth along its axis grows linearly from 0 to the full depth
    /// over this time after firing.
    pub deploy_ms: f64,
    /// Inflator tank-test curves.
    pub inflator: InflatorDesc,
    /// The gas: specific heats (constant).
    #[serde(default)]
    pub gas: GasDesc,
    /// Vents.
    #[serde(default)]
    pub vents: Vec<VentDesc>,
    /// Leakage through the fabric.
    #[serde(default)]
    pub fabric: FabricDesc,
    /// Ambient air.
    #[serde(default)]
    pub ambient: AmbientDesc,
    /// The penalty that stops a body pressing the bag flat against its mount: it acts on a body
    /// nearer the mount plane than `gap_mm`, along the axis.
    #[serde(default)]
    pub bottoming: BottomingDesc,
    /// Bodies (segments or rigid bodies) the bag contacts; empty: every body.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<String>,
}

fn default_exponent() -> f64 {
    2.0
}

/// When an inflator fires.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AirbagTrigger {
    /// At a crash time, ms.
    Time(f64),
    /// A crash sensor: the vehicle deceleration first reaches `g`, and the bag fires `delay_ms` later.
    Sensor {
        /// Deceleration threshold, g.
        g: f64,
        /// Time from the threshold to firing (sensing algorithm and squib).
        delay_ms: f64,
    },
}

/// The inflator's tank-test output as tables of time since firing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InflatorDesc {
    /// Mass flow into the bag: (ms since firing, kg/s), from (0, ·); zero after the last point.
    pub mass_flow_ms_kg_per_s: Vec<(f64, f64)>,
    /// Temperature of the gas entering: (ms since firing, K); held past the ends.
    pub temperature_ms_k: Vec<(f64, f64)>,
    /// Scale on the mass flow (an inflator of more or less output).
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

/// Specific heats of the gas (an inflator's nitrogen-rich gas; air has the same γ).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasDesc {
    /// At constant pressure.
    pub cp_j_per_kg_k: f64,
    /// At constant volume.
    pub cv_j_per_kg_k: f64,
}

impl Default for GasDesc {
    /// Nitrogen: cp 1040, cv 743 J/(kg·K) (γ = 1.4, R = 297 J/(kg·K)).
    fn default() -> Self {
        Self { cp_j_per_kg_k: 1040.0, cv_j_per_kg_k: 743.0 }
    }
}

/// An orifice through which the gas leaves the bag.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VentDesc {
    /// Orifice area.
    pub area_mm2: f64,
    /// Discharge coefficient (the effective area is cd × area).
    #[serde(default = "default_cd")]
    pub discharge_coefficient: f64,
    /// Closed until the gauge pressure first reaches this (a tear seam); None: open from firing.
    #[serde(default)]
    pub opens_at_kpa: Option<f64>,
}

fn default_cd() -> f64 {
    0.65
}

/// Leakage through the fabric, as an effective orifice area per unit of bag surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FabricDesc {
    /// Effective leakage area per m² of unfolded fabric (coated fabric: 0).
    pub leak_mm2_per_m2: f64,
}

impl Default for FabricDesc {
    fn default() -> Self {
        Self { leak_mm2_per_m2: 0.0 }
    }
}

/// Ambient air outside the bag.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AmbientDesc {
    /// Pressure.
    pub pressure_kpa: f64,
    /// Temperature (of the gas the folded bag holds).
    pub temperature_k: f64,
}

impl Default for AmbientDesc {
    fn default() -> Self {
        Self { pressure_kpa: 101.325, temperature_k: 295.0 }
    }
}

/// Bottoming out against the mount.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BottomingDesc {
    /// Distance from the mount plane at which the penalty starts (the folded fabric and module).
    pub gap_mm: f64,
    /// Penalty stiffness.
    pub stiffness_n_per_m: f64,
}

impl Default for BottomingDesc {
    fn default() -> Self {
        Self { gap_mm: 30.0, stiffness_n_per_m: 500_000.0 }
    }
}

/// A steering wheel for driver scenes: a hub plate and a rim ring in the wheel plane, both
/// vehicle-fixed contact faces towards the driver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringWheelDesc {
    /// Wheel centre (hub face), vehicle frame.
    pub center_mm: (f64, f64, f64),
    /// Column axis towards the driver (normalised on load; the faces' outward normal).
    pub axis: (f64, f64, f64),
    /// Rim radius to the centre of the rim's section.
    pub rim_radius_mm: f64,
    /// Radius of the rim's section (the ring's half width).
    pub rim_section_mm: f64,
    /// Hub radius.
    pub hub_radius_mm: f64,
    /// Contact law of rim and hub.
    pub law: super::ContactLaw,
    /// Friction.
    #[serde(default)]
    pub friction: super::FrictionDesc,
}
