//! Certificates that a segment is obstacle-free, checkable with plain arithmetic.

use serde::{Deserialize, Serialize};

use crate::abstraction::Cell;
use crate::geometry::BoxRegion;

/// Why a segment meets no obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SegmentCertificate {
    /// All of the segment but its far end lies in this free convex cell (its
    /// near end is inside the cell, its far end in the cell's closure), and
    /// the far end lies in the free cell `next`. Or the same with the ends
    /// swapped (`reversed`).
    InCell {
        /// The cell holding the segment.
        cell: Cell,
        /// The free cell holding the other end.
        next: Cell,
        /// Whether the segment's far end is the one inside `cell`.
        reversed: bool,
    },
    /// A slab test shows the segment misses every obstacle box.
    MissesObstacles,
    /// Read as exact rationals, the segment stays in Y, misses every closed
    /// obstacle polygon and sees the regions in the order of the plane
    /// lasso's cells it joins (see `plan::plane`).
    ExactInPlane,
    /// Read as exact rationals, the segment stays in Y, misses every closed
    /// obstacle polytope and reads the polyline witness's letters between
    /// its ends (see `plan::polyline`).
    Exact,
}

/// Whether the cell contains the point.
fn inside(c: &Cell, p: &[f64]) -> bool {
    c.contains(p)
}

/// Whether the closure of the cell contains the point.
fn in_closure(c: &Cell, p: &[f64]) -> bool {
    (0..p.len()).all(|j| c.lo[j] <= p[j] && p[j] <= c.hi[j])
}

/// The certificate for a segment between waypoints of consecutive anchors.
pub(super) fn in_cells(p: &[f64], pc: &Cell, q: &[f64], qc: &Cell) -> Option<SegmentCertificate> {
    if inside(pc, p) && in_closure(pc, q) && inside(qc, q) {
        Some(SegmentCertificate::InCell {
            cell: pc.clone(),
            next: qc.clone(),
            reversed: false,
        })
    } else if inside(qc, q) && in_closure(qc, p) && inside(pc, p) {
        Some(SegmentCertificate::InCell {
            cell: qc.clone(),
            next: pc.clone(),
            reversed: true,
        })
    } else {
        None
    }
}

/// Whether the segment from `p` to `q` misses the closed box `b` inflated by
/// `clearance`, by the slab test: the parameter ranges in which the segment
/// lies within each axis's slab have an empty intersection with [0, 1].
///
/// Conservative in floating point: a segment that touches the inflated box
/// within rounding error counts as meeting it.
pub fn segment_misses_box(p: &[f64], q: &[f64], b: &BoxRegion, clearance: f64) -> bool {
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    let slack = 1e-12;
    for j in 0..p.len() {
        let (lo, hi) = (b.lo[j] - clearance, b.hi[j] + clearance);
        let d = q[j] - p[j];
        let scale = 1.0 + p[j].abs().max(q[j].abs()).max(lo.abs()).max(hi.abs());
        if d.abs() <= slack * scale {
            if p[j] < lo - slack * scale || p[j] > hi + slack * scale {
                return true;
            }
            continue;
        }
        let (a, c) = ((lo - p[j]) / d, (hi - p[j]) / d);
        let (enter, leave) = if a < c { (a, c) } else { (c, a) };
        let pad = slack * scale / d.abs();
        t0 = t0.max(enter - pad);
        t1 = t1.min(leave + pad);
        if t0 > t1 {
            return true;
        }
    }
    false
}

/// Whether the segment misses every obstacle by at least `clearance`.
pub(super) fn misses_all(p: &[f64], q: &[f64], obstacles: &[BoxRegion], clearance: f64) -> bool {
    obstacles
        .iter()
        .all(|b| segment_misses_box(p, q, b, clearance))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_test_separates_near_misses_from_hits() {
        let b = BoxRegion::new(vec![1.0, 1.0], vec![2.0, 2.0]);
        assert!(segment_misses_box(&[0.0, 0.0], &[0.9, 3.0], &b, 0.0));
        assert!(!segment_misses_box(&[0.0, 0.0], &[3.0, 3.0], &b, 0.0));
        // Passing the corner (1, 2) at distance about 0.007.
        assert!(segment_misses_box(&[0.0, 1.01], &[1.0, 2.02], &b, 0.0));
        assert!(!segment_misses_box(&[0.0, 1.01], &[1.0, 2.02], &b, 0.01));
        // Touching the face counts as meeting the closed box.
        assert!(!segment_misses_box(&[0.0, 0.5], &[1.0, 1.5], &b, 0.0));
    }
}

/// Whether the triangle with corners `a`, `b`, `c` certainly misses the closed
/// box `o`: the triangle's points are `a + l1 (b - a) + l2 (c - a)` with
/// `l1, l2 >= 0` and `l1 + l2 <= 1`; clipping that set of (l1, l2), a
/// triangle in the plane, by the two half-planes of each axis of the box
/// grown by a relative 1e-9 (far beyond rounding) leaves nothing.
pub fn triangle_misses_box(a: &[f64], b: &[f64], c: &[f64], o: &BoxRegion) -> bool {
    let mut polygon: Vec<(f64, f64)> = vec![(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)];
    for j in 0..a.len() {
        let grow = 1e-9
            * (1.0
                + o.lo[j]
                    .abs()
                    .max(o.hi[j].abs())
                    .max(a[j].abs())
                    .max(b[j].abs())
                    .max(c[j].abs()));
        let (u, v) = (b[j] - a[j], c[j] - a[j]);
        // a_j + u l1 + v l2 >= lo - grow, and <= hi + grow.
        for (su, sv, bound) in [
            (u, v, o.lo[j] - grow - a[j]),
            (-u, -v, a[j] - o.hi[j] - grow),
        ] {
            polygon = clip(&polygon, su, sv, bound);
            if polygon.is_empty() {
                return true;
            }
        }
    }
    false
}

/// The part of a convex polygon where `su x + sv y >= bound` (Sutherland-Hodgman).
fn clip(polygon: &[(f64, f64)], su: f64, sv: f64, bound: f64) -> Vec<(f64, f64)> {
    let inside = |p: (f64, f64)| su * p.0 + sv * p.1 >= bound;
    let mut out = Vec::with_capacity(polygon.len() + 1);
    for k in 0..polygon.len() {
        let (p, q) = (polygon[k], polygon[(k + 1) % polygon.len()]);
        let (fp, fq) = (su * p.0 + sv * p.1 - bound, su * q.0 + sv * q.1 - bound);
        if inside(p) {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            let t = fp / (fp - fq);
            out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
        }
    }
    out
}

#[cfg(test)]
mod triangle_tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// A triangle called clear of the box has no point in it: checked on
        /// a dense grid of barycentric points, on a lattice where touching is common.
        #[test]
        fn a_clear_triangle_meets_no_box(
            corners in proptest::collection::vec(proptest::collection::vec(-4i32..=4, 2), 3),
            lo in proptest::collection::vec(-4i32..=4, 2),
            size in proptest::collection::vec(0i32..=3, 2),
        ) {
            let p: Vec<Vec<f64>> = corners.iter().map(|c| c.iter().map(|&v| f64::from(v) * 0.5).collect()).collect();
            let o = BoxRegion::new(
                lo.iter().map(|&v| f64::from(v) * 0.5).collect(),
                lo.iter().zip(&size).map(|(&v, &s)| f64::from(v + s) * 0.5).collect(),
            );
            if triangle_misses_box(&p[0], &p[1], &p[2], &o) {
                for i in 0..=60 {
                    for k in 0..=(60 - i) {
                        let (l1, l2) = (f64::from(i) / 60.0, f64::from(k) / 60.0);
                        let x: Vec<f64> = (0..2).map(|j| p[0][j] + l1 * (p[1][j] - p[0][j]) + l2 * (p[2][j] - p[0][j])).collect();
                        prop_assert!(!o.contains(&x), "{x:?} in {o:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn triangles_beside_and_over_a_box() {
        let o = BoxRegion::new(vec![1.0, 1.0], vec![2.0, 2.0]);
        assert!(triangle_misses_box(
            &[0.0, 0.0],
            &[3.0, 0.0],
            &[0.0, 0.5],
            &o
        ));
        assert!(!triangle_misses_box(
            &[0.0, 0.0],
            &[3.0, 0.0],
            &[0.0, 3.0],
            &o
        ));
        // Touching at a corner counts as meeting.
        assert!(!triangle_misses_box(
            &[0.0, 0.0],
            &[2.0, 0.0],
            &[0.0, 2.0],
            &o
        ));
    }
}
