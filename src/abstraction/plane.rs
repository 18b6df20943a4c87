//! The exact cell decomposition of a world of convex polygons in the plane,
//! in rational arithmetic: vertical slabs through every vertex and every
//! crossing of two polygon edges.
//!
//! Inside an open slab no two edges cross, so the edges that span it are
//! ordered by height; they cut it into open trapezoids and open edge pieces.
//! Each vertical line between slabs is cut by the edges meeting it into
//! points and open intervals. No cell meets a polygon's boundary unless it
//! lies in it, so each cell is inside or outside every closed polygon and
//! has one label. Every cell is the relative interior of the convex hull of
//! its vertices, and two cells are adjacent when one lies in the closure of
//! the other, as in the box decomposition (see the module above).
//!
//! ```text
//!   x0      x1        x2    three vertical lines, two slabs;
//!   |  T2   |   T4    |     in each slab the edges e, f are ordered:
//!   |-------|---------|  f  trapezoids T1..T4, edge pieces, and on each
//!   |  T1   |   T3   /|     line points and intervals
//!   |_______|_______/_|  e
//! ```
//!
//! Exactness: every input number is read as the rational it is, and every
//! predicate (which side of an edge, which height first) is decided
//! exactly; floating point only screens the many cases far from zero. Every
//! point is where two input lines meet, and every height is read on an
//! input line, so the numbers stay small.

use std::cmp::Ordering;
use std::time::Instant;

use super::AbstractionError;
pub use crate::exact::Frac as Q;
use crate::geometry::Polytope;

/// An exact point of the plane.
pub type Point = [Q; 2];

/// A closed halfplane `a . y <= c`, exactly and in floating point.
#[derive(Clone, Debug)]
struct Halfplane {
    a: [Q; 2],
    c: Q,
    approx: [f64; 3],
}

impl Halfplane {
    fn new(a0: f64, a1: f64, c: f64) -> Option<Halfplane> {
        Some(Halfplane {
            a: [Q::from_f64(a0)?, Q::from_f64(a1)?],
            c: Q::from_f64(c)?,
            approx: [a0, a1, c],
        })
    }

    /// The sign of `a . p - c`, screened in floating point first.
    fn side(&self, p: &Point, approx: &[f64; 2]) -> Ordering {
        self.side_lazily(approx, &|| p.clone())
    }

    /// [`Halfplane::side`] for a point made exactly only when the screen
    /// cannot settle it (`approx` within a few units in the last place).
    fn side_lazily(&self, approx: &[f64; 2], exact: &dyn Fn() -> Point) -> Ordering {
        let [a0, a1, c] = self.approx;
        let value = a0 * approx[0] + a1 * approx[1] - c;
        let scale = (a0 * approx[0]).abs() + (a1 * approx[1]).abs() + c.abs();
        // Rounding of the point (relative 2^-50 per coordinate) and of the
        // three operations stays far below this.
        if value.abs() > 1e-12 * scale {
            return value.partial_cmp(&0.0).expect("finite");
        }
        let p = exact();
        (&self.a[0] * &p[0] + &self.a[1] * &p[1]).cmp(&self.c)
    }
}

/// A closed convex polygon as halfplanes.
#[derive(Clone, Debug)]
struct ExactPolygon {
    rows: Vec<Halfplane>,
}

impl ExactPolygon {
    /// `None` when some number is not finite or the polytope is not in the plane.
    fn new(p: &Polytope) -> Option<ExactPolygon> {
        let mut rows = Vec::with_capacity(p.h.len());
        for (row, &k) in p.h.iter().zip(&p.k) {
            let [a0, a1] = row[..] else {
                return None;
            };
            rows.push(Halfplane::new(a0, a1, k)?);
        }
        Some(ExactPolygon { rows })
    }

    fn contains(&self, p: &Point, approx: &[f64; 2]) -> bool {
        self.rows
            .iter()
            .all(|h| h.side(p, approx) != Ordering::Greater)
    }

    fn contains_lazily(&self, approx: &[f64; 2], exact: &dyn Fn() -> Point) -> bool {
        self.rows
            .iter()
            .all(|h| h.side_lazily(approx, exact) != Ordering::Greater)
    }

    /// A row whose line holds both points (every edge of the polygon lies on one).
    fn line_through(&self, a: &Point, b: &Point) -> Option<&Halfplane> {
        let on = |h: &Halfplane, p: &Point| (&h.a[0] * &p[0] + &h.a[1] * &p[1]) == h.c;
        self.rows
            .iter()
            .find(|h| !(h.a[0].is_zero() && h.a[1].is_zero()) && on(h, a) && on(h, b))
    }

    fn clipped(&self, other: &ExactPolygon) -> ExactPolygon {
        let mut rows = self.rows.clone();
        rows.extend(other.rows.iter().cloned());
        ExactPolygon { rows }
    }

    /// The vertices in counter-clockwise order (one for a point, two for a
    /// segment, none when empty). Only for a bounded polygon.
    fn vertices(&self) -> Vec<Point> {
        let mut points: Vec<Point> = Vec::new();
        for (i, g) in self.rows.iter().enumerate() {
            for h in &self.rows[i + 1..] {
                let det = &g.a[0] * &h.a[1] - &g.a[1] * &h.a[0];
                if det.is_zero() {
                    continue;
                }
                let x = (&g.c * &h.a[1] - &h.c * &g.a[1]) / &det;
                let y = (&g.a[0] * &h.c - &h.a[0] * &g.c) / &det;
                let p = [x, y];
                let approx = to_f64(&p);
                if self.contains(&p, &approx) {
                    points.push(p);
                }
            }
        }
        convex_hull(points)
    }

    /// Whether the polygon is bounded: no direction along a row's line
    /// (where the recession cone's edges would lie) keeps every row.
    fn is_bounded(&self) -> bool {
        let recedes = |d: &[Q; 2]| {
            self.rows
                .iter()
                .all(|h| !(&h.a[0] * &d[0] + &h.a[1] * &d[1]).is_positive())
        };
        let lines: Vec<&Halfplane> = self
            .rows
            .iter()
            .filter(|h| !(h.a[0].is_zero() && h.a[1].is_zero()))
            .collect();
        !lines.is_empty()
            && lines.iter().all(|h| {
                let along = [-h.a[1].clone(), h.a[0].clone()];
                let back = [h.a[1].clone(), -h.a[0].clone()];
                !(recedes(&along) || recedes(&back))
            })
    }
}

/// The floating-point approximation of an exact point.
pub fn to_f64(p: &Point) -> [f64; 2] {
    [p[0].to_f64(), p[1].to_f64()]
}

/// `(b - a) x (c - a)`: positive when `a, b, c` turn left.
fn cross(a: &Point, b: &Point, c: &Point) -> Q {
    (&b[0] - &a[0]) * (&c[1] - &a[1]) - (&b[1] - &a[1]) * (&c[0] - &a[0])
}

/// The convex hull in counter-clockwise order, without repeated or collinear points.
fn convex_hull(mut points: Vec<Point>) -> Vec<Point> {
    points.sort();
    points.dedup();
    if points.len() <= 2 {
        return points;
    }
    let mut hull: Vec<Point> = Vec::with_capacity(2 * points.len());
    // The lower chain left to right, then the upper one right to left.
    let n = points.len();
    for pass in 0..2 {
        let floor = hull.len();
        for k in 0..n {
            let p = &points[if pass == 0 { k } else { n - 1 - k }];
            while hull.len() >= floor + 2
                && !cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p).is_positive()
            {
                hull.pop();
            }
            hull.push(p.clone());
        }
        hull.pop();
    }
    hull
}

/// A cell: the relative interior of the convex hull of `vertices`.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneCell {
    /// Vertices in counter-clockwise order (two for a piece of a line, one for a point).
    pub vertices: Vec<Point>,
    /// 0, 1 or 2.
    pub dimension: usize,
    /// Indices of the regions that contain it.
    pub label: Vec<usize>,
    /// Outside every obstacle (every cell lies in Y).
    pub free: bool,
}

impl PlaneCell {
    /// The largest distance between two vertices, in floating point.
    pub fn diameter(&self) -> f64 {
        diameter(&self.vertices)
    }
}

/// The largest distance between two of the points, in floating point.
fn diameter(points: &[Point]) -> f64 {
    let v: Vec<[f64; 2]> = points.iter().map(to_f64).collect();
    v.iter()
        .flat_map(|a| {
            v.iter()
                .map(move |b| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
        })
        .fold(0.0, f64::max)
}

/// The decomposition: cells of Y and which free cells are adjacent.
#[derive(Clone, Debug)]
pub struct PlaneComplex {
    /// Cells, each inside or outside every region and obstacle.
    pub cells: Vec<PlaneCell>,
    /// For each cell, the free cells adjacent to it.
    pub neighbours: Vec<Vec<usize>>,
    /// The diameter of Y, in floating point.
    diameter: f64,
    lines: Vec<Line>,
    xs: Vec<Q>,
    slabs: Vec<Slab>,
}

/// The cells on one vertical line: points at `heights`, open intervals between.
#[derive(Clone, Debug)]
struct Line {
    heights: Vec<Q>,
    /// Cell ids: point, interval, point, ... (`2 * heights.len() - 1`).
    cells: Vec<usize>,
}

/// The edges spanning one open slab, from the bottom up, and its cells.
#[derive(Clone, Debug)]
struct Slab {
    /// Per edge position: the indices of its heights on the left and the
    /// right line.
    ends: Vec<(usize, usize)>,
    /// Cell ids: edge, trapezoid, edge, ...
    cells: Vec<usize>,
}

/// Why the plane decomposition does not apply.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlaneError {
    /// A limit was reached.
    #[error(transparent)]
    Limit(#[from] AbstractionError),
    /// The workspace is unbounded, or a number is not finite.
    #[error("{0}")]
    Unsupported(String),
}

/// A polygon edge from `lo` to `hi` (`lo` first in (x, y) order), on the
/// input line `a . y = c`.
#[derive(Clone, Debug)]
struct Segment {
    lo: Point,
    hi: Point,
    a: [Q; 2],
    c: Q,
}

impl Segment {
    fn vertical(&self) -> bool {
        self.lo[0] == self.hi[0]
    }

    /// The height at `x`, for a non-vertical segment spanning `x`.
    fn height_at(&self, x: &Q) -> Q {
        if *x == self.lo[0] {
            return self.lo[1].clone();
        }
        if *x == self.hi[0] {
            return self.hi[1].clone();
        }
        (&self.c - &self.a[0] * x) / &self.a[1]
    }

    fn approx_bounds(&self) -> [f64; 4] {
        let (a, b) = (to_f64(&self.lo), to_f64(&self.hi));
        let pad = |v: f64| 1e-9 * (1.0 + v.abs());
        [
            a[0].min(b[0]) - pad(a[0]),
            a[0].max(b[0]) + pad(b[0]),
            a[1].min(b[1]) - pad(a[1].max(b[1]).abs()),
            a[1].max(b[1]) + pad(a[1].max(b[1]).abs()),
        ]
    }
}

/// The crossing point of two segments that cross at one point inside both
/// (touching at an end is not a crossing: the end is a vertex already).
fn crossing(s: &Segment, t: &Segment) -> Option<Point> {
    let d1 = cross(&t.lo, &t.hi, &s.lo);
    let d2 = cross(&t.lo, &t.hi, &s.hi);
    let d3 = cross(&s.lo, &s.hi, &t.lo);
    let d4 = cross(&s.lo, &s.hi, &t.hi);
    let opposite =
        |a: &Q, b: &Q| (a.is_positive() && b.is_negative()) || (a.is_negative() && b.is_positive());
    if !(opposite(&d1, &d2) && opposite(&d3, &d4)) {
        return None;
    }
    // Where the two input lines meet: numbers of the inputs' size.
    let det = &s.a[0] * &t.a[1] - &s.a[1] * &t.a[0];
    Some([
        (&s.c * &t.a[1] - &t.c * &s.a[1]) / &det,
        (&s.a[0] * &t.c - &t.a[0] * &s.c) / &det,
    ])
}

/// A world in the plane: Y, the labelling regions and the obstacles, as polytopes.
pub struct PlaneWorld {
    /// Y.
    pub workspace: Polytope,
    /// Regions with their names, labelled by index.
    pub regions: Vec<(String, Polytope)>,
    /// Obstacles.
    pub obstacles: Vec<Polytope>,
}

impl PlaneWorld {
    /// The world of a problem: Y, the regions its formula names (the only
    /// ones that can change its truth), in declaration order, and every obstacle.
    pub fn of(problem: &crate::spec::Problem) -> PlaneWorld {
        PlaneWorld {
            workspace: problem.workspace.to_polytope(),
            regions: problem
                .formula_regions()
                .map(|r| (r.name.clone(), r.shape.to_polytope()))
                .collect(),
            obstacles: problem
                .obstacles
                .iter()
                .map(|o| o.shape.to_polytope())
                .collect(),
        }
    }
}

/// Decomposes Y among the regions and obstacles.
///
/// # Errors
/// A limit (cells, time), or a world this does not decide (Y unbounded, a
/// number not finite, not in the plane).
///
/// # Complexity
/// With n polygon edges and k crossings: O((n + k) n) cells, each labelled
/// against every polygon.
pub fn decompose_plane(
    world: &PlaneWorld,
    max_cells: usize,
    deadline: Option<Instant>,
) -> Result<PlaneComplex, PlaneError> {
    let exact = |p: &Polytope| {
        ExactPolygon::new(p).ok_or_else(|| {
            PlaneError::Unsupported(
                "a polygon has a number that is not finite, or is not in the plane".into(),
            )
        })
    };
    let y = exact(&world.workspace)?;
    if !y.is_bounded() {
        return Err(PlaneError::Unsupported(
            "the workspace is not bounded".into(),
        ));
    }
    let regions = world
        .regions
        .iter()
        .map(|(_, p)| exact(p))
        .collect::<Result<Vec<_>, _>>()?;
    let obstacles = world
        .obstacles
        .iter()
        .map(exact)
        .collect::<Result<Vec<_>, _>>()?;
    // Every polygon clipped to Y: its edges and lone points.
    let mut segments: Vec<Segment> = Vec::new();
    let mut points: Vec<Point> = Vec::new();
    for polygon in std::iter::once(&y).chain(&regions).chain(&obstacles) {
        let clipped = polygon.clipped(&y);
        let v = clipped.vertices();
        match v.len() {
            0 => {}
            1 => points.push(v[0].clone()),
            n => {
                let sides = if n == 2 { 1 } else { n };
                for i in 0..sides {
                    let (a, b) = (v[i].clone(), v[(i + 1) % n].clone());
                    let line = clipped
                        .line_through(&a, &b)
                        .expect("every edge of a polygon lies on one of its rows")
                        .clone();
                    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
                    segments.push(Segment {
                        lo,
                        hi,
                        a: line.a,
                        c: line.c,
                    });
                }
            }
        }
    }
    let late = || crate::limits::exceeded(deadline).map(AbstractionError::from);
    // Slab boundaries: every end, lone point and crossing.
    let mut xs: Vec<Q> = segments
        .iter()
        .flat_map(|s| [s.lo[0].clone(), s.hi[0].clone()])
        .chain(points.iter().map(|p| p[0].clone()))
        .collect();
    let bounds: Vec<[f64; 4]> = segments.iter().map(Segment::approx_bounds).collect();
    for i in 0..segments.len() {
        if let Some(limit) = late() {
            return Err(limit.into());
        }
        for j in i + 1..segments.len() {
            let (a, b) = (&bounds[i], &bounds[j]);
            if a[1] < b[0] || b[1] < a[0] || a[3] < b[2] || b[3] < a[2] {
                continue;
            }
            if let Some(p) = crossing(&segments[i], &segments[j]) {
                xs.push(p[0].clone());
            }
        }
    }
    xs.sort();
    xs.dedup();
    let index_of = |x: &Q| xs.binary_search(x).expect("every end is a slab boundary");
    let spans: Vec<(usize, usize)> = segments
        .iter()
        .map(|s| (index_of(&s.lo[0]), index_of(&s.hi[0])))
        .collect();
    let mut complex = PlaneComplex {
        cells: Vec::new(),
        neighbours: Vec::new(),
        diameter: diameter(&y.vertices()),
        lines: Vec::with_capacity(xs.len()),
        xs: Vec::new(),
        slabs: Vec::with_capacity(xs.len().saturating_sub(1)),
    };
    // A cell's label is read at the mean of its vertices (inside it: its
    // vertices are one point, two ends, or three or four corners of a
    // convex polygon), made exactly only where the screen needs it.
    let add = |complex: &mut PlaneComplex, vertices: Vec<Point>| -> Result<usize, PlaneError> {
        if complex.cells.len() >= max_cells {
            return Err(AbstractionError::TooManyCells(max_cells).into());
        }
        let corners: Vec<[f64; 2]> = vertices.iter().map(to_f64).collect();
        let n = corners.len() as f64;
        let approx = [
            corners.iter().map(|c| c[0]).sum::<f64>() / n,
            corners.iter().map(|c| c[1]).sum::<f64>() / n,
        ];
        let exact = || mean_point(&vertices);
        let label = (0..regions.len())
            .filter(|&r| regions[r].contains_lazily(&approx, &exact))
            .collect();
        let free = !obstacles.iter().any(|o| o.contains_lazily(&approx, &exact));
        let dimension = vertices.len().min(3) - 1;
        complex.cells.push(PlaneCell {
            vertices,
            dimension,
            label,
            free,
        });
        Ok(complex.cells.len() - 1)
    };
    // Per non-vertical segment, the index of its height in each line it
    // spans (from its first): slabs order their edges by these, exactly and
    // without arithmetic, since edges do not cross inside a slab.
    let mut heights_of: Vec<Vec<usize>> = segments.iter().map(|_| Vec::new()).collect();
    for (i, x) in xs.iter().enumerate() {
        if let Some(limit) = late() {
            return Err(limit.into());
        }
        let mut heights: Vec<Q> = points
            .iter()
            .filter(|p| p[0] == *x)
            .map(|p| p[1].clone())
            .collect();
        let mut spanning: Vec<(usize, Q)> = Vec::new();
        for (k, (s, &(lo, hi))) in segments.iter().zip(&spans).enumerate() {
            if lo <= i && i <= hi {
                if s.vertical() {
                    heights.extend([s.lo[1].clone(), s.hi[1].clone()]);
                } else {
                    spanning.push((k, s.height_at(x)));
                }
            }
        }
        heights.extend(spanning.iter().map(|(_, h)| h.clone()));
        heights.sort();
        heights.dedup();
        for (k, h) in spanning {
            heights_of[k].push(heights.binary_search(&h).expect("every height is kept"));
        }
        let mut cells = Vec::with_capacity(2 * heights.len());
        for (k, h) in heights.iter().enumerate() {
            if k > 0 {
                let below = &heights[k - 1];
                let ends = vec![[x.clone(), below.clone()], [x.clone(), h.clone()]];
                cells.push(add(&mut complex, ends)?);
            }
            cells.push(add(&mut complex, vec![[x.clone(), h.clone()]])?);
        }
        complex.lines.push(Line { heights, cells });
    }
    for i in 0..xs.len().saturating_sub(1) {
        if let Some(limit) = late() {
            return Err(limit.into());
        }
        // Each spanning edge by the heights where it meets the two lines.
        let mut ends: Vec<(usize, usize)> = (0..segments.len())
            .filter(|&s| spans[s].0 <= i && spans[s].1 > i)
            .map(|s| {
                let from = spans[s].0;
                (heights_of[s][i - from], heights_of[s][i + 1 - from])
            })
            .collect();
        ends.sort_unstable();
        // Edges on one line within the slab are one position.
        ends.dedup();
        let (left, right) = (&complex.lines[i], &complex.lines[i + 1]);
        let corner = |(l, r): (usize, usize)| {
            [
                [xs[i].clone(), left.heights[l].clone()],
                [xs[i + 1].clone(), right.heights[r].clone()],
            ]
        };
        let pieces: Vec<[Point; 2]> = ends.iter().map(|&e| corner(e)).collect();
        let mut cells = Vec::with_capacity(2 * ends.len());
        for (k, edge) in pieces.iter().enumerate() {
            if k > 0 {
                let [bl, br] = pieces[k - 1].clone();
                let [tl, tr] = edge.clone();
                let mut corners = vec![bl, br, tr, tl];
                corners.dedup();
                if corners.first() == corners.last() {
                    corners.pop();
                }
                cells.push(add(&mut complex, corners)?);
            }
            cells.push(add(&mut complex, edge.to_vec())?);
        }
        complex.slabs.push(Slab { ends, cells });
    }
    complex.xs = xs;
    complex.link();
    Ok(complex)
}

impl PlaneComplex {
    /// The diameter of Y, in floating point.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether there are no cells (Y is empty).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Records adjacency: each cell with the cells in its closure.
    fn link(&mut self) {
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for line in &self.lines {
            for k in (1..line.cells.len()).step_by(2) {
                pairs.push((line.cells[k], line.cells[k - 1]));
                pairs.push((line.cells[k], line.cells[k + 1]));
            }
        }
        for (i, slab) in self.slabs.iter().enumerate() {
            let (left, right) = (&self.lines[i], &self.lines[i + 1]);
            // Positions in the lines' cells of the points at the edges' ends.
            let ends: Vec<(usize, usize)> =
                slab.ends.iter().map(|&(l, r)| (2 * l, 2 * r)).collect();
            for (k, &(l, r)) in ends.iter().enumerate() {
                let edge = slab.cells[2 * k];
                pairs.push((edge, left.cells[l]));
                pairs.push((edge, right.cells[r]));
                if k > 0 {
                    let trapezoid = slab.cells[2 * k - 1];
                    let (lb, rb) = ends[k - 1];
                    pairs.push((trapezoid, edge));
                    pairs.push((trapezoid, slab.cells[2 * k - 2]));
                    pairs.extend(left.cells[lb..=l].iter().map(|&c| (trapezoid, c)));
                    pairs.extend(right.cells[rb..=r].iter().map(|&c| (trapezoid, c)));
                }
            }
        }
        self.neighbours = vec![Vec::new(); self.cells.len()];
        for (a, b) in pairs {
            if self.cells[a].free && self.cells[b].free {
                self.neighbours[a].push(b);
                self.neighbours[b].push(a);
            }
        }
    }

    /// The cell holding `p`, if `p` lies in Y.
    pub fn locate(&self, p: &[f64; 2]) -> Option<usize> {
        let exact = [Q::from_f64(p[0])?, Q::from_f64(p[1])?];
        match self.xs.binary_search(&exact[0]) {
            Ok(i) => {
                let line = &self.lines[i];
                match line.heights.binary_search(&exact[1]) {
                    Ok(k) => Some(line.cells[2 * k]),
                    Err(k) if k == 0 || k == line.heights.len() => None,
                    Err(k) => Some(line.cells[2 * k - 1]),
                }
            }
            Err(i) if i == 0 || i == self.xs.len() => None,
            Err(i) => {
                let slab = &self.slabs[i - 1];
                // The slab's cells in order; find the first edge at or above p.
                for (k, &c) in slab.cells.iter().enumerate().step_by(2) {
                    let edge = &self.cells[c];
                    let height = line_height(&edge.vertices[0], &edge.vertices[1], &exact[0]);
                    match exact[1].cmp(&height) {
                        Ordering::Equal => return Some(c),
                        Ordering::Less if k == 0 => return None,
                        Ordering::Less => return Some(slab.cells[k - 1]),
                        Ordering::Greater => {}
                    }
                }
                None
            }
        }
    }
}

/// Whether the closed polygon holds the point, decided exactly; `None` when
/// a number is not finite or the polytope is not in the plane.
pub fn polygon_contains(p: &Polytope, y: &[f64]) -> Option<bool> {
    let polygon = ExactPolygon::new(p)?;
    let point = [Q::from_f64(*y.first()?)?, Q::from_f64(*y.get(1)?)?];
    Some(polygon.contains(&point, &[y[0], y[1]]))
}

/// The mean of some points (at least one).
pub fn mean_point(points: &[Point]) -> Point {
    let n = Q::integer(points.len() as i64);
    let sum = |k: usize| {
        points
            .iter()
            .skip(1)
            .fold(points[0][k].clone(), |s, p| &s + &p[k])
    };
    [sum(0) / &n, sum(1) / &n]
}

/// The height at `x` of the line through `a` and `b` (not vertical).
fn line_height(a: &Point, b: &Point, x: &Q) -> Q {
    &a[1] + (x - &a[0]) / (&b[0] - &a[0]) * (&b[1] - &a[1])
}

/// Whether `p` lies in the relative interior of the convex hull of `vertices`
/// (counter-clockwise, as cells have them).
pub fn cell_contains(vertices: &[Point], p: &Point) -> bool {
    match vertices {
        [v] => v == p,
        [a, b] => {
            cross(a, b, p).is_zero() && {
                let along = |q: &Point| {
                    (&q[0] - &a[0]) * (&b[0] - &a[0]) + (&q[1] - &a[1]) * (&b[1] - &a[1])
                };
                let t = along(p);
                t.is_positive() && t < along(b)
            }
        }
        _ => (0..vertices.len())
            .all(|i| cross(&vertices[i], &vertices[(i + 1) % vertices.len()], p).is_positive()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polygon(rows: &[([f64; 2], f64)]) -> Polytope {
        Polytope {
            h: rows.iter().map(|(a, _)| a.to_vec()).collect(),
            k: rows.iter().map(|(_, c)| *c).collect(),
        }
    }

    fn square(lo: f64, hi: f64) -> Polytope {
        polygon(&[
            ([-1.0, 0.0], -lo),
            ([1.0, 0.0], hi),
            ([0.0, -1.0], -lo),
            ([0.0, 1.0], hi),
        ])
    }

    fn q(p: [f64; 2]) -> Point {
        [Q::from_f64(p[0]).unwrap(), Q::from_f64(p[1]).unwrap()]
    }

    #[test]
    fn an_empty_square_is_nine_cells_and_every_cell_holds_its_point() {
        let y = square(0.0, 1.0);
        let c = decompose_plane(
            &PlaneWorld {
                workspace: y,
                regions: Vec::new(),
                obstacles: Vec::new(),
            },
            1000,
            None,
        )
        .unwrap();
        // Two lines of 2 points and 1 interval, and one slab of 2 edges and
        // 1 trapezoid.
        assert_eq!(c.len(), 9);
        for cell in &c.cells {
            assert!(
                cell_contains(&cell.vertices, &mean_point(&cell.vertices)),
                "{cell:?}"
            );
            assert!(cell.free);
        }
        let middle = c.locate(&[0.5, 0.5]).unwrap();
        assert_eq!(c.cells[middle].dimension, 2);
        // The open square meets the closure of nothing but touches all 8 boundary cells.
        assert_eq!(c.neighbours[middle].len(), 8);
        assert_eq!(c.locate(&[1.5, 0.5]), None);
    }

    #[test]
    fn a_diagonal_wall_splits_the_square_and_its_corner_is_exact() {
        let y = square(0.0, 1.0);
        // The closed triangle below the diagonal y <= x, inside Y.
        let wall = polygon(&[([-1.0, 1.0], 0.0), ([0.0, -1.0], 0.0), ([1.0, 0.0], 1.0)]);
        let c = decompose_plane(
            &PlaneWorld {
                workspace: y,
                regions: Vec::new(),
                obstacles: vec![wall],
            },
            1000,
            None,
        )
        .unwrap();
        let above = c.locate(&[0.25, 0.75]).unwrap();
        assert!(c.cells[above].free);
        assert!(!c.cells[c.locate(&[0.75, 0.25]).unwrap()].free);
        // The diagonal itself is in the closed wall.
        assert!(!c.cells[c.locate(&[0.5, 0.5]).unwrap()].free);
        let v = q([0.1, 0.1]);
        assert!(cell_contains(
            &c.cells[c.locate(&[0.1, 0.1]).unwrap()].vertices,
            &v
        ));
    }
}
