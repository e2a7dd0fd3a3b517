//! Head Injury Criterion by exact search over every pair of samples whose window is at most W.
//!
//! HIC = max (t2 − t1) [ (1/(t2 − t1)) ∫ a dt ]^2.5 with a the resultant in g and t in s; the
//! integral is the trapezoid rule of the samples. Windows are pruned with the exact upper bound
//! W · (max a in [t1, t1 + W])^2.5, so the search stays exhaustive.

/// A HIC result.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Hic {
    /// The value.
    pub value: f64,
    /// Window start, s.
    pub t1_s: f64,
    /// Window end, s.
    pub t2_s: f64,
}

/// HIC over windows up to `max_window_s` of the resultant `a_g` (g) sampled every `dt_s` from `t0_s`.
pub fn hic(a_g: &[f64], dt_s: f64, t0_s: f64, max_window_s: f64) -> Hic {
    let n = a_g.len();
    let mut best = Hic { value: 0.0, t1_s: t0_s, t2_s: t0_s };
    if n < 2 {
        return best;
    }
    let m = ((max_window_s / dt_s) * (1.0 + 1e-9)).floor() as usize;
    // Cumulative trapezoid integral.
    let mut cum = Vec::with_capacity(n);
    cum.push(0.0);
    for i in 1..n {
        cum.push(cum[i - 1] + 0.5 * (a_g[i - 1] + a_g[i]) * dt_s);
    }
    // Sliding maximum of a over [i, i + m] (monotone deque) for the pruning bound.
    let mut window_max = vec![0.0; n];
    let mut dq: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    for j in (0..n).rev() {
        while dq.back().is_some_and(|&k| a_g[k] <= a_g[j]) {
            dq.pop_back();
        }
        dq.push_back(j);
        while dq.front().is_some_and(|&k| k > j + m) {
            dq.pop_front();
        }
        window_max[j] = dq.front().map_or(0.0, |&k| a_g[k]);
    }
    // Start from the windows around the peak for a strong bound, then visit all starts.
    let w = m as f64 * dt_s;
    let mut order: Vec<usize> = (0..n - 1).collect();
    order.sort_by(|&x, &y| window_max[y].total_cmp(&window_max[x]));
    // Compare HIC² = I⁵ / Δ³ to avoid roots in the inner loop.
    let mut best_sq = 0.0f64;
    let mut best_ij = (0, 0);
    for &i in &order {
        let amax = window_max[i].max(0.0);
        let bound_sq = (w * amax.powf(2.5)).powi(2);
        if bound_sq <= best_sq {
            break; // starts are sorted by bound: no later start can win
        }
        let ci = cum[i];
        let end = (i + m).min(n - 1);
        for (step, &cj) in cum[i + 1..=end].iter().enumerate() {
            let integral = cj - ci;
            if integral <= 0.0 {
                continue;
            }
            let j = i + 1 + step;
            let d = (j - i) as f64 * dt_s;
            let i2 = integral * integral;
            let v = i2 * i2 * integral / (d * d * d);
            if v > best_sq {
                best_sq = v;
                best_ij = (i, j);
            }
        }
    }
    if best_sq > 0.0 {
        best =
            Hic { value: best_sq.sqrt(), t1_s: t0_s + best_ij.0 as f64 * dt_s, t2_s: t0_s + best_ij.1 as f64 * dt_s };
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn pulse(shape: &str, amp: f64, dur_s: f64, dt: f64, total_s: f64) -> Vec<f64> {
        let n = (total_s / dt).round() as usize + 1;
        (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                if t > dur_s + 1e-12 {
                    return 0.0;
                }
                match shape {
                    "halfsine" => amp * (PI * t / dur_s).sin(),
                    "triangle" => amp * (1.0 - (2.0 * t / dur_s - 1.0).abs()),
                    "haversine" => amp / 2.0 * (1.0 - (2.0 * PI * t / dur_s).cos()),
                    _ => amp,
                }
            })
            .collect()
    }

    #[test]
    fn every_reference_vector_at_10_khz() {
        let text = include_str!("../../assets/criteria/hic_test_vectors.csv");
        let mut count = 0;
        for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("shape")) {
            let f: Vec<&str> = line.split(',').collect();
            let num = |k: usize| f[k].parse::<f64>().unwrap_or(f64::NAN);
            let (shape, amp, dur, w, value) = (f[0], num(1), num(2) * 1e-3, num(3) * 1e-3, num(4));
            let dt = 1e-4;
            let a = pulse(shape, amp, dur, dt, dur + 0.02);
            let h = hic(&a, dt, 0.0, w);
            assert!((h.value - value).abs() < 1e-3 * value, "{line}: {h:?}");
            assert!(h.t2_s - h.t1_s <= w + 1e-12);
            if let (Ok(t1), Ok(t2)) = (f[6].parse::<f64>(), f[7].parse::<f64>()) {
                assert!((h.t1_s * 1e3 - t1).abs() <= 0.11 && (h.t2_s * 1e3 - t2).abs() <= 0.11, "{line}: {h:?}");
            }
            count += 1;
        }
        assert_eq!(count, 12, "all vectors of hic_test_vectors.csv");
    }

    #[test]
    fn pruned_search_equals_brute_force_on_a_noisy_two_peak_signal() {
        let dt = 1e-4;
        let a: Vec<f64> = (0..1500)
            .map(|i| {
                let t = i as f64 * dt;
                60.0 * (-((t - 0.04) / 0.008).powi(2)).exp()
                    + 45.0 * (-((t - 0.09) / 0.01).powi(2)).exp()
                    + 5.0 * (i as f64 * 1.7).sin()
            })
            .collect();
        let h = hic(&a, dt, 0.0, 0.015);
        let mut best = 0.0f64;
        for i in 0..a.len() {
            let mut s = 0.0;
            for j in i + 1..(i + 151).min(a.len()) {
                s += 0.5 * (a[j - 1] + a[j]) * dt;
                let d = (j - i) as f64 * dt;
                if s > 0.0 {
                    best = best.max(d * (s / d).powf(2.5));
                }
            }
        }
        assert!((h.value - best).abs() < 1e-9 * best, "{} vs {best}", h.value);
    }

    #[test]
    fn properties_time_shift_amplitude_scaling_and_bound() {
        let dt = 1e-4;
        for (k, dur) in [0.006, 0.012, 0.03].into_iter().enumerate() {
            let base = pulse("halfsine", 40.0 + 10.0 * k as f64, dur, dt, 0.06);
            let h = hic(&base, dt, 0.0, 0.015);
            // Time shift: prepend zeros.
            let mut shifted = vec![0.0; 137];
            shifted.extend_from_slice(&base);
            let hs = hic(&shifted, dt, 0.0, 0.015);
            assert!((hs.value - h.value).abs() < 1e-9 * h.value);
            assert!((hs.t1_s - h.t1_s - 137.0 * dt).abs() < 1e-12);
            // Amplitude: HIC scales as A^2.5.
            for s in [0.5, 2.0, 3.7] {
                let scaled: Vec<f64> = base.iter().map(|v| v * s).collect();
                let hv = hic(&scaled, dt, 0.0, 0.015).value;
                assert!((hv - h.value * s.powf(2.5)).abs() < 1e-9 * hv);
            }
            // Never above max(a)^2.5 · W.
            let amax = base.iter().copied().fold(0.0, f64::max);
            assert!(h.value <= amax.powf(2.5) * 0.015 + 1e-9);
        }
    }
}
