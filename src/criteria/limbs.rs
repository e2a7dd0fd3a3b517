//! Lower-extremity and thorax criteria: force-versus-cumulative-duration checks (UN R94), tibia
//! index, Viscous Criterion, BrIC.

use super::clip::Exceedance;

/// Result of a force-versus-cumulative-duration check.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DurationCheck {
    /// Smallest margin limit(d) − level(d) over the curve's durations (negative: fails).
    pub margin: f64,
    /// Duration where the margin is smallest, s.
    pub at_duration_s: f64,
    /// Level exceeded for that cumulative duration.
    pub level: f64,
}

/// Checks the exceedance levels of `x` (loading direction positive) against a limit curve of (duration s, level) points, linear
/// between points and flat after the last; durations are sampled every 0.1 ms to the curve end.
pub fn duration_check(x: &[f64], dt_s: f64, curve: &[(f64, f64)]) -> DurationCheck {
    let limit_at = |d: f64| -> f64 {
        let k = curve.partition_point(|p| p.0 <= d);
        if k == 0 {
            return curve.first().map_or(f64::INFINITY, |p| p.1);
        }
        if k >= curve.len() {
            return curve.last().map_or(f64::INFINITY, |p| p.1);
        }
        let (d0, l0) = curve[k - 1];
        let (d1, l1) = curve[k];
        l0 + (l1 - l0) * (d - d0) / (d1 - d0)
    };
    let end = curve.last().map_or(0.0, |p| p.0).max(1e-4);
    let steps = (end / 1e-4).round() as usize;
    let mut out = DurationCheck { margin: f64::INFINITY, at_duration_s: 0.0, level: 0.0 };
    let exceedance = Exceedance::down_to(x, dt_s, steps as f64 * 1e-4);
    let levels = exceedance.levels_for((0..=steps).map(|s| s as f64 * 1e-4));
    for (s, level) in levels.into_iter().enumerate() {
        let d = s as f64 * 1e-4;
        let m = limit_at(d) - level;
        if m < out.margin {
            out = DurationCheck { margin: m, at_duration_s: d, level };
        }
    }
    out
}

/// Tibia index TI = |M_R / (M_R)c| + |Fz / (Fz)c|, M_R = √(Mx² + My²); the maximum over time.
pub fn tibia_index(mx_nm: &[f64], my_nm: &[f64], fz_n: &[f64], mrc_nm: f64, fzc_n: f64) -> f64 {
    mx_nm
        .iter()
        .zip(my_nm)
        .zip(fz_n)
        .map(|((&mx, &my), &fz)| (mx.hypot(my) / mrc_nm).abs() + (fz / fzc_n).abs())
        .fold(0.0, f64::max)
}

/// Viscous Criterion series SF · V(t) · D(t) / D_const with V the five-point derivative of the
/// deflection D (m), m/s; zero at the two samples at each end.
pub fn viscous_criterion_series(d_m: &[f64], dt_s: f64, scale: f64, d_const_m: f64) -> Vec<f64> {
    let n = d_m.len();
    (0..n)
        .map(|t| {
            if t < 2 || t + 2 >= n {
                return 0.0;
            }
            let v = (8.0 * (d_m[t + 1] - d_m[t - 1]) - (d_m[t + 2] - d_m[t - 2])) / (12.0 * dt_s);
            scale * v * d_m[t] / d_const_m
        })
        .collect()
}

/// Viscous Criterion: the maximum of [`viscous_criterion_series`], m/s.
pub fn viscous_criterion(d_m: &[f64], dt_s: f64, scale: f64, d_const_m: f64) -> f64 {
    viscous_criterion_series(d_m, dt_s, scale, d_const_m).into_iter().fold(0.0, f64::max)
}

/// BrIC = √Σ (max|ω_i| / ω_ic)² from head angular velocity components (rad/s).
pub fn bric(wx: &[f64], wy: &[f64], wz: &[f64], critical: [f64; 3]) -> f64 {
    let peak = |w: &[f64]| w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    ((peak(wx) / critical[0]).powi(2) + (peak(wy) / critical[1]).powi(2) + (peak(wz) / critical[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tibia_index_and_vc_vectors() {
        let ti = tibia_index(&[150.0], &[100.0], &[-10_000.0], 225.0, 35_900.0);
        assert!((ti - 1.07979).abs() < 1e-5, "{ti}");
        // Deflection rising at 2 m/s to 50 mm (50M: SF 1.3, D_const 0.229 m) → 0.567686 m/s.
        let dt = 1e-4;
        let d: Vec<f64> = (0..=300).map(|i| 2.0 * i as f64 * dt).collect();
        let vc = viscous_criterion_series(&d, dt, 1.3, 0.229);
        assert!((vc[250] - 0.567686).abs() < 1e-6, "{}", vc[250]);
        assert!((vc[125] - 0.283843).abs() < 1e-6, "{}", vc[125]);
        assert!((viscous_criterion(&d, dt, 1.3, 0.229) - vc[298]).abs() < 1e-12);
        assert!((bric(&[66.3], &[0.0], &[0.0], [66.3, 53.8, 41.5]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn r94_femur_curve() {
        let curve = [(0.0, 9070.0), (0.010, 7580.0)];
        // 8 kN held for 20 ms exceeds 7.58 kN beyond 10 ms: fails by 420 N.
        let x = vec![8000.0; 201];
        let c = duration_check(&x, 1e-4, &curve);
        assert!((c.margin + 420.0).abs() < 1e-6, "{c:?}");
        // 8.5 kN for 2 ms passes (the limit at 2 ms is 8.772 kN); 9 kN for 2 ms fails.
        let block = |level: f64| {
            let mut y = vec![0.0; 300];
            for v in y.iter_mut().skip(100).take(21) {
                *v = level;
            }
            y
        };
        assert!(duration_check(&block(8500.0), 1e-4, &curve).margin > 0.0);
        let c = duration_check(&block(9000.0), 1e-4, &curve);
        assert!((c.margin - (8772.0 - 9000.0)).abs() < 1.0, "{c:?}");
    }
}
