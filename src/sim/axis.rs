//! One axis's program through the corridor, and its two solvers: Clarabel,
//! general and exact to its tolerances, and an interior-point method built
//! on the program's own structure, many times faster.
//!
//! Every inequality of the program bounds a single variable (an input, a
//! position, a derivative), and the equalities are the stepping model plus
//! a few more (positions fixed on a face, the cycle's closure). A
//! primal-dual interior-point step is then an equality-constrained
//! quadratic program with a diagonal Hessian, which the Riccati recursion
//! of a linear-quadratic regulator solves in time linear in the number of
//! samples; the few other equalities border it (their Schur complement is
//! as small as they are few).

#![allow(non_snake_case)]

use crate::sparse::{csc, solve};
use clarabel::solver::SupportedConeT;
use nalgebra::{DMatrix, DVector};

/// Clarabel's iterations per program.
const CLARABEL_ITERATIONS: u32 = 60;

/// How an axis's program is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum AxisSolver {
    /// Clarabel, to its default tolerances.
    Clarabel,
    /// The interior-point method on the program's structure.
    Structured,
}

/// One axis's program over block inputs `u_0..u_(N-1)` and states
/// `x_1..x_N` at block ends: `x_(k+1) = A_k x_k + B_k u_k`,
/// `u_lo <= u_k <= u_hi`, `lo_k <= x_(k+1)[0] <= hi_k`,
/// `|x_k[i]| <= state_bounds[i]`, `x_N = x_P`; the least input energy
/// (a small weight keeps the solution unique and smooth).
pub(super) struct AxisProgram<'a> {
    /// Per block, its map `(A_k, B_k)`.
    pub maps: Vec<(&'a DMatrix<f64>, &'a DVector<f64>)>,
    pub x0: &'a [f64],
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub u_lo: f64,
    pub u_hi: f64,
    pub state_bounds: &'a [f64],
    /// `P`: the block end the last one equals, 0 for the start.
    pub cycle_first: usize,
    pub solver: AxisSolver,
}

/// The input energy's weight.
const ENERGY: f64 = 1e-2;

impl AxisProgram<'_> {
    /// The inputs, when the solver finds the program feasible.
    pub fn solve(&self) -> Option<Vec<f64>> {
        match self.solver {
            AxisSolver::Clarabel => self.solve_by_clarabel(),
            // A program the method does not lay out (an empty range) is
            // Clarabel's to judge.
            AxisSolver::Structured => match Structure::of(self) {
                Some(structure) => match structure.solve() {
                    Outcome::Solved(u) => Some(u),
                    Outcome::Infeasible | Outcome::Undecided => None,
                },
                None => self.solve_by_clarabel(),
            },
        }
    }

    /// The inputs, when Clarabel reports `Solved`.
    fn solve_by_clarabel(&self) -> Option<Vec<f64>> {
        let n = self.lo.len();
        let r = self.x0.len();
        let u = |k: usize| k;
        // State entry i of sample k (k >= 1).
        let x = |k: usize, i: usize| n + (k - 1) * r + i;
        let vars = n + n * r;
        let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
        let mut b = Vec::new();
        let mut row = 0;
        // Zero cone: dynamics, the cycle's closure, positions fixed on an axis.
        for (k, (A, B)) in self.maps.iter().enumerate() {
            for i in 0..r {
                triplets.push((row, x(k + 1, i), 1.0));
                triplets.push((row, u(k), -B[i]));
                let mut rhs = 0.0;
                for l in 0..r {
                    let a = A[(i, l)];
                    if a == 0.0 {
                        continue;
                    }
                    if k == 0 {
                        rhs += a * self.x0[l];
                    } else {
                        triplets.push((row, x(k, l), -a));
                    }
                }
                b.push(rhs);
                row += 1;
            }
        }
        for i in 0..r {
            triplets.push((row, x(n, i), 1.0));
            if self.cycle_first == 0 {
                b.push(self.x0[i]);
            } else {
                triplets.push((row, x(self.cycle_first, i), -1.0));
                b.push(0.0);
            }
            row += 1;
        }
        for k in 0..n {
            if self.lo[k] == self.hi[k] {
                triplets.push((row, x(k + 1, 0), 1.0));
                b.push(self.lo[k]);
                row += 1;
            }
        }
        let zero_rows = row;
        for k in 0..n {
            triplets.push((row, u(k), 1.0));
            b.push(self.u_hi);
            triplets.push((row + 1, u(k), -1.0));
            b.push(-self.u_lo);
            row += 2;
            if self.lo[k] < self.hi[k] {
                triplets.push((row, x(k + 1, 0), 1.0));
                b.push(self.hi[k]);
                triplets.push((row + 1, x(k + 1, 0), -1.0));
                b.push(-self.lo[k]);
                row += 2;
            }
            for (i, &bound) in self.state_bounds.iter().enumerate() {
                if bound.is_finite() {
                    triplets.push((row, x(k + 1, i), 1.0));
                    triplets.push((row + 1, x(k + 1, i), -1.0));
                    b.extend([bound, bound]);
                    row += 2;
                }
            }
        }
        let cones = [
            SupportedConeT::ZeroConeT(zero_rows),
            SupportedConeT::NonnegativeConeT(row - zero_rows),
        ];
        let a = csc(row, vars, &mut triplets);
        let mut p_triplets: Vec<(usize, usize, f64)> = (0..n).map(|k| (k, k, ENERGY)).collect();
        let p = csc(vars, vars, &mut p_triplets);
        let q = vec![0.0; vars];
        let mut x = solve(&p, &q, &a, &b, &cones, CLARABEL_ITERATIONS)?;
        x.truncate(n);
        Some(x)
    }
}

/// Most iterations of the structured method; a program it has not solved
/// by then is taken for infeasible (on dense 007's programs, Clarabel's
/// verdicts came within 7 to 18 iterations, and this method's solutions
/// within 9 to 17).
const MAX_ITERATIONS: usize = 40;

/// The residual of the equalities deemed met, against the program's scale.
const PRIMAL_TOLERANCE: f64 = 1e-9;

/// The residual of stationarity deemed met, against the multipliers' size.
const DUAL_TOLERANCE: f64 = 1e-7;

/// The mean complementarity deemed met.
const GAP_TOLERANCE: f64 = 1e-9;

/// The least size of the multipliers read as a certificate of infeasibility.
const CERTIFICATE_SIZE: f64 = 1e3;

/// Terms of a certificate deemed zero, and the margin it must clear, against its size.
const CERTIFICATE_TOLERANCE: f64 = 1e-8;

/// The shortest step the method goes on from.
const SMALLEST_STEP: f64 = 1e-10;

/// Share of the way to a bound a step goes at most.
const STEP_SHARE: f64 = 0.99;

/// The program laid out for the structured method. Variables are numbered
/// as Clarabel's: `u_k` is `k`, state entry `i` of block end `k >= 1` is
/// `n + (k - 1) r + i`.
struct Structure {
    n: usize,
    r: usize,
    /// Per block, `A_k` row by row.
    a: Vec<f64>,
    /// Per block, `B_k`.
    b: Vec<f64>,
    x0: Vec<f64>,
    /// Per variable, its bounds (infinite where there is none; `lo < hi`).
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// The equalities beyond the stepping model, as (terms, right side).
    equalities: Vec<(Vec<(usize, f64)>, f64)>,
}

/// The Riccati recursion's factors for one Hessian: per block `k`, the
/// value's Hessian `P_(k+1)` after it, `P_(k+1) B_k`, `S_k` and the
/// feedback `K_k`.
struct Factors {
    p: Vec<f64>,
    pb: Vec<f64>,
    s: Vec<f64>,
    k: Vec<f64>,
}

/// How the structured method ends.
#[derive(Debug)]
enum Outcome {
    /// Within its tolerances: the inputs.
    Solved(Vec<f64>),
    /// Proven infeasible by a Farkas certificate.
    Infeasible,
    /// Neither, within its iterations (or a numerical failure).
    Undecided,
}

/// A Newton direction: the variables' and the model's multipliers'.
struct Direction {
    z: Vec<f64>,
    lambda: Vec<f64>,
}

impl Structure {
    /// `None` when some variable's range is empty or a point (but a
    /// position's, which is fixed by an equality).
    fn of(program: &AxisProgram) -> Option<Structure> {
        let n = program.lo.len();
        let r = program.x0.len();
        let below = |a: f64, b: f64| a.partial_cmp(&b) == Some(std::cmp::Ordering::Less);
        if n == 0 || program.maps.len() != n || !below(program.u_lo, program.u_hi) {
            return None;
        }
        let vars = n + n * r;
        let mut a = Vec::with_capacity(n * r * r);
        let mut b = Vec::with_capacity(n * r);
        for (A, B) in &program.maps {
            for i in 0..r {
                a.extend((0..r).map(|l| A[(i, l)]));
            }
            b.extend(B.iter());
        }
        let mut lo = vec![f64::NEG_INFINITY; vars];
        let mut hi = vec![f64::INFINITY; vars];
        lo[..n].fill(program.u_lo);
        hi[..n].fill(program.u_hi);
        let x = |k: usize, i: usize| n + (k - 1) * r + i;
        let mut equalities = Vec::new();
        for k in 1..=n {
            for (i, &bound) in program.state_bounds.iter().enumerate().take(r) {
                if bound.is_finite() {
                    lo[x(k, i)] = -bound;
                    hi[x(k, i)] = bound;
                }
            }
            let v = x(k, 0);
            let (pl, ph) = (program.lo[k - 1], program.hi[k - 1]);
            if pl == ph {
                if !(lo[v] <= pl && pl <= hi[v]) {
                    return None;
                }
                equalities.push((vec![(v, 1.0)], pl));
                (lo[v], hi[v]) = (f64::NEG_INFINITY, f64::INFINITY);
            } else {
                lo[v] = lo[v].max(pl);
                hi[v] = hi[v].min(ph);
                if !below(lo[v], hi[v]) {
                    return None;
                }
            }
        }
        let p = program.cycle_first;
        for i in 0..r {
            match p {
                0 => equalities.push((vec![(x(n, i), 1.0)], program.x0[i])),
                p if p < n => equalities.push((vec![(x(n, i), 1.0), (x(p, i), -1.0)], 0.0)),
                _ => {}
            }
        }
        Some(Structure {
            n,
            r,
            a,
            b,
            x0: program.x0.to_vec(),
            lo,
            hi,
            equalities,
        })
    }

    fn x(&self, k: usize, i: usize) -> usize {
        self.n + (k - 1) * self.r + i
    }

    /// Block end `k`'s state (the start's for `k == 0`).
    fn state<'v>(&'v self, z: &'v [f64], k: usize) -> &'v [f64] {
        match k {
            0 => &self.x0,
            _ => &z[self.x(k, 0)..self.x(k, 0) + self.r],
        }
    }

    /// Per model row (block `k`, entry `i`): `x_(k+1) - A_k x_k - B_k u_k`.
    fn model_residual(&self, z: &[f64]) -> Vec<f64> {
        let (n, r) = (self.n, self.r);
        let mut out = vec![0.0; n * r];
        for k in 0..n {
            let before = self.state(z, k);
            let after = self.state(z, k + 1);
            for i in 0..r {
                let row = &self.a[(k * r + i) * r..(k * r + i + 1) * r];
                let ax: f64 = row.iter().zip(before).map(|(a, x)| a * x).sum();
                out[k * r + i] = after[i] - ax - self.b[k * r + i] * z[k];
            }
        }
        out
    }

    /// Adds `E' lambda + G' mu` to `out`: the model rows' and the other
    /// equalities' transposes, with their multipliers.
    fn add_transpose(&self, lambda: &[f64], mu: &[f64], out: &mut [f64]) {
        for ((terms, _), &y) in self.equalities.iter().zip(mu) {
            for &(v, c) in terms {
                out[v] += c * y;
            }
        }
        let (n, r) = (self.n, self.r);
        for k in 0..n {
            let l = &lambda[k * r..(k + 1) * r];
            for i in 0..r {
                out[self.x(k + 1, i)] += l[i];
                out[k] -= self.b[k * r + i] * l[i];
                if k > 0 {
                    let row = &self.a[(k * r + i) * r..(k * r + i + 1) * r];
                    for (m, a) in row.iter().enumerate() {
                        out[self.x(k, m)] -= a * l[i];
                    }
                }
            }
        }
    }

    /// The Riccati factors for the diagonal Hessian `h`.
    fn factor(&self, h: &[f64]) -> Option<Factors> {
        let (n, r) = (self.n, self.r);
        let mut p = vec![0.0; n * r * r];
        let mut pbs = vec![0.0; n * r];
        let mut s = vec![0.0; n];
        let mut gain = vec![0.0; n * r];
        // The value's Hessian after the last block: the last state's own.
        let mut next: Vec<f64> = vec![0.0; r * r];
        for i in 0..r {
            next[i * r + i] = h[self.x(n, i)];
        }
        let mut pb = vec![0.0; r];
        let mut apb = vec![0.0; r];
        let mut pa = vec![0.0; r * r];
        for k in (0..n).rev() {
            let a = &self.a[k * r * r..(k + 1) * r * r];
            let b = &self.b[k * r..(k + 1) * r];
            for i in 0..r {
                pb[i] = (0..r).map(|l| next[i * r + l] * b[l]).sum();
            }
            let sk = h[k] + (0..r).map(|i| b[i] * pb[i]).sum::<f64>();
            if !(sk > 0.0 && sk.is_finite()) {
                return None;
            }
            // A' P B, and K = -(B' P A) / S.
            for m in 0..r {
                apb[m] = (0..r).map(|i| a[i * r + m] * pb[i]).sum();
                gain[k * r + m] = -apb[m] / sk;
            }
            p[k * r * r..(k + 1) * r * r].copy_from_slice(&next);
            pbs[k * r..(k + 1) * r].copy_from_slice(&pb);
            s[k] = sk;
            if k == 0 {
                break;
            }
            // P_k = Q_k + A' P A - (A' P B)(A' P B)' / S, kept symmetric.
            for i in 0..r {
                for m in 0..r {
                    pa[i * r + m] = (0..r).map(|l| next[i * r + l] * a[l * r + m]).sum();
                }
            }
            for i in 0..r {
                for m in i..r {
                    let apa: f64 = (0..r).map(|l| a[l * r + i] * pa[l * r + m]).sum();
                    let v = apa - apb[i] * apb[m] / sk;
                    next[i * r + m] = v;
                    next[m * r + i] = v;
                }
                next[i * r + i] += h[self.x(k, i)];
            }
        }
        Some(Factors {
            p,
            pb: pbs,
            s,
            k: gain,
        })
    }

    /// The solution of `H dz + E' dlambda = rz`, `E dz = re` (the model
    /// rows), by the Riccati recursion.
    fn solve_model(&self, f: &Factors, rz: &[f64], re: &[f64]) -> Direction {
        let (n, r) = (self.n, self.r);
        // The value's gradient after each block, backwards; kappa per block.
        let mut grad = vec![0.0; n * r];
        let mut kappa = vec![0.0; n];
        let mut next: Vec<f64> = (0..r).map(|i| -rz[self.x(n, i)]).collect();
        let mut h = vec![0.0; r];
        for k in (0..n).rev() {
            let p = &f.p[k * r * r..(k + 1) * r * r];
            let a = &self.a[k * r * r..(k + 1) * r * r];
            let b = &self.b[k * r..(k + 1) * r];
            let e = &re[k * r..(k + 1) * r];
            grad[k * r..(k + 1) * r].copy_from_slice(&next);
            for i in 0..r {
                h[i] = (0..r).map(|l| p[i * r + l] * e[l]).sum::<f64>() + next[i];
            }
            let bh: f64 = (0..r).map(|i| b[i] * h[i]).sum();
            kappa[k] = -(bh - rz[k]) / f.s[k];
            if k == 0 {
                break;
            }
            // p_k = q_k + A' (P (B kappa + e) + p).
            for (h, pb) in h.iter_mut().zip(&f.pb[k * r..(k + 1) * r]) {
                *h += kappa[k] * pb;
            }
            for m in 0..r {
                next[m] = -rz[self.x(k, m)] + (0..r).map(|i| a[i * r + m] * h[i]).sum::<f64>();
            }
        }
        let mut z = vec![0.0; self.lo.len()];
        let mut lambda = vec![0.0; n * r];
        let mut x = vec![0.0; r];
        let mut after = vec![0.0; r];
        for k in 0..n {
            let a = &self.a[k * r * r..(k + 1) * r * r];
            let b = &self.b[k * r..(k + 1) * r];
            let du = (0..r).map(|m| f.k[k * r + m] * x[m]).sum::<f64>() + kappa[k];
            z[k] = du;
            for i in 0..r {
                after[i] =
                    (0..r).map(|m| a[i * r + m] * x[m]).sum::<f64>() + b[i] * du + re[k * r + i];
            }
            let p = &f.p[k * r * r..(k + 1) * r * r];
            for i in 0..r {
                let px: f64 = (0..r).map(|m| p[i * r + m] * after[m]).sum();
                lambda[k * r + i] = -(px + grad[k * r + i]);
                z[self.x(k + 1, i)] = after[i];
            }
            x.copy_from_slice(&after);
        }
        Direction { z, lambda }
    }

    /// Whether the equalities' multipliers `(lambda, mu)` are a Farkas
    /// certificate: a combination `y` of the equalities whose left side
    /// `y' E z` cannot reach its right side `y' c` within the bounds (its
    /// terms in unbounded variables vanishing). An interior-point method's
    /// multipliers grow along such a combination when there is one.
    fn proves_infeasible(&self, lambda: &[f64], mu: &[f64]) -> bool {
        let size = lambda.iter().chain(mu).fold(0.0f64, |s, v| s.max(v.abs()));
        if size.is_nan() || size <= CERTIFICATE_SIZE {
            return false;
        }
        let mut g = vec![0.0; self.lo.len()];
        self.add_transpose(lambda, mu, &mut g);
        // The model's right side is only the first block's, A_0 x0.
        let r = self.r;
        let right: f64 = (0..r)
            .map(|i| {
                let row = &self.a[i * r..(i + 1) * r];
                lambda[i] * row.iter().zip(&self.x0).map(|(a, x)| a * x).sum::<f64>()
            })
            .chain(self.equalities.iter().zip(mu).map(|((_, rhs), y)| y * rhs))
            .sum();
        let (mut least, mut most) = (0.0, 0.0);
        for (v, &gv) in g.iter().enumerate() {
            let (lo, hi) = (self.lo[v] * gv, self.hi[v] * gv);
            let (low, high) = if gv >= 0.0 { (lo, hi) } else { (hi, lo) };
            if gv.abs() <= CERTIFICATE_TOLERANCE * size {
                continue;
            }
            if !(low.is_finite() && high.is_finite()) {
                return false;
            }
            least += low;
            most += high;
        }
        let margin = CERTIFICATE_TOLERANCE
            * size
            * (1.0 + right.abs().max(most.abs()).max(least.abs()) / size);
        right > most + margin || right < least - margin
    }

    /// The primal-dual interior-point method (Mehrotra's predictor and
    /// corrector, from the bounds' middles).
    fn solve(&self) -> Outcome {
        self.iterate().unwrap_or(Outcome::Undecided)
    }

    /// The iterations of [`Structure::solve`]; `None` on a numerical failure.
    fn iterate(&self) -> Option<Outcome> {
        let (n, vars) = (self.n, self.lo.len());
        let m = self.equalities.len();
        let bounded: Vec<usize> = (0..vars)
            .filter(|&v| self.lo[v].is_finite() || self.hi[v].is_finite())
            .collect();
        let sides = bounded
            .iter()
            .map(|&v| self.lo[v].is_finite() as usize + self.hi[v].is_finite() as usize)
            .sum::<usize>() as f64;
        let mut z: Vec<f64> = (0..vars)
            .map(|v| match (self.lo[v].is_finite(), self.hi[v].is_finite()) {
                (true, true) => 0.5 * (self.lo[v] + self.hi[v]),
                (true, false) => self.lo[v] + 1.0,
                (false, true) => self.hi[v] - 1.0,
                (false, false) => 0.0,
            })
            .collect();
        for (terms, rhs) in &self.equalities {
            if let [(v, 1.0)] = terms[..] {
                z[v] = *rhs;
            }
        }
        let mut lambda = vec![0.0; n * self.r];
        let mut mu = vec![0.0; m];
        let mut w_lo: Vec<f64> = (0..vars)
            .map(|v| self.lo[v].is_finite() as u8 as f64)
            .collect();
        let mut w_hi: Vec<f64> = (0..vars)
            .map(|v| self.hi[v].is_finite() as u8 as f64)
            .collect();
        let scale = 1.0
            + self
                .lo
                .iter()
                .chain(&self.hi)
                .chain(&self.x0)
                .filter(|v| v.is_finite())
                .fold(0.0f64, |s, v| s.max(v.abs()));
        let slacks = |z: &[f64], v: usize| (z[v] - self.lo[v], self.hi[v] - z[v]);
        // An equality's left side at `z`.
        let apply = |terms: &[(usize, f64)], z: &[f64]| -> f64 {
            terms.iter().map(|&(v, c)| c * z[v]).sum()
        };
        for _ in 0..MAX_ITERATIONS {
            let model = self.model_residual(&z);
            let equal: Vec<f64> = self
                .equalities
                .iter()
                .map(|(terms, rhs)| apply(terms, &z) - rhs)
                .collect();
            let mut dual = vec![0.0; vars];
            for k in 0..n {
                dual[k] = ENERGY * z[k];
            }
            self.add_transpose(&lambda, &mu, &mut dual);
            for &v in &bounded {
                dual[v] += w_hi[v] - w_lo[v];
            }
            // The mean complementarity a step `alpha` along (d, dl, dh) reaches.
            let complementarity = |alpha: f64, d: &[f64], dl: &[f64], dh: &[f64]| {
                bounded
                    .iter()
                    .map(|&v| {
                        let (sl, sh) = slacks(&z, v);
                        let step = alpha * d[v];
                        let lo = if self.lo[v].is_finite() {
                            (sl + step) * (w_lo[v] + alpha * dl[v])
                        } else {
                            0.0
                        };
                        let hi = if self.hi[v].is_finite() {
                            (sh - step) * (w_hi[v] + alpha * dh[v])
                        } else {
                            0.0
                        };
                        lo + hi
                    })
                    .sum::<f64>()
                    / sides
            };
            let zero = vec![0.0; vars];
            let gap = complementarity(0.0, &zero, &zero, &zero);
            let worst = |r: &[f64]| r.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let primal = worst(&model).max(worst(&equal));
            let largest_multiplier = worst(&lambda)
                .max(worst(&mu))
                .max(worst(&w_lo))
                .max(worst(&w_hi));
            if primal <= PRIMAL_TOLERANCE * scale
                && worst(&dual) <= DUAL_TOLERANCE * (1.0 + largest_multiplier)
                && gap <= GAP_TOLERANCE
            {
                return Some(Outcome::Solved(z[..n].to_vec()));
            }
            if !(primal.is_finite() && gap.is_finite()) {
                return None;
            }
            if self.proves_infeasible(&lambda, &mu) {
                return Some(Outcome::Infeasible);
            }
            // The Hessian with the bounds' barrier terms.
            let mut h = vec![0.0; vars];
            h[..n].fill(ENERGY);
            for &v in &bounded {
                let (sl, sh) = slacks(&z, v);
                if self.lo[v].is_finite() {
                    h[v] += w_lo[v] / sl;
                }
                if self.hi[v].is_finite() {
                    h[v] += w_hi[v] / sh;
                }
            }
            let factors = self.factor(&h)?;
            // The other equalities border the model's system: per row, the
            // direction its multiplier moves, and their Schur complement.
            let zero_model = vec![0.0; model.len()];
            let bordered: Vec<Direction> = self
                .equalities
                .iter()
                .map(|(terms, _)| {
                    let mut rz = vec![0.0; vars];
                    for &(v, c) in terms {
                        rz[v] = -c;
                    }
                    self.solve_model(&factors, &rz, &zero_model)
                })
                .collect();
            let mut schur = DMatrix::<f64>::zeros(m, m);
            for (i, (terms, _)) in self.equalities.iter().enumerate() {
                for (j, d) in bordered.iter().enumerate() {
                    schur[(i, j)] = apply(terms, &d.z);
                }
            }
            let largest = (0..m).map(|i| schur[(i, i)].abs()).fold(0.0, f64::max);
            for i in 0..m {
                schur[(i, i)] -= 1e-12 * (1.0 + largest);
            }
            let schur = schur.lu();
            let minus_model: Vec<f64> = model.iter().map(|v| -v).collect();
            // The direction for complementarity targets `t` (per side).
            let direct = |t_lo: &[f64], t_hi: &[f64]| -> Option<(Direction, Vec<f64>)> {
                let mut rz: Vec<f64> = dual.iter().map(|v| -v).collect();
                for &v in &bounded {
                    let (sl, sh) = slacks(&z, v);
                    if self.lo[v].is_finite() {
                        rz[v] += t_lo[v] / sl - w_lo[v];
                    }
                    if self.hi[v].is_finite() {
                        rz[v] -= t_hi[v] / sh - w_hi[v];
                    }
                }
                let mut d = self.solve_model(&factors, &rz, &minus_model);
                if m > 0 {
                    let rhs = DVector::from_iterator(
                        m,
                        self.equalities
                            .iter()
                            .zip(&equal)
                            .map(|((terms, _), e)| -e - apply(terms, &d.z)),
                    );
                    let dmu = schur.solve(&rhs)?;
                    for (j, b) in bordered.iter().enumerate() {
                        for (v, bz) in d.z.iter_mut().zip(&b.z) {
                            *v += dmu[j] * bz;
                        }
                        for (v, bl) in d.lambda.iter_mut().zip(&b.lambda) {
                            *v += dmu[j] * bl;
                        }
                    }
                    Some((d, dmu.iter().copied().collect()))
                } else {
                    Some((d, Vec::new()))
                }
            };
            // The bounds' multipliers' directions, given the variables'.
            let bound_directions =
                |d: &[f64], t_lo: &[f64], t_hi: &[f64]| -> (Vec<f64>, Vec<f64>) {
                    let mut dl = vec![0.0; vars];
                    let mut dh = vec![0.0; vars];
                    for &v in &bounded {
                        let (sl, sh) = slacks(&z, v);
                        if self.lo[v].is_finite() {
                            dl[v] = (t_lo[v] - sl * w_lo[v] - w_lo[v] * d[v]) / sl;
                        }
                        if self.hi[v].is_finite() {
                            dh[v] = (t_hi[v] - sh * w_hi[v] + w_hi[v] * d[v]) / sh;
                        }
                    }
                    (dl, dh)
                };
            // The longest step in [0, 1] keeping slacks and multipliers positive.
            let longest = |d: &[f64], dl: &[f64], dh: &[f64]| -> f64 {
                let mut alpha = 1.0f64;
                for &v in &bounded {
                    let (sl, sh) = slacks(&z, v);
                    if self.lo[v].is_finite() {
                        if d[v] < 0.0 {
                            alpha = alpha.min(-sl / d[v]);
                        }
                        if dl[v] < 0.0 {
                            alpha = alpha.min(-w_lo[v] / dl[v]);
                        }
                    }
                    if self.hi[v].is_finite() {
                        if d[v] > 0.0 {
                            alpha = alpha.min(sh / d[v]);
                        }
                        if dh[v] < 0.0 {
                            alpha = alpha.min(-w_hi[v] / dh[v]);
                        }
                    }
                }
                alpha
            };
            let (affine, _) = direct(&zero, &zero)?;
            let (al, ah) = bound_directions(&affine.z, &zero, &zero);
            let alpha = longest(&affine.z, &al, &ah);
            let affine_gap = complementarity(alpha, &affine.z, &al, &ah);
            let sigma = (affine_gap / gap).clamp(0.0, 1.0).powi(3);
            let mut t_lo = vec![0.0; vars];
            let mut t_hi = vec![0.0; vars];
            for &v in &bounded {
                t_lo[v] = sigma * gap - affine.z[v] * al[v];
                t_hi[v] = sigma * gap + affine.z[v] * ah[v];
            }
            let (step, dmu) = direct(&t_lo, &t_hi)?;
            let (dl, dh) = bound_directions(&step.z, &t_lo, &t_hi);
            let alpha = (STEP_SHARE * longest(&step.z, &dl, &dh)).min(1.0);
            // Jammed against its bounds (an infeasible program the
            // certificate has not caught): no step will free it.
            if alpha.is_nan() || alpha < SMALLEST_STEP {
                return Some(Outcome::Undecided);
            }
            for v in 0..vars {
                z[v] += alpha * step.z[v];
                w_lo[v] += alpha * dl[v];
                w_hi[v] += alpha * dh[v];
            }
            for (l, d) in lambda.iter_mut().zip(&step.lambda) {
                *l += alpha * d;
            }
            for (y, d) in mu.iter_mut().zip(&dmu) {
                *y += alpha * d;
            }
        }
        Some(Outcome::Undecided)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{discretize, Model};
    use proptest::prelude::*;

    /// A random program: blocks of 1 to 3 steps, position bounds around a
    /// random motion under inputs in U (some fixed to it, as on a face),
    /// derivatives bounded or not, the cycle closed at a random block end.
    #[derive(Debug, Clone)]
    struct Case {
        order: usize,
        zoh: bool,
        lengths: Vec<usize>,
        inputs: Vec<f64>,
        widths: Vec<f64>,
        fixed: Vec<bool>,
        x0: Vec<f64>,
        state_bound: Option<f64>,
        cycle_first: usize,
    }

    fn case() -> impl Strategy<Value = Case> {
        (1usize..=3, any::<bool>(), 4usize..30).prop_flat_map(|(order, zoh, n)| {
            (
                Just(order),
                Just(zoh),
                prop::collection::vec(1usize..=3, n),
                prop::collection::vec(-1.0f64..=1.0, n),
                prop::collection::vec(0.001f64..0.3, n),
                prop::collection::vec(prop::bool::weighted(0.05), n),
                prop::collection::vec(-0.2f64..0.2, order),
                prop::option::of(0.05f64..2.0),
                // The cycle holds a block at least (as in the corridor).
                0..n,
            )
                .prop_map(
                    |(order, zoh, lengths, inputs, widths, fixed, x0, state_bound, cycle_first)| {
                        Case {
                            order,
                            zoh,
                            lengths,
                            inputs,
                            widths,
                            fixed,
                            x0,
                            state_bound,
                            cycle_first,
                        }
                    },
                )
        })
    }

    const DT: f64 = 0.1;
    const U: f64 = 1.0;

    /// The block maps of a case, per block length.
    fn maps(case: &Case) -> Vec<(DMatrix<f64>, DVector<f64>)> {
        let model = if case.zoh { Model::Zoh } else { Model::Euler };
        let (A, B) = discretize(case.order, DT, model);
        let mut out = vec![(
            DMatrix::identity(case.order, case.order),
            DVector::zeros(case.order),
        )];
        for m in 1..=3 {
            let (a, b) = &out[m - 1];
            out.push((&A * a, &A * b + &B));
        }
        out
    }

    /// The states at block ends from `x0` under block inputs `u`.
    fn states(
        maps: &[(DMatrix<f64>, DVector<f64>)],
        lengths: &[usize],
        x0: &[f64],
        u: &[f64],
    ) -> Vec<DVector<f64>> {
        let mut x = DVector::from_column_slice(x0);
        let mut out = Vec::new();
        for (&m, &v) in lengths.iter().zip(u) {
            x = &maps[m].0 * &x + &maps[m].1 * v;
            out.push(x.clone());
        }
        out
    }

    /// The case's program, its position bounds moved out by `grow` (in by
    /// a negative one), with `solver`.
    fn program<'a>(
        case: &'a Case,
        maps: &'a [(DMatrix<f64>, DVector<f64>)],
        bounds: &'a [f64],
        grow: f64,
        solver: AxisSolver,
    ) -> AxisProgram<'a> {
        let motion = states(maps, &case.lengths, &case.x0, &case.inputs);
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for ((x, &w), &fixed) in motion.iter().zip(&case.widths).zip(&case.fixed) {
            let (l, h) = if fixed {
                (x[0], x[0])
            } else {
                (x[0] - w - grow, x[0] + w + grow)
            };
            lo.push(l);
            hi.push(h.max(l));
        }
        AxisProgram {
            maps: case
                .lengths
                .iter()
                .map(|&m| (&maps[m].0, &maps[m].1))
                .collect(),
            x0: &case.x0,
            lo,
            hi,
            u_lo: -U,
            u_hi: U,
            state_bounds: bounds,
            cycle_first: case.cycle_first,
            solver,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Against Clarabel at full accuracy, the oracle: where Clarabel
        /// solves the program with its bounds moved in by 1e-4, the
        /// structured method solves it, and where Clarabel finds it
        /// infeasible with them moved out by 1e-4, so does the structured
        /// method. Whatever it solves holds: inputs in U, positions within
        /// their bounds and the cycle closed (to 1e-6, simulated here), and
        /// its energy is that of Clarabel's optimum (to 1e-3 of it, plus
        /// Clarabel's own tolerance).
        #[test]
        fn the_structured_method_agrees_with_clarabel(case in case()) {
            let maps = maps(&case);
            let mut bounds = vec![f64::INFINITY; case.order];
            if let (Some(b), true) = (case.state_bound, case.order >= 3) {
                bounds[2] = b;
            }
            let full = AxisSolver::Clarabel;
            let inside = program(&case, &maps, &bounds, -1e-4, full).solve();
            let outside = program(&case, &maps, &bounds, 1e-4, full).solve();
            let exact = program(&case, &maps, &bounds, 0.0, full).solve();
            let mine = program(&case, &maps, &bounds, 0.0, AxisSolver::Structured);
            let solved = mine.solve();
            if inside.is_some() {
                prop_assert!(solved.is_some(), "Clarabel solves it with room to spare");
            }
            if outside.is_none() {
                prop_assert!(solved.is_none(), "Clarabel finds it infeasible with room to spare");
            }
            if let Some(u) = solved {
                prop_assert!(u.iter().all(|v| v.abs() <= U + 1e-9));
                let x = states(&maps, &case.lengths, &case.x0, &u);
                for (k, xk) in x.iter().enumerate() {
                    prop_assert!(mine.lo[k] - 1e-6 <= xk[0] && xk[0] <= mine.hi[k] + 1e-6, "sample {k}");
                    for (i, b) in bounds.iter().enumerate() {
                        prop_assert!(xk[i].abs() <= b + 1e-6);
                    }
                }
                let first = match case.cycle_first {
                    0 => DVector::from_column_slice(&case.x0),
                    p => x[p - 1].clone(),
                };
                prop_assert!((&x[x.len() - 1] - first).amax() <= 1e-6, "the cycle closes");
                if let Some(theirs) = exact {
                    // Clarabel's objective, ENERGY / 2 times this, is within
                    // 1e-8 of its optimum (its absolute gap): 2e-6 here.
                    let energy = |u: &[f64]| u.iter().map(|v| v * v).sum::<f64>();
                    let (e, t) = (energy(&u), energy(&theirs));
                    prop_assert!((e - t).abs() <= 1e-3 * t + 4e-6, "energy {e} against {t}");
                }
            }
        }
    }
}
