//! The plan of a polyline witness (a world of polytopes outside the plane):
//! its points, straightened where a longer segment is certified exactly.

use super::{
    shortcut, skips_only_ends, Corridor, PlanError, Polyline, SegmentCertificate, Waypoint,
};
use crate::abstraction::refine::{RefineWorld, Segments};
use crate::certificate::PolylineLasso;
use crate::spec::Problem;

/// Rounds of straightening before shortcuts.
const PULL_ROUNDS: usize = 8;

/// A polyline through the witness's points, every segment certified
/// exactly: it stays in Y, misses every closed obstacle and reads the
/// witness's letters between its ends in order.
///
/// # Errors
/// [`PlanError::Uncertified`] when a segment of the witness itself fails.
pub fn polyline_plan(lasso: &PolylineLasso, problem: &Problem) -> Result<Polyline, PlanError> {
    let world = RefineWorld::of(problem).ok_or(PlanError::Uncertified(0))?;
    let segments = Segments::of(&world);
    let mut points: Vec<Vec<f64>> = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .chain(lasso.cycle.first())
        .cloned()
        .collect();
    let labels: Vec<Vec<usize>> = points.iter().map(|p| world.label(p)).collect();
    let split = lasso.prefix.len();
    let last = points.len() - 1;
    // Whether the segment stays free and reads these letters in order,
    // stuttering removed.
    let reads = |a: &[f64], b: &[f64], letters: &[Vec<usize>]| {
        let mut expected: Vec<&Vec<usize>> = letters.iter().collect();
        expected.dedup();
        segments.is_free(a, b) && segments.full_word(a, b).iter().eq(expected)
    };
    // Straighten: a point reading like both its neighbours moves towards
    // their middle while its two steps stay clean (the word is unchanged).
    // The start and the cycle's first point stay where they are.
    for _ in 0..PULL_ROUNDS {
        for k in 1..last {
            if k == split || labels[k] != labels[k - 1] || labels[k] != labels[k + 1] {
                continue;
            }
            let middle: Vec<f64> = (0..points[k].len())
                .map(|j| (points[k - 1][j] + points[k + 1][j]) / 2.0)
                .collect();
            for share in [1.0, 0.5, 0.25] {
                let moved: Vec<f64> = (0..middle.len())
                    .map(|j| points[k][j] + share * (middle[j] - points[k][j]))
                    .collect();
                if world.label(&moved) == labels[k]
                    && reads(&points[k - 1], &moved, &labels[k - 1..=k])
                    && reads(&moved, &points[k + 1], &labels[k..=k + 1])
                {
                    points[k] = moved;
                    break;
                }
            }
        }
    }
    // The segment from point i to point j reads the letters of the points
    // between, stuttering removed (each step of a witness reads its ends).
    let certified = |i: usize, j: usize| {
        skips_only_ends(&labels[i..=j]) && reads(&points[i], &points[j], &labels[i..=j])
    };
    let indices: Vec<usize> = (0..points.len()).collect();
    let prefix = shortcut(&indices[..=split], 0, certified)?;
    let cycle = shortcut(&indices[split..], prefix.len() - 1, |a, c| {
        certified(split + a, split + c)
    })?;
    let waypoint = |&k: &usize| Waypoint {
        point: points[k].clone(),
        visit: true,
        visit_box: None,
    };
    Ok(Polyline {
        certificates: vec![SegmentCertificate::Exact; prefix.len() + cycle.len() - 2],
        prefix: prefix.iter().map(waypoint).collect(),
        cycle: cycle[1..].iter().map(waypoint).collect(),
        optimized: false,
        blend: false,
        corridor: Corridor::default(),
    })
}
