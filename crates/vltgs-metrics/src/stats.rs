//! The workspace's one statistics type: Table I's cells and Table II's figures are both
//! `mean ± std` over some runs.

use serde::{Deserialize, Serialize};

/// Mean and sample standard deviation of a set of numbers.
///
/// ```
/// use vltgs_metrics::Summary;
///
/// let s = Summary::of(&[1.0, 2.0, 3.0]);
/// assert_eq!((s.n, s.mean, s.std), (3, 2.0, 1.0));
/// assert_eq!(s.cell(1), "2.0 ± 1.0");
/// assert_eq!(Summary::of_values(std::iter::empty()).cell(1), "–");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Arithmetic mean (NaN when `n` = 0).
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 when `n` ≤ 1).
    pub std: f64,
    /// How many values.
    pub n: usize,
}

impl Summary {
    /// Summarises `values`.
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return Summary { mean: f64::NAN, std: f64::NAN, n };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = if n > 1 { values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        Summary { mean, std: var.sqrt(), n }
    }

    /// Summarises the values an iterator gives.
    pub fn of_values(values: impl IntoIterator<Item = f64>) -> Self {
        Summary::of(&values.into_iter().collect::<Vec<_>>())
    }

    /// `mean ± std` with `digits` decimals, or `–` without values (a table cell).
    pub fn cell(&self, digits: usize) -> String {
        if self.n == 0 { "–".into() } else { format!("{:.d$} ± {:.d$}", self.mean, self.std, d = digits) }
    }

    /// The same summary with mean and standard deviation multiplied by `factor` (a share as
    /// percent).
    pub fn scaled(&self, factor: f64) -> Self {
        Summary { mean: self.mean * factor, std: self.std * factor.abs(), n: self.n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sample_std_of_none_one_and_many() {
        let s = Summary::of(&[1.0, 2.0, 3.0, 4.0]);
        assert!((s.mean - 2.5).abs() < 1e-12 && (s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(Summary::of(&[5.0]).std, 0.0);
        assert!(Summary::of(&[]).mean.is_nan() && Summary::of(&[]).n == 0);
        assert_eq!(Summary::of_values([0.5, 0.7]).scaled(100.0).cell(0), "60 ± 14");
    }
}
