//! Chains of integrators: discretisations, exact rest-to-rest input profiles
//! along straight segments, and LQR gains from a discrete Riccati equation
//! solved by doubling; hands a `Reference` and a `Gain` to `sim`.
//!
//! Every axis of the chain is the same r-th order integrator, so one r-by-r
//! Riccati solve serves all d axes.

#![allow(non_snake_case)]

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::geometry::Shape;

/// How the continuous chain is stepped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// The benchmark's forward Euler: `x_i += dt * x_(i+1)`, then `x_(r-1) += dt * u`.
    Euler,
    /// The exact zero-order hold of the continuous chain.
    Zoh,
}

/// The one-axis discrete system `x+ = A x + B u` of an r-th order chain.
pub fn discretize(order: usize, dt: f64, model: Model) -> (DMatrix<f64>, DVector<f64>) {
    let r = order;
    match model {
        Model::Euler => {
            let mut A = DMatrix::identity(r, r);
            for i in 0..r - 1 {
                A[(i, i + 1)] = dt;
            }
            let mut B = DVector::zeros(r);
            B[r - 1] = dt;
            (A, B)
        }
        Model::Zoh => {
            // exp(dt N) for the nilpotent shift N is a finite sum.
            let mut A = DMatrix::zeros(r, r);
            let mut B = DVector::zeros(r);
            for i in 0..r {
                for j in i..r {
                    A[(i, j)] = dt.powi((j - i) as i32) / factorial(j - i);
                }
                B[i] = dt.powi((r - i) as i32) / factorial(r - i);
            }
            (A, B)
        }
    }
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

fn binomial(n: usize, k: usize) -> f64 {
    factorial(n) / (factorial(k) * factorial(n - k))
}

/// The rest-to-rest profile of one segment: the scalar input is `amplitude`
/// times `(-1)^m C(r-1, m)` during block m (m = 0..r-1) of `block_steps`
/// steps each. Its velocity is a cardinal B-spline of order r with knot
/// spacing `block_steps * dt`; it moves the chain from rest by exactly
/// `amplitude * (block_steps * dt)^r` and ends at rest, under forward Euler
/// and under the zero-order hold alike.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Steps per block.
    pub block_steps: usize,
    /// Scalar input amplitude.
    pub amplitude: f64,
    /// Order of the chain.
    pub order: usize,
}

impl Profile {
    /// The fastest profile of this shape that moves `length` with scalar
    /// input at most `bound`, on the period `dt`.
    pub fn new(length: f64, bound: f64, order: usize, dt: f64) -> Profile {
        let peak = binomial(order - 1, (order - 1) / 2);
        // amplitude * peak <= bound and amplitude * T^r = length.
        let t = (length * peak / bound).powf(1.0 / order as f64);
        let block_steps = ((t / dt).ceil() as usize).max(1);
        let duration = block_steps as f64 * dt;
        Profile {
            block_steps,
            amplitude: length / duration.powi(order as i32),
            order,
        }
    }

    /// Number of steps until the chain is at rest again.
    pub fn steps(&self) -> usize {
        self.order * self.block_steps
    }

    /// The scalar input at step k.
    pub fn input(&self, k: usize) -> f64 {
        let block = k / self.block_steps;
        if block >= self.order {
            return 0.0;
        }
        let sign = if block.is_multiple_of(2) { 1.0 } else { -1.0 };
        sign * binomial(self.order - 1, block) * self.amplitude
    }
}

/// The largest scalar speed of the input along unit direction `e` that stays
/// inside `U` scaled by `fraction`; for a box, `min_j bound_j / |e_j|`.
pub fn input_bound(u: &Shape, e: &[f64], fraction: f64) -> f64 {
    match u {
        Shape::Box(b) => {
            e.iter()
                .enumerate()
                .filter(|(_, &x)| x != 0.0)
                .map(|(j, &x)| if x > 0.0 { b.hi[j] / x } else { b.lo[j] / x })
                .fold(f64::INFINITY, f64::min)
                * fraction
        }
        Shape::Polytope(p) => {
            p.h.iter()
                .zip(&p.k)
                .map(|(row, k)| {
                    let along: f64 = row.iter().zip(e).map(|(a, b)| a * b).sum();
                    if along > 0.0 {
                        k / along
                    } else {
                        f64::INFINITY
                    }
                })
                .fold(f64::INFINITY, f64::min)
                * fraction
        }
    }
}

/// An LQR gain for one axis with its quality figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gain {
    /// The feedback row: `u = u_ref - K (x - x_ref)` for each axis.
    pub k: Vec<f64>,
    /// Relative residual of the discrete Riccati equation.
    pub residual: f64,
    /// Spectral radius of `A - B K`.
    pub spectral_radius: f64,
    /// Doubling iterations used.
    pub iterations: usize,
}

/// Why no gain came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The doubling iteration met a singular matrix or did not converge.
    #[error("the Riccati solve failed: {0}")]
    Riccati(String),
    /// The closed loop is not stable, or the solution is not accurate.
    #[error(
        "the LQR gain is not trustworthy: residual {residual:.1e}, spectral radius {radius:.6}"
    )]
    IllConditioned {
        /// Relative Riccati residual.
        residual: f64,
        /// Spectral radius of the closed loop.
        radius: f64,
    },
}

/// Solves the discrete algebraic Riccati equation
/// `P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q` with `Q = q I`, `R = rho` by the
/// structure-preserving doubling algorithm, and returns the LQR gain.
///
/// # Complexity
/// A dozen or so iterations of O(r^3) each.
///
/// # References
/// E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling
/// algorithm for continuous-time algebraic Riccati equations", LAA 2005
/// (the discrete-time form).
pub fn lqr(A: &DMatrix<f64>, B: &DVector<f64>, q: f64, rho: f64) -> Result<Gain, ControlError> {
    let r = A.nrows();
    let I = DMatrix::<f64>::identity(r, r);
    let mut Ak = A.clone();
    let mut Gk = B * B.transpose() / rho;
    let mut Hk = I.clone() * q;
    let mut iterations = 0;
    loop {
        iterations += 1;
        let W = &I + &Gk * &Hk;
        let lu = W.clone().lu();
        let Winv_A = lu
            .solve(&Ak)
            .ok_or_else(|| ControlError::Riccati("singular I + G H".into()))?;
        let Winv_G = lu
            .solve(&Gk)
            .ok_or_else(|| ControlError::Riccati("singular I + G H".into()))?;
        let A_next = &Ak * &Winv_A;
        let G_next = &Gk + &Ak * &Winv_G * Ak.transpose();
        let H_next = &Hk + Ak.transpose() * &Hk * &Winv_A;
        let change = (&H_next - &Hk).norm() / H_next.norm().max(1e-300);
        Ak = A_next;
        Gk = G_next;
        Hk = H_next;
        if !Hk.iter().all(|v| v.is_finite()) {
            return Err(ControlError::Riccati("the iteration diverged".into()));
        }
        if change < 1e-15 || iterations >= 60 {
            break;
        }
    }
    let P = (&Hk + Hk.transpose()) * 0.5;
    let s = rho + (B.transpose() * &P * B)[(0, 0)];
    let K = (B.transpose() * &P * A) / s;
    let residual = riccati_residual(A, B, &P, q, rho);
    let closed = A - B * &K;
    let spectral_radius = closed
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    if !(residual < 1e-8 && spectral_radius < 1.0) {
        return Err(ControlError::IllConditioned {
            residual,
            radius: spectral_radius,
        });
    }
    Ok(Gain {
        k: K.iter().copied().collect(),
        residual,
        spectral_radius,
        iterations,
    })
}

/// `||A'PA - P - A'PB (R + B'PB)^-1 B'PA + Q|| / ||P||`.
pub fn riccati_residual(
    A: &DMatrix<f64>,
    B: &DVector<f64>,
    P: &DMatrix<f64>,
    q: f64,
    rho: f64,
) -> f64 {
    let r = A.nrows();
    let s = rho + (B.transpose() * P * B)[(0, 0)];
    let PB = P * B;
    let term = A.transpose() * &PB * PB.transpose() * A / s;
    let R = A.transpose() * P * A - P - term + DMatrix::<f64>::identity(r, r) * q;
    R.norm() / P.norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn simulate(profile: &Profile, order: usize, dt: f64, model: Model) -> DVector<f64> {
        let (A, B) = discretize(order, dt, model);
        let mut x = DVector::zeros(order);
        for k in 0..profile.steps() {
            x = &A * x + &B * profile.input(k);
        }
        x
    }

    #[test]
    fn profiles_move_rest_to_rest_exactly_in_both_models() {
        for order in 1..=6 {
            for model in [Model::Euler, Model::Zoh] {
                let p = Profile::new(7.5, 1.0, order, 0.05);
                let x = simulate(&p, order, 0.05, model);
                assert!((x[0] - 7.5).abs() < 1e-9, "order {order} {model:?}: {x}");
                for i in 1..order {
                    assert!(x[i].abs() < 1e-9, "order {order} {model:?}: {x}");
                }
                let peak = (0..p.steps()).map(|k| p.input(k).abs()).fold(0.0, f64::max);
                assert!(peak <= 1.0 + 1e-12);
            }
        }
    }

    #[test]
    fn double_integrator_profile_is_time_optimal() {
        // Bang-bang over distance L with |u| <= 1 takes 2 sqrt(L).
        let p = Profile::new(4.0, 1.0, 2, 0.001);
        assert!((p.steps() as f64 * 0.001 - 4.0).abs() < 0.01);
    }
}
