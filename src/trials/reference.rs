//! The benchmark's example controller: it always declares the instance
//! realizable and drives the state by LQR (Q = I, R = I) to the centre of each
//! goal in turn, at rest, switching to the next goal once the norm of the
//! state error falls below 0.01.

use crate::control::{discretize, lqr, Gain, Model};
use crate::geometry::BoxRegion;
use crate::spec::Problem;

/// The reference controller for one problem.
pub struct ReferenceLqr {
    gain: Gain,
    targets: Vec<Vec<f64>>,
    dt: f64,
}

/// Computes the gain (the controller's decision); `None` if no stabilising gain exists.
pub fn reference_lqr(problem: &Problem, dt: f64) -> Option<ReferenceLqr> {
    let (a, b) = discretize(problem.order, dt, Model::Euler);
    let gain = lqr(&a, &b, 1.0, 1.0).ok()?;
    // Generated and benchmark goals are boxes; a polytope goal has no centre
    // here, so the controller holds the start for it (and fails that goal).
    let targets = problem
        .regions
        .iter()
        .map(|g| {
            g.shape
                .as_box()
                .map_or_else(|| problem.start().to_vec(), BoxRegion::center)
        })
        .collect();
    Some(ReferenceLqr { gain, targets, dt })
}

impl ReferenceLqr {
    /// Simulates `duration` seconds with the benchmark's forward Euler; returns
    /// states and the (saturated) inputs applied after each.
    pub fn simulate(&self, problem: &Problem, duration: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let (d, r) = (problem.dims, problem.order);
        let steps = (duration / self.dt).round() as usize;
        let mut x = problem.init.clone();
        let mut goal = 0;
        let mut states = Vec::with_capacity(steps + 1);
        let mut inputs = Vec::with_capacity(steps + 1);
        for _ in 0..steps {
            let target = &self.targets[goal % self.targets.len().max(1)];
            let error: Vec<f64> = (0..d * r)
                .map(|i| x[i] - if i < d { target[i] } else { 0.0 })
                .collect();
            if error.iter().map(|e| e * e).sum::<f64>().sqrt() < 0.01 {
                goal += 1;
            }
            let target = &self.targets[goal % self.targets.len().max(1)];
            let mut u: Vec<f64> = (0..d)
                .map(|j| {
                    -(0..r)
                        .map(|i| {
                            self.gain.k[i] * (x[i * d + j] - if i == 0 { target[j] } else { 0.0 })
                        })
                        .sum::<f64>()
                })
                .collect();
            if let Some(b) = problem.input.as_box() {
                for (j, v) in u.iter_mut().enumerate() {
                    *v = v.clamp(b.lo[j], b.hi[j]);
                }
            }
            states.push(x.clone());
            let mut next = x.clone();
            for j in 0..d {
                for i in 0..r - 1 {
                    next[i * d + j] += self.dt * x[(i + 1) * d + j];
                }
                next[(r - 1) * d + j] += self.dt * u[j];
            }
            inputs.push(u);
            x = next;
        }
        states.push(x);
        inputs.push(vec![0.0; d]);
        (states, inputs)
    }
}
