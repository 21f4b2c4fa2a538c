use vltgs_core::Point2;

/// Distance from `p` to the segment `a`–`b`, metres (a degenerate segment is its point).
pub fn point_segment_distance(p: &Point2, a: &Point2, b: &Point2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// Distance from `p` to the polyline through `points`, metres (infinite for no points).
///
/// ```
/// use vltgs_core::Point2;
/// let line = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0)];
/// assert_eq!(vltgs_metrics::point_polyline_distance(&Point2::new(1.0, 0.5), &line), 0.5);
/// ```
pub fn point_polyline_distance(p: &Point2, points: &[Point2]) -> f64 {
    match points {
        [] => f64::INFINITY,
        [a] => (p - a).norm(),
        _ => points.windows(2).map(|w| point_segment_distance(p, &w[0], &w[1])).fold(f64::INFINITY, f64::min),
    }
}

/// The parameter interval `[lo, hi] ⊆ [0, 1]` of the segment `a + t (b − a)` whose points lie
/// within `eps` of `c`, or `None` when no point does.
pub(crate) fn free_interval(a: &Point2, b: &Point2, c: &Point2, eps: f64) -> Option<(f64, f64)> {
    let d = b - a;
    let f = a - c;
    let qa = d.norm_squared();
    let qc = f.norm_squared() - eps * eps;
    if qa == 0.0 {
        return (qc <= 0.0).then_some((0.0, 1.0));
    }
    let qb = f.dot(&d); // half the linear coefficient
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    // numerically stable roots
    let (t1, t2) = if qb >= 0.0 {
        let q = -(qb + s);
        (q / qa, if q != 0.0 { qc / q } else { 0.0 })
    } else {
        let q = -qb + s;
        (qc / q, q / qa)
    };
    let (lo, hi) = if t1 <= t2 { (t1, t2) } else { (t2, t1) };
    let lo = lo.max(0.0);
    let hi = hi.min(1.0);
    (lo <= hi).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_of_a_unit_circle_across_a_segment() {
        let (lo, hi) = free_interval(&Point2::new(-2.0, 0.0), &Point2::new(2.0, 0.0), &Point2::origin(), 1.0).unwrap();
        assert!((lo - 0.25).abs() < 1e-15 && (hi - 0.75).abs() < 1e-15);
        assert!(free_interval(&Point2::new(-2.0, 2.0), &Point2::new(2.0, 2.0), &Point2::origin(), 1.0).is_none());
        let (lo, hi) = free_interval(&Point2::new(0.0, 0.0), &Point2::new(4.0, 0.0), &Point2::origin(), 1.0).unwrap();
        assert!(lo == 0.0 && (hi - 0.25).abs() < 1e-15);
        assert_eq!(point_segment_distance(&Point2::new(1.0, 1.0), &Point2::origin(), &Point2::new(2.0, 0.0)), 1.0);
    }
}
