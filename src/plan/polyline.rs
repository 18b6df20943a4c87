//! The plan of a polyline witness (a world of polytopes outside the plane):
//! its points, straightened where a longer segment is certified exactly.

use super::{shortcut, Corridor, PlanError, Polyline, SegmentCertificate, Waypoint};
use crate::abstraction::refine::{RefineWorld, Segments};
use crate::certificate::PolylineLasso;
use crate::spec::Problem;

/// A polyline through the witness's points, every segment certified
/// exactly: it stays in Y, misses every closed obstacle and reads the
/// witness's letters between its ends in order.
///
/// # Errors
/// [`PlanError::Uncertified`] when a segment of the witness itself fails.
pub fn polyline_plan(lasso: &PolylineLasso, problem: &Problem) -> Result<Polyline, PlanError> {
    let world = RefineWorld::of(problem).ok_or(PlanError::Uncertified(0))?;
    let segments = Segments::of(&world);
    let points: Vec<&Vec<f64>> = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .chain(lasso.cycle.first())
        .collect();
    let labels: Vec<Vec<usize>> = points.iter().map(|p| world.label(p)).collect();
    // The segment from point i to point j reads the letters of the points
    // between, stuttering removed (each step of a witness reads its ends).
    let certified = |i: usize, j: usize| {
        let mut expected: Vec<&Vec<usize>> = labels[i..=j].iter().collect();
        expected.dedup();
        let word = segments.full_word(points[i], points[j]);
        segments.is_free(points[i], points[j]) && word.iter().eq(expected.iter().copied())
    };
    let split = lasso.prefix.len();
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
