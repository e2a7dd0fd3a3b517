//! Belts: one continuous webbing along anchors, slip rings (capstan friction) and body points, a
//! retractor (lock sensors, film spool, pretensioner, load limiter, or an ideal constant-force
//! actuator) and a webbing law per belt.
//!
//! Model: rings split the webbing into parts, each with its own unstretched length L0. Body points
//! are frictionless within a part (the webbing slides over the segment), so a part carries one
//! tension. The webbing is massless: every step the retractor and the rings are balanced with the
//! full law (rate terms against the previous step, unloading branches) — a ring lets webbing
//! through when the tension ratio across it exceeds e^(μθ), θ the wrap angle — and the balanced
//! tensions are the ones applied.

use glam::DVec3;

use crate::scene::{BeltDesc, BeltNodeDesc, PretensionerTrigger, RetractorDesc, WebbingLaw};

/// Retractor–ring balance sweeps per step.
const SWEEPS: usize = 4;

/// What a belt node is.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    /// A fixed end or the retractor outlet.
    Fixed,
    /// A slip ring with friction μ, fixed or riding on a body (body index, local point).
    Ring(f64, Option<(usize, DVec3)>),
    /// A point on a body, local coordinates.
    Body {
        /// Body index in the world.
        body: usize,
        /// Point in the body frame.
        local_m: DVec3,
    },
}

/// One webbing part between rings (or ends).
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Name in channels.
    pub name: String,
    /// First node index.
    pub first: usize,
    /// Last node index.
    pub last: usize,
    /// Unstretched length.
    pub l0_m: f64,
    /// Current length.
    pub length_m: f64,
    /// Current tension.
    pub tension_n: f64,
    strain_prev: f64,
    elongation_prev: f64,
    max_strain: f64,
}

/// Retractor state, as reported in channels (numeric code in brackets).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RetractorState {
    /// Free, held by the rewind spring (0).
    Unlocked,
    /// Locked on the film spool (1).
    Locked,
    /// Load limiter paying out (2).
    Limiting,
    /// Pretensioner pulling in (3).
    Pretensioning,
    /// Ideal constant-force actuator (4).
    ConstantForce,
}

impl RetractorState {
    /// Numeric code for channels.
    pub fn code(self) -> f64 {
        match self {
            Self::Unlocked => 0.0,
            Self::Locked => 1.0,
            Self::Limiting => 2.0,
            Self::Pretensioning => 3.0,
            Self::ConstantForce => 4.0,
        }
    }
}

/// A retractor and its devices.
#[derive(Clone, Debug, PartialEq)]
pub struct Retractor {
    desc: RetractorDesc,
    /// Whether it sits at the path's start (else its end).
    pub at_start: bool,
    /// State.
    pub state: RetractorState,
    /// Webbing paid out since fitting (negative: pulled in).
    pub payout_m: f64,
    payout_hist: [f64; 2],
    sensed_at: Option<f64>,
    /// Time the spool locked.
    pub locked_at: Option<f64>,
    spool_zero_m: f64,
    decel_seen_at: Option<f64>,
    /// Time the pretensioner fired.
    pub fired_at: Option<f64>,
    payout_at_fire: f64,
    /// Pretensioner stroke (webbing pulled in by it).
    pub stroke_m: f64,
    limiter_payout_m: f64,
    stage: usize,
}

/// A belt ready to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct Belt {
    /// Name in channels.
    pub name: String,
    /// Nodes along the path.
    pub nodes: Vec<NodeKind>,
    /// Parts between rings.
    pub parts: Vec<Part>,
    laws: Vec<WebbingLaw>,
    scale: f64,
    slack_m: f64,
    /// Retractor, if any.
    pub retractor: Option<Retractor>,
    fitted: bool,
}

fn table(pts: &[(f64, f64)], x: f64) -> f64 {
    if x <= 0.0 || pts.len() < 2 {
        return 0.0;
    }
    let k = pts.partition_point(|p| p.0 <= x).clamp(1, pts.len() - 1);
    let (x0, y0) = pts[k - 1];
    let (x1, y1) = pts[k];
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// Root of `f`, decreasing on [lo, hi], by the Illinois variant of regula falsi (bracketed,
/// superlinear); returns the nearer end when the root lies outside.
fn bisect(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa <= 0.0 {
        return a;
    }
    if fb >= 0.0 {
        return b;
    }
    let mut side = 0;
    for _ in 0..100 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = f(c);
        if fc == 0.0 || (b - a).abs() < 1e-12 * (1.0 + a.abs()) {
            return c;
        }
        if fc > 0.0 {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
        if (b - a).abs() < 1e-12 * (1.0 + a.abs()) {
            break;
        }
    }
    0.5 * (a + b)
}

/// The webbing `d` that moves through a ring from part b into part a until `T_a = e T_b`, both
/// linear (`(a, b)` branches of [`Belt::linear_branch`], length, L0): the smaller root of the
/// quadratic that `(T_a − e T_b)(L0_a + d)(L0_b − d)` is, taken in the form without
/// cancellation. `None` where it lies outside `(0, hi)` or off either law's positive branch.
fn slip_linear(part_a: ((f64, f64), f64, f64), part_b: ((f64, f64), f64, f64), e: f64, hi: f64) -> Option<f64> {
    let (((aa, ba), la, l0a), ((ab, bb), lb, l0b)) = (part_a, part_b);
    let t_lin = |(a, b): (f64, f64), len: f64, l0: f64| a * ((len - l0) / l0) - b;
    // T = A/L0 − B on the positive branch.
    let (big_a_a, big_b_a, big_a_b, big_b_b) = (aa * la, aa + ba, ab * lb, ab + bb);
    let g = e * big_b_b - big_b_a;
    let p0 = l0a * l0b * (t_lin((aa, ba), la, l0a) - e * t_lin((ab, bb), lb, l0b));
    let p1 = g * (l0b - l0a) - big_a_a - e * big_a_b;
    let p2 = -g;
    let disc = p1 * p1 - 4.0 * p2 * p0;
    if p0 <= 0.0 || p1 >= 0.0 || disc < 0.0 {
        return None;
    }
    let d = 2.0 * p0 / (-p1 + disc.sqrt());
    let (l0a_d, l0b_d) = (l0a + d, l0b - d);
    let on_branch =
        l0a_d < la && l0b_d < lb && l0b_d > 0.0 && t_lin((aa, ba), la, l0a_d) > 0.0 && t_lin((ab, bb), lb, l0b_d) > 0.0;
    (d.is_finite() && d > 0.0 && d < hi && on_branch).then_some(d)
}

impl Belt {
    /// Builds a belt from its description and its resolved nodes (same order as `desc.path`,
    /// with any surface points the fitting inserted).
    pub fn new(desc: &BeltDesc, nodes: Vec<NodeKind>) -> Self {
        let part_names = &desc.part_names;
        let at_start = matches!(desc.path.first(), Some(BeltNodeDesc::Retractor(_)));
        let retractor = desc.retractor.clone().map(|r| (r, at_start));
        let mut parts = Vec::new();
        let mut first = 0;
        for (i, n) in nodes.iter().enumerate().skip(1) {
            if matches!(n, NodeKind::Ring(..)) || i == nodes.len() - 1 {
                let k = parts.len();
                parts.push(Part {
                    name: part_names.get(k).cloned().unwrap_or_else(|| format!("part{k}")),
                    first,
                    last: i,
                    l0_m: 0.0,
                    length_m: 0.0,
                    tension_n: 0.0,
                    strain_prev: 0.0,
                    elongation_prev: 0.0,
                    max_strain: 0.0,
                });
                first = i;
            }
        }
        let retractor = retractor.map(|(desc, at_start)| Retractor {
            state: if desc.constant_force.is_some() { RetractorState::ConstantForce } else { RetractorState::Unlocked },
            desc,
            at_start,
            payout_m: 0.0,
            payout_hist: [0.0; 2],
            sensed_at: None,
            locked_at: None,
            spool_zero_m: 0.0,
            decel_seen_at: None,
            fired_at: None,
            payout_at_fire: 0.0,
            stroke_m: 0.0,
            limiter_payout_m: 0.0,
            stage: 0,
        });
        let laws = (0..parts.len())
            .map(|k| desc.part_webbing.get(k).cloned().unwrap_or_else(|| desc.webbing.clone()))
            .collect();
        Self {
            name: desc.name.clone(),
            nodes,
            parts,
            laws,
            scale: desc.stiffness_scale,
            slack_m: desc.slack_mm * 1e-3,
            retractor,
            fitted: false,
        }
    }

    fn part_length(&self, k: usize, pos: &[DVec3]) -> f64 {
        let p = &self.parts[k];
        (p.first..p.last).map(|i| (pos[i + 1] - pos[i]).length()).sum()
    }

    fn retractor_part(&self) -> Option<usize> {
        self.retractor.as_ref().map(|r| if r.at_start { 0 } else { self.parts.len() - 1 })
    }

    /// Fits the webbing at the current node positions: L0 = length, slack added to the
    /// retractor's part (or the first part).
    pub fn fit(&mut self, pos: &[DVec3]) {
        for k in 0..self.parts.len() {
            let len = self.part_length(k, pos);
            let p = &mut self.parts[k];
            p.length_m = len;
            p.l0_m = len;
        }
        let k = self.retractor_part().unwrap_or(0);
        self.parts[k].l0_m += self.slack_m;
        self.fitted = true;
        // Balance at the rewind force before t = 0, so the first step shows no jump.
        for _ in 0..3 {
            if let Some(rk) = self.retractor_part() {
                self.retractor_step(rk, 0.0, 1.0, 0.0, false);
            }
            let _ = self.ring_slips(pos, 1.0);
        }
        for p in &mut self.parts {
            p.strain_prev = (p.length_m - p.l0_m) / p.l0_m;
            p.elongation_prev = p.length_m - p.l0_m;
            p.max_strain = p.strain_prev.max(0.0);
        }
        if let Some(r) = &mut self.retractor {
            // Payout counts from the fitted, balanced belt.
            r.payout_m = 0.0;
            r.payout_hist = [0.0; 2];
        }
    }

    /// Tension of part `k` by the full law (rate from the part's previous step, unloading
    /// branches) if its length were `len` with L0 `l0`; pure, so the balances can search L0.
    fn tension_at(&self, k: usize, len: f64, l0: f64, dt: f64) -> f64 {
        let p = &self.parts[k];
        let d = len - l0;
        if d <= 0.0 || l0 <= 0.0 {
            return 0.0;
        }
        let e = d / l0;
        let rate = (e - p.strain_prev) / dt;
        let f = match &self.laws[k] {
            WebbingLaw::Linear { stiffness_n_per_strain, damping_n_s_per_strain } => {
                stiffness_n_per_strain * e + damping_n_s_per_strain * rate
            }
            WebbingLaw::Polynomial { loading: (k1, k2, k3), rate_n_s_per_m, unloading: (u1, u2) } => {
                // The seed's law is in elongation d = L − L0 and its rate.
                let d_rate = (d - p.elongation_prev) / dt;
                if d_rate >= 0.0 {
                    k1 * d + k2 * d * d + k3 * d * d * d + rate_n_s_per_m * d_rate
                } else {
                    u1 * d + u2 * d * d
                }
            }
            WebbingLaw::Table { loading_pct_n, unloading_pct_n, damping_n_s_per_strain } => {
                let elastic = if e >= p.max_strain {
                    table(loading_pct_n, e * 100.0)
                } else {
                    let u_peak = table(unloading_pct_n, p.max_strain * 100.0);
                    let peak = table(loading_pct_n, p.max_strain * 100.0);
                    if u_peak > 0.0 { peak * table(unloading_pct_n, e * 100.0) / u_peak } else { 0.0 }
                };
                elastic + damping_n_s_per_strain * rate
            }
        };
        (self.scale * f).max(0.0)
    }

    /// For linear webbing, part `k`'s law this step as `T = max(a e − b, 0)` for strain e > 0
    /// (zero for e ≤ 0): `(a, b)` = scale × (stiffness + damping/dt, damping × previous strain/dt),
    /// with `a > 0`. `None` for the other laws, whose balances are solved by search.
    fn linear_branch(&self, k: usize, dt: f64) -> Option<(f64, f64)> {
        let WebbingLaw::Linear { stiffness_n_per_strain, damping_n_s_per_strain } = self.laws[k] else {
            return None;
        };
        let a = self.scale * (stiffness_n_per_strain + damping_n_s_per_strain / dt);
        let b = self.scale * (damping_n_s_per_strain * self.parts[k].strain_prev / dt);
        (a > 0.0 && a.is_finite() && b.is_finite()).then_some((a, b))
    }

    /// L0 of part `k` that gives tension `target` (tension decreases with L0), within
    /// [0.3 × length, length].
    fn l0_for(&self, k: usize, target: f64, dt: f64) -> f64 {
        let len = self.parts[k].length_m;
        if target <= 0.0 {
            return len;
        }
        let lo = 0.3 * len;
        if let Some((a, b)) = self.linear_branch(k, dt) {
            // a e − b = target at e = len/L0 − 1. Where that strain is not positive, any
            // stretch at all pulls harder than the target: the search's answer is the length.
            let e = (target + b) / a;
            return if e <= 0.0 { len } else { (len / (1.0 + e)).max(lo) };
        }
        bisect(lo, len, |l0| self.tension_at(k, len, l0, dt) - target)
    }

    /// For linear webbing in part `k` (length `len`, L0 `l0_at_zero` at the spool's zero, tension
    /// `t_zero` there), the payout v beyond the zero at which the webbing's tension equals the
    /// spool's `k_spool v`: the smaller root of `k v² + (k L + a + b) v − L T = 0` (from
    /// `a len/(L + v) − (a + b) = k v`). `None` where that root leaves the law's positive branch
    /// (the search then decides).
    fn spool_balance_linear(
        &self,
        k: usize,
        len: f64,
        l0_at_zero: f64,
        t_zero: f64,
        k_spool: f64,
        dt: f64,
    ) -> Option<f64> {
        let (a, b) = self.linear_branch(k, dt)?;
        if t_zero <= 0.0 || l0_at_zero <= 0.0 || l0_at_zero >= len || k_spool <= 0.0 {
            return None;
        }
        let half_b = 0.5 * (k_spool * l0_at_zero + a + b);
        let c = l0_at_zero * t_zero;
        // v = c / (b/2 + sqrt((b/2)² + k c)): no cancellation, the denominator positive.
        let v = c / (half_b + (half_b * half_b + k_spool * c).sqrt());
        let l0 = l0_at_zero + v;
        (v.is_finite() && v >= 0.0 && l0 < len && a * ((len - l0) / l0) - b > 0.0).then_some(v)
    }

    /// Tension of part `k` now, committing its law state (strain history, peak strain).
    fn full_tension(&mut self, k: usize, dt: f64) -> f64 {
        let (len, l0) = (self.parts[k].length_m, self.parts[k].l0_m);
        let t = self.tension_at(k, len, l0, dt);
        let p = &mut self.parts[k];
        let d = len - l0;
        p.strain_prev = d / l0;
        p.elongation_prev = d;
        p.max_strain = p.max_strain.max(d / l0);
        t
    }

    /// Advances the retractor devices and the ring slips to time `t_s`, then sets every part's tension.
    pub fn update(&mut self, t_s: f64, dt_s: f64, decel_g: f64, pos: &[DVec3]) {
        if !self.fitted {
            return;
        }
        for k in 0..self.parts.len() {
            self.parts[k].length_m = self.part_length(k, pos);
        }
        let payout_before = self.retractor.as_ref().map_or(0.0, |r| r.payout_m);
        // Gauss–Seidel over the retractor and the rings, ending on the retractor so its law
        // (rewind force, spool, limiter plateau, actuator force) holds exactly.
        for sweep in 0..SWEEPS {
            if let Some(rk) = self.retractor_part() {
                self.retractor_step(rk, t_s, dt_s, decel_g, sweep == 0);
            }
            if self.ring_slips(pos, dt_s) < 1e-9 && sweep > 0 {
                break;
            }
        }
        if let Some(rk) = self.retractor_part() {
            self.retractor_step(rk, t_s, dt_s, decel_g, false);
        }
        for k in 0..self.parts.len() {
            let t = self.full_tension(k, dt_s);
            self.parts[k].tension_n = t;
        }
        // The ideal actuator prescribes its part's tension; the law only sets the payout it needs.
        if let (Some(rk), Some(cf)) =
            (self.retractor_part(), self.retractor.as_ref().and_then(|r| r.desc.constant_force.as_ref()))
        {
            let ramp = if cf.ramp_ms > 0.0 { (t_s / (cf.ramp_ms * 1e-3)).min(1.0) } else { 1.0 };
            self.parts[rk].tension_n = cf.force_n * ramp.max(0.0);
        }
        if let Some(r) = &mut self.retractor {
            r.payout_hist = [r.payout_hist[1], payout_before];
        }
    }

    /// Webbing acceleration out of the retractor: second difference of the payouts of the last
    /// three steps.
    fn payout_acc(r: &Retractor, dt: f64) -> f64 {
        (r.payout_m - 2.0 * r.payout_hist[1] + r.payout_hist[0]) / (dt * dt)
    }

    fn retractor_step(&mut self, rk: usize, t: f64, dt: f64, decel_g: f64, first_sweep: bool) {
        let Some(mut r) = self.retractor.take() else { return };
        let len = self.parts[rk].length_m;
        let l0 = self.parts[rk].l0_m;
        let tension_at = |belt: &Self, payout: f64| belt.tension_at(rk, len, l0 + payout - r.payout_m, dt);
        let k_spool = r.desc.spool_stiffness_n_per_m;
        if first_sweep && r.state != RetractorState::ConstantForce {
            // Pretensioner trigger.
            if let Some(pt) = &r.desc.pretensioner {
                if r.fired_at.is_none() {
                    let fire = match pt.trigger {
                        PretensionerTrigger::Time(ms) => (t >= ms * 1e-3).then_some(t),
                        PretensionerTrigger::Decel { g, delay_ms } => {
                            if r.decel_seen_at.is_none() && decel_g >= g {
                                r.decel_seen_at = Some(t);
                            }
                            r.decel_seen_at.filter(|s| t >= s + delay_ms * 1e-3).map(|_| t)
                        }
                    };
                    if let Some(tf) = fire {
                        r.fired_at = Some(tf);
                        r.payout_at_fire = r.payout_m;
                        r.state = RetractorState::Pretensioning;
                    }
                }
            }
            // Lock sensors.
            if r.state == RetractorState::Unlocked {
                let vehicle = r.desc.vehicle_lock_g.is_some_and(|g| decel_g >= g);
                let webbing = r.desc.webbing_lock_m_per_s2.is_some_and(|a| Self::payout_acc(&r, dt) >= a);
                if r.sensed_at.is_none() && (vehicle || webbing) {
                    r.sensed_at = Some(t);
                }
                if r.sensed_at.is_some_and(|s| t >= s + r.desc.lock_delay_ms * 1e-3) {
                    r.state = RetractorState::Locked;
                    r.locked_at = Some(t);
                    r.spool_zero_m = r.payout_m;
                }
            }
        }
        let new_payout = match r.state {
            RetractorState::ConstantForce => {
                let cf = r
                    .desc
                    .constant_force
                    .clone()
                    .unwrap_or(crate::scene::ConstantForceDesc { force_n: 0.0, ramp_ms: 0.0 });
                let ramp = if cf.ramp_ms > 0.0 { (t / (cf.ramp_ms * 1e-3)).min(1.0) } else { 1.0 };
                let l0_new = self.l0_for(rk, cf.force_n * ramp, dt);
                r.payout_m + (l0_new - l0)
            }
            RetractorState::Unlocked => {
                let l0_new = self.l0_for(rk, r.desc.rewind_force_n, dt);
                r.payout_m + (l0_new - l0)
            }
            RetractorState::Pretensioning => {
                let pt = r.desc.pretensioner.clone();
                let fired = r.fired_at.unwrap_or(t);
                match pt {
                    Some(pt) if t - fired <= pt.pull_in_ms_mm.last().map_or(0.0, |p| p.0) * 1e-3 => {
                        let target = r.payout_at_fire - table(&pt.pull_in_ms_mm, (t - fired) * 1e3) * 1e-3;
                        let at_limit = if tension_at(self, target) <= pt.force_limit_n {
                            target
                        } else {
                            r.payout_m + (self.l0_for(rk, pt.force_limit_n, dt) - l0)
                        };
                        // A pretensioner only pulls in.
                        at_limit.max(target).min(r.payout_m)
                    }
                    _ => {
                        // Stroke complete: locked at the reached position, continuously.
                        let tension = tension_at(self, r.payout_m);
                        r.state = RetractorState::Locked;
                        r.locked_at.get_or_insert(t);
                        r.spool_zero_m = r.payout_m - tension / k_spool;
                        r.payout_m
                    }
                }
            }
            RetractorState::Locked | RetractorState::Limiting => {
                let zero = r.spool_zero_m;
                // Film spool: tension = k (payout − zero).
                let t_max = tension_at(self, zero).max(0.0);
                let p = self
                    .spool_balance_linear(rk, len, l0 + zero - r.payout_m, t_max, k_spool, dt)
                    .map(|v| zero + v)
                    .unwrap_or_else(|| {
                        bisect(zero, zero + t_max / k_spool + 1e-9, |p| tension_at(self, p) - k_spool * (p - zero))
                    });
                let stage_force = r.desc.load_limiter.get(r.stage).map(|s| s.force_n);
                match stage_force {
                    Some(f) if k_spool * (p - zero) > f => {
                        let p_ll = r.payout_m + (self.l0_for(rk, f, dt) - l0);
                        let p_ll = p_ll.max(r.payout_m);
                        let new_zero = p_ll - f / k_spool;
                        r.limiter_payout_m += new_zero - zero;
                        r.spool_zero_m = new_zero;
                        r.state = RetractorState::Limiting;
                        if let Some(until) = r.desc.load_limiter.get(r.stage).and_then(|s| s.until_payout_mm) {
                            if r.limiter_payout_m >= until * 1e-3 && r.stage + 1 < r.desc.load_limiter.len() {
                                r.stage += 1;
                            }
                        }
                        p_ll
                    }
                    _ => {
                        if r.state == RetractorState::Limiting && first_sweep {
                            r.state = RetractorState::Locked;
                        }
                        p
                    }
                }
            }
        };
        self.parts[rk].l0_m = l0 + (new_payout - r.payout_m);
        r.payout_m = new_payout;
        if r.fired_at.is_some() {
            r.stroke_m = (r.payout_at_fire - r.payout_m).max(r.stroke_m);
        }
        self.retractor = Some(r);
    }

    /// Balances every ring: webbing moves through where the tension ratio exceeds e^(μθ).
    fn ring_slips(&mut self, pos: &[DVec3], dt: f64) -> f64 {
        let mut moved: f64 = 0.0;
        for a in 0..self.parts.len().saturating_sub(1) {
            let ring = self.parts[a].last;
            let NodeKind::Ring(mu, _) = self.nodes[ring] else { continue };
            let u_in = (pos[ring] - pos[ring - 1]).normalize_or_zero();
            let u_out = (pos[ring + 1] - pos[ring]).normalize_or_zero();
            let theta = u_in.dot(u_out).clamp(-1.0, 1.0).acos();
            let e = (mu * theta).exp();
            let (la, lb) = (self.parts[a].length_m, self.parts[a + 1].length_m);
            let (l0a, l0b) = (self.parts[a].l0_m, self.parts[a + 1].l0_m);
            let ta = self.tension_at(a, la, l0a, dt);
            let tb = self.tension_at(a + 1, lb, l0b, dt);
            // The webbing that moves from part `from` into part `into` until T_into = e T_from:
            // in closed form where both laws are linear, by search otherwise.
            let slip = |into: usize, from: usize| {
                let (l_in, l_from) = (self.parts[into].length_m, self.parts[from].length_m);
                let (l0_in, l0_from) = (self.parts[into].l0_m, self.parts[from].l0_m);
                let hi = (l0_from - 0.3 * l_from).max(0.0);
                match (self.linear_branch(into, dt), self.linear_branch(from, dt)) {
                    (Some(law_in), Some(law_from)) => {
                        slip_linear((law_in, l_in, l0_in), (law_from, l_from, l0_from), e, hi)
                    }
                    _ => None,
                }
                .unwrap_or_else(|| {
                    bisect(0.0, hi, |d| {
                        self.tension_at(into, l_in, l0_in + d, dt) - e * self.tension_at(from, l_from, l0_from - d, dt)
                    })
                })
            };
            let delta = if ta > e * tb * (1.0 + 1e-12) {
                // Webbing pulled from b into a.
                slip(a, a + 1)
            } else if tb > e * ta * (1.0 + 1e-12) {
                -slip(a + 1, a)
            } else {
                0.0
            };
            self.parts[a].l0_m += delta;
            self.parts[a + 1].l0_m -= delta;
            moved = moved.max(delta.abs());
        }
        moved
    }

    /// Forces on body nodes and body-mounted rings: (node index, force) — each adjacent part's
    /// tension along the webbing towards its neighbour node.
    pub fn node_forces(&self, pos: &[DVec3]) -> Vec<(usize, DVec3)> {
        let mut out = Vec::with_capacity(self.nodes.len());
        for p in &self.parts {
            for i in p.first + 1..p.last {
                if matches!(self.nodes[i], NodeKind::Body { .. }) {
                    let dir = (pos[i - 1] - pos[i]).normalize_or_zero() + (pos[i + 1] - pos[i]).normalize_or_zero();
                    out.push((i, p.tension_n * dir));
                }
            }
        }
        for a in 0..self.parts.len().saturating_sub(1) {
            let ring = self.parts[a].last;
            if let NodeKind::Ring(_, Some(_)) = self.nodes[ring] {
                let f = self.parts[a].tension_n * (pos[ring - 1] - pos[ring]).normalize_or_zero()
                    + self.parts[a + 1].tension_n * (pos[ring + 1] - pos[ring]).normalize_or_zero();
                out.push((ring, f));
            }
        }
        out
    }

    /// Forces the webbing exerts on its fixed nodes (anchors, retractor, vehicle- or seat-fixed
    /// rings): for each, the tensions of the parts meeting there along their directions.
    pub fn fixed_node_forces(&self, pos: &[DVec3]) -> Vec<(usize, DVec3)> {
        let mut out = Vec::with_capacity(self.nodes.len());
        for (i, n) in self.nodes.iter().enumerate() {
            if !matches!(n, NodeKind::Fixed | NodeKind::Ring(_, None)) {
                continue;
            }
            let mut f = DVec3::ZERO;
            for p in &self.parts {
                if p.first == i && i + 1 < pos.len() {
                    f += p.tension_n * (pos[i + 1] - pos[i]).normalize_or_zero();
                }
                if p.last == i && i > 0 {
                    f += p.tension_n * (pos[i - 1] - pos[i]).normalize_or_zero();
                }
            }
            out.push((i, f));
        }
        out
    }

    /// The webbing's stiffness against pushing the nodes by `push(i)` per unit (a direction, or
    /// zero for nodes that stay), N/m: Σ over parts of the tangent dT/dL of the part's law (its
    /// rate term over `dt_s` included) times the square of the part's length change per unit
    /// push. The belt's share of an implicit solve for the push (the sternum's).
    pub fn push_stiffness_n_per_m(&self, pos: &[DVec3], push: impl Fn(usize) -> DVec3, dt_s: f64) -> f64 {
        const DL_M: f64 = 1e-7;
        let mut total = 0.0;
        for (k, p) in self.parts.iter().enumerate() {
            let dl_dpush: f64 =
                (p.first..p.last).map(|i| (pos[i + 1] - pos[i]).normalize_or_zero().dot(push(i + 1) - push(i))).sum();
            if dl_dpush == 0.0 || !self.fitted {
                continue;
            }
            let t0 = self.tension_at(k, p.length_m, p.l0_m, dt_s);
            let t1 = self.tension_at(k, p.length_m + DL_M, p.l0_m, dt_s);
            total += (t1 - t0) / DL_M * dl_dpush * dl_dpush;
        }
        total
    }

    /// Whether the belt has been fitted.
    pub fn fitted(&self) -> bool {
        self.fitted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Anchor – ring – anchor with the ring moved to load the belt: frictionless ring → equal tensions.
    #[test]
    fn frictionless_ring_equalises_tension_and_capstan_ratio_with_friction() {
        for mu in [0.0, 0.3] {
            let mut b = two_part_belt(1e5, 0.0, 1.0, mu);
            // 90° wrap at the ring: part a horizontal, part b vertical.
            let mut pos = vec![DVec3::new(-0.5, 0.0, 1.0), DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, 0.3)];
            b.fit(&pos);
            // Pull the lower end down 20 mm: part b stretches, webbing slides from a if μθ allows.
            pos[2].z -= 0.02;
            b.update(0.0, 1e-4, 0.0, &pos);
            let (ta, tb) = (b.parts[0].tension_n, b.parts[1].tension_n);
            let ratio = tb / ta;
            let expected = (mu * std::f64::consts::FRAC_PI_2).exp();
            assert!((ratio - expected).abs() < 0.01 * expected, "μ = {mu}: {tb} / {ta} = {ratio} vs {expected}");
            // Conservation of webbing: total stretch = ta·la/k + tb·lb/k.
            let l0 = b.parts[0].l0_m + b.parts[1].l0_m;
            assert!((l0 - 1.2).abs() < 1e-12, "webbing conserved: {l0}");
        }
    }

    /// A two-part linear belt (anchor, ring of friction `mu`, anchor), not yet fitted.
    fn two_part_belt(stiffness: f64, damping: f64, scale: f64, mu: f64) -> Belt {
        let anchor = |x: f64| BeltNodeDesc::Anchor(crate::scene::AnchorPoint::Vehicle((x, 0.0, 0.0)));
        let desc = BeltDesc {
            name: "b".into(),
            occupant: 0,
            path: vec![
                anchor(0.0),
                BeltNodeDesc::Ring { at: crate::scene::AnchorPoint::Vehicle((0.0, 0.0, 0.0)), friction: mu },
                anchor(1.0),
            ],
            part_names: Vec::new(),
            webbing: WebbingLaw::Linear { stiffness_n_per_strain: stiffness, damping_n_s_per_strain: damping },
            part_webbing: Vec::new(),
            stiffness_scale: scale,
            slack_mm: 0.0,
            retractor: None,
        };
        Belt::new(&desc, vec![NodeKind::Fixed, NodeKind::Ring(mu, None), NodeKind::Fixed])
    }

    /// The linear webbing's balances in closed form agree with the search they replace (to its
    /// 1e-12 tolerance, and a little rounding), over random belts, states and loads.
    #[test]
    fn linear_balances_in_closed_form_agree_with_the_search() {
        let mut next = crate::sim::test_uniform(0x9e37_79b9_7f4a_7c15);
        let dt = 1e-4;
        let (mut l0s, mut slips, mut spools) = (0, 0, 0);
        for _ in 0..3000 {
            let mut b = two_part_belt(2e4 + 3e5 * next(), 2000.0 * next(), 0.5 + next(), 0.3);
            for p in &mut b.parts {
                p.length_m = 0.2 + next();
                p.l0_m = p.length_m * (0.9 + 0.1 * next());
                p.strain_prev = (p.length_m - p.l0_m) / p.l0_m * (0.9 + 0.2 * next()) - 0.002 * next();
            }
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-10 * (1.0 + x.abs());
            // The L0 that gives a tension.
            let target = 1e4 * next();
            let len = b.parts[0].length_m;
            let searched = bisect(0.3 * len, len, |l0| b.tension_at(0, len, l0, dt) - target);
            let closed = b.l0_for(0, target, dt);
            assert!(close(closed, searched), "L0 {closed} vs {searched}");
            l0s += 1;
            // The ring's slip from part b into part a.
            let (la, lb, l0a, l0b) = (b.parts[0].length_m, b.parts[1].length_m, b.parts[0].l0_m, b.parts[1].l0_m);
            let e = 1.0 + next();
            let (ta, tb) = (b.tension_at(0, la, l0a, dt), b.tension_at(1, lb, l0b, dt));
            if ta > e * tb * (1.0 + 1e-12) {
                let hi = (l0b - 0.3 * lb).max(0.0);
                let law = |k| b.linear_branch(k, dt).unwrap_or_else(|| panic!("linear"));
                if let Some(d) = slip_linear((law(0), la, l0a), (law(1), lb, l0b), e, hi) {
                    let searched =
                        bisect(0.0, hi, |d| b.tension_at(0, la, l0a + d, dt) - e * b.tension_at(1, lb, l0b - d, dt));
                    assert!((d - searched).abs() <= 1e-10 * (1.0 + l0a.max(l0b)), "slip {d} vs {searched}");
                    slips += 1;
                }
            }
            // The spool's balance against the webbing.
            let (k_spool, l0_zero) = (1e5 + 1e6 * next(), l0a);
            let t_zero = b.tension_at(0, la, l0_zero, dt);
            if let Some(v) = b.spool_balance_linear(0, la, l0_zero, t_zero, k_spool, dt) {
                let searched =
                    bisect(0.0, t_zero / k_spool + 1e-9, |v| b.tension_at(0, la, l0_zero + v, dt) - k_spool * v);
                assert!(close(v, searched), "spool {v} vs {searched}");
                spools += 1;
            }
        }
        // The closed forms are what most states get (the rest keep the search).
        assert!(l0s == 3000 && slips > 900 && spools > 1000, "{l0s} {slips} {spools}");
    }
}
