//! The chest deflection element: a massless sternum on the thorax's front that deflects rearward against the rib cage's spring (loading table, elastic unloading from the largest deflection) and damper, solved implicitly with the loads that press on it.
//!
//! Frame: the deflection δ ≥ 0 is the sternum's rearward (−x of the thorax segment) displacement
//! relative to the spine, m. The sternum carries no mass, so at every step the load pressing on
//! it (belt webbing on the chest, contacts on the chest's front) balances the rib cage's spring
//! and damper: `P(δ′) = k(δ′) + c (δ′ − δ)/dt`, where the contact loads depend on δ′ through
//! their depth (the chest's surface recedes by δ′). The equation is solved for δ′ by bisection
//! (the residual is monotone), which is stable for any stiffness and step. The whole load passes
//! through the element to the thorax, so the thorax receives what it received without it; what
//! changes is where the loaded surface is (belt path, contact depth).

use crate::anthropometry::ChestLaw;

/// Bisection steps of the implicit solve (the bracket shrinks to 2⁻⁶⁰ of its width).
const SOLVE_STEPS: usize = 60;

/// Width of the rib cage's edges, m (see [`Chest::share`]).
pub const EDGE_M: f64 = 0.02;

/// Largest deflection the solve considers, m (past the Hybrid III's 100 mm stop).
pub const MAX_DEFLECTION_M: f64 = 0.2;

/// One occupant's sternum.
#[derive(Clone, Debug, PartialEq)]
pub struct Chest {
    law: ChestLaw,
    /// Rearward deflection of the sternum relative to the spine, m (≥ 0).
    pub deflection_m: f64,
    /// Its rate, m/s (positive: compressing).
    pub rate_m_per_s: f64,
    /// Largest deflection reached (the start of the unloading branch), m.
    max_m: f64,
    /// Load through the sternum (rib-cage spring plus damper), N, compression positive.
    pub force_n: f64,
}

impl Chest {
    /// An undeflected sternum with the rib cage `law`.
    pub fn new(law: ChestLaw) -> Self {
        Self { law, deflection_m: 0.0, rate_m_per_s: 0.0, max_m: 0.0, force_n: 0.0 }
    }

    /// The rib cage's law.
    pub fn law(&self) -> &ChestLaw {
        &self.law
    }

    /// How much of the sternum's deflection a point of the thorax (its frame, from its centre)
    /// follows, 0 to 1: 1 on the rib cage's front, falling linearly to 0 over [`EDGE_M`] either
    /// side of its top and over the first [`EDGE_M`] forward of the centre, so that a contact
    /// sliding off the rib cage meets the undeflected surface gradually.
    pub fn share(&self, local_m: glam::DVec3) -> f64 {
        let top = ((self.law.top_m + EDGE_M - local_m.z) / (2.0 * EDGE_M)).clamp(0.0, 1.0);
        let front = (local_m.x / EDGE_M).clamp(0.0, 1.0);
        top * front
    }

    /// Elastic force of the rib cage at deflection `d_m` with the current largest deflection:
    /// the loading curve at or beyond it; below it the steeper of the unloading line from the
    /// peak and the unloading curve (the loading curve × `unloading_ratio`), never above the
    /// loading curve: the chest gives back part of its energy and returns to zero deflection.
    pub fn elastic_n(&self, d_m: f64) -> f64 {
        let load = |d: f64| crate::sim::contact::table_force(&self.law.loading_mm_n, d * 1e3);
        if d_m >= self.max_m {
            load(d_m)
        } else {
            let (peak, now) = (load(self.max_m), load(d_m));
            let line = peak - self.law.unloading_stiffness_n_per_m * (self.max_m - d_m);
            line.max(self.law.unloading_ratio * now).min(now).max(0.0)
        }
    }

    /// Advances the sternum by one step `dt_s`. `belt_n`: the belt's push on the chest's nodes at
    /// the current deflection (rearward positive), falling by `belt_stiffness_n_per_m` per metre of
    /// further deflection (the webbing slackens as the chest gives; linearised, so the step stays
    /// stable however stiff or damped the webbing); `contacts(δ′, rate′)`: the rearward load of the
    /// contacts on the chest's front at a trial deflection and rate, non-increasing in both.
    pub fn step(&mut self, dt_s: f64, belt_n: f64, belt_stiffness_n_per_m: f64, contacts: impl Fn(f64, f64) -> f64) {
        let c = self.law.damping_n_s_per_m;
        let d0 = self.deflection_m;
        let rate = |d: f64| (d - d0) / dt_s;
        let belt = |d: f64| (belt_n - belt_stiffness_n_per_m * (d - d0)).max(0.0);
        // Residual: rib cage minus the load at δ′; non-decreasing in δ′.
        let residual = |d: f64| self.elastic_n(d) + c * rate(d) - belt(d) - contacts(d, rate(d));
        let d = if residual(0.0) >= 0.0 {
            0.0
        } else if residual(MAX_DEFLECTION_M) <= 0.0 {
            MAX_DEFLECTION_M
        } else {
            let (mut lo, mut hi) = (0.0, MAX_DEFLECTION_M);
            for _ in 0..SOLVE_STEPS {
                let mid = 0.5 * (lo + hi);
                if mid == lo || mid == hi {
                    // Adjacent doubles: every further halving keeps lo and hi as they are.
                    break;
                }
                if residual(mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        };
        self.rate_m_per_s = rate(d);
        self.force_n = self.elastic_n(d) + c * self.rate_m_per_s;
        self.deflection_m = d;
        self.max_m = self.max_m.max(d);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ChestLaw {
        ChestLaw {
            loading_mm_n: vec![(0.0, 0.0), (10.0, 1000.0), (50.0, 3400.0)],
            unloading_stiffness_n_per_m: 250_000.0,
            unloading_ratio: 0.25,
            damping_n_s_per_m: 150.0,
            top_m: 0.06,
            source: String::new(),
        }
    }

    #[test]
    fn held_load_settles_on_the_loading_table_and_unloads_on_the_elastic_line() {
        let mut c = Chest::new(law());
        // 2200 N held: the table gives 30 mm (1000 N at 10 mm, 60 N/mm beyond).
        for _ in 0..2000 {
            c.step(1e-4, 2200.0, 0.0, |_, _| 0.0);
        }
        assert!((c.deflection_m - 0.030).abs() < 1e-9, "{}", c.deflection_m);
        assert!((c.force_n - 2200.0).abs() < 1e-6, "{}", c.force_n);
        // Down to 1200 N: back along 250 kN/m from (30 mm, 2200 N) → 26 mm.
        for _ in 0..2000 {
            c.step(1e-4, 1200.0, 0.0, |_, _| 0.0);
        }
        assert!((c.deflection_m - 0.026).abs() < 1e-9, "{}", c.deflection_m);
        // Down to 400 N: the line reaches 400 N at 22.8 mm, where the unloading curve (¼ of the
        // table) still gives 442 N, so it ends on the curve: 0.25 (1000 + 60 (d − 10)) = 400 → 20 mm.
        for _ in 0..4000 {
            c.step(1e-4, 400.0, 0.0, |_, _| 0.0);
        }
        assert!((c.deflection_m - 0.020).abs() < 1e-9, "{}", c.deflection_m);
        // Released: back to zero deflection, never pulled forward.
        for _ in 0..5000 {
            c.step(1e-4, 0.0, 0.0, |_, _| 0.0);
        }
        assert!(c.deflection_m < 1e-6, "{}", c.deflection_m);
    }

    #[test]
    fn the_damper_sets_the_first_order_response_on_the_linear_branch() {
        // 500 N on the 100 kN/m branch: δ(t) = 5 mm (1 − e^(−t k/c)), k/c = 666.7 /s.
        let mut c = Chest::new(law());
        let dt: f64 = 1e-6;
        let tau: f64 = 150.0 / 100_000.0;
        for _ in 0..(tau / dt).round() as usize {
            c.step(dt, 500.0, 0.0, |_, _| 0.0);
        }
        let expect = 0.005 * (1.0 - (-1.0f64).exp());
        assert!((c.deflection_m - expect).abs() < 2e-3 * expect, "{} vs {expect}", c.deflection_m);
    }

    #[test]
    fn a_stiff_contact_in_series_is_solved_without_instability() {
        // A 1e9 N/m face pressed 40 mm into the chest at a 1 ms step: explicit coupling would
        // diverge; the implicit solve puts nearly all of it in the rib cage.
        let mut c = Chest::new(law());
        for _ in 0..200 {
            c.step(1e-3, 0.0, 0.0, |d, _| 1e9 * (0.040 - d).max(0.0));
        }
        let f = 1e9 * (0.040 - c.deflection_m);
        assert!((f - c.elastic_n(c.deflection_m)).abs() < 1e-3 * f, "{f} vs {}", c.force_n);
        assert!(c.deflection_m < 0.040 && c.deflection_m > 0.0399, "{}", c.deflection_m);
    }
}
