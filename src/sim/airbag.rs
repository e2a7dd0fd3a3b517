//! The uniform-pressure airbag: ideal gas in a control volume (inflator in, vents and fabric out, adiabatic work on volume change), the unfolding superellipsoid bag and its contact law.
//!
//! The model is LS-DYNA's `*AIRBAG_SIMPLE_AIRBAG_MODEL` (Wang–Nefske) and MADYMO's
//! uniform-pressure bag: one pressure and temperature for the whole bag, p = (γ − 1) ρ e. What
//! differs: the volume comes from the bag's shape (a superellipsoid unfolding along its axis)
//! less the caps of the bodies pressed into it, not from a fabric mesh; until the gas fills the
//! shape at ambient pressure the fabric is slack (p = ambient, no force).

use glam::{DMat3, DVec3};

use super::contact::{CapGeometry, SeparatingAxisHint, cap_geometry, pair_depth_beyond};
use super::superellipsoid::Superellipsoid;
use crate::scene::{AirbagDesc, AirbagTrigger};

/// What the bag is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AirbagState {
    /// Not fired.
    Folded,
    /// Fired, unfolding along its axis.
    Unfolding,
    /// At its full depth.
    Deployed,
}

impl AirbagState {
    /// Code in the `airbag.NAME.state` channel.
    pub fn code(self) -> f64 {
        match self {
            Self::Folded => 0.0,
            Self::Unfolding => 1.0,
            Self::Deployed => 2.0,
        }
    }
}

/// One vent: effective area and the gauge pressure that opens it.
#[derive(Clone, Debug, PartialEq)]
struct Vent {
    area_eff_m2: f64,
    opens_at_pa: Option<f64>,
    open: bool,
}

/// Mass flow through an orifice of effective area `cd_area_m2` from gas at `p_pa`, `t_k` into
/// `p_out_pa` (isentropic nozzle; choked when p_out/p ≤ (2/(γ+1))^(γ/(γ−1))), kg/s; 0 when
/// the outside pressure is not lower.
pub fn orifice_mass_flow_kg_per_s(cd_area_m2: f64, p_pa: f64, t_k: f64, p_out_pa: f64, gamma: f64, r: f64) -> f64 {
    if p_pa <= p_out_pa || cd_area_m2 <= 0.0 || t_k <= 0.0 {
        return 0.0;
    }
    let pr = p_out_pa / p_pa;
    let g = gamma;
    let critical = (2.0 / (g + 1.0)).powf(g / (g - 1.0));
    if pr <= critical {
        cd_area_m2 * p_pa * (g / (r * t_k)).sqrt() * (2.0 / (g + 1.0)).powf((g + 1.0) / (2.0 * (g - 1.0)))
    } else {
        let term = pr.powf(2.0 / g) - pr.powf((g + 1.0) / g);
        cd_area_m2 * p_pa * (2.0 * g / ((g - 1.0) * r * t_k) * term.max(0.0)).sqrt()
    }
}

/// A body pressed into the bag this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BagContact {
    /// Force of the bag on the body (pressure and bottoming), vehicle frame, N.
    pub force_n: DVec3,
    /// Its bottoming part, N.
    pub bottoming_n: DVec3,
    /// Where it acts.
    pub point_m: DVec3,
    /// Unit normal from the bag into the body (the pressure force's direction).
    pub normal: DVec3,
    /// Depth of the body in the bag's undeformed surface, m.
    pub depth_m: f64,
    /// The body's cap at the contact (its area at a depth: the pressure's area).
    pub cap: CapGeometry,
    /// Volume of the body's cap inside the bag, m³.
    pub intrusion_m3: f64,
}

/// A body the bag may touch: its surface and pose.
pub struct BodyPose<'a> {
    /// Surface.
    pub shape: &'a Superellipsoid,
    /// Vehicle from body.
    pub rot: &'a DMat3,
    /// Centre.
    pub pos: DVec3,
}

/// One airbag: its fixed description and its gas state.
#[derive(Clone, Debug, PartialEq)]
pub struct Airbag {
    /// Name in channels.
    pub name: String,
    mount_m: DVec3,
    /// Vehicle from bag (x: the unfolding axis).
    rot: DMat3,
    full_semi_axes_m: DVec3,
    exponent: f64,
    trigger: AirbagTrigger,
    deploy_s: f64,
    flow_ms_kg_per_s: Vec<(f64, f64)>,
    temperature_ms_k: Vec<(f64, f64)>,
    flow_scale: f64,
    cp: f64,
    cv: f64,
    vents: Vec<Vent>,
    leak_m2_per_m2: f64,
    p_ambient_pa: f64,
    t_ambient_k: f64,
    bottom_gap_m: f64,
    bottom_stiffness_n_per_m: f64,
    /// Bodies it contacts (empty: all).
    pub bodies: Vec<String>,
    /// Time the deceleration reached the sensor's threshold.
    sensed_at_s: Option<f64>,
    /// Firing time, once fired.
    pub fired_at_s: Option<f64>,
    /// State.
    pub state: AirbagState,
    /// Unfolded fraction of the depth, 0–1.
    pub unfold: f64,
    /// Gas mass, kg.
    pub mass_kg: f64,
    /// Gas temperature, K.
    pub temperature_k: f64,
    /// Volume of the gas (the shape less intrusions when taut), m³.
    pub volume_m3: f64,
    /// The shape's volume less the bodies' caps in it, m³.
    pub geometric_volume_m3: f64,
    /// Absolute pressure, Pa.
    pub pressure_pa: f64,
    /// Mass flows of the latest step, kg/s.
    pub inflow_kg_per_s: f64,
    /// Through the vents.
    pub vent_kg_per_s: f64,
    /// Through the fabric.
    pub leak_kg_per_s: f64,
    /// Totals since firing, kg.
    pub mass_in_kg: f64,
    /// Totals out (vents and fabric).
    pub mass_out_kg: f64,
    /// Force of the bag on its mount (the reaction of every contact), vehicle frame, N.
    pub mount_force_n: DVec3,
}

impl Airbag {
    /// Builds a folded bag from its (validated) description.
    pub fn from_desc(d: &AirbagDesc) -> Self {
        let v = |t: (f64, f64, f64)| DVec3::new(t.0, t.1, t.2);
        let x = v(d.direction).normalize_or(DVec3::X);
        let across = if x.y.abs() > 0.999 { DVec3::Z } else { DVec3::Y };
        let y = (across - across.dot(x) * x).normalize_or(DVec3::Y);
        let z = x.cross(y);
        let p_ambient_pa = d.ambient.pressure_kpa * 1e3;
        Self {
            name: d.name.clone(),
            mount_m: v(d.mount_mm) * 1e-3,
            rot: DMat3::from_cols(x, y, z),
            full_semi_axes_m: v(d.semi_axes_mm) * 1e-3,
            exponent: d.exponent,
            trigger: d.trigger.clone(),
            deploy_s: d.deploy_ms * 1e-3,
            flow_ms_kg_per_s: d.inflator.mass_flow_ms_kg_per_s.clone(),
            temperature_ms_k: d.inflator.temperature_ms_k.clone(),
            flow_scale: d.inflator.scale,
            cp: d.gas.cp_j_per_kg_k,
            cv: d.gas.cv_j_per_kg_k,
            vents: d
                .vents
                .iter()
                .map(|vd| Vent {
                    area_eff_m2: vd.discharge_coefficient * vd.area_mm2 * 1e-6,
                    opens_at_pa: vd.opens_at_kpa.map(|p| p * 1e3),
                    open: vd.opens_at_kpa.is_none(),
                })
                .collect(),
            leak_m2_per_m2: d.fabric.leak_mm2_per_m2 * 1e-6,
            p_ambient_pa,
            t_ambient_k: d.ambient.temperature_k,
            bottom_gap_m: d.bottoming.gap_mm * 1e-3,
            bottom_stiffness_n_per_m: d.bottoming.stiffness_n_per_m,
            bodies: d.bodies.clone(),
            sensed_at_s: None,
            fired_at_s: None,
            state: AirbagState::Folded,
            unfold: 0.0,
            mass_kg: 0.0,
            temperature_k: d.ambient.temperature_k,
            volume_m3: 0.0,
            geometric_volume_m3: 0.0,
            pressure_pa: p_ambient_pa,
            inflow_kg_per_s: 0.0,
            vent_kg_per_s: 0.0,
            leak_kg_per_s: 0.0,
            mass_in_kg: 0.0,
            mass_out_kg: 0.0,
            mount_force_n: DVec3::ZERO,
        }
    }

    /// Superellipsoid degree of the surface.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The surface and pressure now, for frames (zero semi-axes while folded).
    pub fn pose(&self) -> crate::frame::AirbagPose {
        let (semi, centre) = self.shape().map_or((DVec3::ZERO, self.mount_m), |(s, c, _)| (s.semi_axes_m, c));
        crate::frame::AirbagPose {
            center_m: centre.to_array(),
            rotation_xyzw: glam::DQuat::from_mat3(&self.rot).to_array(),
            semi_axes_m: semi.to_array(),
            gauge_pa: self.gauge_pa(),
        }
    }

    /// γ = cp / cv.
    pub fn gamma(&self) -> f64 {
        self.cp / self.cv
    }

    /// Gas constant R = cp − cv, J/(kg·K).
    pub fn gas_constant(&self) -> f64 {
        self.cp - self.cv
    }

    /// Gauge pressure, Pa.
    pub fn gauge_pa(&self) -> f64 {
        self.pressure_pa - self.p_ambient_pa
    }

    /// Whether every vent that opens at a pressure has opened (true without such vents once fired).
    pub fn vents_open(&self) -> bool {
        self.fired_at_s.is_some() && self.vents.iter().all(|v| v.open)
    }

    /// The bag's surface and centre now (None while folded).
    pub fn shape(&self) -> Option<(Superellipsoid, DVec3, DMat3)> {
        if self.unfold <= 0.0 {
            return None;
        }
        let a = self.full_semi_axes_m;
        let semi = DVec3::new(a.x * self.unfold, a.y, a.z);
        let centre = self.mount_m + self.rot.col(0) * semi.x;
        Some((Superellipsoid { semi_axes_m: semi, exponent: self.exponent }, centre, self.rot))
    }

    /// Fires the inflator when its trigger says so (call every crash step with the step's time
    /// and vehicle deceleration, g) and sets the unfolded fraction.
    pub fn update_trigger(&mut self, t_s: f64, decel_g: f64) {
        if self.fired_at_s.is_none() {
            let fire = match self.trigger {
                AirbagTrigger::Time(ms) => t_s >= ms * 1e-3,
                AirbagTrigger::Sensor { g, delay_ms } => {
                    if self.sensed_at_s.is_none() && decel_g >= g {
                        self.sensed_at_s = Some(t_s);
                    }
                    self.sensed_at_s.is_some_and(|s| t_s >= s + delay_ms * 1e-3)
                }
            };
            if fire {
                self.fired_at_s = Some(t_s);
                self.temperature_k = self.t_ambient_k;
            }
        }
        if let Some(t0) = self.fired_at_s {
            self.unfold = if self.deploy_s > 0.0 { ((t_s - t0) / self.deploy_s).clamp(0.0, 1.0) } else { 1.0 };
            self.state = if self.unfold >= 1.0 { AirbagState::Deployed } else { AirbagState::Unfolding };
        }
    }

    /// Forces of the bag on the posed bodies (`None` where a body is not in the bag's list) and
    /// the gas state at the new volume (adiabatic work from the previous one). Call once per
    /// crash step after [`Self::update_trigger`].
    pub fn contacts(&mut self, bodies: &[Option<BodyPose<'_>>], out: &mut Vec<Option<BagContact>>) {
        out.clear();
        self.mount_force_n = DVec3::ZERO;
        let Some((bag, centre, rot)) = self.shape() else {
            out.extend(bodies.iter().map(|_| None));
            return;
        };
        let axis = rot.col(0);
        // Geometry first: each body's cap in the bag.
        let mut intrusion = 0.0;
        let mut geo = Vec::with_capacity(bodies.len());
        for b in bodies {
            let Some(b) = b else {
                geo.push(None);
                continue;
            };
            // The full search's depth and normal where the depth is positive, found with its culls.
            let hint = &mut SeparatingAxisHint::default();
            let Some((depth, n, _)) = pair_depth_beyond((&bag, &rot, centre), (b.shape, b.rot, b.pos), 0.0, hint)
            else {
                geo.push(None);
                continue;
            };
            // The pressure on the body's cap acts along the cap's axis, through its pole (the
            // body's point deepest in the bag): no moment on a round body.
            let point = b.pos + *b.rot * b.shape.support_point(b.rot.transpose() * -n);
            let cap = cap_geometry(b.shape, b.rot, n);
            let (area, vol) = cap.area_and_volume(depth);
            intrusion += vol;
            geo.push(Some((n, point, area, vol, depth, cap)));
        }
        let shape_volume = bag.volume_m3();
        let v_geom = (shape_volume - intrusion).max(0.1 * shape_volume);
        self.change_volume(v_geom);
        let gauge = self.gauge_pa().max(0.0);
        for g in geo {
            let Some((n, point, area, vol, depth, cap)) = g else {
                out.push(None);
                continue;
            };
            let mut bottoming = DVec3::ZERO;
            // Bottoming: a body pressing the bag towards its mount (the contact normal within
            // 60° of the axis) with its pole inside the bag and nearer the mount plane than the
            // gap (the penetration counted to at most twice the gap). A body entering from the
            // side near the mount (a knee under the wheel) meets the mount's own faces instead.
            let h = axis.dot(point - self.mount_m);
            if h < self.bottom_gap_m && n.dot(axis) > 0.5 && bag.implicit(rot.transpose() * (point - centre)) <= 1.0 {
                bottoming = self.bottom_stiffness_n_per_m * (self.bottom_gap_m - h.max(-self.bottom_gap_m)) * axis;
            }
            let f = gauge * area * n + bottoming;
            self.mount_force_n -= f;
            out.push(Some(BagContact {
                force_n: f,
                bottoming_n: bottoming,
                point_m: point,
                normal: n,
                depth_m: depth,
                cap,
                intrusion_m3: vol,
            }));
        }
    }

    /// Isentropic work on the gas as the bag's volume goes to `v_geom_m3` (a slack bag takes up
    /// volume at ambient pressure without work on its gas).
    fn change_volume(&mut self, v_geom_m3: f64) {
        let g = self.gamma();
        if self.mass_kg > 0.0 && self.volume_m3 > 0.0 {
            let v_old = self.volume_m3;
            let v_end = if v_geom_m3 < v_old {
                v_geom_m3
            } else {
                // Expands until it fills the new shape or its pressure falls to ambient.
                v_geom_m3.min(v_old * (self.pressure_pa / self.p_ambient_pa).max(1.0).powf(1.0 / g))
            };
            self.temperature_k *= (v_old / v_end).powf(g - 1.0);
        }
        self.geometric_volume_m3 = v_geom_m3;
        self.refresh_pressure();
    }

    /// Pressure and gas volume from the state: m R T / V in the shape when taut, ambient in the
    /// volume the gas fills at ambient pressure when slack.
    fn refresh_pressure(&mut self) {
        let r = self.gas_constant();
        let v_ambient = self.mass_kg * r * self.temperature_k / self.p_ambient_pa;
        if v_ambient >= self.geometric_volume_m3 && self.geometric_volume_m3 > 0.0 {
            self.volume_m3 = self.geometric_volume_m3;
            self.pressure_pa = self.mass_kg * r * self.temperature_k / self.volume_m3;
        } else {
            self.volume_m3 = v_ambient;
            self.pressure_pa = self.p_ambient_pa;
        }
    }

    /// Inflow, vents and leakage over `dt` from crash time `t_s`, at the current volume.
    pub fn flow(&mut self, t_s: f64, dt: f64) {
        let Some(t0) = self.fired_at_s else { return };
        let tau_ms = (t_s - t0) * 1e3;
        let last = self.flow_ms_kg_per_s.last().map_or(0.0, |p| p.0);
        self.inflow_kg_per_s =
            if tau_ms < 0.0 || tau_ms > last { 0.0 } else { self.flow_scale * interp(&self.flow_ms_kg_per_s, tau_ms) };
        let t_in = interp(&self.temperature_ms_k, tau_ms);
        let (g, r) = (self.gamma(), self.gas_constant());
        let gauge = self.gauge_pa();
        for v in &mut self.vents {
            if let Some(p) = v.opens_at_pa
                && !v.open
                && gauge >= p
            {
                v.open = true;
            }
        }
        let (p, t, pa) = (self.pressure_pa, self.temperature_k, self.p_ambient_pa);
        let vent_area: f64 = self.vents.iter().filter(|v| v.open).map(|v| v.area_eff_m2).sum();
        let fabric_m2 = self.shape().map_or(0.0, |(s, _, _)| surface_area_m2(s.semi_axes_m));
        self.vent_kg_per_s = orifice_mass_flow_kg_per_s(vent_area, p, t, pa, g, r);
        self.leak_kg_per_s = orifice_mass_flow_kg_per_s(self.leak_m2_per_m2 * fabric_m2, p, t, pa, g, r);
        let (dm_in, mut dm_out) = (self.inflow_kg_per_s * dt, (self.vent_kg_per_s + self.leak_kg_per_s) * dt);
        // An explicit step never empties more than half the bag.
        if dm_out > 0.5 * self.mass_kg {
            let k = 0.5 * self.mass_kg / dm_out;
            dm_out *= k;
            self.vent_kg_per_s *= k;
            self.leak_kg_per_s *= k;
        }
        let m_new = self.mass_kg + dm_in - dm_out;
        if m_new <= 0.0 {
            return;
        }
        let taut = self.pressure_pa > self.p_ambient_pa;
        self.temperature_k = if taut {
            // Fixed volume: internal energy gains the inflow's enthalpy, loses the outflow's.
            (self.mass_kg * self.cv * t + dm_in * self.cp * t_in - dm_out * self.cp * t) / (m_new * self.cv)
        } else {
            // Slack fabric at ambient pressure: enthalpy is conserved.
            (self.mass_kg * t + dm_in * t_in - dm_out * t) / m_new
        };
        self.mass_kg = m_new;
        self.mass_in_kg += dm_in;
        self.mass_out_kg += dm_out;
        self.refresh_pressure();
    }
}

/// Piecewise-linear interpolation, held at the ends.
fn interp(pts: &[(f64, f64)], x: f64) -> f64 {
    match pts {
        [] => 0.0,
        [p] => p.1,
        _ if x <= pts[0].0 => pts[0].1,
        _ if x >= pts[pts.len() - 1].0 => pts[pts.len() - 1].1,
        _ => {
            // Rising or falling: the same segment formula as the contact tables' (their x from 0).
            let k = pts.partition_point(|p| p.0 <= x).clamp(1, pts.len() - 1);
            let (x0, y0) = pts[k - 1];
            let (x1, y1) = pts[k];
            if (x1 - x0).abs() < 1e-300 { y1 } else { y0 + (y1 - y0) * (x - x0) / (x1 - x0) }
        }
    }
}

/// Surface area of an ellipsoid of semi-axes `a` (Knud Thomsen's formula, within 1.1 %), m².
pub fn surface_area_m2(a: DVec3) -> f64 {
    let p = 1.6075;
    let (x, y, z) = (a.x.powf(p), a.y.powf(p), a.z.powf(p));
    4.0 * std::f64::consts::PI * ((x * y + x * z + y * z) / 3.0).powf(1.0 / p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{AirbagDesc, AmbientDesc, BottomingDesc, FabricDesc, GasDesc, InflatorDesc, VentDesc};

    fn bag(vents: Vec<VentDesc>, flow: Vec<(f64, f64)>) -> Airbag {
        Airbag::from_desc(&AirbagDesc {
            name: "bag".into(),
            mount_mm: (0.0, 0.0, 0.0),
            direction: (0.0, 0.0, 1.0),
            semi_axes_mm: (150.0, 300.0, 300.0),
            exponent: 2.0,
            trigger: AirbagTrigger::Time(0.0),
            deploy_ms: 0.0,
            inflator: InflatorDesc { mass_flow_ms_kg_per_s: flow, temperature_ms_k: vec![(0.0, 600.0)], scale: 1.0 },
            gas: GasDesc::default(),
            vents,
            fabric: FabricDesc::default(),
            ambient: AmbientDesc::default(),
            bottoming: BottomingDesc::default(),
            bodies: Vec::new(),
        })
    }

    fn fill(b: &mut Airbag, ms: usize) {
        let dt = 1e-4;
        for k in 0..ms * 10 {
            let t = k as f64 * dt;
            b.update_trigger(t, 0.0);
            b.contacts(&[], &mut Vec::new());
            b.flow(t, dt);
        }
    }

    #[test]
    fn closed_bag_fills_to_the_ideal_gas_pressure() {
        let mut b = bag(Vec::new(), vec![(0.0, 4.0), (20.0, 4.0)]);
        fill(&mut b, 30);
        let v = b.shape().map(|(s, _, _)| s.volume_m3()).unwrap_or(0.0);
        let m = b.mass_kg;
        assert!((m - 0.08).abs() < 4.1e-4, "{m}");
        let (r, cp, cv, t_in) = (b.gas_constant(), 1040.0, 743.0, 600.0);
        assert!((b.pressure_pa - m * r * b.temperature_k / v).abs() < 1e-9 * b.pressure_pa);
        // Slack until the gas fills the shape at ambient pressure (enthalpy mixing: T = 600 K),
        // then filled at constant volume: U = m_s cv T_in + cp T_in (m − m_s).
        let m_s = 101_325.0 * v / (r * t_in);
        let t = (m_s * cv * t_in + cp * t_in * (m - m_s)) / (m * cv);
        assert!((b.temperature_k - t).abs() < 2e-3 * t, "{} vs {t}", b.temperature_k);
    }

    #[test]
    fn choked_and_unchoked_orifice_flow() {
        let (g, r, a, t) = (1.4f64, 297.0, 1e-3, 600.0);
        // Choked at 3 bar into 1 bar: ṁ = A p √(γ/RT) (2/(γ+1))^((γ+1)/(2(γ−1))).
        let m = orifice_mass_flow_kg_per_s(a, 3e5, t, 1e5, g, r);
        let closed = a * 3e5 * (g / (r * t)).sqrt() * (2.0 / 2.4f64).powf(3.0);
        assert!((m - closed).abs() < 1e-12 * closed);
        // Continuous at the critical ratio, and lower below it.
        let crit = (2.0 / 2.4f64).powf(3.5);
        let p = 1e5 / crit;
        let below = orifice_mass_flow_kg_per_s(a, p * 0.999_999, t, 1e5, g, r);
        let above = orifice_mass_flow_kg_per_s(a, p * 1.000_001, t, 1e5, g, r);
        assert!((below - above).abs() < 1e-5 * above, "{below} {above}");
        assert_eq!(orifice_mass_flow_kg_per_s(a, 0.9e5, t, 1e5, g, r), 0.0);
    }

    #[test]
    fn mass_in_less_mass_out_is_the_mass_inside() {
        let vent = VentDesc { area_mm2: 1500.0, discharge_coefficient: 0.65, opens_at_kpa: None };
        let mut b = bag(vec![vent], vec![(0.0, 0.0), (5.0, 3.0), (20.0, 1.0), (35.0, 0.0)]);
        fill(&mut b, 80);
        assert!(b.mass_out_kg > 0.1 * b.mass_in_kg, "{} of {}", b.mass_out_kg, b.mass_in_kg);
        assert!((b.mass_in_kg - b.mass_out_kg - b.mass_kg).abs() < 1e-12);
    }

    #[test]
    fn pressure_vent_opens_at_its_pressure() {
        let vent = VentDesc { area_mm2: 1500.0, discharge_coefficient: 0.65, opens_at_kpa: Some(20.0) };
        let mut b = bag(vec![vent], vec![(0.0, 2.0), (30.0, 2.0)]);
        let dt = 1e-4;
        let mut opened_at = None;
        for k in 0..300 {
            let t = k as f64 * dt;
            b.update_trigger(t, 0.0);
            let before = b.gauge_pa();
            b.contacts(&[], &mut Vec::new());
            b.flow(t, dt);
            if b.vents_open() && opened_at.is_none() {
                opened_at = Some(before);
            }
        }
        let p = opened_at.expect("the vent opens");
        assert!((20e3..21e3).contains(&p), "{p}");
    }
}
