//! Neck criteria: Nij (four quadrant-constrained modes), Nkm, NIC.

/// Nij intercepts of one dummy (FMVSS 208).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NijIntercepts {
    /// Tension intercept, N.
    pub fz_tension_n: f64,
    /// Compression intercept, N.
    pub fz_compression_n: f64,
    /// Flexion intercept, N·m.
    pub my_flexion_nm: f64,
    /// Extension intercept, N·m.
    pub my_extension_nm: f64,
    /// Load cell to occipital condyle distance for MOCy = My − d·Fx, m.
    pub condyle_offset_m: f64,
}

/// Peak of each Nij mode and the overall maximum.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Nij {
    /// Tension–extension.
    pub nte: f64,
    /// Tension–flexion.
    pub ntf: f64,
    /// Compression–extension.
    pub nce: f64,
    /// Compression–flexion.
    pub ncf: f64,
    /// Maximum over modes and time.
    pub max: f64,
    /// Time of the maximum, s.
    pub t_s: f64,
    /// Mode of the maximum.
    pub mode: &'static str,
}

/// Nij over time from Fz (tension positive, N), Fx (N) and My (flexion positive, N·m) at the load
/// cell; each sample is scored only in the mode of its own sign quadrant.
pub fn nij(fz_n: &[f64], fx_n: &[f64], my_nm: &[f64], c: &NijIntercepts, dt_s: f64, t0_s: f64) -> Nij {
    let mut out = Nij { nte: 0.0, ntf: 0.0, nce: 0.0, ncf: 0.0, max: 0.0, t_s: t0_s, mode: "NTE" };
    for (k, ((&fz, &fx), &my)) in fz_n.iter().zip(fx_n).zip(my_nm).enumerate() {
        let moc = my - c.condyle_offset_m * fx;
        let tension = fz >= 0.0;
        let flexion = moc >= 0.0;
        let fzc = if tension { c.fz_tension_n } else { c.fz_compression_n };
        let myc = if flexion { c.my_flexion_nm } else { c.my_extension_nm };
        let v = fz.abs() / fzc + moc.abs() / myc;
        let (slot, mode) = match (tension, flexion) {
            (true, false) => (&mut out.nte, "NTE"),
            (true, true) => (&mut out.ntf, "NTF"),
            (false, false) => (&mut out.nce, "NCE"),
            (false, true) => (&mut out.ncf, "NCF"),
        };
        *slot = slot.max(v);
        if v > out.max {
            out.max = v;
            out.t_s = t0_s + k as f64 * dt_s;
            out.mode = mode;
        }
    }
    out
}

/// Nij at each sample (the mode of its own sign quadrant), as [`nij`] scores it.
pub fn nij_series(fz_n: &[f64], fx_n: &[f64], my_nm: &[f64], c: &NijIntercepts) -> Vec<f64> {
    fz_n.iter()
        .zip(fx_n)
        .zip(my_nm)
        .map(|((&fz, &fx), &my)| {
            let moc = my - c.condyle_offset_m * fx;
            let fzc = if fz >= 0.0 { c.fz_tension_n } else { c.fz_compression_n };
            let myc = if moc >= 0.0 { c.my_flexion_nm } else { c.my_extension_nm };
            fz.abs() / fzc + moc.abs() / myc
        })
        .collect()
}

/// The two largest distinct peaks of a history, in time order: the highest local maximum, and
/// the highest other local maximum at least `min_separation_s` from it with a dip between them
/// below `dip_ratio` × the lower of the two (one entry when there is no such second peak).
/// Returns (time, value) pairs.
pub fn distinct_peaks(series: &[f64], dt_s: f64, t0_s: f64, min_separation_s: f64, dip_ratio: f64) -> Vec<(f64, f64)> {
    let n = series.len();
    let mut maxima: Vec<usize> = (0..n)
        .filter(|&k| {
            let left = k == 0 || series[k] >= series[k - 1];
            let right = k + 1 == n || series[k] > series[k + 1];
            left && right
        })
        .collect();
    maxima.sort_by(|&a, &b| series[b].total_cmp(&series[a]).then(a.cmp(&b)));
    let Some(&first) = maxima.first() else { return Vec::new() };
    let time = |k: usize| t0_s + k as f64 * dt_s;
    let mut out = vec![first];
    for &k in &maxima[1..] {
        if (k.abs_diff(first) as f64) * dt_s < min_separation_s {
            continue;
        }
        let (lo, hi) = (k.min(first), k.max(first));
        let dip = series[lo..=hi].iter().copied().fold(f64::INFINITY, f64::min);
        if dip < dip_ratio * series[k].min(series[first]) {
            out.push(k);
            break;
        }
    }
    out.sort_unstable();
    out.into_iter().map(|k| (time(k), series[k])).collect()
}

/// Nkm (Schmitt et al. 2001): Fx/Fint + My/Mint in four shear/moment modes; returns (max, time, mode).
///
/// Fx positive is anterior shear, My positive flexion; intercepts 845 N shear, 88.1 N·m flexion,
/// 47.5 N·m extension ([GK], see `assets/criteria/limits.csv`).
pub fn nkm(
    fx_n: &[f64],
    my_nm: &[f64],
    fint_n: f64,
    mint_flex_nm: f64,
    mint_ext_nm: f64,
    dt_s: f64,
    t0_s: f64,
) -> (f64, f64, &'static str) {
    let mut best = (0.0, t0_s, "NFA");
    for (k, (&fx, &my)) in fx_n.iter().zip(my_nm).enumerate() {
        let flexion = my >= 0.0;
        let v = fx.abs() / fint_n + my.abs() / if flexion { mint_flex_nm } else { mint_ext_nm };
        if v > best.0 {
            let mode = match (flexion, fx >= 0.0) {
                (true, true) => "NFA",
                (true, false) => "NFP",
                (false, true) => "NEA",
                (false, false) => "NEP",
            };
            best = (v, t0_s + k as f64 * dt_s, mode);
        }
    }
    best
}

/// NIC(t) = 0.2 a_rel + v_rel², a_rel = a_x(T1) − a_x(head) (m/s², CFC 60), v_rel = ∫ a_rel from
/// the first sample; returns (max over the first `until` samples, its time).
pub fn nic(t1_ax: &[f64], head_ax: &[f64], dt_s: f64, t0_s: f64, until: usize) -> (f64, f64) {
    let mut v = 0.0;
    let mut prev = None;
    let mut best = (f64::NEG_INFINITY, t0_s);
    for (k, (&a1, &ah)) in t1_ax.iter().zip(head_ax).enumerate().take(until.max(1)) {
        let a = a1 - ah;
        if let Some(p) = prev {
            v += 0.5 * (p + a) * dt_s;
        }
        prev = Some(a);
        let n = 0.2 * a + v * v;
        if n > best.0 {
            best = (n, t0_s + k as f64 * dt_s);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const H50: NijIntercepts = NijIntercepts {
        fz_tension_n: 6806.0,
        fz_compression_n: 6160.0,
        my_flexion_nm: 310.0,
        my_extension_nm: 135.0,
        condyle_offset_m: 0.01778,
    };
    const F05: NijIntercepts = NijIntercepts {
        fz_tension_n: 4287.0,
        fz_compression_n: 3880.0,
        my_flexion_nm: 155.0,
        my_extension_nm: 67.0,
        condyle_offset_m: 0.01778,
    };

    #[test]
    fn two_distinct_peaks_in_time_order() {
        // Peaks 0.5 at 10 ms and 0.8 at 40 ms, a dip to 0.1 between, a ripple beside the first.
        let s: Vec<f64> = (0..60)
            .map(|k| {
                let t = k as f64;
                0.5 * (-(t - 10.0).powi(2) / 8.0).exp() + 0.8 * (-(t - 40.0).powi(2) / 8.0).exp() + 0.1
            })
            .collect();
        let p = distinct_peaks(&s, 1e-3, 0.0, 0.01, 0.75);
        // The series scores each sample as `nij` does.
        let (fz, fx, my) = ([3403.0, -1000.0, 500.0], [0.0, 200.0, -100.0], [155.0, -30.0, 20.0]);
        let max = nij_series(&fz, &fx, &my, &H50).into_iter().fold(0.0, f64::max);
        assert_eq!(max, nij(&fz, &fx, &my, &H50, 1e-4, 0.0).max);
        assert_eq!(p.len(), 2);
        assert!((p[0].0 - 0.010).abs() < 1e-12 && (p[1].0 - 0.040).abs() < 1e-12, "{p:?}");
        assert!(p[1].1 > p[0].1);
        // One hump only: one peak.
        let one: Vec<f64> = (0..60).map(|k| (-(k as f64 - 30.0).powi(2) / 50.0).exp()).collect();
        assert_eq!(distinct_peaks(&one, 1e-3, 0.0, 0.01, 0.75).len(), 1);
    }

    #[test]
    fn nij_vectors() {
        let n = nij(&[3403.0], &[0.0], &[155.0], &H50, 1e-4, 0.0);
        assert!((n.ntf - 1.0).abs() < 1e-3 && n.mode == "NTF" && n.nte == 0.0);
        // Fx = 1000 N, My = 172.78 N·m → MOCy = 155.00 N·m.
        let n = nij(&[0.0], &[1000.0], &[172.78], &H50, 1e-4, 0.0);
        assert!((n.max - 155.0 / 310.0).abs() < 1e-4);
        let n = nij(&[-3080.0], &[0.0], &[-67.5], &H50, 1e-4, 0.0);
        assert!((n.nce - 1.0).abs() < 1e-3 && n.mode == "NCE");
        let n = nij(&[2143.5], &[0.0], &[-33.5], &F05, 1e-4, 0.0);
        assert!((n.nte - 1.0).abs() < 1e-3 && n.mode == "NTE");
        // Each mode counted once: a series visiting all four quadrants.
        let n = nij(&[100.0, 100.0, -100.0, -100.0], &[0.0; 4], &[10.0, -10.0, 10.0, -10.0], &H50, 1e-4, 0.0);
        assert!(n.ntf > 0.0 && n.nte > 0.0 && n.ncf > 0.0 && n.nce > 0.0);
        assert!((n.max - n.nte.max(n.ntf).max(n.nce).max(n.ncf)).abs() < 1e-15);
    }

    #[test]
    fn nkm_and_nic_vectors() {
        let (v, _, mode) = nkm(&[422.5], &[44.05], 845.0, 88.1, 47.5, 1e-4, 0.0);
        assert!((v - 1.0).abs() < 1e-3 && mode == "NFA");
        // Constant a_rel = 50 m/s² from t = 0: NIC(0.1 s) = 10 + 25 = 35 m²/s².
        let n = 1001;
        let (v, t) = nic(&vec![50.0; n], &vec![0.0; n], 1e-4, 0.0, n);
        assert!((v - 35.0).abs() < 1e-9 && (t - 0.1).abs() < 1e-9, "{v} at {t}");
    }
}
