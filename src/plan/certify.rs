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
