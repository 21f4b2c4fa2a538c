//! The plumb_bob lens distortion of ROS and OpenCV, and its inverse.

/// The plumb_bob (Brown-Conrady) distortion of ROS `sensor_msgs/CameraInfo` and OpenCV:
/// `D = [k1, k2, p1, p2, k3]`, acting on normalised image coordinates (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlumbBob {
    /// Radial coefficient of r².
    pub k1: f64,
    /// Radial coefficient of r⁴.
    pub k2: f64,
    /// First tangential coefficient.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
    /// Radial coefficient of r⁶.
    pub k3: f64,
}

impl PlumbBob {
    /// No distortion (a rectified image).
    pub const NONE: Self = Self { k1: 0.0, k2: 0.0, p1: 0.0, p2: 0.0, k3: 0.0 };

    /// True when every coefficient is zero.
    pub fn is_none(&self) -> bool {
        *self == Self::NONE
    }

    /// Distorts normalised coordinates `(x, y) = (X/Z, Y/Z)`.
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        let xd = x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y;
        (xd, yd)
    }

    /// Inverts [`PlumbBob::distort`] by fixed-point iteration (as OpenCV's `undistortPoints`),
    /// refined with Newton steps. `None` when no undistorted point maps there (the distorted
    /// point lies beyond what the lens model can produce) or the iteration does not converge.
    pub fn undistort(&self, xd: f64, yd: f64) -> Option<(f64, f64)> {
        if self.is_none() {
            return Some((xd, yd));
        }
        let (mut x, mut y) = (xd, yd);
        for _ in 0..20 {
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
            if !(radial > 0.0) {
                break;
            }
            let dx = 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x);
            let dy = self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y;
            x = (xd - dx) / radial;
            y = (yd - dy) / radial;
        }
        // Newton polish with a numerical Jacobian: the fixed point converges slowly for strong lenses.
        for _ in 0..8 {
            let (fx, fy) = self.distort(x, y);
            let (ex, ey) = (fx - xd, fy - yd);
            if ex.abs() < 1e-15 && ey.abs() < 1e-15 {
                break;
            }
            let h = 1e-7;
            let (ax, ay) = self.distort(x + h, y);
            let (bx, by) = self.distort(x, y + h);
            let (j11, j21, j12, j22) = ((ax - fx) / h, (ay - fy) / h, (bx - fx) / h, (by - fy) / h);
            let det = j11 * j22 - j12 * j21;
            if !(det.abs() > 1e-12) {
                break;
            }
            x -= (j22 * ex - j12 * ey) / det;
            y -= (-j21 * ex + j11 * ey) / det;
        }
        let (fx, fy) = self.distort(x, y);
        let residual = (fx - xd).hypot(fy - yd);
        (residual < 1e-9 * (1.0 + xd.hypot(yd)) && x.is_finite() && y.is_finite()).then_some((x, y))
    }

    /// The largest normalised radius (dimensionless, capped at 10) up to which the radial part
    /// `r (1 + k1 r² + k2 r⁴ + k3 r⁶)` still grows. Beyond it the polynomial folds back and would
    /// map points far outside the field of view into the image, so projection refuses them.
    pub fn valid_radius(&self) -> f64 {
        const CAP: f64 = 10.0;
        if self.k1 >= 0.0 && self.k2 >= 0.0 && self.k3 >= 0.0 {
            return CAP;
        }
        let step = 1e-3;
        let mut r = 0.0;
        while r < CAP {
            let r2 = r * r;
            let derivative = 1.0 + 3.0 * self.k1 * r2 + 5.0 * self.k2 * r2 * r2 + 7.0 * self.k3 * r2 * r2 * r2;
            if derivative <= 0.0 {
                return r;
            }
            r += step;
        }
        CAP
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plumb_bob_round_trip_and_valid_radius() {
        let d = PlumbBob { k1: -0.28, k2: 0.07, p1: 1e-4, p2: -2e-4, k3: 0.0 };
        for &(x, y) in &[(0.1, -0.2), (0.5, 0.3), (-0.6, 0.1)] {
            let (xd, yd) = d.distort(x, y);
            let (xu, yu) = d.undistort(xd, yd).unwrap();
            assert!((xu - x).abs() < 1e-10 && (yu - y).abs() < 1e-10);
        }
        // Beyond the largest radius the lens can produce, there is no inverse.
        assert!(PlumbBob { k1: -0.3, ..PlumbBob::NONE }.undistort(1.5, 0.5).is_none());
        let r = PlumbBob { k1: -0.3, ..PlumbBob::NONE }.valid_radius();
        // d/dr [r - 0.3 r³] = 1 - 0.9 r² = 0 at r = 1/sqrt(0.9).
        assert!((r - 1.0 / 0.9f64.sqrt()).abs() < 2e-3, "{r}");
    }
}
