//! Guided impactors (the probes of 49 CFR 572): a mass on one axis whose face is a contact plate, integrated with the bodies.

use super::*;

/// A probe on its guide: one degree of freedom along `axis`, integrated by SeatLab with the
/// bodies (semi-implicit Euler), loaded by the reaction of its face's contacts and the pulse's
/// inertial field (not gravity: the probe hangs on its cables).
#[derive(Clone)]
pub(super) struct Impactor {
    pub(super) name: String,
    /// Its face in `plates`.
    pub(super) plate: usize,
    /// Unit direction of travel (the face normal).
    pub(super) axis: DVec3,
    pub(super) mass_kg: f64,
    /// Speed along the axis at t = 0.
    pub(super) launch_speed_m_per_s: f64,
    /// Gap to the nearest struck body at t = 0 (None: start at the given centre).
    pub(super) gap_m: Option<f64>,
    /// Face centre with `s_m` = 0.
    pub(super) center0_m: DVec3,
    /// Travel along the axis, and its rate.
    pub(super) s_m: f64,
    pub(super) v_m_per_s: f64,
    /// Force of the struck bodies on the face against the direction of travel, latest step.
    pub(super) force_n: f64,
    /// Acceleration along the axis relative to the vehicle, latest step.
    pub(super) a_m_per_s2: f64,
    /// Deepest penetration of the face into a struck body, latest step.
    pub(super) depth_m: f64,
    /// Held before t = 0 (the probe waits while the dummy settles).
    pub(super) held: bool,
}

impl Impactor {
    pub(super) fn from_desc(d: &crate::scene::ImpactorDesc, plate: usize) -> Self {
        Self {
            name: d.name.clone(),
            plate,
            axis: v3(d.direction).normalize_or_zero(),
            mass_kg: d.mass_kg,
            launch_speed_m_per_s: d.speed_m_per_s,
            gap_m: d.gap_mm.map(|g| g * 1e-3),
            center0_m: v3(d.face_center_mm) * 1e-3,
            s_m: 0.0,
            v_m_per_s: 0.0,
            force_n: 0.0,
            a_m_per_s2: 0.0,
            depth_m: 0.0,
            held: true,
        }
    }

    /// The face plate of a probe description (a square of the face's area, deep enough for any stroke).
    pub(super) fn plate_of(d: &crate::scene::ImpactorDesc) -> Plate {
        let half = 0.5 * d.face_diameter_mm * 1e-3 * std::f64::consts::PI.sqrt() / 2.0;
        Plate::new(
            format!("impactor_{}", d.name),
            v3(d.face_center_mm) * 1e-3,
            v3(d.direction).normalize_or_zero(),
            half,
            half,
            0.3,
            d.law.clone(),
            d.friction.clone(),
            d.bodies.clone(),
        )
        .with_kind(PlateKind::Impactor)
    }
}

impl World {
    /// Moves the impactor faces to their travel.
    pub(super) fn place_impactors(&mut self) {
        for im in &self.impactors {
            let p = &mut self.plates[im.plate];
            p.center_m = im.center0_m + im.axis * im.s_m;
            p.velocity_m_per_s = im.axis * im.v_m_per_s;
        }
    }

    /// Launches the impactors at t = 0: each starts where its face centre was given (or its gap
    /// from the nearest struck body), moving at its speed.
    pub(super) fn launch_impactors(&mut self) {
        for im in &mut self.impactors {
            im.held = false;
            im.v_m_per_s = im.launch_speed_m_per_s;
            if let Some(gap) = im.gap_m {
                // Depth grows one for one with travel along the face normal.
                let mut face = self.plates[im.plate].clone();
                face.center_m = im.center0_m;
                let deepest = self
                    .bodies
                    .iter()
                    .filter(|b| b.touches(&face))
                    .map(|b| face.signed_depth(&b.shape, &b.rot_m, b.pos))
                    .fold(f64::NEG_INFINITY, f64::max);
                if deepest.is_finite() {
                    im.s_m = -deepest - gap;
                }
            }
        }
        self.place_impactors();
    }

    /// Force on each impactor from this step's contacts, and its acceleration.
    pub(super) fn impactor_forces(&mut self) {
        let a_vehicle = self.gravity - self.g_eff;
        for im in &mut self.impactors {
            // The plate's total is its force on the bodies; the bodies push back.
            let on_probe = -self.plate_force_n[im.plate];
            im.force_n = -on_probe.dot(im.axis);
            let plate = &self.plates[im.plate];
            im.depth_m = self.plate_bodies[im.plate]
                .iter()
                .map(|&bi| &self.bodies[bi])
                .filter_map(|b| plate.penetration(&b.shape, &b.rot_m, b.pos).map(|(d, _)| d))
                .fold(0.0, f64::max);
            im.a_m_per_s2 = if im.held { 0.0 } else { on_probe.dot(im.axis) / im.mass_kg - a_vehicle.dot(im.axis) };
        }
    }

    /// Semi-implicit Euler step of every impactor along its axis.
    pub(super) fn integrate_impactors(&mut self, dt: f64) -> Result<(), SimError> {
        let phase = if self.phase == Phase::Crash { "crash" } else { "settling" };
        for im in self.impactors.iter_mut().filter(|im| !im.held) {
            im.v_m_per_s += im.a_m_per_s2 * dt;
            im.s_m += im.v_m_per_s * dt;
            if !(im.s_m.is_finite() && im.v_m_per_s.is_finite()) || im.v_m_per_s.abs() > 200.0 {
                return Err(SimError::Diverged {
                    time_s: self.time_s,
                    phase,
                    body: format!("impactor.{}", im.name),
                    what: format!("travel {:.3} m, speed {:.1} m/s (limit 200 m/s)", im.s_m, im.v_m_per_s),
                });
            }
        }
        Ok(())
    }
}
