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

#[cfg(test)]
fn binomial(n: usize, k: usize) -> f64 {
    factorial(n) / (factorial(k) * factorial(n - k))
}

/// The rest-to-rest profile of one segment. With lags `M_0..M_(r-1)` (in
/// steps) the scalar input is `amplitude` times the pattern
///
/// ```text
/// box_(M_0) * (1 - z^-M_1) * ... * (1 - z^-M_(r-1))
/// ```
///
/// a signed sum of boxes of `M_0` steps at every subset sum of the other
/// lags. Its velocity is a convolution of r boxes, so the chain moves from
/// rest by exactly `amplitude * dt^r * M_0 * ... * M_(r-1)` and ends at rest,
/// under forward Euler and under the zero-order hold alike, for any lags.
/// Equal lags give a cardinal B-spline; lags `(1, 1, 2)` give `+ - - +`, the
/// time-optimal bang-bang of the triple integrator. The lag ratios are
/// chosen per order to minimise the duration for the input bound.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Lags in steps.
    pub lags: Vec<usize>,
    /// Scalar input amplitude.
    pub amplitude: f64,
    /// The pattern: input at each step divided by the amplitude.
    pattern: Vec<f64>,
}

/// The unit pattern of a lag vector (see [`Profile`]).
fn pattern(lags: &[usize]) -> Vec<f64> {
    let (box_len, rest) = lags.split_first().expect("at least one lag");
    if rest.iter().all(|m| m == box_len) {
        // Equal lags: block b holds (-1)^b C(r-1, b); no subsets to enumerate,
        // so any order works.
        let r = lags.len();
        let mut coefficient = 1.0f64;
        let mut out = Vec::with_capacity(r * box_len);
        for b in 0..r {
            if b > 0 {
                coefficient *= (r - b) as f64 / b as f64;
            }
            let sign = if b % 2 == 0 { 1.0 } else { -1.0 };
            out.extend(std::iter::repeat_n(sign * coefficient, *box_len));
        }
        return out;
    }
    let len = box_len + rest.iter().sum::<usize>();
    let mut diff = vec![0i64; len + 1];
    for subset in 0..(1usize << rest.len()) {
        let offset: usize = rest
            .iter()
            .enumerate()
            .filter(|(i, _)| subset & (1 << i) != 0)
            .map(|(_, m)| m)
            .sum();
        let sign = if subset.count_ones() % 2 == 0 { 1 } else { -1 };
        diff[offset] += sign;
        diff[offset + box_len] -= sign;
    }
    let mut value = 0i64;
    diff[..len]
        .iter()
        .map(|d| {
            value += d;
            value as f64
        })
        .collect()
}

/// Orders up to this have their lag ratios searched; above, equal lags.
const SEARCHED_ORDERS: usize = 12;

/// Lag ratios and the peak of their pattern.
type LagRatios = (Vec<usize>, f64);

/// The best lag ratios for an order and their pattern's peak, found once.
///
/// The duration per unit length of ratios λ is `Σλ · (peak(λ) / Πλ)^(1/r)`
/// (independent of the length, the bound and the period up to rounding), so
/// the multisets of ratios in 1..=4 that contain a 1 are searched once per order.
fn best_ratios(order: usize) -> LagRatios {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static CACHE: OnceLock<Mutex<HashMap<usize, LagRatios>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(found) = cache.lock().expect("not poisoned").get(&order) {
        return found.clone();
    }
    let equal = vec![1; order];
    let peak_of = |l: &[usize]| pattern(l).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let score = |l: &[usize], peak: f64| {
        let sum: usize = l.iter().sum();
        let product: f64 = l.iter().map(|&x| x as f64).product();
        sum as f64 * (peak / product).powf(1.0 / order as f64)
    };
    let mut best = (equal.clone(), peak_of(&equal));
    if order <= SEARCHED_ORDERS {
        let mut best_score = score(&best.0, best.1);
        // Nondecreasing sequences over 1..=4 starting with 1.
        let mut current = vec![1usize; order];
        loop {
            let peak = peak_of(&current);
            let s = score(&current, peak);
            if s < best_score - 1e-12 {
                best_score = s;
                best = (current.clone(), peak);
            }
            // Next nondecreasing sequence (the first entry stays 1).
            let Some(i) = (1..order).rev().find(|&i| current[i] < 4) else {
                break;
            };
            let v = current[i] + 1;
            for x in current[i..].iter_mut() {
                *x = v;
            }
        }
    }
    cache
        .lock()
        .expect("not poisoned")
        .insert(order, best.clone());
    best
}

impl Profile {
    /// The fastest profile of the best shape for this order that moves
    /// `length` with scalar input at most `bound`, on the period `dt`.
    pub fn new(length: f64, bound: f64, order: usize, dt: f64) -> Profile {
        Profile::within(length, bound, order, dt, usize::MAX).expect("no step limit")
    }

    /// [`Profile::new`], or `None` when it would take more than `max_steps`
    /// steps (a tiny input bound or period makes it astronomically long):
    /// the length is checked before anything is allocated.
    pub fn within(
        length: f64,
        bound: f64,
        order: usize,
        dt: f64,
        max_steps: usize,
    ) -> Option<Profile> {
        let (ratios, peak) = best_ratios(order);
        let product: f64 = ratios.iter().map(|&x| x as f64).product();
        // amplitude * peak <= bound and amplitude * dt^r * product * m^r = length.
        let m = (length * peak / (bound * product)).powf(1.0 / order as f64) / dt;
        let ratio_sum: f64 = ratios.iter().map(|&x| x as f64).sum();
        let steps = m.ceil().max(1.0) * ratio_sum;
        if !(steps.is_finite() && steps <= max_steps as f64) {
            return None;
        }
        let m = (m.ceil() as usize).max(1);
        let lags: Vec<usize> = ratios.iter().map(|&x| x * m).collect();
        let steps_product: f64 = lags.iter().map(|&x| x as f64).product();
        Some(Profile {
            amplitude: length / (dt.powi(order as i32) * steps_product),
            pattern: pattern(&lags),
            lags,
        })
    }

    /// Number of steps until the chain is at rest again.
    pub fn steps(&self) -> usize {
        self.pattern.len()
    }

    /// The scalar input at step k.
    pub fn input(&self, k: usize) -> f64 {
        self.pattern.get(k).map_or(0.0, |p| p * self.amplitude)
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
        for order in 1..=12 {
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
    fn searched_shapes_beat_the_b_spline_and_match_known_optima() {
        assert_eq!(
            best_ratios(3).0,
            vec![1, 1, 2],
            "+ - - + is optimal for r = 3"
        );
        for r in 2..=12 {
            let (ratios, peak) = best_ratios(r);
            let sum: usize = ratios.iter().sum();
            let product: f64 = ratios.iter().map(|&x| x as f64).product();
            let searched = sum as f64 * (peak / product).powf(1.0 / r as f64);
            let b_spline = r as f64 * binomial(r - 1, (r - 1) / 2).powf(1.0 / r as f64);
            assert!(searched <= b_spline + 1e-12, "r = {r}");
        }
    }

    #[test]
    fn double_integrator_profile_is_time_optimal() {
        // Bang-bang over distance L with |u| <= 1 takes 2 sqrt(L).
        let p = Profile::new(4.0, 1.0, 2, 0.001);
        assert!((p.steps() as f64 * 0.001 - 4.0).abs() < 0.01);
    }
}
