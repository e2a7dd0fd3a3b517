//! Head Injury Criterion by exact search over every pair of samples whose window is at most W.
//!
//! HIC = max (t2 − t1) [ (1/(t2 − t1)) ∫ a dt ]^2.5 with a the resultant in g and t in s; the
//! integral is the trapezoid rule of the samples. Start times are pruned with an exact upper
//! bound (see `hic`), so the result equals the exhaustive search.

/// Ends per block of the pruned row search.
const BLOCK: usize = 16;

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
    // Sliding maximum of a over [i, i + m] for the pruning bound.
    let window_max = forward_window_max(a_g, m);
    // Upper bound of HIC over the windows starting at i: with I ≤ Δ·a_max, HIC = I^2.5/Δ^1.5 ≤
    // I·a_max^1.5 ≤ I_max·a_max^1.5, I_max the largest integral from i within W (sliding max of
    // the cumulative integral). Starts are visited by decreasing bound, so the search can stop
    // at the first start whose bound cannot beat the best found: the result stays exact.
    // A resultant is never negative, so its integral only grows and the largest within W is at
    // the window's end: the same values the sliding maximum gives.
    let cum_max = if cum.windows(2).all(|w| w[0] <= w[1]) {
        (0..n).map(|i| cum[(i + m).min(n - 1)]).collect()
    } else {
        forward_window_max(&cum, m)
    };
    // The sliding maximum holds its value for long runs: a^1.5 is taken once per run.
    let mut last_pow = (f64::NAN, f64::NAN);
    let bound_sq: Vec<f64> = (0..n)
        .map(|i| {
            let amax = window_max[i].max(0.0);
            if amax.to_bits() != last_pow.0.to_bits() {
                last_pow = (amax, amax.powf(1.5));
            }
            let imax = (cum_max[i] - cum[i]).max(0.0);
            (imax * last_pow.1).powi(2)
        })
        .collect();
    // Compare HIC² = I⁵ / Δ³ to avoid roots; 1/Δ³ is tabulated so the inner loop only multiplies.
    let inv_d3: Vec<f64> = (1..=m).map(|k| 1.0 / (k as f64 * dt_s).powi(3)).collect();
    let hic_sq = |integral: f64, inv: f64| {
        let x = integral.max(0.0);
        let x2 = x * x;
        x2 * x2 * x * inv
    };
    let mut best_sq = 0.0f64;
    let mut best_ij = (0, 0);
    // Ends come in blocks of BLOCK samples with the largest cumulative integral of each: a block
    // whose HIC² at its largest integral and its shortest window cannot beat what is known is
    // skipped (both are monotone in floating point too, so the bound is exact).
    let block_max: Vec<f64> = cum.chunks(BLOCK).map(|b| b.iter().copied().fold(f64::NEG_INFINITY, f64::max)).collect();
    let mut visit = |i: usize, best_sq: &mut f64| {
        let ci = cum[i];
        let end = (i + m).min(n - 1);
        // The row's largest HIC² and its first end, as a scan of every end would find them.
        let (mut row_max, mut row_end) = (0.0f64, i + 1);
        let mut j0 = i + 1;
        while j0 <= end {
            let j1 = ((j0 / BLOCK + 1) * BLOCK).min(end + 1);
            let whole = j0 % BLOCK == 0 && j1 - j0 == BLOCK;
            if whole && hic_sq(block_max[j0 / BLOCK] - ci, inv_d3[j0 - i - 1]) <= best_sq.max(row_max) {
                j0 = j1;
                continue;
            }
            for (j, (&cj, &inv)) in cum[j0..j1].iter().zip(&inv_d3[j0 - i - 1..]).enumerate() {
                let v = hic_sq(cj - ci, inv);
                if v > row_max {
                    (row_max, row_end) = (v, j0 + j);
                }
            }
            j0 = j1;
        }
        if row_max > *best_sq {
            *best_sq = row_max;
            best_ij = (i, row_end);
        }
    };
    // The start of the largest bound (the earliest of equals) comes first; only the starts whose
    // bound beats what it found can win, and only those are sorted (by bound down, then start up).
    let first = (0..n - 1).fold(0, |b, i| if bound_sq[i] > bound_sq[b] { i } else { b });
    visit(first, &mut best_sq);
    let mut order: Vec<usize> = (0..n - 1).filter(|&i| i != first && bound_sq[i] > best_sq).collect();
    order.sort_unstable_by(|&x, &y| bound_sq[y].total_cmp(&bound_sq[x]).then(x.cmp(&y)));
    for i in order {
        if bound_sq[i] <= best_sq {
            break; // starts are sorted by bound: no later start can win
        }
        visit(i, &mut best_sq);
    }
    if best_sq > 0.0 {
        best =
            Hic { value: best_sq.sqrt(), t1_s: t0_s + best_ij.0 as f64 * dt_s, t2_s: t0_s + best_ij.1 as f64 * dt_s };
    }
    best
}

/// out[j] = max of x[j..=j + m] (clipped at the end), by a monotone deque in O(n).
fn forward_window_max(x: &[f64], m: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = vec![0.0; n];
    let mut dq: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    for j in (0..n).rev() {
        while dq.back().is_some_and(|&k| x[k] <= x[j]) {
            dq.pop_back();
        }
        dq.push_back(j);
        while dq.front().is_some_and(|&k| k > j + m) {
            dq.pop_front();
        }
        out[j] = dq.front().map_or(0.0, |&k| x[k]);
    }
    out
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
