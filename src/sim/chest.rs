//! The chest deflection element: a massless sternum on the thorax's front that deflects rearward against the rib cage's spring (loading table, elastic unloading from the largest deflection) and damper, solved implicitly with the loads that press on it.
//!
//! Frame: the deflection δ ≥ 0 is the sternum's rearward (−x of the thorax segment) displacement
//! relative to the spine, m. The sternum carries no mass, so at every step the load pressing on
//! it (belt webbing on the chest, contacts on the chest's front) balances the rib cage's spring
//! and damper: `P(δ′) = k(δ′) + c (δ′ − δ)/dt`, where the contact loads depend on δ′ through
//! their depth (the chest's surface recedes by δ′). The equation is solved for δ′ by bracketed
//! false position (Illinois; the residual is monotone), which is stable for any stiffness and
//! step. The whole load passes through the element to the thorax, so the thorax receives what it
//! received without it; what changes is where the loaded surface is (belt path, contact depth).

use crate::anthropometry::ChestLaw;

/// Bisection steps that shrink the solve's bracket to 2⁻⁶⁰ of its width (the Illinois steps
/// stop at adjacent doubles well before four times as many).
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
        let (r_lo, r_hi) = (residual(0.0), residual(MAX_DEFLECTION_M));
        let d = if r_lo >= 0.0 {
            0.0
        } else if r_hi <= 0.0 {
            MAX_DEFLECTION_M
        } else {
            first_non_negative(residual, (0.0, r_lo), (MAX_DEFLECTION_M, r_hi))
        };
        self.rate_m_per_s = rate(d);
        self.force_n = self.elastic_n(d) + c * self.rate_m_per_s;
        self.deflection_m = d;
        self.max_m = self.max_m.max(d);
    }
}

/// Where a non-decreasing `residual` turns non-negative: the upper end of the bracket
/// `(lo, r(lo) < 0)`, `(hi, r(hi) ≥ 0)` once its ends are adjacent doubles, the bracket shrunk by
/// the Illinois variant of false position. Each step keeps the root bracketed, and a step that
/// would not land strictly inside the bracket bisects it instead. Where the residual, evaluated
/// in floating point, is monotone, the answer is the one bisection gives, since that root is
/// unique (`tests::illinois_*` compares the two and counts their evaluations).
fn first_non_negative(residual: impl Fn(f64) -> f64, lo: (f64, f64), hi: (f64, f64)) -> f64 {
    let ((mut lo, mut r_lo), (mut hi, mut r_hi)) = (lo, hi);
    // Which end the last step moved: -1 the lower, 1 the upper.
    let mut moved = 0;
    for _ in 0..4 * SOLVE_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            // Adjacent doubles: no step can shrink the bracket further.
            break;
        }
        let x = lo + (hi - lo) * (r_lo / (r_lo - r_hi));
        let x = if x > lo && x < hi { x } else { mid };
        let r = residual(x);
        // The double next to x towards the other end: where false position has come within an
        // ulp of the root it closes the bracket at once; elsewhere it tightens it a little.
        if r < 0.0 {
            (lo, r_lo) = (x, r);
            let y = next_up(x);
            if y < hi {
                let ry = residual(y);
                if ry < 0.0 {
                    (lo, r_lo) = (y, ry);
                } else {
                    (hi, r_hi) = (y, ry);
                    moved = 0;
                    continue;
                }
            }
            if moved < 0 {
                // The upper end stayed twice: halve its weight so that the next step reaches past
                // the root.
                r_hi *= 0.5;
            }
            moved = -1;
        } else {
            (hi, r_hi) = (x, r);
            let y = -next_up(-x);
            if y > lo {
                let ry = residual(y);
                if ry >= 0.0 {
                    (hi, r_hi) = (y, ry);
                } else {
                    (lo, r_lo) = (y, ry);
                    moved = 0;
                    continue;
                }
            }
            if moved > 0 {
                r_lo *= 0.5;
            }
            moved = 1;
        }
    }
    hi
}

/// The least double above `x` (`f64::next_up`, stable only since Rust 1.86, above this crate's
/// MSRV); `x` itself for NaN and +∞.
fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        x
    } else if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What bisection of the same bracket gives (the solve before the Illinois steps).
    fn bisect(residual: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> (f64, usize) {
        let mut n = 0;
        loop {
            let mid = 0.5 * (lo + hi);
            if mid == lo || mid == hi {
                return (hi, n);
            }
            n += 1;
            if residual(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }

    #[test]
    fn next_up_is_the_neighbouring_double() {
        for x in [0.0, -0.0, 1e-300, 0.1, 1.0, -1.0, -f64::MIN_POSITIVE, f64::MAX] {
            let up = next_up(x);
            assert!(up > x && up.to_bits().abs_diff(x.to_bits()) <= 1 || x == 0.0 && up == f64::from_bits(1), "{x}");
            assert!(-next_up(-x) < x, "{x}");
        }
        assert_eq!(next_up(f64::MAX), f64::INFINITY);
    }

    #[test]
    fn illinois_steps_find_the_root_bisection_finds_in_a_fraction_of_its_evaluations() {
        // Monotone residuals like the sternum's: tables with kinks, a stiff contact in series,
        // a damper, flat stretches; roots anywhere in the bracket.
        let mut next = crate::sim::test_uniform(0x2545_f491_4f6c_dd1d);
        let (mut evals_illinois, mut evals_bisect) = (0, 0);
        for case in 0..2000 {
            let root = MAX_DEFLECTION_M * next();
            let (k1, k2, kink) = (1e3 + 1e7 * next(), 1e3 + 1e9 * next(), MAX_DEFLECTION_M * next());
            let stiff = case % 3 == 0;
            let f = move |d: f64| {
                let spring = |d: f64| if d < kink { k1 * d } else { k1 * kink + k2 * (d - kink) };
                let contact = if stiff { 1e9 * (root - d).max(0.0) } else { spring(root) };
                spring(d) + 150.0 * d / 1e-4 - contact - 150.0 * root / 1e-4 * f64::from(u8::from(!stiff))
            };
            let (r_lo, r_hi) = (f(0.0), f(MAX_DEFLECTION_M));
            if r_lo >= 0.0 || r_hi <= 0.0 {
                continue;
            }
            let count = std::cell::Cell::new(0);
            let counted = |d: f64| {
                count.set(count.get() + 1);
                f(d)
            };
            let ours = first_non_negative(counted, (0.0, r_lo), (MAX_DEFLECTION_M, r_hi));
            let (theirs, n) = bisect(f, 0.0, MAX_DEFLECTION_M);
            assert_eq!(ours.to_bits(), theirs.to_bits(), "case {case}: {ours} vs {theirs}");
            assert!(f(ours) >= 0.0 && f(-next_up(-ours)) < 0.0, "case {case}");
            evals_illinois += count.get();
            evals_bisect += n;
        }
        assert!(evals_illinois * 2 < evals_bisect, "{evals_illinois} evaluations against bisection's {evals_bisect}");
    }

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
