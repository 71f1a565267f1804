//! Small numerical helpers of the calibration: the affine least-squares fit of a displacement
//! field, shape-preserving (monotone cubic Hermite) interpolation of the sweep curves, the
//! crossing of a target value, and sample statistics.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};

/// Least-squares displacement gradient G (u ≈ u_0 + G (p - p̄)) over a set of points:
/// row c of G solves the normal equations M g_c = Σ (p - p̄) u_c, M = Σ (p - p̄)(p - p̄)^T.
/// The diagonal entries are the mean normal strains of the set (a rigid rotation only adds
/// to the antisymmetric part).
pub(crate) fn displacement_gradient(
    points: &[Vector3<f64>],
    displacements: &[Vector3<f64>],
) -> Result<Matrix3<f64>> {
    if points.len() != displacements.len() || points.len() < 4 {
        return Err(Error::Usage(format!(
            "strain fit needs at least 4 points with one displacement each ({} points, {} displacements)",
            points.len(),
            displacements.len()
        )));
    }
    let n = points.len() as f64;
    let centre = points.iter().sum::<Vector3<f64>>() / n;
    let mean_u = displacements.iter().sum::<Vector3<f64>>() / n;
    let mut moment = Matrix3::zeros();
    let mut cross = Matrix3::zeros();
    for (p, u) in points.iter().zip(displacements) {
        let dp = p - centre;
        moment += dp * dp.transpose();
        cross += (u - mean_u) * dp.transpose();
    }
    // G M = Σ (u - ū)(p - p̄)^T, M symmetric: G = cross M^-1.
    let inverse =
        moment.try_inverse().ok_or_else(|| Error::Solver("strain fit: the points are coplanar".into()))?;
    Ok(cross * inverse)
}

/// Monotone piecewise cubic Hermite interpolant (Fritsch-Carlson slopes, "PCHIP"): it keeps
/// the monotonicity of the data, so a crossing found on it lies between the bracketing
/// samples.
#[derive(Debug, Clone, PartialEq)]
pub struct MonotoneCubic {
    xs: Vec<f64>,
    ys: Vec<f64>,
    slopes: Vec<f64>,
}

impl MonotoneCubic {
    /// Builds the interpolant through (xs, ys); xs strictly increasing, at least 2 points.
    pub fn new(xs: &[f64], ys: &[f64]) -> Result<Self> {
        let n = xs.len();
        if n < 2 || ys.len() != n {
            return Err(Error::Usage(format!(
                "interpolation needs at least 2 points with one value each ({n} abscissae, {} values)",
                ys.len()
            )));
        }
        if xs.windows(2).any(|w| !(w[1] > w[0])) || xs.iter().chain(ys).any(|v| !v.is_finite()) {
            return Err(Error::Solver(
                "interpolation abscissae must be finite and strictly increasing".into(),
            ));
        }
        let secants: Vec<f64> = (0..n - 1).map(|i| (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])).collect();
        let mut slopes = vec![0.0; n];
        if n == 2 {
            slopes = vec![secants[0]; 2];
        } else {
            for i in 1..n - 1 {
                let (d0, d1) = (secants[i - 1], secants[i]);
                if d0 * d1 > 0.0 {
                    // Weighted harmonic mean (Fritsch-Butland), monotone for uneven spacing.
                    let (h0, h1) = (xs[i] - xs[i - 1], xs[i + 1] - xs[i]);
                    let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
                    slopes[i] = (w0 + w1) / (w0 / d0 + w1 / d1);
                }
            }
            slopes[0] = end_slope(xs[1] - xs[0], xs[2] - xs[1], secants[0], secants[1]);
            slopes[n - 1] =
                end_slope(xs[n - 1] - xs[n - 2], xs[n - 2] - xs[n - 3], secants[n - 2], secants[n - 3]);
        }
        Ok(Self { xs: xs.to_vec(), ys: ys.to_vec(), slopes })
    }

    /// Range of the abscissae (first, last).
    pub fn domain(&self) -> (f64, f64) {
        (self.xs[0], self.xs[self.xs.len() - 1])
    }

    /// Value at x (clamped to the domain's ends outside it).
    pub(crate) fn eval(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if x <= self.xs[0] {
            return self.ys[0];
        }
        if x >= self.xs[n - 1] {
            return self.ys[n - 1];
        }
        let i = self.xs.partition_point(|&xi| xi <= x).saturating_sub(1).min(n - 2);
        let h = self.xs[i + 1] - self.xs[i];
        let t = (x - self.xs[i]) / h;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * self.ys[i]
            + (t3 - 2.0 * t2 + t) * h * self.slopes[i]
            + (-2.0 * t3 + 3.0 * t2) * self.ys[i + 1]
            + (t3 - t2) * h * self.slopes[i + 1]
    }

    /// The smallest x where the interpolant equals `target` (bisection on the first
    /// bracketing interval), or `None` when the samples never reach it.
    pub(crate) fn first_crossing(&self, target: f64) -> Option<f64> {
        for i in 0..self.xs.len() - 1 {
            let (f0, f1) = (self.ys[i] - target, self.ys[i + 1] - target);
            if f0 == 0.0 {
                return Some(self.xs[i]);
            }
            if f0 * f1 <= 0.0 {
                let (mut lo, mut hi) = (self.xs[i], self.xs[i + 1]);
                let lo_sign = f0 > 0.0;
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if (self.eval(mid) - target > 0.0) == lo_sign {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
        }
        None
    }
}

/// Three-point end slope, limited so that the end interval stays monotone.
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let slope = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if slope * d0 <= 0.0 {
        0.0
    } else if d0 * d1 <= 0.0 && slope.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        slope
    }
}

/// Mean and sample standard deviation (n - 1 in the denominator; 0 for a single value).
pub(crate) fn mean_and_std(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return (mean, 0.0);
    }
    let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, variance.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn affine_fit_recovers_a_homogeneous_strain_and_ignores_a_rigid_rotation() {
        let strain = Matrix3::new(1e-3, 0.0, 0.0, 0.0, -2e-4, 0.0, 0.0, 0.0, 5e-4);
        let spin = Matrix3::new(0.0, -3e-4, 1e-4, 3e-4, 0.0, -2e-4, -1e-4, 2e-4, 0.0);
        let points: Vec<Vector3<f64>> = (0..27)
            .map(|i| Vector3::new((i % 3) as f64, ((i / 3) % 3) as f64 * 1.3, (i / 9) as f64 * 0.7))
            .collect();
        let u: Vec<Vector3<f64>> =
            points.iter().map(|p| Vector3::new(0.1, -0.2, 0.3) + (strain + spin) * p).collect();
        let g = displacement_gradient(&points, &u).expect("non-coplanar points");
        for k in 0..3 {
            assert!((g[(k, k)] - strain[(k, k)]).abs() < 1e-15);
        }
    }

    #[test]
    fn monotone_cubic_reproduces_the_samples_and_stays_monotone() {
        let xs = [0.3, 0.4, 0.5, 0.6, 0.7, 0.9];
        let ys = [0.35, 0.3, 0.22, 0.2, 0.19, 0.185];
        let c = MonotoneCubic::new(&xs, &ys).expect("valid data");
        for (x, y) in xs.iter().zip(&ys) {
            assert!((c.eval(*x) - y).abs() < 1e-15);
        }
        let mut last = f64::INFINITY;
        for k in 0..=600 {
            let v = c.eval(0.3 + 0.001 * k as f64);
            assert!(v <= last + 1e-15, "not monotone at step {k}");
            last = v;
        }
    }

    #[test]
    fn monotone_cubic_is_exact_on_a_straight_line_and_finds_its_crossing() {
        let xs = [0.0, 1.0, 3.0, 4.0];
        let ys: Vec<f64> = xs.iter().map(|x| 2.0 - 0.5 * x).collect();
        let c = MonotoneCubic::new(&xs, &ys).expect("valid data");
        assert!((c.eval(2.2) - (2.0 - 1.1)).abs() < 1e-14);
        let x = c.first_crossing(0.6).expect("0.6 is reached");
        assert!((x - 2.8).abs() < 1e-12);
        assert!(c.first_crossing(5.0).is_none());
    }

    #[test]
    fn sample_standard_deviation_uses_n_minus_one() {
        let (m, s) = mean_and_std(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((s - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}
