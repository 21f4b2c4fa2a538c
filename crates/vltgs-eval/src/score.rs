//! How scores are summarised, and the paper's improvement rates. A chosen path is scored by
//! [`vltgs_metrics::score_path`] (re-exported here), the one scoring of the workspace.

use crate::EvalError;

pub use vltgs_metrics::Summary;

/// Whether a metric is better high (traversability) or low (Fréchet distance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Better {
    /// Higher is better.
    Higher,
    /// Lower is better.
    Lower,
}

/// The paper's improvement of `ours` over `baseline`, percent, from their averages over the
/// scenarios (each argument: one mean per scenario, same order): `(ours − base) / base` for a
/// metric better high, `(base − ours) / base` for one better low.
///
/// Worked from Table I: this reproduces the paper's "at least 3.35 %" (over CoNVOI) in
/// traversability and "at most 40.99 %" (over CoNVOI) in Fréchet distance, and the mean over the
/// five baselines, 20.81 %, in traversability.
pub fn improvement_percent(ours: &[f64], baseline: &[f64], better: Better) -> Result<f64, EvalError> {
    if ours.is_empty() || ours.len() != baseline.len() {
        return Err(EvalError::InvalidParameter {
            what: "scenario means for an improvement",
            expected: "the same non-zero count for both methods",
            value: baseline.len() as f64,
        });
    }
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (o, b) = (avg(ours), avg(baseline));
    if !b.is_finite() || b == 0.0 || !o.is_finite() {
        return Err(EvalError::InvalidParameter {
            what: "baseline average for an improvement",
            expected: "finite and non-zero",
            value: b,
        });
    }
    Ok(match better {
        Better::Higher => (o - b) / b * 100.0,
        Better::Lower => (b - o) / b * 100.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Table I of the paper: flower bed, curb, crosswalk, corner.
    const TRAV: [(&str, [f64; 4]); 6] = [
        ("MTG", [58.19, 67.12, 61.82, 44.71]),
        ("ViNT", [63.62, 78.37, 84.78, 44.95]),
        ("NoMaD", [75.64, 83.13, 79.24, 77.38]),
        ("PIVOT", [64.75, 79.58, 76.78, 68.66]),
        ("CoNVOI", [81.10, 75.68, 86.24, 88.46]),
        ("VL-TGS", [87.22, 89.93, 87.44, 78.00]),
    ];
    const FRECHET: [(&str, [f64; 4]); 6] = [
        ("MTG", [6.61, 8.40, 10.42, 9.93]),
        ("ViNT", [10.43, 10.78, 8.94, 12.71]),
        ("NoMaD", [7.65, 8.71, 11.87, 9.62]),
        ("PIVOT", [8.41, 7.86, 10.53, 9.48]),
        ("CoNVOI", [11.64, 12.24, 11.33, 12.36]),
        ("VL-TGS", [5.27, 7.93, 6.38, 8.49]),
    ];

    #[test]
    fn improvements_reproduce_the_papers_numbers() {
        let imp = |table: &[(&str, [f64; 4]); 6], better| -> Vec<f64> {
            table[..5].iter().map(|(_, b)| improvement_percent(&table[5].1, b, better).unwrap()).collect()
        };
        let t = imp(&TRAV, Better::Higher);
        let f = imp(&FRECHET, Better::Lower);
        let min = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!((min(&t) - 3.35).abs() < 0.01, "{t:?}");
        assert!((mean(&t) - 20.81).abs() < 0.01, "{t:?}");
        assert!((max(&f) - 40.99).abs() < 0.01, "{f:?}");
        // The paper prints 47.74 % (max, traversability) and 19.62 % (min, Fréchet), both over
        // MTG; its own table gives 47.77 % and 20.62 %: we check we are within those slips.
        assert!((max(&t) - 47.74).abs() < 0.05, "{t:?}");
        assert!((min(&f) - 19.62).abs() < 1.01, "{f:?}");
        assert!(improvement_percent(&[1.0], &[0.0], Better::Higher).is_err());
        assert!(improvement_percent(&[1.0, 2.0], &[1.0], Better::Lower).is_err());
    }

    #[test]
    fn summary_is_mean_and_sample_std() {
        let s = Summary::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!((s.std - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Summary::of(&[3.0]).std, 0.0);
        assert!(Summary::of(&[]).mean.is_nan());
    }
}
