//! Designs of experiments: full factorial, explicit list, Latin hypercube (seeded, so every
//! shard of a sweep expands the same runs).

use serde::{Deserialize, Serialize};

use super::ParameterDesc;

/// Values of one parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Values {
    /// These values.
    List(Vec<f64>),
    /// `steps` evenly spaced values from `start` to `end` inclusive.
    Range {
        /// First value.
        start: f64,
        /// Last value.
        end: f64,
        /// Number of values (≥ 2).
        steps: usize,
    },
    /// Uniform on [min, max] (Latin hypercube only).
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Normal (Latin hypercube only).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
}

/// How a block's values combine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Design {
    /// Every combination; the first parameter varies slowest.
    Factorial,
    /// Run i takes the i-th value of every parameter (all lists of one length).
    List,
    /// `runs` runs, each parameter's range cut into `runs` strata sampled once each.
    LatinHypercube {
        /// Number of runs.
        runs: usize,
        /// Random seed.
        seed: u64,
    },
}

type FieldError = (String, String);

fn discrete(p: &ParameterDesc, i: usize) -> Result<Vec<f64>, FieldError> {
    let field = format!("parameters[{i}].values");
    let v = match &p.values {
        Values::List(v) => v.clone(),
        Values::Range { start, end, steps } => {
            if *steps < 2 {
                return Err((field, format!("Range needs steps ≥ 2, found {steps}")));
            }
            (0..*steps).map(|k| start + (end - start) * k as f64 / (*steps - 1) as f64).collect()
        }
        Values::Uniform { .. } | Values::Normal { .. } => {
            return Err((field, "a distribution needs design LatinHypercube; use List or Range here".into()));
        }
    };
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        return Err((field, "at least one value, all finite".into()));
    }
    Ok(v)
}

/// The number of runs a block expands to, computed without expanding it (checked arithmetic:
/// `None` when it does not fit in 64 bits), so an oversized design is refused before anything is
/// allocated.
pub fn run_count(design: &Design, params: &[ParameterDesc]) -> Result<Option<u64>, FieldError> {
    let len = |p: &ParameterDesc, i: usize| -> Result<u64, FieldError> {
        let field = format!("parameters[{i}].values");
        match &p.values {
            Values::List(v) if v.is_empty() => Err((field, "at least one value, all finite".into())),
            Values::List(v) => Ok(v.len() as u64),
            Values::Range { steps, .. } if *steps < 2 => Err((field, format!("Range needs steps ≥ 2, found {steps}"))),
            Values::Range { steps, .. } => Ok(*steps as u64),
            Values::Uniform { .. } | Values::Normal { .. } => {
                Err((field, "a distribution needs design LatinHypercube; use List or Range here".into()))
            }
        }
    };
    match design {
        Design::Factorial => {
            let mut n: Option<u64> = Some(1);
            for (i, p) in params.iter().enumerate() {
                let k = len(p, i)?;
                n = n.and_then(|n| n.checked_mul(k));
            }
            Ok(n)
        }
        Design::List => {
            let mut n = None;
            for (i, p) in params.iter().enumerate() {
                let k = len(p, i)?;
                match n {
                    None => n = Some(k),
                    Some(n0) if n0 != k => {
                        return Err((
                            format!("parameters[{i}].values"),
                            format!("design List needs lists of one length: {k} here, {n0} in parameters[0]"),
                        ));
                    }
                    Some(_) => {}
                }
            }
            Ok(Some(n.unwrap_or(0)))
        }
        Design::LatinHypercube { runs, .. } => {
            if *runs < 1 {
                return Err(("design.runs".into(), "at least 1 run".into()));
            }
            Ok(Some(*runs as u64))
        }
    }
}

/// SplitMix64: a small, well-mixed deterministic generator.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
pub fn inverse_normal_cdf(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] =
        [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The runs of one block: one row of values (in parameter order) per run.
pub fn expand(design: &Design, params: &[ParameterDesc]) -> Result<Vec<Vec<f64>>, FieldError> {
    match design {
        Design::Factorial => {
            let lists: Vec<Vec<f64>> =
                params.iter().enumerate().map(|(i, p)| discrete(p, i)).collect::<Result<_, _>>()?;
            let mut rows = vec![Vec::new()];
            for list in &lists {
                rows =
                    rows.into_iter().flat_map(|r| list.iter().map(move |v| [r.clone(), vec![*v]].concat())).collect();
            }
            Ok(rows)
        }
        Design::List => {
            let lists: Vec<Vec<f64>> =
                params.iter().enumerate().map(|(i, p)| discrete(p, i)).collect::<Result<_, _>>()?;
            let n = lists[0].len();
            if let Some(i) = lists.iter().position(|l| l.len() != n) {
                return Err((
                    format!("parameters[{i}].values"),
                    format!("design List needs lists of one length: {} here, {n} in parameters[0]", lists[i].len()),
                ));
            }
            Ok((0..n).map(|k| lists.iter().map(|l| l[k]).collect()).collect())
        }
        Design::LatinHypercube { runs, seed } => {
            if *runs < 1 {
                return Err(("design.runs".into(), "at least 1 run".into()));
            }
            let mut rng = Rng(*seed);
            let mut columns = Vec::new();
            for (i, p) in params.iter().enumerate() {
                let mut strata: Vec<usize> = (0..*runs).collect();
                for k in (1..strata.len()).rev() {
                    let j = (rng.next_u64() % (k as u64 + 1)) as usize;
                    strata.swap(k, j);
                }
                let col: Vec<f64> = strata
                    .iter()
                    .map(|&s| {
                        let u = (s as f64 + rng.unit()) / *runs as f64;
                        match &p.values {
                            Values::Uniform { min, max } => Ok(min + (max - min) * u),
                            Values::Normal { mean, sd } => Ok(mean + sd * inverse_normal_cdf(u)),
                            Values::Range { start, end, .. } => Ok(start + (end - start) * u),
                            Values::List(v) if !v.is_empty() => Ok(v[((u * v.len() as f64) as usize).min(v.len() - 1)]),
                            Values::List(_) => Err((format!("parameters[{i}].values"), "an empty list".to_owned())),
                        }
                    })
                    .collect::<Result<_, _>>()?;
                columns.push(col);
            }
            Ok((0..*runs).map(|k| columns.iter().map(|c| c[k]).collect()).collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(values: Values) -> ParameterDesc {
        ParameterDesc { path: "x".into(), values }
    }

    #[test]
    fn factorial_order_and_count() {
        let rows = expand(
            &Design::Factorial,
            &[p(Values::List(vec![1.0, 2.0])), p(Values::Range { start: 0.0, end: 1.0, steps: 3 })],
        )
        .unwrap_or_default();
        assert_eq!(rows.len(), 6);
        assert_eq!(rows[0], [1.0, 0.0]);
        assert_eq!(rows[1], [1.0, 0.5]);
        assert_eq!(rows[5], [2.0, 1.0]);
    }

    #[test]
    fn run_count_is_arithmetic_and_checked() {
        let r = |steps| p(Values::Range { start: 0.0, end: 1.0, steps });
        assert_eq!(run_count(&Design::Factorial, &[r(3), p(Values::List(vec![1.0, 2.0]))]), Ok(Some(6)));
        assert_eq!(run_count(&Design::Factorial, &[r(50_000), r(50_000), r(50_000)]), Ok(Some(125_000_000_000_000)));
        assert_eq!(run_count(&Design::Factorial, &[r(usize::MAX), r(usize::MAX)]), Ok(None));
        let lhs = Design::LatinHypercube { runs: 100_000_000_000, seed: 1 };
        assert_eq!(run_count(&lhs, &[p(Values::Uniform { min: 0.0, max: 1.0 })]), Ok(Some(100_000_000_000)));
    }

    #[test]
    fn list_needs_equal_lengths() {
        let e = expand(&Design::List, &[p(Values::List(vec![1.0, 2.0])), p(Values::List(vec![1.0]))]);
        assert!(e.is_err_and(|(f, m)| f == "parameters[1].values" && m.contains("one length")));
    }

    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let rows = expand(
            &Design::LatinHypercube { runs: 10, seed: 7 },
            &[p(Values::Uniform { min: 0.0, max: 10.0 }), p(Values::Normal { mean: 5.0, sd: 1.0 })],
        )
        .unwrap_or_default();
        let mut strata: Vec<usize> = rows.iter().map(|r| r[0].floor() as usize).collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..10).collect::<Vec<_>>());
        let again = expand(
            &Design::LatinHypercube { runs: 10, seed: 7 },
            &[p(Values::Uniform { min: 0.0, max: 10.0 }), p(Values::Normal { mean: 5.0, sd: 1.0 })],
        )
        .unwrap_or_default();
        assert_eq!(rows, again, "seeded");
        assert!((inverse_normal_cdf(0.975) - 1.959_963_985).abs() < 1e-8);
        assert!(expand(&Design::Factorial, &[p(Values::Uniform { min: 0.0, max: 1.0 })]).is_err());
    }
}
