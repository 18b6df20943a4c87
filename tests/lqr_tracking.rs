//! LQR gains from doubling agree with a long value iteration, for orders 1 to
//! 12 and both stepping models, and the closed loop is stable.

use chainsynth::control::{discretize, lqr, Model};
use nalgebra::{DMatrix, DVector};

/// Independent computation: iterate the Riccati difference equation to a fixpoint.
fn value_iteration(a: &DMatrix<f64>, b: &DVector<f64>) -> DMatrix<f64> {
    let r = a.nrows();
    let q = DMatrix::<f64>::identity(r, r);
    let mut p = q.clone();
    for _ in 0..200_000 {
        let s = 1.0 + (b.transpose() * &p * b)[(0, 0)];
        let pb = &p * b;
        let next = a.transpose() * &p * a - a.transpose() * &pb * pb.transpose() * a / s + &q;
        // Keep P symmetric: rounding asymmetry otherwise grows for r >= 5.
        let next = (&next + next.transpose()) * 0.5;
        let change = (&next - &p).norm() / next.norm();
        p = next;
        if change < 1e-14 {
            break;
        }
    }
    p
}

#[test]
fn doubling_matches_value_iteration_for_orders_1_to_12() {
    for model in [Model::Euler, Model::Zoh] {
        for r in 1..=12 {
            let (a, b) = discretize(r, 0.05, model);
            let gain = lqr(&a, &b, 1.0, 1.0).unwrap_or_else(|e| panic!("r = {r}: {e}"));
            let p = value_iteration(&a, &b);
            let s = 1.0 + (b.transpose() * &p * &b)[(0, 0)];
            let k = (b.transpose() * &p * &a) / s;
            let difference = k
                .iter()
                .zip(&gain.k)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            let scale = k.iter().map(|x| x.abs()).fold(0.0, f64::max);
            assert!(
                difference <= 1e-6 * scale,
                "r = {r} {model:?}: {difference:e} vs {scale:e}"
            );
            assert!(
                gain.residual < 1e-10,
                "r = {r}: residual {:e}",
                gain.residual
            );
            assert!(
                gain.spectral_radius < 1.0,
                "r = {r}: radius {}",
                gain.spectral_radius
            );
        }
    }
}

#[test]
fn an_unstabilisable_system_is_refused() {
    // B = 0: no gain can stabilise the double integrator.
    let (a, _) = discretize(2, 0.05, Model::Euler);
    assert!(lqr(&a, &DVector::zeros(2), 1.0, 1.0).is_err());
}
