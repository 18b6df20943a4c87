//! Visiting orders ranked by what stopping costs a chain of order two or
//! more: the orders a witness offers its synthesis to race.
//!
//! The witness's own order is shortest by largest-axis distance, the time
//! of a first-order chain. A chain of higher order must stop each axis
//! where it turns back, and goes slower through many short legs than few
//! long ones; which order it runs fastest depends on its motion, so the
//! orders ranked best by two such estimates are offered, and synthesis runs
//! whichever sees every goal soonest. Run through the corridor, every
//! order of the visits of 36 fresh mc-small and dense worlds of orders 2
//! and 3 with 3 to 7 goals: the fastest saw every goal after 0.951 of the
//! time of the witness's order (geometric mean), the fastest of the two
//! best by each estimate after 0.957. Raced in synthesis, on the 390 fresh
//! instances of two draws (two runs each): first cycles 0.991 as long at
//! order 2 and at order 3, holds 0.018 s longer.

/// What the chain is taken to stop for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Stops {
    /// Each axis at each point where it turns back, an axis's runs between
    /// them one after another; the slowest axis's time.
    AtReversals,
    /// At every visit, each leg taking its largest-axis distance's time.
    AtVisits,
}

/// Least time of a chain of `order` at unit input bound to move `distance`
/// from rest to rest: exact up to order 3 (bang-bang: `distance` is `t`,
/// `t^2 / 4`, `t^3 / 32`); above, half way from rest at least, then as
/// long again to stop.
fn rest_to_rest(order: usize, distance: f64) -> f64 {
    match order {
        1 => distance,
        2 => 2.0 * distance.sqrt(),
        3 => (32.0 * distance).cbrt(),
        _ => 2.0 * rest_to_moving(order, distance / 2.0),
    }
}

/// Least time of a chain of `order` at unit input bound to move `distance`
/// from rest, moving at the end: `distance = t^order / order!`.
fn rest_to_moving(order: usize, distance: f64) -> f64 {
    let factorial: f64 = (1..=order).map(|k| k as f64).product();
    (factorial * distance).powf(1.0 / order as f64)
}

/// The estimate along a path, extended one point at a time.
#[derive(Clone)]
struct Partial {
    /// Per axis: the time of its runs ended by a reversal, the length of
    /// the run it is on and its sign (0 before it moves).
    axes: Vec<(f64, f64, i8)>,
    /// The sum of the legs' times, each from rest to rest.
    legs: f64,
    at: Vec<f64>,
}

impl Partial {
    fn new(origin: &[f64]) -> Partial {
        Partial {
            axes: vec![(0.0, 0.0, 0); origin.len()],
            legs: 0.0,
            at: origin.to_vec(),
        }
    }

    fn then(&self, order: usize, point: &[f64]) -> Partial {
        let mut next = self.clone();
        let mut largest = 0.0f64;
        for (j, axis) in next.axes.iter_mut().enumerate() {
            let step = point[j] - self.at[j];
            largest = largest.max(step.abs());
            if step == 0.0 {
                continue;
            }
            let sign = if step > 0.0 { 1 } else { -1 };
            if axis.2 != 0 && axis.2 != sign {
                axis.0 += rest_to_rest(order, axis.1);
                axis.1 = 0.0;
            }
            axis.1 += step.abs();
            axis.2 = sign;
        }
        next.legs += rest_to_rest(order, largest);
        next.at = point.to_vec();
        next
    }

    /// The estimate so far: it never decreases as the path goes on.
    fn estimate(&self, order: usize, stops: Stops) -> f64 {
        match stops {
            Stops::AtReversals => self
                .axes
                .iter()
                .map(|&(ended, run, _)| ended + rest_to_moving(order, run))
                .fold(0.0, f64::max),
            Stops::AtVisits => self.legs,
        }
    }
}

/// How many paths the ranking may extend by a point: beyond it (visits of
/// ten or more without a tight incumbent), the best found so far stand.
const RANKING_WORK: usize = 50_000;

/// Up to `count` orders of `points` for an open path from `origin`, best
/// first by `stops` for a chain of `order`: exactly, by branch and bound
/// (the estimate never decreases along a path), within [`RANKING_WORK`].
pub(super) fn best_orders(
    order: usize,
    stops: Stops,
    origin: &[f64],
    points: &[Vec<f64>],
    count: usize,
) -> Vec<Vec<usize>> {
    struct Search<'a> {
        order: usize,
        stops: Stops,
        points: &'a [Vec<f64>],
        count: usize,
        work: usize,
        best: Vec<(f64, Vec<usize>)>,
        path: Vec<usize>,
        used: Vec<bool>,
    }
    impl Search<'_> {
        fn bar(&self) -> f64 {
            match self.best.len() < self.count {
                true => f64::INFINITY,
                false => self.best[self.count - 1].0,
            }
        }
        fn extend(&mut self, partial: &Partial) {
            if self.path.len() == self.points.len() {
                let estimate = partial.estimate(self.order, self.stops);
                let at = self.best.partition_point(|b| b.0 <= estimate);
                self.best.insert(at, (estimate, self.path.clone()));
                self.best.truncate(self.count);
                return;
            }
            for k in 0..self.points.len() {
                if self.used[k] || self.work == 0 {
                    continue;
                }
                self.work -= 1;
                let next = partial.then(self.order, &self.points[k]);
                if next.estimate(self.order, self.stops) >= self.bar() {
                    continue;
                }
                self.used[k] = true;
                self.path.push(k);
                self.extend(&next);
                self.path.pop();
                self.used[k] = false;
            }
        }
    }
    let mut search = Search {
        order,
        stops,
        points,
        count,
        work: RANKING_WORK,
        best: Vec::new(),
        path: Vec::with_capacity(points.len()),
        used: vec![false; points.len()],
    };
    search.extend(&Partial::new(origin));
    search.best.into_iter().map(|(_, path)| path).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn estimate(
        order: usize,
        stops: Stops,
        origin: &[f64],
        points: &[Vec<f64>],
        path: &[usize],
    ) -> f64 {
        path.iter()
            .fold(Partial::new(origin), |p, &k| p.then(order, &points[k]))
            .estimate(order, stops)
    }

    /// Every order of `n` items, by a method unlike the search's.
    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![Vec::new()];
        }
        permutations(n - 1)
            .into_iter()
            .flat_map(|p| {
                (0..n).map(move |at| {
                    let mut q = p.clone();
                    q.insert(at, n - 1);
                    q
                })
            })
            .collect()
    }

    #[test]
    fn the_estimates_are_the_chains_times_where_they_are_exact() {
        // Order 2 from rest to rest over 4: 2 sqrt(4) = 4; from rest over
        // 2 at full input: t^2 / 2 = 2, t = 2.
        assert!((rest_to_rest(2, 4.0) - 4.0).abs() < 1e-12);
        assert!((rest_to_moving(2, 2.0) - 2.0).abs() < 1e-12);
        assert!((rest_to_rest(1, 3.0) - 3.0).abs() < 1e-12);
        // Order 3, jerk +1, -1, +1 for t/4, t/2, t/4: over 1 in 32^(1/3).
        assert!((rest_to_rest(3, 1.0) - 32f64.cbrt()).abs() < 1e-12);
        // Above order 3 the half-way bound, which is exact at order 2.
        assert!((2.0 * rest_to_moving(2, 2.0) - rest_to_rest(2, 4.0)).abs() < 1e-12);
        assert!(rest_to_rest(4, 1.0) > rest_to_moving(4, 1.0));
        // Out 4 and back 2 on one axis, order 2: a stop after 4, then 2
        // from rest, moving at the end.
        let points = [vec![4.0], vec![2.0]];
        let turning = estimate(2, Stops::AtReversals, &[0.0], &points, &[0, 1]);
        assert!((turning - (4.0 + 2.0)).abs() < 1e-12, "{turning}");
        // Straight on through both points: no reversal.
        let straight = estimate(2, Stops::AtReversals, &[0.0], &points, &[1, 0]);
        assert!(
            (straight - rest_to_moving(2, 4.0)).abs() < 1e-12,
            "{straight}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// The ranking is the brute-force ranking over every order: the
        /// same estimates, best first.
        #[test]
        fn the_ranking_is_the_brute_force_one(
            order in 2usize..=4,
            reversals in any::<bool>(),
            origin in prop::collection::vec(-5.0f64..5.0, 2),
            points in prop::collection::vec(prop::collection::vec(-5.0f64..5.0, 2), 1..=6),
            count in 1usize..=3,
        ) {
            let stops = if reversals { Stops::AtReversals } else { Stops::AtVisits };
            let ranked = best_orders(order, stops, &origin, &points, count);
            let mut all: Vec<f64> = permutations(points.len())
                .iter()
                .map(|p| estimate(order, stops, &origin, &points, p))
                .collect();
            all.sort_by(f64::total_cmp);
            prop_assert_eq!(ranked.len(), count.min(all.len()));
            for (path, best) in ranked.iter().zip(&all) {
                let mut sorted = path.clone();
                sorted.sort_unstable();
                prop_assert_eq!(sorted, (0..points.len()).collect::<Vec<_>>());
                let e = estimate(order, stops, &origin, &points, path);
                prop_assert!((e - best).abs() <= 1e-9 * (1.0 + best), "{} against {}", e, best);
            }
        }
    }
}
