//! SAE J211-1 Appendix C channel-frequency-class filters: a two-pole Butterworth run forward and backward.
//!
//! End padding: each end is extended by 10 ms (or the whole record if shorter) of odd reflection,
//! x[−k] = 2·x[0] − x[k], and each pass starts in steady state at its first padded value, so a
//! constant or linear record passes unchanged and the ends carry no start-up transient.

use std::f64::consts::PI;

/// A channel frequency class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Cfc {
    /// CFC 60.
    C60,
    /// CFC 180.
    C180,
    /// CFC 600.
    C600,
    /// CFC 1000.
    C1000,
}

impl Cfc {
    /// The class number.
    pub fn value(self) -> f64 {
        match self {
            Self::C60 => 60.0,
            Self::C180 => 180.0,
            Self::C600 => 600.0,
            Self::C1000 => 1000.0,
        }
    }

    /// Lowest sample rate SeatLab filters this class at: 5 × CFC (5 kHz for CFC 1000). Below
    /// it the bilinear prewarp tan(ωd·T/2) of J211's design approaches its pole at ωd·T/2 = π/2
    /// (0.24 ms for CFC 1000) and then wraps, turning the filter into a much lower one.
    pub fn min_sample_rate_hz(self) -> f64 {
        5.0 * self.value()
    }

    /// Whether records sampled every `dt_s` can be filtered at this class.
    pub fn accepts_dt(self, dt_s: f64) -> bool {
        dt_s > 0.0 && dt_s * self.min_sample_rate_hz() <= 1.0 + 1e-9
    }

    /// ISO/TS 13499 filter-class letter of the code's last character.
    pub fn iso_letter(self) -> char {
        match self {
            Self::C1000 => 'A',
            Self::C600 => 'B',
            Self::C180 => 'C',
            Self::C60 => 'D',
        }
    }
}

/// Coefficients (a0, a1, a2, b1, b2) of J211 equation C1 for sample period `dt_s`;
/// y[i] = a0 x[i] + a1 x[i−1] + a2 x[i−2] + b1 y[i−1] + b2 y[i−2].
pub fn coefficients(cfc: Cfc, dt_s: f64) -> [f64; 5] {
    let wd = 2.0 * PI * cfc.value() * 2.0775;
    let wa = (wd * dt_s / 2.0).tan();
    let s2 = std::f64::consts::SQRT_2;
    let den = 1.0 + s2 * wa + wa * wa;
    let a0 = wa * wa / den;
    let b1 = -2.0 * (wa * wa - 1.0) / den;
    let b2 = (-1.0 + s2 * wa - wa * wa) / den;
    [a0, 2.0 * a0, a0, b1, b2]
}

/// One pass of equation C1 over `samples` for N records at once, starting in steady state at
/// `first`. The N recurrences are independent, so interleaving them hides the latency of each;
/// every lane does exactly the operations of a single-record pass, so its bits are the same.
fn pass<'a, const N: usize>(c: &[f64; 5], first: [f64; N], samples: impl Iterator<Item = &'a mut [f64; N]>) {
    let [a0, a1, a2, b1, b2] = *c;
    let (mut x1, mut x2, mut y1, mut y2) = (first, first, first, first);
    for v in samples {
        let x0 = *v;
        let mut y0 = [0.0; N];
        for l in 0..N {
            y0[l] = a0 * x0[l] + a1 * x1[l] + a2 * x2[l] + b1 * y1[l] + b2 * y2[l];
        }
        x2 = x1;
        x1 = x0;
        y2 = y1;
        y1 = y0;
        *v = y0;
    }
}

/// Zero-phase CFC filter of a uniformly sampled record (see the module note on end padding).
pub fn cfc_filter(x: &[f64], dt_s: f64, cfc: Cfc) -> Vec<f64> {
    let [y] = cfc_filter_lanes([x], dt_s, cfc);
    y
}

/// [`cfc_filter`] of every record, four at a time (each result equals its own `cfc_filter`).
pub fn cfc_filter_all(xs: &[&[f64]], dt_s: f64, cfc: Cfc) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(xs.len());
    let mut chunks = xs.chunks_exact(4);
    for c in chunks.by_ref() {
        out.extend(cfc_filter_lanes([c[0], c[1], c[2], c[3]], dt_s, cfc));
    }
    match *chunks.remainder() {
        [a, b, c] => out.extend(cfc_filter_lanes([a, b, c], dt_s, cfc)),
        [a, b] => out.extend(cfc_filter_lanes([a, b], dt_s, cfc)),
        [a] => out.extend(cfc_filter_lanes([a], dt_s, cfc)),
        _ => {}
    }
    out
}

/// [`cfc_filter`] of N records in one interleaved forward and backward sweep; records of
/// different lengths are filtered one by one.
fn cfc_filter_lanes<const N: usize>(xs: [&[f64]; N], dt_s: f64, cfc: Cfc) -> [Vec<f64>; N] {
    let n = xs.first().map_or(0, |x| x.len());
    if N > 1 && xs.iter().any(|x| x.len() != n) {
        return xs.map(|x| cfc_filter(x, dt_s, cfc));
    }
    if n < 2 {
        return xs.map(<[f64]>::to_vec);
    }
    let pad = ((0.010 / dt_s).round() as usize).clamp(1, n - 1);
    let lanes = |k: usize| -> [f64; N] { std::array::from_fn(|l| xs[l][k]) };
    let mut buf: Vec<[f64; N]> = Vec::with_capacity(n + 2 * pad);
    let (first, last) = (lanes(0), lanes(n - 1));
    buf.extend((1..=pad).rev().map(|k| {
        let v = lanes(k);
        std::array::from_fn(|l| 2.0 * first[l] - v[l])
    }));
    buf.extend((0..n).map(lanes));
    buf.extend((1..=pad).map(|k| {
        let v = lanes(n - 1 - k);
        std::array::from_fn(|l| 2.0 * last[l] - v[l])
    }));
    let c = coefficients(cfc, dt_s);
    let start = buf[0];
    pass(&c, start, buf.iter_mut());
    let end = buf[buf.len() - 1];
    pass(&c, end, buf.iter_mut().rev());
    std::array::from_fn(|l| buf[pad..pad + n].iter().map(|v| v[l]).collect())
}

/// Gain |H(f)|² of the forward–backward filter at frequency `f_hz` (for tests and docs).
pub fn gain_db(cfc: Cfc, dt_s: f64, f_hz: f64) -> f64 {
    let [a0, a1, a2, b1, b2] = coefficients(cfc, dt_s);
    let w = 2.0 * PI * f_hz * dt_s;
    let (c1, s1, c2, s2) = (w.cos(), w.sin(), (2.0 * w).cos(), (2.0 * w).sin());
    let num = (a0 + a1 * c1 + a2 * c2).powi(2) + (a1 * s1 + a2 * s2).powi(2);
    let den = (1.0 - b1 * c1 - b2 * c2).powi(2) + (b1 * s1 + b2 * s2).powi(2);
    10.0 * (num / den).log10() * 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `cfc_coefficients_J211.csv`: fs, CFC, a0, b1, b2, gain at CFC, gain at CFC/0.6.
    const TABLE: [(f64, Cfc, f64, f64, f64, f64, f64); 8] = [
        (10000.0, Cfc::C1000, 0.219231417219, 0.311896544996, -0.188822213872, -0.278995982132, -2.44700315384),
        (10000.0, Cfc::C600, 0.0971846252794, 0.945574009062, -0.334312510179, -0.386873530332, -2.81875253819),
        (10000.0, Cfc::C180, 0.0117962710998, 1.67011746327, -0.717302547667, -0.447959143889, -2.99360342443),
        (10000.0, Cfc::C60, 0.00145236747355, 1.88934322422, -0.895152694116, -0.453503573221, -3.00848382028),
        (20000.0, Cfc::C1000, 0.0718930970684, 1.11158617616, -0.39915856443, -0.406968853826, -2.87861617334),
        (50000.0, Cfc::C60, 6.06668952174e-05, 1.97784867665, -0.978091344234, -0.454170733379, -3.01026419154),
        (50000.0, Cfc::C1000, 0.0143274273742, 1.63400508197, -0.69131479147, -0.446500586267, -2.98966354243),
        (100000.0, Cfc::C180, 0.000135753594859, 1.96677466082, -0.967317675201, -0.454135975817, -3.01017149175),
    ];

    #[test]
    fn coarse_sampling_is_refused_before_the_prewarp_wraps() {
        assert!(Cfc::C1000.accepts_dt(1e-4) && Cfc::C1000.accepts_dt(2e-4));
        assert!(!Cfc::C1000.accepts_dt(2.5e-4) && Cfc::C60.accepts_dt(1e-3));
        // At the limit the prewarp is still well below its pole.
        let wd = 2.0 * PI * 1000.0 * 2.0775;
        assert!(wd * 2e-4 / 2.0 < 0.85 * PI / 2.0);
    }

    #[test]
    fn coefficients_and_gains_match_reference_table() {
        for (fs, cfc, a0, b1, b2, g_cfc, g_3db) in TABLE {
            let c = coefficients(cfc, 1.0 / fs);
            for (got, want) in [(c[0], a0), (c[1], 2.0 * a0), (c[2], a0), (c[3], b1), (c[4], b2)] {
                assert!((got - want).abs() < 1e-10 * want.abs().max(1.0), "{cfc:?} {fs}: {got} vs {want}");
            }
            // DC gain exactly 1: a0 + a1 + a2 = 1 − b1 − b2.
            assert!((c[0] + c[1] + c[2] - (1.0 - c[3] - c[4])).abs() < 1e-12);
            assert!((gain_db(cfc, 1.0 / fs, cfc.value()) - g_cfc).abs() < 1e-6, "{cfc:?} {fs} at CFC");
            assert!((gain_db(cfc, 1.0 / fs, cfc.value() / 0.6) - g_3db).abs() < 1e-6, "{cfc:?} {fs} at CFC/0.6");
        }
    }

    #[test]
    fn filtered_sine_has_the_predicted_gain_and_no_phase() {
        let dt = 1e-4;
        let f = 300.0;
        let x: Vec<f64> = (0..4000).map(|i| (2.0 * PI * f * i as f64 * dt).sin()).collect();
        let y = cfc_filter(&x, dt, Cfc::C180);
        let g = 10f64.powf(gain_db(Cfc::C180, dt, f) / 20.0);
        for i in 1000..3000 {
            assert!((y[i] - g * x[i]).abs() < 2e-3, "sample {i}: {} vs {}", y[i], g * x[i]);
        }
    }

    #[test]
    fn records_filtered_together_equal_each_filtered_alone() {
        let dt = 1e-4;
        let records: Vec<Vec<f64>> = (0..7)
            .map(|r| (0..900).map(|i| (i as f64 * (0.01 + 0.003 * r as f64)).sin() * (1.0 + r as f64)).collect())
            .collect();
        let views: Vec<&[f64]> = records.iter().map(Vec::as_slice).collect();
        for k in 1..=views.len() {
            let together = cfc_filter_all(&views[..k], dt, Cfc::C600);
            for (x, y) in views.iter().zip(&together) {
                let alone = cfc_filter(x, dt, Cfc::C600);
                assert!(alone.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits()), "{k} records");
            }
        }
        // Different lengths fall back to one at a time.
        let short = &records[0][..300];
        let mixed = cfc_filter_all(&[short, &records[1], &records[2]], dt, Cfc::C60);
        assert_eq!(mixed[0], cfc_filter(short, dt, Cfc::C60));
        assert_eq!(mixed[1], cfc_filter(&records[1], dt, Cfc::C60));
    }

    #[test]
    fn constant_passes_exactly_and_ramp_unchanged_away_from_the_ends() {
        let c = vec![3.25; 300];
        assert!(cfc_filter(&c, 1e-4, Cfc::C60).iter().all(|v| (v - 3.25).abs() < 1e-12));
        // Forward lag and backward lead cancel on a linear signal once the start transient
        // (inside the 10 ms padding) has decayed.
        let x: Vec<f64> = (0..2000).map(|i| 3.0 + 0.01 * i as f64).collect();
        let y = cfc_filter(&x, 1e-4, Cfc::C60);
        for i in 200..1800 {
            assert!((x[i] - y[i]).abs() < 1e-6, "sample {i}: {} vs {}", x[i], y[i]);
        }
    }
}
