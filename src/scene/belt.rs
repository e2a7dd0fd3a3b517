//! Belt descriptions: anchor points, the webbing path and its nodes (anchors, rings, retractor),
//! webbing laws, pretensioners, load limiters, constant-force retractors.

use serde::{Deserialize, Serialize};

/// A fixed point of a belt: on the vehicle, or on the seat (relative to the seat bight, so it
/// moves with the seat).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AnchorPoint {
    /// Vehicle frame.
    Vehicle((f64, f64, f64)),
    /// Relative to the seat bight (x, lateral from the occupant plane, z).
    Seat((f64, f64, f64)),
}

/// A node of a belt path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BeltNodeDesc {
    /// A fixed end.
    Anchor(AnchorPoint),
    /// The retractor end (the belt's `retractor` describes it); first or last node.
    Retractor(AnchorPoint),
    /// A slip ring (D-ring, buckle tongue): the webbing slides through when the tension ratio
    /// exceeds e^(μθ), θ the wrap angle. Rings split the webbing into parts.
    Ring {
        /// Position.
        at: AnchorPoint,
        /// Friction coefficient μ.
        friction: f64,
    },
    /// A slip ring riding on a segment's front surface (a buckle tongue on the pelvis, the centre
    /// buckle of a four-point belt); splits parts like `Ring`.
    BodyRing {
        /// Segment or rigid-body name.
        segment: String,
        /// Local lateral offset.
        y_mm: f64,
        /// Local vertical offset.
        z_mm: f64,
        /// Friction coefficient μ.
        friction: f64,
    },
    /// A point on the front surface (+x) of an occupant segment or a rigid body at local (y, z)
    /// from its centre; the webbing slides over it freely within its part.
    Body {
        /// Segment or rigid-body name.
        segment: String,
        /// Local lateral offset.
        y_mm: f64,
        /// Local vertical offset.
        z_mm: f64,
    },
}

/// Webbing force law of every part of a belt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum WebbingLaw {
    /// F = k ε + c ε̇ (ε strain), tension only.
    Linear {
        /// Force per unit strain.
        stiffness_n_per_strain: f64,
        /// Force per unit strain rate.
        damping_n_s_per_strain: f64,
    },
    /// Seed 000's viscoelastic polynomial in elongation d (m): loading (ḋ ≥ 0)
    /// F = k1 d + k2 d² + k3 d³ + c ḋ; unloading F = u1 d + u2 d².
    Polynomial {
        /// k1, k2, k3 (N/m, N/m², N/m³).
        loading: (f64, f64, f64),
        /// c (N·s/m).
        rate_n_s_per_m: f64,
        /// u1, u2 (N/m, N/m²).
        unloading: (f64, f64),
    },
    /// Load–strain tables: loading curve, and an unloading curve scaled through the peak reached.
    Table {
        /// (strain %, force N), from (0, 0), increasing.
        loading_pct_n: Vec<(f64, f64)>,
        /// (strain %, force N), from (0, 0), increasing.
        unloading_pct_n: Vec<(f64, f64)>,
        /// Force per unit strain rate.
        damping_n_s_per_strain: f64,
    },
}

/// What fires a pretensioner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PretensionerTrigger {
    /// At a crash time.
    Time(f64),
    /// When the vehicle deceleration first reaches a level, after a delay.
    Decel {
        /// Level.
        g: f64,
        /// Delay.
        delay_ms: f64,
    },
}

/// A pretensioner in the retractor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PretensionerDesc {
    /// Trigger.
    pub trigger: PretensionerTrigger,
    /// Pull-in versus time since firing: (ms, mm), from (0, 0).
    pub pull_in_ms_mm: Vec<(f64, f64)>,
    /// It stops pulling when the webbing tension reaches this.
    pub force_limit_n: f64,
}

/// One stage of a load limiter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadLimiterStage {
    /// Plateau force.
    pub force_n: f64,
    /// Limiter payout at which the next stage takes over (None: last stage).
    #[serde(default)]
    pub until_payout_mm: Option<f64>,
}

/// An ideal constant-force actuator in place of the spool: the force ramps to `force_n` over
/// `ramp_ms` from t = 0, then holds; the payout it needs is reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantForceDesc {
    /// Force held.
    pub force_n: f64,
    /// Ramp time.
    pub ramp_ms: f64,
}

/// Retractor at one end of a belt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetractorDesc {
    /// Vehicle-sensitive lock at this deceleration.
    #[serde(default)]
    pub vehicle_lock_g: Option<f64>,
    /// Webbing-sensitive lock at this payout acceleration.
    #[serde(default)]
    pub webbing_lock_m_per_s2: Option<f64>,
    /// Delay from sensing to lock.
    #[serde(default)]
    pub lock_delay_ms: f64,
    /// Film-spool stiffness once locked (payout = tension / k).
    pub spool_stiffness_n_per_m: f64,
    /// Rewind spring force while unlocked.
    #[serde(default = "default_rewind_force")]
    pub rewind_force_n: f64,
    /// Pretensioner.
    #[serde(default)]
    pub pretensioner: Option<PretensionerDesc>,
    /// Load limiter stages (empty: none).
    #[serde(default)]
    pub load_limiter: Vec<LoadLimiterStage>,
    /// Ideal constant-force actuator (replaces the spool law).
    #[serde(default)]
    pub constant_force: Option<ConstantForceDesc>,
}

fn default_rewind_force() -> f64 {
    5.0
}

fn default_scale() -> f64 {
    1.0
}

/// A belt: one continuous webbing along a path of anchors, rings and body points, fitted after settling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeltDesc {
    /// Name, used in channels.
    pub name: String,
    /// Index of the occupant.
    #[serde(default)]
    pub occupant: usize,
    /// Path from one end to the other.
    pub path: Vec<BeltNodeDesc>,
    /// Names of the parts between rings, in path order (default part0, part1, …).
    #[serde(default)]
    pub part_names: Vec<String>,
    /// Webbing law of every part.
    pub webbing: WebbingLaw,
    /// Per-part laws overriding `webbing`, in part order (empty: all parts use `webbing`).
    #[serde(default)]
    pub part_webbing: Vec<WebbingLaw>,
    /// Multiplies the webbing force (seed 001's 50–150 % study).
    #[serde(default = "default_scale")]
    pub stiffness_scale: f64,
    /// Slack added at fitting (to the part at the retractor, or the first part).
    #[serde(default)]
    pub slack_mm: f64,
    /// Retractor at the `Retractor` end.
    #[serde(default)]
    pub retractor: Option<RetractorDesc>,
}
