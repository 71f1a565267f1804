//! Penalised cubic B-splines (P-splines, Eilers and Marx 1996) on a tensor grid of design
//! points, fitted by the sandwich smoother (Xiao, Li and Ruppert 2013, "Fast bivariate
//! P-splines: the sandwich smoother", JRSS B 75): the coefficients are the data multiplied
//! along each axis by that axis's one-dimensional P-spline hat matrix. The smoothing of each
//! axis is chosen by generalised cross-validation (Craven and Wahba 1979) over a fixed grid.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The smoothing parameters GCV chooses from, per axis: 10^-3 .. 10^3.
const LAMBDAS: [f64; 7] = [1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3];

/// One axis: a uniform cubic B-spline basis of `basis` functions on [lo, hi] of a transformed
/// coordinate, with design nodes spread uniformly over it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Lower end of the coordinate.
    pub lo: f64,
    /// Upper end of the coordinate.
    pub hi: f64,
    /// Number of design nodes (uniform, ends included).
    pub nodes: usize,
    /// Number of cubic B-spline basis functions (at least 4).
    pub basis: usize,
}

/// Value, first and second derivative of the 4 basis functions that are nonzero at one point,
/// from basis index `first` on.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Local {
    pub first: usize,
    pub value: [f64; 4],
    pub d1: [f64; 4],
    pub d2: [f64; 4],
}

impl Axis {
    /// The coordinate of design node `i`.
    pub fn node(&self, i: usize) -> f64 {
        if self.nodes == 1 {
            return self.lo;
        }
        self.lo + (self.hi - self.lo) * i as f64 / (self.nodes - 1) as f64
    }

    /// The nonzero basis functions at `x` (clamped to [lo, hi]) with their derivatives with
    /// respect to x: uniform cubic B-splines on `basis - 3` intervals.
    pub(crate) fn local(&self, x: f64) -> Local {
        let intervals = (self.basis - 3) as f64;
        let span = self.hi - self.lo;
        let t = ((x - self.lo) / span).clamp(0.0, 1.0) * intervals;
        let j = (t.floor() as usize).min(self.basis - 4);
        let u = t - j as f64;
        let v = 1.0 - u;
        let scale = intervals / span;
        Local {
            first: j,
            value: [
                v * v * v / 6.0,
                (3.0 * u * u * u - 6.0 * u * u + 4.0) / 6.0,
                (-3.0 * u * u * u + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
                u * u * u / 6.0,
            ],
            d1: [
                -v * v / 2.0 * scale,
                (3.0 * u * u - 4.0 * u) / 2.0 * scale,
                (-3.0 * u * u + 2.0 * u + 1.0) / 2.0 * scale,
                u * u / 2.0 * scale,
            ],
            d2: [
                v * scale * scale,
                (3.0 * u - 2.0) * scale * scale,
                (1.0 - 3.0 * u) * scale * scale,
                u * scale * scale,
            ],
        }
    }

    /// The basis at the design nodes (nodes x basis).
    fn design_matrix(&self) -> DMatrix<f64> {
        let mut b = DMatrix::zeros(self.nodes, self.basis);
        for i in 0..self.nodes {
            let l = self.local(self.node(i));
            for k in 0..4 {
                b[(i, l.first + k)] = l.value[k];
            }
        }
        b
    }

    /// The P-spline hat matrix H = (B'B + lambda D'D)^-1 B' (basis x nodes), D the second
    /// differences of the coefficients, and the trace of the smoother B H.
    fn hat(&self, lambda: f64) -> (DMatrix<f64>, f64) {
        let b = self.design_matrix();
        let k = self.basis;
        let mut d = DMatrix::zeros(k - 2, k);
        for i in 0..k - 2 {
            d[(i, i)] = 1.0;
            d[(i, i + 1)] = -2.0;
            d[(i, i + 2)] = 1.0;
        }
        let normal = b.transpose() * &b + lambda * d.transpose() * &d;
        // B'B + lambda D'D is symmetric positive definite for lambda > 0 (the second
        // differences vanish on lines only, which B'B does not).
        let hat = match normal.cholesky() {
            Some(c) => c.solve(&b.transpose()),
            None => DMatrix::zeros(k, self.nodes),
        };
        let trace = (&b * &hat).trace();
        (hat, trace)
    }
}

/// A smooth function on the tensor grid of three axes: sum over the coefficients c_jkl of
/// b_j(x1) b_k(x2) b_l(x3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    /// Coefficients, axis 3 fastest.
    #[serde(with = "super::bits")]
    coefficients: Vec<f64>,
    /// The smoothing chosen per axis.
    pub lambdas: [f64; 3],
}

/// What a surface gives at a point: value, gradient, and the second derivatives along axis
/// 1 and each axis (d2f/dx1 dx_j).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    pub value: f64,
    pub gradient: [f64; 3],
    pub hessian_row1: [f64; 3],
}

impl Surface {
    /// Fits `data` (nodes of axis 1 x axis 2 x axis 3, axis 3 fastest) with the sandwich
    /// smoother, each axis's lambda chosen by GCV over [`LAMBDAS`]^3.
    pub(crate) fn fit(axes: &[Axis; 3], hats: &Hats, data: &[f64]) -> Surface {
        let n = data.len() as f64;
        let sizes = [axes[0].nodes, axes[1].nodes, axes[2].nodes];
        let mut best = (f64::INFINITY, [0usize; 3]);
        // Along axis 1 first: each partial product is reused across the later axes.
        for (i, (s1, t1)) in hats.smoothers[0].iter().enumerate() {
            let a1 = apply_hat(s1, data, sizes, 0);
            for (j, (s2, t2)) in hats.smoothers[1].iter().enumerate() {
                let a2 = apply_hat(s2, &a1, sizes, 1);
                for (k, (s3, t3)) in hats.smoothers[2].iter().enumerate() {
                    let fit = apply_hat(s3, &a2, sizes, 2);
                    let rss: f64 = fit.iter().zip(data).map(|(f, y)| (f - y).powi(2)).sum();
                    // The sandwich smoother is a Kronecker product: its trace is the product.
                    let gcv = n * rss / (n - t1 * t2 * t3).powi(2);
                    if gcv < best.0 {
                        best = (gcv, [i, j, k]);
                    }
                }
            }
        }
        let [i, j, k] = best.1;
        let sizes = [axes[0].nodes, axes[1].nodes, axes[2].nodes];
        let c1 = apply_hat(&hats.hats[0][i], data, sizes, 0);
        let sizes = [axes[0].basis, axes[1].nodes, axes[2].nodes];
        let c2 = apply_hat(&hats.hats[1][j], &c1, sizes, 1);
        let sizes = [axes[0].basis, axes[1].basis, axes[2].nodes];
        let coefficients = apply_hat(&hats.hats[2][k], &c2, sizes, 2);
        Surface { coefficients, lambdas: [LAMBDAS[i], LAMBDAS[j], LAMBDAS[k]] }
    }

    /// Number of coefficients.
    pub(crate) fn len(&self) -> usize {
        self.coefficients.len()
    }

    /// The surface at `x` (each coordinate clamped to its axis).
    pub(crate) fn jet(&self, axes: &[Axis; 3], x: [f64; 3]) -> Jet {
        let l = [axes[0].local(x[0]), axes[1].local(x[1]), axes[2].local(x[2])];
        let (n2, n3) = (axes[1].basis, axes[2].basis);
        let mut jet = Jet { value: 0.0, gradient: [0.0; 3], hessian_row1: [0.0; 3] };
        for a in 0..4 {
            for b in 0..4 {
                for c in 0..4 {
                    let index = ((l[0].first + a) * n2 + l[1].first + b) * n3 + l[2].first + c;
                    let w = self.coefficients[index];
                    let (v1, v2, v3) = (l[0].value[a], l[1].value[b], l[2].value[c]);
                    let (d1, d2, d3) = (l[0].d1[a], l[1].d1[b], l[2].d1[c]);
                    jet.value += w * v1 * v2 * v3;
                    jet.gradient[0] += w * d1 * v2 * v3;
                    jet.gradient[1] += w * v1 * d2 * v3;
                    jet.gradient[2] += w * v1 * v2 * d3;
                    jet.hessian_row1[0] += w * l[0].d2[a] * v2 * v3;
                    jet.hessian_row1[1] += w * d1 * d2 * v3;
                    jet.hessian_row1[2] += w * d1 * v2 * d3;
                }
            }
        }
        jet
    }
}

/// The per-axis hat matrices and smoothers for every lambda of [`LAMBDAS`], computed once
/// for all the surfaces of a map.
pub(crate) struct Hats {
    /// hats[axis][lambda]: H (basis x nodes).
    hats: [Vec<DMatrix<f64>>; 3],
    /// smoothers[axis][lambda]: (B H, its trace).
    smoothers: [Vec<(DMatrix<f64>, f64)>; 3],
}

impl Hats {
    pub(crate) fn new(axes: &[Axis; 3]) -> Hats {
        let per_axis = |axis: &Axis| {
            let b = axis.design_matrix();
            let pairs: Vec<(DMatrix<f64>, f64)> = LAMBDAS.iter().map(|&l| axis.hat(l)).collect();
            let smoothers = pairs.iter().map(|(h, t)| (&b * h, *t)).collect::<Vec<_>>();
            (pairs.into_iter().map(|(h, _)| h).collect::<Vec<_>>(), smoothers)
        };
        let (h0, s0) = per_axis(&axes[0]);
        let (h1, s1) = per_axis(&axes[1]);
        let (h2, s2) = per_axis(&axes[2]);
        Hats { hats: [h0, h1, h2], smoothers: [s0, s1, s2] }
    }
}

/// Multiplies the tensor `data` (sizes, last index fastest) along `axis` by `m` (rows x
/// sizes[axis]); the result has `m.nrows()` along that axis.
fn apply_hat(m: &DMatrix<f64>, data: &[f64], sizes: [usize; 3], axis: usize) -> Vec<f64> {
    let mut out_sizes = sizes;
    out_sizes[axis] = m.nrows();
    let mut out = vec![0.0; out_sizes.iter().product()];
    let index = |s: [usize; 3], i: [usize; 3]| (i[0] * s[1] + i[1]) * s[2] + i[2];
    let mut fibre = DVector::zeros(sizes[axis]);
    let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
    for p in 0..sizes[others[0]] {
        for q in 0..sizes[others[1]] {
            let mut i = [0usize; 3];
            i[others[0]] = p;
            i[others[1]] = q;
            for r in 0..sizes[axis] {
                i[axis] = r;
                fibre[r] = data[index(sizes, i)];
            }
            let result = m * &fibre;
            for r in 0..m.nrows() {
                i[axis] = r;
                out[index(out_sizes, i)] = result[r];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> [Axis; 3] {
        [
            Axis { lo: 0.0, hi: 2.0, nodes: 12, basis: 8 },
            Axis { lo: -1.0, hi: 1.0, nodes: 5, basis: 4 },
            Axis { lo: 1.0, hi: 3.0, nodes: 8, basis: 6 },
        ]
    }

    fn grid(axes: &[Axis; 3], f: impl Fn([f64; 3]) -> f64) -> Vec<f64> {
        let mut data = Vec::new();
        for i in 0..axes[0].nodes {
            for j in 0..axes[1].nodes {
                for k in 0..axes[2].nodes {
                    data.push(f([axes[0].node(i), axes[1].node(j), axes[2].node(k)]));
                }
            }
        }
        data
    }

    #[test]
    fn a_quadratic_is_reproduced_with_its_derivatives() {
        // A cubic spline holds every polynomial of degree <= 3 per axis; the second-difference
        // penalty costs a quadratic little, so the fit is close whatever lambda GCV takes.
        let axes = axes();
        let f = |x: [f64; 3]| 1.0 + 0.5 * x[0] - 0.2 * x[0] * x[0] + 0.3 * x[1] + 0.1 * x[0] * x[2];
        let surface = Surface::fit(&axes, &Hats::new(&axes), &grid(&axes, f));
        for x in [[0.3, 0.2, 1.5], [1.7, -0.8, 2.9], [1.0, 0.0, 2.0]] {
            let jet = surface.jet(&axes, x);
            assert!((jet.value - f(x)).abs() < 2e-3, "{} against {}", jet.value, f(x));
            let g = [0.5 - 0.4 * x[0] + 0.1 * x[2], 0.3, 0.1 * x[0]];
            for (a, (got, want)) in jet.gradient.iter().zip(g).enumerate() {
                assert!((got - want).abs() < 2e-2, "axis {a}: {got} against {want}");
            }
            assert!((jet.hessian_row1[0] + 0.4).abs() < 5e-2, "{}", jet.hessian_row1[0]);
            assert!((jet.hessian_row1[2] - 0.1).abs() < 5e-2, "{}", jet.hessian_row1[2]);
        }
    }

    #[test]
    fn the_derivatives_are_those_of_the_surface() {
        let axes = axes();
        let f = |x: [f64; 3]| (x[0] * 1.3).sin() * (1.0 + x[1] * x[1]) / x[2];
        let surface = Surface::fit(&axes, &Hats::new(&axes), &grid(&axes, f));
        let x = [0.77, 0.31, 2.2];
        let jet = surface.jet(&axes, x);
        let h = 1e-5;
        for a in 0..3 {
            let (mut p, mut m) = (x, x);
            p[a] += h;
            m[a] -= h;
            let central = (surface.jet(&axes, p).value - surface.jet(&axes, m).value) / (2.0 * h);
            assert!((jet.gradient[a] - central).abs() < 1e-6 * (1.0 + central.abs()), "axis {a}");
            let row = (surface.jet(&axes, p).gradient[0] - surface.jet(&axes, m).gradient[0]) / (2.0 * h);
            assert!((jet.hessian_row1[a] - row).abs() < 1e-5 * (1.0 + row.abs()), "axis {a}");
        }
    }

    #[test]
    fn noise_is_smoothed_towards_the_trend() {
        // A line plus alternating noise of 0.05: GCV smooths the noise rather than follows it.
        let axes = axes();
        let data: Vec<f64> = grid(&axes, |x| x[0])
            .iter()
            .enumerate()
            .map(|(i, y)| y + if i % 2 == 0 { 0.05 } else { -0.05 })
            .collect();
        let surface = Surface::fit(&axes, &Hats::new(&axes), &data);
        let worst = (0..50)
            .map(|i| {
                let x = [2.0 * i as f64 / 49.0, 0.1, 2.1];
                (surface.jet(&axes, x).value - x[0]).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.02, "worst deviation from the trend {worst}");
    }
}
