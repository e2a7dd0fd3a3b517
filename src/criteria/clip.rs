//! Exceedance levels: the 3 ms clip (cumulative, the regulatory definition, and continuous) and
//! the level exceeded for a cumulative duration, used by force-versus-duration limit curves.

/// Total time the piecewise-linear signal spends at or above `level`.
pub fn time_above_s(x: &[f64], dt_s: f64, level: f64) -> f64 {
    let mut t = 0.0;
    for w in x.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        if lo >= level {
            t += dt_s;
        } else if hi > level {
            t += dt_s * (hi - level) / (hi - lo);
        }
    }
    t
}

/// T(L), the time the piecewise-linear signal spends at or above level L, tabulated at its
/// breakpoints (the sample values) by one sorted sweep; T is continuous and non-increasing in L
/// except for steps at flat segments.
pub struct Exceedance {
    /// (level, time above) from the highest level down, time non-decreasing.
    points: Vec<(f64, f64)>,
}

impl Exceedance {
    /// Tabulates T(L) for `x` sampled every `dt_s`.
    pub fn new(x: &[f64], dt_s: f64) -> Self {
        Self::down_to(x, dt_s, f64::INFINITY)
    }

    /// Tabulates T(L) from the highest level down until T reaches `duration_s` (every level if it
    /// never does): [`Exceedance::level_for`] then answers every duration up to `duration_s`
    /// exactly as the whole table would, and only the samples that high are sorted.
    pub fn down_to(x: &[f64], dt_s: f64, duration_s: f64) -> Self {
        // Sweep L downward through the sample values. At a sample that tops a sloped segment the
        // segment's rate dT/dL = dt/(hi − lo) starts, at one that bottoms it the rate stops; a flat
        // segment adds dt at its level (booked on its left sample). Samples are visited in a
        // total order (level down, then index up), so equal levels always sum in the same order.
        let n = x.len();
        let key = |v: f64| {
            let b = v.to_bits();
            !(if b >> 63 == 1 { !b } else { b | (1 << 63) })
        };
        let mut order: Vec<(u64, u32)> = x.iter().enumerate().map(|(i, &v)| (key(v), i as u32)).collect();
        // A first guess of how many of the highest samples reach `duration_s`: each carries at
        // most 2·dt of time above its level, and about one dt where the signal is smooth.
        let guess = if duration_s.is_finite() { (duration_s / dt_s * 1.25) as usize + 8 } else { n };
        let mut sorted = guess.min(n);
        if sorted < n {
            order.select_nth_unstable(sorted);
        }
        order[..sorted].sort_unstable();
        let mut points = Vec::with_capacity(sorted + 1);
        let (mut t, mut slope) = (0.0, 0.0);
        let mut level = order.first().map_or(0.0, |&(_, i)| x[i as usize]);
        points.push((level, 0.0));
        let mut k = 0;
        while k < n {
            if k == sorted {
                // The guess fell short: the rest, all lower, in order.
                order[sorted..].sort_unstable();
                sorted = n;
            }
            let i = order[k].1 as usize;
            k += 1;
            let l = x[i];
            t += slope * (level - l);
            level = l;
            for (a, b) in [(i.wrapping_sub(1), i), (i, i + 1)] {
                if a >= n || b >= n {
                    continue;
                }
                let (xa, xb) = (x[a], x[b]);
                let other = if a == i { xb } else { xa };
                if xa == xb {
                    if a == i {
                        t += dt_s;
                    }
                } else if other < l {
                    slope += dt_s / (l - other);
                } else {
                    slope -= dt_s / (other - l);
                }
            }
            points.push((l, t));
            if t >= duration_s {
                break;
            }
        }
        Self { points }
    }

    /// [`Exceedance::level_for`] of every duration of an ascending list, in one walk when the
    /// table's times are non-decreasing (the same answers; a table whose rounding breaks that
    /// is searched per duration).
    pub fn levels_for(&self, ascending_s: impl Iterator<Item = f64>) -> Vec<f64> {
        let p = &self.points;
        if !p.windows(2).all(|w| w[0].1 <= w[1].1) {
            return ascending_s.map(|d| self.level_for(d)).collect();
        }
        let mut k = 0;
        ascending_s
            .map(|d| {
                while k < p.len() && p[k].1 < d {
                    k += 1;
                }
                self.level_at(k, d)
            })
            .collect()
    }

    /// Largest level L with T(L) ≥ `duration_s` (the lowest sample value if never reached).
    pub fn level_for(&self, duration_s: f64) -> f64 {
        self.level_at(self.points.partition_point(|q| q.1 < duration_s), duration_s)
    }

    /// The level for `duration_s` given k, the first table point whose time reaches it.
    fn level_at(&self, k: usize, duration_s: f64) -> f64 {
        let p = &self.points;
        if k == 0 {
            return p.first().map_or(0.0, |q| q.0);
        }
        if k >= p.len() {
            return p.last().map_or(0.0, |q| q.0);
        }
        let ((l0, t0), (l1, t1)) = (p[k - 1], p[k]);
        if t1 <= t0 { l1 } else { l0 + (l1 - l0) * (duration_s - t0) / (t1 - t0) }
    }
}

/// Largest level exceeded for a cumulative duration of at least `duration_s` (linear interpolation
/// between samples). For `duration_s` = 3 ms this is the cumulative 3 ms clip.
pub fn cumulative_level(x: &[f64], dt_s: f64, duration_s: f64) -> f64 {
    if x.len() < 2 {
        return x.first().copied().unwrap_or(0.0);
    }
    Exceedance::down_to(x, dt_s, duration_s).level_for(duration_s)
}

/// Continuous ("single peak") clip: the largest minimum over any window of `duration_s`.
pub fn continuous_level(x: &[f64], dt_s: f64, duration_s: f64) -> f64 {
    let k = ((duration_s / dt_s) - 1e-9).ceil().max(0.0) as usize;
    if x.len() <= k {
        return x.iter().copied().fold(f64::INFINITY, f64::min);
    }
    // The minimum of each window of k + 1 samples by a monotone deque of candidate indices, O(n).
    let mut candidates = std::collections::VecDeque::with_capacity(k + 1);
    let mut best = f64::NEG_INFINITY;
    for (j, &v) in x.iter().enumerate() {
        while candidates.back().is_some_and(|&b: &usize| x[b] >= v) {
            candidates.pop_back();
        }
        candidates.push_back(j);
        if candidates.front().is_some_and(|&f| f + k < j) {
            candidates.pop_front();
        }
        if j >= k {
            best = best.max(candidates.front().map_or(v, |&f| x[f]));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn reference_vectors() {
        let dt = 1e-4;
        let n = 301;
        let half_sine: Vec<f64> = (0..n).map(|i| 60.0 * (PI * i as f64 * dt / 0.02).sin().max(0.0)).collect();
        assert!((cumulative_level(&half_sine, dt, 0.003) - 58.3422).abs() < 1e-3);
        assert!((continuous_level(&half_sine, dt, 0.003) - 58.3422).abs() < 1e-3);
        let tri: Vec<f64> =
            (0..n).map(|i| (60.0 * (1.0 - (2.0 * i as f64 * dt / 0.02 - 1.0).abs())).max(0.0)).collect();
        assert!((cumulative_level(&tri, dt, 0.003) - 51.0).abs() < 1e-3);
        let rect = vec![45.0; 200];
        assert!((cumulative_level(&rect, dt, 0.003) - 45.0).abs() < 1e-9);
        // 40 g for 30 ms with two 70 g spikes of 2 ms (0–2 ms and 10–12 ms).
        let two: Vec<f64> = (0..=300)
            .map(|i| {
                let t = i as f64 * dt;
                if t <= 0.002 + 1e-12 || ((0.010 - 1e-12)..=(0.012 + 1e-12)).contains(&t) { 70.0 } else { 40.0 }
            })
            .collect();
        assert!((cumulative_level(&two, dt, 0.003) - 70.0).abs() < 1e-6, "{}", cumulative_level(&two, dt, 0.003));
        assert!((continuous_level(&two, dt, 0.003) - 40.0).abs() < 1e-9);
    }

    #[test]
    fn continuous_level_is_the_largest_window_minimum() {
        let dt = 1e-4;
        let x: Vec<f64> = (0..700).map(|i| 30.0 * (i as f64 * 0.021).sin() + 7.0 * (i as f64 * 0.37).cos()).collect();
        for d in [0.0, 0.0001, 0.00025, 0.003, 0.01] {
            let k = ((d / dt) - 1e-9f64).ceil().max(0.0) as usize;
            let direct =
                x.windows(k + 1).map(|w| w.iter().copied().fold(f64::INFINITY, f64::min)).fold(f64::MIN, f64::max);
            assert_eq!(continuous_level(&x, dt, d), direct, "d = {d}");
        }
    }

    #[test]
    fn sweep_agrees_with_direct_time_above() {
        let dt = 1e-4;
        let x: Vec<f64> = (0..800).map(|i| 30.0 * (i as f64 * 0.013).sin() + 10.0 * (i as f64 * 0.071).cos()).collect();
        let e = Exceedance::new(&x, dt);
        for d in [0.0005, 0.003, 0.007, 0.02] {
            let l = e.level_for(d);
            assert!((time_above_s(&x, dt, l) - d).abs() < 1e-9, "d = {d}: T({l}) = {}", time_above_s(&x, dt, l));
            // The table cut at d or later answers the same.
            for cut in [d, 0.02] {
                assert_eq!(Exceedance::down_to(&x, dt, cut).level_for(d).to_bits(), l.to_bits(), "d = {d}, cut {cut}");
            }
        }
        // Isolated peaks carry little time each, so the first guess of how many samples to sort
        // falls short and the sweep goes on through the rest: still the whole table's answers.
        let spiky: Vec<f64> = (0..900).map(|i| if i % 2 == 1 { 50.0 + 0.01 * i as f64 } else { 0.0 }).collect();
        let whole = Exceedance::new(&spiky, dt);
        for d in [0.0005, 0.003, 0.02] {
            assert_eq!(Exceedance::down_to(&spiky, dt, d).level_for(d).to_bits(), whole.level_for(d).to_bits());
        }
        // One walk over ascending durations answers as a search per duration.
        let durations: Vec<f64> = (0..=300).map(|s| s as f64 * 1e-4).collect();
        for table in [&whole, &e] {
            let walked = table.levels_for(durations.iter().copied());
            for (d, l) in durations.iter().zip(walked) {
                assert_eq!(l.to_bits(), table.level_for(*d).to_bits(), "d = {d}");
            }
        }
    }
}
