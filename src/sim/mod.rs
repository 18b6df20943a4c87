//! Closed-loop simulation: the reference of a certified polyline tracked by
//! LQR, stepped by the benchmark's forward Euler or the exact zero-order hold,
//! inputs saturated to U; hands a `Trajectory` to `verify` and `report`.

#![allow(non_snake_case)]

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::control::{discretize, input_bound, Gain, Model, Profile};
use crate::geometry::Shape;
use crate::plan::Polyline;

/// Options for [`simulate`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct SimOptions {
    /// Stepping model.
    pub model: Model,
    /// Complete cycles to run (when `duration` is not given).
    pub cycles: usize,
    /// Simulated seconds to run instead of a number of cycles.
    pub duration: Option<f64>,
    /// Share of the input bound the reference may use (the rest is left to feedback).
    pub input_share: f64,
    /// Bound of a uniform disturbance added to every state entry each step.
    pub disturbance: f64,
    /// Seed of the disturbance.
    pub seed: u64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            model: Model::Euler,
            cycles: 2,
            duration: None,
            input_share: 0.95,
            disturbance: 0.0,
            seed: 1,
        }
    }
}

/// A simulated run, sampled every `dt` seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Sample period.
    pub dt: f64,
    /// States in the benchmark's layout (`x[i * d + j]`), one per sample.
    pub states: Vec<Vec<f64>>,
    /// Inputs applied from each sample to the next (the last is zero).
    pub inputs: Vec<Vec<f64>>,
    /// Sample index at which each cycle of the polyline begins.
    pub cycle_starts: Vec<usize>,
}

/// Most samples one run may hold; memory is checked too, before allocating.
pub const MAX_SAMPLES: usize = 100_000_000;

/// Why a run was not simulated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A size derived from the input is beyond the limits.
    #[error("the run would need {needed} samples ({what}), beyond the limit of {limit} (or the memory budget)")]
    TooManySamples {
        /// What needs them.
        what: &'static str,
        /// How many (saturating).
        needed: f64,
        /// The limit.
        limit: usize,
    },
}

fn too_many(what: &'static str, needed: f64) -> SimError {
    SimError::TooManySamples {
        what,
        needed,
        limit: MAX_SAMPLES,
    }
}

/// Bytes one sample of a chain of dimension d and order r holds.
fn sample_bytes(d: usize, order: usize) -> usize {
    (d * order + d) * std::mem::size_of::<f64>() + 2 * std::mem::size_of::<Vec<f64>>()
}

/// The reference for one polyline: per step, the position offset, its
/// derivatives and the feed-forward input, all as d-by-r data.
struct Reference {
    /// Per step: reference state in the benchmark layout.
    states: Vec<Vec<f64>>,
    /// Per step: feed-forward input.
    inputs: Vec<Vec<f64>>,
}

fn segments_reference(
    points: &[&[f64]],
    u: &Shape,
    order: usize,
    dt: f64,
    share: f64,
    model: Model,
) -> Result<Reference, SimError> {
    let d = points[0].len();
    let (A, B) = discretize(order, dt, model);
    let mut states = Vec::new();
    let mut inputs = Vec::new();
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        let length = delta.iter().map(|v| v * v).sum::<f64>().sqrt();
        if length == 0.0 {
            continue;
        }
        let e: Vec<f64> = delta.iter().map(|v| v / length).collect();
        let left = MAX_SAMPLES - states.len();
        let profile = Profile::within(length, input_bound(u, &e, share), order, dt, left)
            .filter(|p| crate::limits::fits(p.steps(), sample_bytes(d, order)))
            .ok_or_else(|| too_many("a segment at this input bound and period", f64::INFINITY))?;
        let mut s = DVector::<f64>::zeros(order);
        for k in 0..profile.steps() {
            let mut x = vec![0.0; d * order];
            for j in 0..d {
                x[j] = a[j] + e[j] * s[0];
                for i in 1..order {
                    x[i * d + j] = e[j] * s[i];
                }
            }
            let v = profile.input(k);
            states.push(x);
            inputs.push(e.iter().map(|ej| ej * v).collect());
            s = &A * s + &B * v;
        }
    }
    Ok(Reference { states, inputs })
}

/// Saturates an input to U (exactly, for a box).
fn saturate(u: &mut [f64], set: &Shape) {
    match set {
        Shape::Box(b) => {
            for (j, v) in u.iter_mut().enumerate() {
                *v = v.clamp(b.lo[j], b.hi[j]);
            }
        }
        Shape::Polytope(p) => {
            // Scale towards 0 (inside U) until every row holds.
            let worst =
                p.h.iter()
                    .zip(&p.k)
                    .map(|(row, k)| row.iter().zip(u.iter()).map(|(a, b)| a * b).sum::<f64>() / k)
                    .fold(0.0, f64::max);
            if worst > 1.0 {
                let scale = (1.0 / worst) * (1.0 - 1e-12);
                for v in u.iter_mut() {
                    *v *= scale;
                }
            }
        }
    }
}

/// Simulates the polyline's reference under LQR feedback from `init`.
///
/// # Arguments
/// * `polyline`: the certified waypoints.
/// * `init`: the initial state (benchmark layout).
/// * `u`: the input set; inputs are saturated to it.
/// * `order`, `dt`: the chain and the sample period.
/// * `gain`: the LQR gain of one axis (for the same model and period).
///
/// # Returns
/// The sampled trajectory: the prefix once, then cycles until `cycles`
/// complete or `duration` seconds have passed.
pub fn simulate(
    polyline: &Polyline,
    init: &[f64],
    u: &Shape,
    order: usize,
    dt: f64,
    gain: &Gain,
    options: &SimOptions,
) -> Result<Trajectory, SimError> {
    let d = polyline.prefix[0].point.len();
    let prefix_points: Vec<&[f64]> = polyline.prefix.iter().map(|w| w.point.as_slice()).collect();
    let mut cycle_points: Vec<&[f64]> =
        vec![prefix_points.last().expect("the prefix holds the start")];
    cycle_points.extend(polyline.cycle.iter().map(|w| w.point.as_slice()));
    let prefix = segments_reference(
        &prefix_points,
        u,
        order,
        dt,
        options.input_share,
        options.model,
    )?;
    let cycle = segments_reference(
        &cycle_points,
        u,
        order,
        dt,
        options.input_share,
        options.model,
    )?;
    let total_steps = match options.duration {
        Some(seconds) => (seconds / dt).round(),
        None => {
            prefix.states.len() as f64
                + options.cycles as f64 * cycle.states.len().max(1) as f64
                + 1.0
        }
    };
    let fits = total_steps.is_finite()
        && total_steps < MAX_SAMPLES as f64
        && crate::limits::fits(total_steps as usize + 1, sample_bytes(d, order));
    if !fits {
        return Err(too_many("the requested duration or cycles", total_steps));
    }
    let total_steps = total_steps as usize;
    let (A, B) = discretize(order, dt, options.model);
    let K = DMatrix::from_row_slice(1, order, &gain.k);
    let rest: Vec<f64> = {
        let mut x = vec![0.0; d * order];
        x[..d].copy_from_slice(prefix_points.last().expect("non-empty"));
        x
    };
    let reference = |k: usize| -> (&[f64], Vec<f64>) {
        if k < prefix.states.len() {
            (&prefix.states[k], prefix.inputs[k].clone())
        } else if cycle.states.is_empty() {
            (&rest, vec![0.0; d])
        } else {
            let c = (k - prefix.states.len()) % cycle.states.len();
            (&cycle.states[c], cycle.inputs[c].clone())
        }
    };
    let mut rng = options.seed.max(1);
    let mut noise = move || {
        // xorshift64*: deterministic, dependency-free disturbance.
        rng ^= rng >> 12;
        rng ^= rng << 25;
        rng ^= rng >> 27;
        (rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut x = init.to_vec();
    let mut states = Vec::with_capacity(total_steps + 1);
    let mut inputs = Vec::with_capacity(total_steps + 1);
    for k in 0..total_steps {
        let (x_ref, mut input) = reference(k);
        // Where the reference is at rest on an axis (at a waypoint, or held
        // still), a state within rounding of it is put exactly on it: a run
        // that must reach a corner or stay on a face then does so exactly. The
        // change is below 1e-12 relative, far inside the stepping tolerance
        // that `verify` allows.
        for j in 0..d {
            let at_rest = (1..order).all(|i| x_ref[i * d + j] == 0.0);
            let close = (0..order).all(|i| {
                (x[i * d + j] - x_ref[i * d + j]).abs() <= 1e-12 * (1.0 + x_ref[i * d + j].abs())
            });
            if at_rest && close {
                for i in 0..order {
                    x[i * d + j] = x_ref[i * d + j];
                }
            }
        }
        for j in 0..d {
            let error: Vec<f64> = (0..order)
                .map(|i| x[i * d + j] - x_ref[i * d + j])
                .collect();
            let feedback: f64 = (0..order).map(|i| K[(0, i)] * error[i]).sum();
            input[j] -= feedback;
        }
        saturate(&mut input, u);
        states.push(x.clone());
        // Step each axis of the chain.
        let mut next = vec![0.0; d * order];
        for j in 0..d {
            let axis = DVector::from_iterator(order, (0..order).map(|i| x[i * d + j]));
            let stepped = &A * axis + &B * input[j];
            for i in 0..order {
                next[i * d + j] = stepped[i];
            }
        }
        if options.disturbance > 0.0 {
            for v in next.iter_mut() {
                *v += options.disturbance * noise();
            }
        }
        inputs.push(input);
        x = next;
    }
    states.push(x);
    inputs.push(vec![0.0; d]);
    let cycle_starts = if cycle.states.is_empty() {
        // The cycle is to stay at rest where the prefix ends.
        vec![
            prefix.states.len(),
            total_steps.max(prefix.states.len() + 1),
        ]
    } else {
        (prefix.states.len()..=total_steps)
            .step_by(cycle.states.len())
            .collect()
    };
    Ok(Trajectory {
        dt,
        states,
        inputs,
        cycle_starts,
    })
}
