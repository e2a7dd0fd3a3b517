//! The seat on its suspension: one degree of freedom along a guide, spring, damper and bump stops, integrated with the bodies.

use super::*;

impl World {
    /// Moves the seat plates and seat-fixed belt points to the seat's displacement.
    pub(super) fn place_seat(&mut self) {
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
    pub(super) fn seat_forces(&mut self) {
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
    pub(super) fn integrate_seat(&mut self, dt: f64) -> Result<(), SimError> {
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
}

/// The seat on its suspension: one degree of freedom along `axis`, integrated by SeatLab
/// (semi-implicit Euler, the same step as the bodies), loaded by the reactions of the seat's
/// contacts and seat-fixed belt points.
#[derive(Clone)]
pub(super) struct SeatSuspension {
    pub(super) axis: DVec3,
    pub(super) mass_kg: f64,
    pub(super) stiffness_n_per_m: f64,
    pub(super) damping_n_s_per_m: f64,
    pub(super) preload_n: f64,
    /// Preload still to be set at the end of settling (the seat is held until then).
    pub(super) auto_preload: bool,
    /// Allowed travel: (−s_min, s_max), both ≥ 0.
    pub(super) stroke_m: (f64, f64),
    pub(super) stop_stiffness_n_per_m: f64,
    /// Displacement along the axis from the design position, and its rate.
    pub(super) s_m: f64,
    pub(super) v_m_per_s: f64,
    /// Acceleration along the axis relative to the vehicle, latest step.
    pub(super) a_rel_m_per_s2: f64,
    /// Held at the design position (settling with an automatic preload).
    pub(super) held: bool,
    /// Design centres of the seat plates: (plate, centre).
    pub(super) plate_centres: Vec<(usize, DVec3)>,
    /// Spring + damper + bump-stop force on the seat along the axis, latest step.
    pub(super) axial_n: f64,
    /// Force of the guide on the seat (across the axis), latest step.
    pub(super) guide_n: DVec3,
    /// Running sum and count of the static load along the axis while the preload is measured.
    pub(super) preload_sum: Option<(f64, usize)>,
}

impl SeatSuspension {
    pub(super) fn kinetic_energy_j(&self) -> f64 {
        0.5 * self.mass_kg * self.v_m_per_s * self.v_m_per_s
    }

    pub(super) fn offset_m(&self) -> DVec3 {
        self.axis * self.s_m
    }

    /// Spring, damper and bump stops: force on the seat along the axis.
    pub(super) fn axial_force_n(&self) -> f64 {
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
