//! Cells: products of per-axis elements, each a point `{a}` or an open interval
//! `(a, b)`; and the exact cover test of a cell by closed boxes.

use crate::geometry::BoxRegion;

/// A relatively open box: on each axis a point (`lo == hi`) or an open
/// interval (`lo < hi`). Cells of one decomposition are pairwise disjoint.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    /// Lower ends (or the point) per axis.
    pub lo: Vec<f64>,
    /// Upper ends (or the point) per axis.
    pub hi: Vec<f64>,
}

impl Cell {
    /// The cell whose closure is the box `b` and which is open on every axis of positive width.
    pub fn open_interior(b: &BoxRegion) -> Cell {
        Cell {
            lo: b.lo.clone(),
            hi: b.hi.clone(),
        }
    }

    /// Number of axes.
    pub fn dims(&self) -> usize {
        self.lo.len()
    }

    /// Whether axis `j` is an open interval (not a point).
    pub fn is_open(&self, j: usize) -> bool {
        self.lo[j] < self.hi[j]
    }

    /// Dimension of the cell: the number of open axes.
    pub fn dimension(&self) -> usize {
        (0..self.dims()).filter(|&j| self.is_open(j)).count()
    }

    /// A point inside the cell (its centre).
    pub fn center(&self) -> Vec<f64> {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(a, b)| a + (b - a) / 2.0)
            .collect()
    }

    /// Whether the closed box contains the whole cell.
    pub fn inside(&self, b: &BoxRegion) -> bool {
        (0..self.dims()).all(|j| b.lo[j] <= self.lo[j] && self.hi[j] <= b.hi[j])
    }

    /// Whether the closed box meets the cell.
    pub fn meets(&self, b: &BoxRegion) -> bool {
        (0..self.dims()).all(|j| {
            if self.is_open(j) {
                b.lo[j] < self.hi[j] && self.lo[j] < b.hi[j]
            } else {
                b.lo[j] <= self.lo[j] && self.lo[j] <= b.hi[j]
            }
        })
    }

    /// Whether the cell contains the point.
    pub fn contains(&self, y: &[f64]) -> bool {
        (0..self.dims()).all(|j| {
            if self.is_open(j) {
                self.lo[j] < y[j] && y[j] < self.hi[j]
            } else {
                y[j] == self.lo[j]
            }
        })
    }

    /// Whether the cell meets the closure of `other`: a straight segment can
    /// then go from inside `self` into `other` without leaving the two.
    pub fn meets_closure_of(&self, other: &Cell) -> bool {
        (0..self.dims()).all(|j| {
            if self.is_open(j) {
                other.lo[j] < self.hi[j] && self.lo[j] < other.hi[j]
            } else {
                other.lo[j] <= self.lo[j] && self.lo[j] <= other.hi[j]
            }
        })
    }

    /// Whether the cell lies in the closure of `outer`.
    pub fn lies_in_closure_of(&self, outer: &Cell) -> bool {
        (0..self.dims()).all(|j| outer.lo[j] <= self.lo[j] && self.hi[j] <= outer.hi[j])
    }

    /// The closure, as a closed box.
    pub fn closure(&self) -> BoxRegion {
        BoxRegion::new(self.lo.clone(), self.hi.clone())
    }

    /// A coordinate of a box boundary strictly inside an open axis, if any:
    /// where to split the cell so that `b` no longer crosses it.
    pub fn crossing(&self, b: &BoxRegion) -> Option<(usize, f64)> {
        (0..self.dims()).find_map(|j| {
            if !self.is_open(j) {
                return None;
            }
            let inside = |c: f64| self.lo[j] < c && c < self.hi[j];
            if inside(b.lo[j]) {
                Some((j, b.lo[j]))
            } else if inside(b.hi[j]) {
                Some((j, b.hi[j]))
            } else {
                None
            }
        })
    }

    /// The three pieces of a split of axis `j` at `c`: below, at, above.
    pub fn split(&self, j: usize, c: f64) -> [Cell; 3] {
        let mut below = self.clone();
        below.hi[j] = c;
        let mut at = self.clone();
        at.lo[j] = c;
        at.hi[j] = c;
        let mut above = self.clone();
        above.lo[j] = c;
        [below, at, above]
    }
}

/// A piece of `cell` that no box of `blockers` meets, or `None` if the boxes
/// cover the cell. Pieces of the cell's own dimension are preferred, so a
/// returned piece of an open cell is open.
///
/// # Complexity
/// Exponential in the dimension in the worst case, but only boxes that meet
/// the cell take part, which keeps it small in practice.
pub fn uncovered_piece(cell: &Cell, blockers: &[&BoxRegion]) -> Option<Cell> {
    let meeting: Vec<&BoxRegion> = blockers.iter().copied().filter(|b| cell.meets(b)).collect();
    if meeting.is_empty() {
        return Some(cell.clone());
    }
    if meeting.iter().any(|b| cell.inside(b)) {
        return None;
    }
    let (j, c) = meeting
        .iter()
        .find_map(|b| cell.crossing(b))
        .expect("a box that meets a cell without containing it crosses an open axis");
    let [below, at, above] = cell.split(j, c);
    uncovered_piece(&below, &meeting)
        .or_else(|| uncovered_piece(&above, &meeting))
        .or_else(|| uncovered_piece(&at, &meeting))
}

/// A point of the closed box `region` that lies in no box of `blockers`, or
/// `None` if they cover it.
///
/// The box is halved (into two closed boxes) at a blocker coordinate strictly
/// inside it until no blocker crosses a piece. Then every blocker that meets
/// the piece without containing it only touches its boundary, so the piece's
/// centre is free.
pub fn uncovered_point(region: &BoxRegion, blockers: &[&BoxRegion]) -> Option<Vec<f64>> {
    let closed_meets = |b: &BoxRegion| {
        (0..region.dims()).all(|j| b.lo[j] <= region.hi[j] && region.lo[j] <= b.hi[j])
    };
    let meeting: Vec<&BoxRegion> = blockers
        .iter()
        .copied()
        .filter(|b| closed_meets(b))
        .collect();
    if meeting.iter().any(|b| b.holds(region)) {
        return None;
    }
    let inside = |j: usize, c: f64| region.lo[j] < c && c < region.hi[j];
    let crossing = meeting.iter().find_map(|b| {
        (0..region.dims()).find_map(|j| {
            [b.lo[j], b.hi[j]]
                .into_iter()
                .find(|&c| inside(j, c))
                .map(|c| (j, c))
        })
    });
    let Some((j, c)) = crossing else {
        return Some(region.center());
    };
    let mut lower = region.clone();
    lower.hi[j] = c;
    let mut upper = region.clone();
    upper.lo[j] = c;
    uncovered_point(&lower, &meeting).or_else(|| uncovered_point(&upper, &meeting))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(lo: &[f64], hi: &[f64]) -> BoxRegion {
        BoxRegion::new(lo.to_vec(), hi.to_vec())
    }

    #[test]
    fn touching_closed_boxes_cover_the_seam() {
        let region = b(&[0.0, 0.0], &[2.0, 1.0]);
        let left = b(&[0.0, 0.0], &[1.0, 1.0]);
        let right = b(&[1.0, 0.0], &[2.0, 1.0]);
        assert_eq!(uncovered_point(&region, &[&left, &right]), None);
        let gap = b(&[1.001, 0.0], &[2.0, 1.0]);
        let p = uncovered_point(&region, &[&left, &gap]).unwrap();
        assert!(p[0] > 1.0 && p[0] < 1.001);
    }

    #[test]
    fn a_free_corner_of_a_box_is_found() {
        // The unit square covered except its corner (1, 1).
        let region = b(&[0.0, 0.0], &[1.0, 1.0]);
        let a = b(&[0.0, 0.0], &[1.0, 0.999]);
        let c = b(&[0.0, 0.0], &[0.999, 1.0]);
        let p = uncovered_point(&region, &[&a, &c]).unwrap();
        assert!(!a.contains(&p) && !c.contains(&p) && region.contains(&p));
        // A point goal on a covered face is covered.
        let point = b(&[1.0, 0.5], &[1.0, 0.5]);
        let wall = b(&[1.0, 0.0], &[2.0, 1.0]);
        assert_eq!(uncovered_point(&point, &[&wall]), None);
    }
}
