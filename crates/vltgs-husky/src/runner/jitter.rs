//! How late the control cycles start: a fixed histogram, so an hours-long run keeps constant
//! memory and the percentiles stay exact to its bin width.

/// Bin width, seconds (0.1 ms: well under any control period).
const BIN_S: f64 = 1e-4;
/// Bins up to 1 s of lateness; later cycles land in the last bin (their exact value is in
/// `max_s`).
const BINS: usize = 10_000;

/// Lateness of control cycles after their deadlines, seconds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Jitter {
    /// Median lateness (upper edge of its 0.1 ms bin), seconds.
    pub p50_s: f64,
    /// 99th percentile, seconds.
    pub p99_s: f64,
    /// Largest, seconds.
    pub max_s: f64,
    /// Cycles measured.
    pub samples: u64,
}

/// Accumulates [`Jitter`].
#[derive(Debug, Clone)]
pub(crate) struct JitterMeter {
    bins: Vec<u64>,
    max_s: f64,
    samples: u64,
}

impl JitterMeter {
    pub(crate) fn new() -> Self {
        JitterMeter { bins: vec![0; BINS], max_s: 0.0, samples: 0 }
    }

    /// One cycle that started `late_s` after its deadline.
    pub(crate) fn add(&mut self, late_s: f64) {
        let late_s = late_s.max(0.0);
        let bin = ((late_s / BIN_S) as usize).min(BINS - 1);
        self.bins[bin] += 1;
        self.max_s = self.max_s.max(late_s);
        self.samples += 1;
    }

    pub(crate) fn summary(&self) -> Jitter {
        let quantile = |q: f64| {
            let rank = ((q * self.samples as f64).ceil() as u64).max(1);
            let mut seen = 0;
            for (k, &n) in self.bins.iter().enumerate() {
                seen += n;
                if seen >= rank {
                    return ((k + 1) as f64 * BIN_S).min(self.max_s);
                }
            }
            self.max_s
        };
        if self.samples == 0 {
            return Jitter::default();
        }
        Jitter { p50_s: quantile(0.5), p99_s: quantile(0.99), max_s: self.max_s, samples: self.samples }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_spread() {
        let mut m = JitterMeter::new();
        assert_eq!(m.summary(), Jitter::default());
        // 1..=100 ms: median 50 ms, p99 99 ms, max 100 ms; plus one 3 s stall.
        for k in 1..=100 {
            m.add(k as f64 * 1e-3 - 1e-6);
        }
        let j = m.summary();
        assert!((j.p50_s - 0.050).abs() < 2e-4 && (j.p99_s - 0.099).abs() < 2e-4, "{j:?}");
        m.add(3.0);
        let j = m.summary();
        assert_eq!((j.max_s, j.samples), (3.0, 101));
        assert!(j.p99_s < 0.101, "{j:?}");
        m.add(-1.0); // early (a clock step): counted as on time
        assert_eq!(m.summary().samples, 102);
    }
}
