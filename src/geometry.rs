//! Regions of the workspace and of the input space: axis-aligned boxes and
//! H-polytopes `{y : H y <= K}`, all closed; shared by every stage.

use serde::{Deserialize, Serialize};

/// A closed axis-aligned box `[lo_1, hi_1] x ... x [lo_d, hi_d]`; widths may be zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxRegion {
    /// Lower corner.
    pub lo: Vec<f64>,
    /// Upper corner.
    pub hi: Vec<f64>,
}

impl BoxRegion {
    /// The box with the given corners.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> BoxRegion {
        debug_assert_eq!(lo.len(), hi.len());
        BoxRegion { lo, hi }
    }

    /// Number of axes.
    pub fn dims(&self) -> usize {
        self.lo.len()
    }

    /// Whether the closed box contains `y`.
    pub fn contains(&self, y: &[f64]) -> bool {
        y.iter()
            .zip(self.lo.iter().zip(&self.hi))
            .all(|(v, (lo, hi))| lo <= v && v <= hi)
    }

    /// Whether the closed box contains the closed box `inner`.
    pub fn holds(&self, inner: &BoxRegion) -> bool {
        (0..self.dims()).all(|j| self.lo[j] <= inner.lo[j] && inner.hi[j] <= self.hi[j])
    }

    /// The intersection with another closed box, if not empty.
    pub fn intersection(&self, other: &BoxRegion) -> Option<BoxRegion> {
        let lo: Vec<f64> = self
            .lo
            .iter()
            .zip(&other.lo)
            .map(|(x, y)| x.max(*y))
            .collect();
        let hi: Vec<f64> = self
            .hi
            .iter()
            .zip(&other.hi)
            .map(|(x, y)| x.min(*y))
            .collect();
        let b = BoxRegion::new(lo, hi);
        (!b.is_empty()).then_some(b)
    }

    /// Whether some axis has `lo > hi` (the box is empty).
    pub fn is_empty(&self) -> bool {
        self.lo.iter().zip(&self.hi).any(|(lo, hi)| lo > hi)
    }

    /// The centre point.
    pub fn center(&self) -> Vec<f64> {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(lo, hi)| lo + (hi - lo) / 2.0)
            .collect()
    }

    /// The H-representation in the benchmark's row order: `-e_1, +e_1, -e_2, +e_2, ...`.
    pub fn to_polytope(&self) -> Polytope {
        let d = self.dims();
        let mut h = Vec::with_capacity(2 * d);
        let mut k = Vec::with_capacity(2 * d);
        for j in 0..d {
            let mut row = vec![0.0; d];
            row[j] = -1.0;
            h.push(row.clone());
            k.push(-self.lo[j]);
            row[j] = 1.0;
            h.push(row);
            k.push(self.hi[j]);
        }
        Polytope { h, k }
    }
}

/// A closed convex polytope `{y : H y <= K}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polytope {
    /// Rows of H.
    pub h: Vec<Vec<f64>>,
    /// Right-hand sides.
    pub k: Vec<f64>,
}

impl Polytope {
    /// Number of axes (columns of H).
    pub fn dims(&self) -> usize {
        self.h.first().map_or(0, Vec::len)
    }

    /// Whether the closed polytope contains `y`, evaluated in floating point.
    pub fn contains(&self, y: &[f64]) -> bool {
        self.h
            .iter()
            .zip(&self.k)
            .all(|(row, k)| row.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() <= *k)
    }

    /// The box this polytope is, when every row is `+e_j` or `-e_j` and every
    /// axis is bounded on both sides. Bounds are read exactly (negation is exact).
    pub fn as_box(&self) -> Option<BoxRegion> {
        let d = self.dims();
        let mut lo = vec![f64::NEG_INFINITY; d];
        let mut hi = vec![f64::INFINITY; d];
        for (row, &k) in self.h.iter().zip(&self.k) {
            if row.len() != d {
                return None;
            }
            let mut axis = None;
            for (j, &a) in row.iter().enumerate() {
                if a != 0.0 {
                    if axis.is_some() {
                        return None;
                    }
                    axis = Some((j, a));
                }
            }
            match axis? {
                (j, 1.0) => hi[j] = hi[j].min(k),
                (j, -1.0) => lo[j] = lo[j].max(-k),
                _ => return None,
            }
        }
        let bounded = lo.iter().chain(&hi).all(|v| v.is_finite());
        bounded.then(|| BoxRegion::new(lo, hi))
    }
}

/// A region: a box (the common, exact case) or a general polytope.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// An axis-aligned box.
    Box(BoxRegion),
    /// Any other convex polytope.
    Polytope(Polytope),
}

impl Shape {
    /// Number of axes.
    pub fn dims(&self) -> usize {
        match self {
            Shape::Box(b) => b.dims(),
            Shape::Polytope(p) => p.dims(),
        }
    }

    /// The box, if this is one.
    pub fn as_box(&self) -> Option<&BoxRegion> {
        match self {
            Shape::Box(b) => Some(b),
            Shape::Polytope(_) => None,
        }
    }

    /// Whether the closed region contains `y`.
    pub fn contains(&self, y: &[f64]) -> bool {
        match self {
            Shape::Box(b) => b.contains(y),
            Shape::Polytope(p) => p.contains(y),
        }
    }

    /// The H-representation.
    pub fn to_polytope(&self) -> Polytope {
        match self {
            Shape::Box(b) => b.to_polytope(),
            Shape::Polytope(p) => p.clone(),
        }
    }

    /// A box when the polytope is one, else the polytope itself.
    pub fn from_polytope(p: Polytope) -> Shape {
        match p.as_box() {
            Some(b) => Shape::Box(b),
            None => Shape::Polytope(p),
        }
    }
}

/// Euclidean distance between two points.
pub fn euclidean(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The largest distance along one axis: with one input bound per axis, the
/// time between two points at unit speed.
pub fn max_axis_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_survive_the_benchmark_row_layout() {
        let b = BoxRegion::new(vec![-0.433269, 2.0], vec![9.83726, 2.0]);
        assert_eq!(b.to_polytope().as_box(), Some(b.clone()));
        assert!(b.contains(&[0.0, 2.0]) && !b.contains(&[0.0, 2.0000001]));
    }

    #[test]
    fn ragged_rows_are_not_boxes() {
        // Found by the spec-parser fuzz target: a longer second row.
        let ragged = Polytope {
            h: vec![
                vec![1.0, 0.0],
                vec![-1.0, 0.0, 0.0],
                vec![0.0, 1.0],
                vec![0.0, -1.0],
            ],
            k: vec![1.0, 1.0, 1.0, 1.0],
        };
        assert_eq!(ragged.as_box(), None);
    }

    #[test]
    fn slanted_or_unbounded_rows_are_not_boxes() {
        let slanted = Polytope {
            h: vec![vec![1.0, 1.0], vec![-1.0, 0.0], vec![0.0, -1.0]],
            k: vec![1.0, 0.0, 0.0],
        };
        assert_eq!(slanted.as_box(), None);
        let open = Polytope {
            h: vec![vec![1.0, 0.0], vec![-1.0, 0.0], vec![0.0, 1.0]],
            k: vec![1.0, 0.0, 0.0],
        };
        assert_eq!(open.as_box(), None);
    }
}
