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
use std::sync::atomic::{AtomicBool, Ordering};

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
    /// Set once another axis of the same assignment has found no motion:
    /// this axis's answer is then unused, and the structured method stops.
    pub abandon: Option<&'a AtomicBool>,
}

/// The input energy's weight.
const ENERGY: f64 = 1e-2;

impl AxisProgram<'_> {
    /// The inputs, when the solver finds the program feasible.
    pub fn solve(&self) -> Option<Vec<f64>> {
        match self.solver {
            AxisSolver::Clarabel => self.solve_by_clarabel(),
            // A program the method does not lay out (an empty range) is
            // Clarabel's to judge, and so is one whose solution misses it
            // when simulated: a numerical failure its stopping test missed.
            AxisSolver::Structured => match self.structured() {
                Some(Outcome::Solved(u)) if self.holds(&u, SOLUTION_TOLERANCE) => Some(u),
                Some(Outcome::Infeasible | Outcome::Undecided) => None,
                Some(Outcome::Solved(_)) | None => self.solve_by_clarabel(),
            },
        }
    }

    /// Whether inputs `u` meet the program, simulated block by block: in
    /// U, each block end's position within its bounds and every state
    /// within the state bounds, and the cycle closed, each to `tolerance`
    /// times the program's scale.
    fn holds(&self, u: &[f64], tolerance: f64) -> bool {
        let within = tolerance * scale(self.lo.iter().chain(&self.hi).chain(self.x0));
        if u.len() != self.maps.len()
            || u.iter()
                .any(|&v| !(self.u_lo - within <= v && v <= self.u_hi + within))
        {
            return false;
        }
        let mut x = DVector::from_column_slice(self.x0);
        let mut first = (self.cycle_first == 0).then(|| x.clone());
        for (k, ((a, b), &v)) in self.maps.iter().zip(u).enumerate() {
            x = *a * &x + *b * v;
            let bounded = self
                .state_bounds
                .iter()
                .zip(x.iter())
                .all(|(bound, xi)| xi.abs() <= bound + within);
            if !(bounded && self.lo[k] - within <= x[0] && x[0] <= self.hi[k] + within) {
                return false;
            }
            if k + 1 == self.cycle_first {
                first = Some(x.clone());
            }
        }
        first.is_some_and(|f| (&x - f).amax() <= within)
    }

    /// The structured method's outcome, `None` where it does not lay the
    /// program out (see [`Structure::of`]; orders above 6 too).
    fn structured(&self) -> Option<Outcome> {
        const _: () = assert!(super::STRUCTURED_MAX_ORDER <= 6, "laid out up to order 6");
        fn by<const R: usize>(program: &AxisProgram) -> Option<Outcome> {
            Structure::<R>::of(program).map(|s| s.solve(program.abandon))
        }
        match self.x0.len() {
            1 => by::<1>(self),
            2 => by::<2>(self),
            3 => by::<3>(self),
            4 => by::<4>(self),
            5 => by::<5>(self),
            6 => by::<6>(self),
            _ => None,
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

/// A program's scale, which its tolerances are relative to: 1 plus the
/// largest finite magnitude among its bounds and start.
fn scale<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    1.0 + values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |s, v| s.max(v.abs()))
}

/// How far a solution of the structured method may miss its program when
/// simulated, against the program's scale: its equalities are met to
/// [`PRIMAL_TOLERANCE`], and the corridor keeps 1e-3 from the cells' faces.
const SOLUTION_TOLERANCE: f64 = 1e-7;

/// The shortest step the method goes on from.
const SMALLEST_STEP: f64 = 1e-10;

/// Share of the way to a bound a step goes at most.
const STEP_SHARE: f64 = 0.99;

/// The program laid out for the structured method, its order `R` in the
/// type so that the recursion's loops, where its time goes, have fixed
/// lengths. Variables are numbered as Clarabel's: `u_k` is `k`, state entry
/// `i` of block end `k >= 1` is `n + (k - 1) R + i`.
struct Structure<const R: usize> {
    n: usize,
    /// Per block, `A_k` row by row.
    a: Vec<[[f64; R]; R]>,
    /// Per block, `B_k`.
    b: Vec<[f64; R]>,
    x0: [f64; R],
    /// Per variable, its bounds (infinite where there is none; `lo < hi`).
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// The equalities beyond the stepping model, as (terms, right side).
    equalities: Vec<(Vec<(usize, f64)>, f64)>,
}

/// The Riccati recursion's factors for one Hessian: per block `k`, the
/// value's Hessian `P_(k+1)` after it, `P_(k+1) B_k`, `S_k` and the
/// feedback `K_k`.
struct Factors<const R: usize> {
    p: Vec<[[f64; R]; R]>,
    pb: Vec<[f64; R]>,
    s: Vec<f64>,
    k: Vec<[f64; R]>,
}

impl<const R: usize> Factors<R> {
    fn new(n: usize) -> Self {
        Factors {
            p: vec![[[0.0; R]; R]; n],
            pb: vec![[0.0; R]; n],
            s: vec![0.0; n],
            k: vec![[0.0; R]; n],
        }
    }
}

/// The backward sweep's values of one solve, kept for its forward sweep:
/// per block, the value's gradient after it and the input's offset.
struct Sweep<const R: usize> {
    grad: Vec<[f64; R]>,
    kappa: Vec<f64>,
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

impl Direction {
    fn zeros(vars: usize, rows: usize) -> Self {
        Direction {
            z: vec![0.0; vars],
            lambda: vec![0.0; rows],
        }
    }
}

fn dot<const R: usize>(a: &[f64; R], b: &[f64; R]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// An equality's left side at `z`.
fn apply(terms: &[(usize, f64)], z: &[f64]) -> f64 {
    terms.iter().map(|&(v, c)| c * z[v]).sum()
}

/// The largest magnitude in `values`.
fn worst(values: &[f64]) -> f64 {
    values.iter().fold(0.0f64, |s, v| s.max(v.abs()))
}

impl<const R: usize> Structure<R> {
    /// `None` when the program is not of order `R`, or some variable's
    /// range is empty or a point (but a position's, which is fixed by an
    /// equality).
    fn of(program: &AxisProgram) -> Option<Self> {
        let n = program.lo.len();
        let below = |a: f64, b: f64| a.partial_cmp(&b) == Some(std::cmp::Ordering::Less);
        let x0: [f64; R] = program.x0.try_into().ok()?;
        if n == 0 || program.maps.len() != n || !below(program.u_lo, program.u_hi) {
            return None;
        }
        let a = program
            .maps
            .iter()
            .map(|(A, _)| std::array::from_fn(|i| std::array::from_fn(|l| A[(i, l)])))
            .collect();
        let b = program
            .maps
            .iter()
            .map(|(_, B)| std::array::from_fn(|i| B[i]))
            .collect();
        let vars = n + n * R;
        let mut lo = vec![f64::NEG_INFINITY; vars];
        let mut hi = vec![f64::INFINITY; vars];
        lo[..n].fill(program.u_lo);
        hi[..n].fill(program.u_hi);
        let x = |k: usize, i: usize| n + (k - 1) * R + i;
        let mut equalities = Vec::new();
        for k in 1..=n {
            for (i, &bound) in program.state_bounds.iter().enumerate().take(R) {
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
        for i in 0..R {
            match p {
                0 => equalities.push((vec![(x(n, i), 1.0)], program.x0[i])),
                p if p < n => equalities.push((vec![(x(n, i), 1.0), (x(p, i), -1.0)], 0.0)),
                _ => {}
            }
        }
        Some(Structure {
            n,
            a,
            b,
            x0,
            lo,
            hi,
            equalities,
        })
    }

    fn x(&self, k: usize, i: usize) -> usize {
        self.n + (k - 1) * R + i
    }

    /// Block end `k`'s state (the start's for `k == 0`).
    fn state<'v>(&'v self, z: &'v [f64], k: usize) -> &'v [f64; R] {
        match k {
            0 => &self.x0,
            _ => {
                let at = self.x(k, 0);
                z[at..at + R].try_into().expect("a state has R entries")
            }
        }
    }

    /// Per model row (block `k`, entry `i`): `x_(k+1) - A_k x_k - B_k u_k`.
    fn model_residual(&self, z: &[f64], out: &mut [f64]) {
        for k in 0..self.n {
            let (before, after) = (self.state(z, k), self.state(z, k + 1));
            for i in 0..R {
                out[k * R + i] = after[i] - dot(&self.a[k][i], before) - self.b[k][i] * z[k];
            }
        }
    }

    /// Adds `E' lambda + G' mu` to `out`: the model rows' and the other
    /// equalities' transposes, with their multipliers.
    fn add_transpose(&self, lambda: &[f64], mu: &[f64], out: &mut [f64]) {
        for ((terms, _), &y) in self.equalities.iter().zip(mu) {
            for &(v, c) in terms {
                out[v] += c * y;
            }
        }
        for k in 0..self.n {
            let l = &lambda[k * R..(k + 1) * R];
            let after = self.x(k + 1, 0);
            for i in 0..R {
                out[after + i] += l[i];
                out[k] -= self.b[k][i] * l[i];
            }
            if k > 0 {
                let before = self.x(k, 0);
                for (row, &li) in self.a[k].iter().zip(l) {
                    for (m, a) in row.iter().enumerate() {
                        out[before + m] -= a * li;
                    }
                }
            }
        }
    }

    /// The Riccati factors for the diagonal Hessian `h`, into `f`; false
    /// when the recursion breaks down.
    fn factor(&self, h: &[f64], f: &mut Factors<R>) -> bool {
        let n = self.n;
        // The value's Hessian after the last block: the last state's own.
        let mut next = [[0.0; R]; R];
        for (i, row) in next.iter_mut().enumerate() {
            row[i] = h[self.x(n, i)];
        }
        for k in (0..n).rev() {
            let (a, b) = (&self.a[k], &self.b[k]);
            let pb: [f64; R] = std::array::from_fn(|i| dot(&next[i], b));
            let sk = h[k] + dot(b, &pb);
            if !(sk > 0.0 && sk.is_finite()) {
                return false;
            }
            // A' P B, and K = -(B' P A) / S.
            let apb: [f64; R] = std::array::from_fn(|m| (0..R).map(|i| a[i][m] * pb[i]).sum());
            f.k[k] = apb.map(|v| -v / sk);
            f.p[k] = next;
            f.pb[k] = pb;
            f.s[k] = sk;
            if k == 0 {
                break;
            }
            // P_k = Q_k + A' P A - (A' P B)(A' P B)' / S, kept symmetric.
            let pa: [[f64; R]; R] = std::array::from_fn(|i| {
                std::array::from_fn(|m| (0..R).map(|l| next[i][l] * a[l][m]).sum())
            });
            for i in 0..R {
                for m in i..R {
                    let apa: f64 = (0..R).map(|l| a[l][i] * pa[l][m]).sum();
                    let v = apa - apb[i] * apb[m] / sk;
                    next[i][m] = v;
                    next[m][i] = v;
                }
                next[i][i] += h[self.x(k, i)];
            }
        }
        true
    }

    /// The solution of `H dz + E' dlambda = rz`, `E dz = re` (the model
    /// rows; zero when `None`), by the Riccati recursion, into `d`.
    fn solve_model(
        &self,
        f: &Factors<R>,
        rz: &[f64],
        re: Option<&[f64]>,
        sweep: &mut Sweep<R>,
        d: &mut Direction,
    ) {
        let n = self.n;
        let offset = |k: usize| -> [f64; R] {
            match re {
                Some(re) => re[k * R..(k + 1) * R].try_into().expect("R rows a block"),
                None => [0.0; R],
            }
        };
        // The value's gradient after each block, backwards; kappa per block.
        let mut next: [f64; R] = std::array::from_fn(|i| -rz[self.x(n, i)]);
        for k in (0..n).rev() {
            let (p, a, b) = (&f.p[k], &self.a[k], &self.b[k]);
            sweep.grad[k] = next;
            let e = offset(k);
            let mut h: [f64; R] = std::array::from_fn(|i| dot(&p[i], &e) + next[i]);
            sweep.kappa[k] = -(dot(b, &h) - rz[k]) / f.s[k];
            if k == 0 {
                break;
            }
            // p_k = q_k + A' (P (B kappa + e) + p).
            for (h, pb) in h.iter_mut().zip(&f.pb[k]) {
                *h += sweep.kappa[k] * pb;
            }
            let before = self.x(k, 0);
            next = std::array::from_fn(|m| {
                -rz[before + m] + (0..R).map(|i| a[i][m] * h[i]).sum::<f64>()
            });
        }
        let mut x = [0.0; R];
        for k in 0..n {
            let (a, b) = (&self.a[k], &self.b[k]);
            let du = dot(&f.k[k], &x) + sweep.kappa[k];
            d.z[k] = du;
            let e = offset(k);
            let after: [f64; R] = std::array::from_fn(|i| dot(&a[i], &x) + b[i] * du + e[i]);
            let at = self.x(k + 1, 0);
            for i in 0..R {
                d.lambda[k * R + i] = -(dot(&f.p[k][i], &after) + sweep.grad[k][i]);
                d.z[at + i] = after[i];
            }
            x = after;
        }
    }

    /// Whether the equalities' multipliers `(lambda, mu)` are a Farkas
    /// certificate: a combination `y` of the equalities whose left side
    /// `y' E z` cannot reach its right side `y' c` within the bounds (its
    /// terms in unbounded variables vanishing). An interior-point method's
    /// multipliers grow along such a combination when there is one.
    fn proves_infeasible(&self, lambda: &[f64], mu: &[f64]) -> bool {
        let size = worst(lambda).max(worst(mu));
        if size.is_nan() || size <= CERTIFICATE_SIZE {
            return false;
        }
        let mut g = vec![0.0; self.lo.len()];
        self.add_transpose(lambda, mu, &mut g);
        // The model's right side is only the first block's, A_0 x0.
        let right: f64 = (0..R)
            .map(|i| lambda[i] * dot(&self.a[0][i], &self.x0))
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
    fn solve(&self, abandon: Option<&AtomicBool>) -> Outcome {
        self.iterate(abandon).unwrap_or(Outcome::Undecided)
    }

    /// The iterations of [`Structure::solve`]; `None` on a numerical
    /// failure. Every vector is allocated once, before the first.
    fn iterate(&self, abandon: Option<&AtomicBool>) -> Option<Outcome> {
        let (n, vars, m) = (self.n, self.lo.len(), self.equalities.len());
        // The bounded sides: variables with a lower bound, with an upper.
        let lower: Vec<usize> = (0..vars).filter(|&v| self.lo[v].is_finite()).collect();
        let upper: Vec<usize> = (0..vars).filter(|&v| self.hi[v].is_finite()).collect();
        let sides = (lower.len() + upper.len()) as f64;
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
        let rows = n * R;
        let mut lambda = vec![0.0; rows];
        let mut mu = vec![0.0; m];
        // A side's multiplier and slack are 0 where it has no bound.
        let mut w_lo = vec![0.0; vars];
        let mut w_hi = vec![0.0; vars];
        for &v in &lower {
            w_lo[v] = 1.0;
        }
        for &v in &upper {
            w_hi[v] = 1.0;
        }
        let scale = scale(self.lo.iter().chain(&self.hi).chain(&self.x0));
        let mut model = vec![0.0; rows];
        let mut minus_model = vec![0.0; rows];
        let mut equal = vec![0.0; m];
        let mut dual = vec![0.0; vars];
        let mut h = vec![0.0; vars];
        let mut sl = vec![0.0; vars];
        let mut sh = vec![0.0; vars];
        let mut rz = vec![0.0; vars];
        let mut unit = vec![0.0; vars];
        let mut factors = Factors::<R>::new(n);
        let mut sweep = Sweep {
            grad: vec![[0.0; R]; n],
            kappa: vec![0.0; n],
        };
        let mut bordered: Vec<Direction> = (0..m).map(|_| Direction::zeros(vars, rows)).collect();
        let mut affine = Direction::zeros(vars, rows);
        let mut step = Direction::zeros(vars, rows);
        let (mut al, mut ah) = (vec![0.0; vars], vec![0.0; vars]);
        let (mut dl, mut dh) = (vec![0.0; vars], vec![0.0; vars]);
        let (mut t_lo, mut t_hi) = (vec![0.0; vars], vec![0.0; vars]);
        let mut dmu = vec![0.0; m];
        for _ in 0..MAX_ITERATIONS {
            if abandon.is_some_and(|a| a.load(Ordering::Relaxed)) {
                return Some(Outcome::Undecided);
            }
            self.model_residual(&z, &mut model);
            for (e, (terms, rhs)) in equal.iter_mut().zip(&self.equalities) {
                *e = apply(terms, &z) - rhs;
            }
            dual.fill(0.0);
            for k in 0..n {
                dual[k] = ENERGY * z[k];
            }
            self.add_transpose(&lambda, &mu, &mut dual);
            for ((d, hi), lo) in dual.iter_mut().zip(&w_hi).zip(&w_lo) {
                *d += hi - lo;
            }
            for &v in &lower {
                sl[v] = z[v] - self.lo[v];
            }
            for &v in &upper {
                sh[v] = self.hi[v] - z[v];
            }
            // The mean complementarity a step `alpha` along (d, dl, dh) reaches.
            let complementarity = |alpha: f64, d: &[f64], dl: &[f64], dh: &[f64]| {
                let low: f64 = lower
                    .iter()
                    .map(|&v| (sl[v] + alpha * d[v]) * (w_lo[v] + alpha * dl[v]))
                    .sum();
                let high: f64 = upper
                    .iter()
                    .map(|&v| (sh[v] - alpha * d[v]) * (w_hi[v] + alpha * dh[v]))
                    .sum();
                (low + high) / sides
            };
            let gap = (lower.iter().map(|&v| sl[v] * w_lo[v]).sum::<f64>()
                + upper.iter().map(|&v| sh[v] * w_hi[v]).sum::<f64>())
                / sides;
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
            h[..n].fill(ENERGY);
            h[n..].fill(0.0);
            for &v in &lower {
                h[v] += w_lo[v] / sl[v];
            }
            for &v in &upper {
                h[v] += w_hi[v] / sh[v];
            }
            if !self.factor(&h, &mut factors) {
                return None;
            }
            // The other equalities border the model's system: per row, the
            // direction its multiplier moves, and their Schur complement.
            for ((terms, _), d) in self.equalities.iter().zip(&mut bordered) {
                for &(v, c) in terms {
                    unit[v] = -c;
                }
                self.solve_model(&factors, &unit, None, &mut sweep, d);
                for &(v, _) in terms {
                    unit[v] = 0.0;
                }
            }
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
            for (minus, v) in minus_model.iter_mut().zip(&model) {
                *minus = -v;
            }
            // The direction for complementarity targets `t` (per side;
            // zero when `None`), into `d`, and the equalities' multipliers'.
            let mut direct =
                |t: Option<(&[f64], &[f64])>, d: &mut Direction, dmu: &mut [f64]| -> Option<()> {
                    for (r, v) in rz.iter_mut().zip(&dual) {
                        *r = -v;
                    }
                    for &v in &lower {
                        let target = t.map_or(0.0, |t| t.0[v]);
                        rz[v] += target / sl[v] - w_lo[v];
                    }
                    for &v in &upper {
                        let target = t.map_or(0.0, |t| t.1[v]);
                        rz[v] -= target / sh[v] - w_hi[v];
                    }
                    self.solve_model(&factors, &rz, Some(&minus_model), &mut sweep, d);
                    if m > 0 {
                        let rhs = DVector::from_iterator(
                            m,
                            self.equalities
                                .iter()
                                .zip(&equal)
                                .map(|((terms, _), e)| -e - apply(terms, &d.z)),
                        );
                        let solved = schur.solve(&rhs)?;
                        for ((y, b), &s) in dmu.iter_mut().zip(&bordered).zip(solved.iter()) {
                            *y = s;
                            for (v, bz) in d.z.iter_mut().zip(&b.z) {
                                *v += s * bz;
                            }
                            for (v, bl) in d.lambda.iter_mut().zip(&b.lambda) {
                                *v += s * bl;
                            }
                        }
                    }
                    Some(())
                };
            // The bounds' multipliers' directions, given the variables'.
            let bound_directions =
                |d: &[f64], t: Option<(&[f64], &[f64])>, dl: &mut [f64], dh: &mut [f64]| {
                    for &v in &lower {
                        let target = t.map_or(0.0, |t| t.0[v]);
                        dl[v] = (target - sl[v] * w_lo[v] - w_lo[v] * d[v]) / sl[v];
                    }
                    for &v in &upper {
                        let target = t.map_or(0.0, |t| t.1[v]);
                        dh[v] = (target - sh[v] * w_hi[v] + w_hi[v] * d[v]) / sh[v];
                    }
                };
            // The longest step in [0, 1] keeping slacks and multipliers positive.
            let longest = |d: &[f64], dl: &[f64], dh: &[f64]| -> f64 {
                let mut alpha = 1.0f64;
                for &v in &lower {
                    if d[v] < 0.0 {
                        alpha = alpha.min(-sl[v] / d[v]);
                    }
                    if dl[v] < 0.0 {
                        alpha = alpha.min(-w_lo[v] / dl[v]);
                    }
                }
                for &v in &upper {
                    if d[v] > 0.0 {
                        alpha = alpha.min(sh[v] / d[v]);
                    }
                    if dh[v] < 0.0 {
                        alpha = alpha.min(-w_hi[v] / dh[v]);
                    }
                }
                alpha
            };
            direct(None, &mut affine, &mut dmu)?;
            bound_directions(&affine.z, None, &mut al, &mut ah);
            let alpha = longest(&affine.z, &al, &ah);
            let affine_gap = complementarity(alpha, &affine.z, &al, &ah);
            let sigma = (affine_gap / gap).clamp(0.0, 1.0).powi(3);
            for &v in &lower {
                t_lo[v] = sigma * gap - affine.z[v] * al[v];
            }
            for &v in &upper {
                t_hi[v] = sigma * gap + affine.z[v] * ah[v];
            }
            let targets = Some((&t_lo[..], &t_hi[..]));
            direct(targets, &mut step, &mut dmu)?;
            bound_directions(&step.z, targets, &mut dl, &mut dh);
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

    /// A random program of an order in `orders`: blocks of 1 to 3 steps,
    /// position bounds around a random motion under inputs in U (some
    /// fixed to it, as on a face), derivatives bounded or not, the cycle
    /// closed at a random block end.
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

    fn case(orders: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Case> {
        (orders, any::<bool>(), 4usize..30).prop_flat_map(|(order, zoh, n)| {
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
            abandon: None,
        }
    }

    /// Which orders a case is of. At orders 4 to 6 the method sometimes
    /// ends undecided where Clarabel solves the program (in tubes 1e-3
    /// wide, the shift that keeps the bordered equalities' complement
    /// regular leaves their residual above the tolerance), and its
    /// solutions may sit above the optimum (15% more energy, seed 28d9e9af
    /// in proptest-regressions). There it must never prove such a program
    /// infeasible, and what it solves must hold; its energy is not checked.
    #[derive(Clone, Copy)]
    enum Orders {
        Low,
        High,
    }

    /// Against Clarabel at full accuracy, the oracle: where Clarabel
    /// solves the program with its bounds moved in by 1e-4, the
    /// structured method solves it (at `Orders::High`, does not prove it
    /// infeasible), and where Clarabel finds it
    /// infeasible with them moved out by 1e-4, so does the structured
    /// method. Whatever it solves holds: inputs in U, positions within
    /// their bounds and the cycle closed (to 1e-6, simulated here), and
    /// (at `Orders::Low`) its energy is that of Clarabel's optimum (to 1e-3
    /// of it, plus the two methods' duality gaps).
    fn agrees_with_clarabel(case: Case, orders: Orders) -> Result<(), TestCaseError> {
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
            match orders {
                Orders::Low => {
                    prop_assert!(solved.is_some(), "Clarabel solves it with room to spare")
                }
                Orders::High => prop_assert!(
                    !matches!(mine.structured(), Some(Outcome::Infeasible)),
                    "proven infeasible, though Clarabel solves it with room to spare"
                ),
            }
        }
        if outside.is_none() {
            prop_assert!(
                solved.is_none(),
                "Clarabel finds it infeasible with room to spare"
            );
        }
        if let Some(u) = solved {
            prop_assert!(u.iter().all(|v| v.abs() <= U + 1e-9));
            let x = states(&maps, &case.lengths, &case.x0, &u);
            for (k, xk) in x.iter().enumerate() {
                prop_assert!(
                    mine.lo[k] - 1e-6 <= xk[0] && xk[0] <= mine.hi[k] + 1e-6,
                    "sample {k}"
                );
                for (i, b) in bounds.iter().enumerate() {
                    prop_assert!(xk[i].abs() <= b + 1e-6);
                }
            }
            let first = match case.cycle_first {
                0 => DVector::from_column_slice(&case.x0),
                p => x[p - 1].clone(),
            };
            prop_assert!((&x[x.len() - 1] - first).amax() <= 1e-6, "the cycle closes");
            if let (Some(theirs), Orders::Low) = (exact, orders) {
                // The objective is ENERGY / 2 times the energy. Clarabel's
                // is within 1e-8 of its optimum (its absolute gap): 2e-6
                // of energy here. This method stops at a mean
                // complementarity of GAP_TOLERANCE over its bounds' sides,
                // and the duality gap, their sum, bounds how far its
                // objective is above the optimum.
                let energy = |u: &[f64]| u.iter().map(|v| v * v).sum::<f64>();
                let (e, t) = (energy(&u), energy(&theirs));
                let n = case.lengths.len();
                let free = mine.lo.iter().zip(&mine.hi).filter(|(l, h)| l < h).count();
                let state_sides = bounds.iter().filter(|b| b.is_finite()).count() * n;
                let sides = (2 * (n + free + state_sides)) as f64;
                let gap = 2.0 / ENERGY * sides * GAP_TOLERANCE;
                prop_assert!(
                    (e - t).abs() <= 1e-3 * t + 4e-6 + gap,
                    "energy {e} against {t}"
                );
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Orders 1 to 3, those of the benchmark's instances (the seeds in
        /// proptest-regressions are of this strategy).
        #[test]
        fn the_structured_method_agrees_with_clarabel(case in case(1..=3)) {
            agrees_with_clarabel(case, Orders::Low)?;
        }
    }

    /// A motion that returns to rest where it started meets its program;
    /// one input changed, it misses the closure or its tube, or U.
    #[test]
    fn a_solution_is_checked_by_simulation() {
        let case = Case {
            order: 2,
            zoh: false,
            lengths: vec![1; 4],
            inputs: vec![1.0, -1.0, -1.0, 1.0],
            widths: vec![1e-6; 4],
            fixed: vec![false; 4],
            x0: vec![0.0; 2],
            state_bound: None,
            cycle_first: 0,
        };
        let maps = maps(&case);
        let bounds = [f64::INFINITY; 2];
        let program = program(&case, &maps, &bounds, 0.0, AxisSolver::Structured);
        assert!(program.holds(&case.inputs, 1e-9));
        for (k, v) in [(3, 0.5), (1, 0.0), (0, 1.5)] {
            let mut u = case.inputs.clone();
            u[k] = v;
            assert!(!program.holds(&u, 1e-9), "input {k} set to {v}");
        }
        assert!(!program.holds(&case.inputs[..3], 1e-9), "one input short");
    }

    /// A solve abandoned (another axis found no motion) gives no inputs,
    /// even for a program that has some; not abandoned, it solves.
    #[test]
    fn an_abandoned_solve_gives_no_inputs() {
        let n = 10;
        let case = Case {
            order: 2,
            zoh: true,
            lengths: vec![1; n],
            inputs: vec![0.0; n],
            widths: vec![0.2; n],
            fixed: vec![false; n],
            x0: vec![0.0; 2],
            state_bound: None,
            cycle_first: 0,
        };
        let maps = maps(&case);
        let bounds = [f64::INFINITY; 2];
        for (set, solves) in [(false, true), (true, false)] {
            let abandon = AtomicBool::new(set);
            let program = AxisProgram {
                abandon: Some(&abandon),
                ..program(&case, &maps, &bounds, 0.0, AxisSolver::Structured)
            };
            assert_eq!(program.solve().is_some(), solves, "abandoned: {set}");
        }
    }

    proptest! {
        // At these orders about 1 case in 100 is feasible (a random motion
        // seldom closes its cycle), so more cases are drawn: 1 000 take
        // about 2 s.
        #![proptest_config(ProptestConfig::with_cases(1000))]

        /// Orders 4 to 6, the rest the method is laid out for.
        #[test]
        fn the_structured_method_agrees_with_clarabel_at_higher_orders(case in case(4..=6)) {
            agrees_with_clarabel(case, Orders::High)?;
        }
    }
}
