//! Worlds of convex polygons in the plane, checked in exact rational
//! arithmetic with verify's own geometry: the witness cells' freedom, labels
//! and adjacency, and a brute-force decision on the whole arrangement of the
//! polygons' lines for refutations.
//!
//! The arrangement is read through sign vectors: a cell is the set of points
//! with one sign (-, 0, +) against every line. Every cell inside the bounded
//! workspace has a vertex in its closure, and around a vertex v the cells are
//! v itself, the rays along each line through v and the wedges between
//! consecutive rays; their signs against a line through v are those of the
//! ray's or the wedge's direction. So visiting every vertex finds every cell
//! and every pair of a cell and a cell in its closure, without building the
//! polygons' faces. (The producer's slab decomposition is a different
//! construction.)

use std::cmp::Ordering;
use std::collections::{BTreeSet, HashMap};

use num_rational::BigRational;
use num_traits::{Signed, Zero};

use crate::certificate::{ExactCell, PlaneLasso};
use crate::geometry::{Polytope, Shape};
use crate::ltl::{Lasso, Letter};
use crate::spec::Problem;

type R = BigRational;
type Point = [R; 2];

/// Lines (pairs of lines give vertices) beyond which the arrangement is not built.
pub const MAX_LINES: usize = 400;

/// A halfplane `a . y <= c` of a polytope, exactly.
#[derive(Clone, Debug)]
struct Row {
    a: [R; 2],
    c: R,
}

impl Row {
    /// `a . p - c`.
    fn excess(&self, p: &Point) -> R {
        &self.a[0] * &p[0] + &self.a[1] * &p[1] - &self.c
    }
}

/// The rows of a polytope in the plane; `None` for a non-finite number or another dimension.
fn rows_of(p: &Polytope) -> Option<Vec<Row>> {
    p.h.iter()
        .zip(&p.k)
        .map(|(h, &k)| match h[..] {
            [a0, a1] => Some(Row {
                a: [R::from_float(a0)?, R::from_float(a1)?],
                c: R::from_float(k)?,
            }),
            _ => None,
        })
        .collect()
}

fn rows_of_shape(s: &Shape) -> Option<Vec<Row>> {
    rows_of(&s.to_polytope())
}

fn in_closed(rows: &[Row], p: &Point) -> bool {
    rows.iter().all(|r| !r.excess(p).is_positive())
}

fn cross(o: &Point, a: &Point, b: &Point) -> R {
    (&a[0] - &o[0]) * (&b[1] - &o[1]) - (&a[1] - &o[1]) * (&b[0] - &o[0])
}

/// A witness cell, read and checked for shape: one point, two distinct
/// points, or a strictly convex counter-clockwise polygon.
struct Hull {
    vertices: Vec<Point>,
}

impl Hull {
    fn read(cell: &ExactCell) -> Result<Hull, String> {
        let mut vertices = Vec::with_capacity(cell.vertices.len());
        for [x, y] in &cell.vertices {
            let parse = |s: &str| {
                s.parse::<R>()
                    .map_err(|_| format!("`{s}` is not an exact rational"))
            };
            vertices.push([parse(x)?, parse(y)?]);
        }
        let n = vertices.len();
        let shaped = match n {
            0 => false,
            1 => true,
            2 => vertices[0] != vertices[1],
            _ => (0..n).all(|i| {
                cross(&vertices[i], &vertices[(i + 1) % n], &vertices[(i + 2) % n]).is_positive()
            }),
        };
        if !shaped {
            return Err("its vertices are not a point, a segment or a convex polygon in counter-clockwise order".into());
        }
        Ok(Hull { vertices })
    }

    /// Whether the closed hull holds `p`.
    fn closure_holds(&self, p: &Point) -> bool {
        let v = &self.vertices;
        match v.len() {
            1 => v[0] == *p,
            2 => {
                cross(&v[0], &v[1], p).is_zero() && {
                    let dot = (&p[0] - &v[0][0]) * (&v[1][0] - &v[0][0])
                        + (&p[1] - &v[0][1]) * (&v[1][1] - &v[0][1]);
                    let length = (&v[1][0] - &v[0][0]).pow(2) + (&v[1][1] - &v[0][1]).pow(2);
                    !dot.is_negative() && dot <= length
                }
            }
            n => (0..n).all(|i| !cross(&v[i], &v[(i + 1) % n], p).is_negative()),
        }
    }

    /// Whether the relative interior holds `p`.
    fn holds(&self, p: &Point) -> bool {
        let v = &self.vertices;
        match v.len() {
            1 => v[0] == *p,
            2 => self.closure_holds(p) && *p != v[0] && *p != v[1],
            n => (0..n).all(|i| cross(&v[i], &v[(i + 1) % n], p).is_positive()),
        }
    }

    fn within_closure_of(&self, other: &Hull) -> bool {
        self.vertices.iter().all(|p| other.closure_holds(p))
    }

    /// Inside the closed polytope (`Some(true)`), disjoint from it
    /// (`Some(false)`), or partly inside (`None`). Disjointness: the part Z
    /// of the closed hull inside the polytope (clipped row by row) misses
    /// the relative interior exactly when the mean of Z's points does not
    /// lie in it, since a convex part of the hull's boundary lies in one edge.
    fn against(&self, rows: &[Row]) -> Option<bool> {
        if self.vertices.iter().all(|v| in_closed(rows, v)) {
            return Some(true);
        }
        let mut part = self.vertices.clone();
        for row in rows {
            part = clip(&part, row);
            if part.is_empty() {
                return Some(false);
            }
        }
        let count = R::from_integer(part.len().into());
        let mean = |k: usize| {
            part.iter()
                .map(|v| v[k].clone())
                .fold(R::zero(), |s, v| s + v)
                / &count
        };
        (!self.holds(&[mean(0), mean(1)])).then_some(false)
    }
}

/// The points of a closed convex hull (vertices in order) with `a . y <= c`:
/// Sutherland-Hodgman, without repeated points.
fn clip(points: &[Point], row: &Row) -> Vec<Point> {
    let n = points.len();
    let mut out: Vec<Point> = Vec::with_capacity(n + 1);
    for i in 0..n {
        let (p, q) = (&points[i], &points[(i + 1) % n]);
        let (ep, eq) = (row.excess(p), row.excess(q));
        if !ep.is_positive() {
            out.push(p.clone());
        }
        if (ep.is_negative() && eq.is_positive()) || (ep.is_positive() && eq.is_negative()) {
            let t = &ep / (&ep - &eq);
            out.push([&p[0] + &t * (&q[0] - &p[0]), &p[1] + &t * (&q[1] - &p[1])]);
        }
    }
    let mut distinct: Vec<Point> = Vec::with_capacity(out.len());
    for p in out {
        if !distinct.contains(&p) {
            distinct.push(p);
        }
    }
    distinct
}

fn exact_point(y: &[f64]) -> Option<Point> {
    match y {
        [a, b] => Some([R::from_float(*a)?, R::from_float(*b)?]),
        _ => None,
    }
}

/// Whether the start point lies in the closed polygon `shape` (Y or an
/// obstacle); `None` outside the plane or for a number that is not finite.
pub(super) fn start_inside(problem: &Problem, shape: &Shape) -> Option<bool> {
    let start = exact_point(problem.start())?;
    Some(in_closed(&rows_of_shape(shape)?, &start))
}

/// Checks a plane lasso: shapes, freedom, labels, the start, adjacency and the word.
pub(super) fn verify_lasso(problem: &Problem, lasso: &PlaneLasso) -> Result<(), String> {
    if problem.dims != 2 {
        return Err("a plane witness is for a world in two dimensions".into());
    }
    if lasso.prefix.is_empty() || lasso.cycle.is_empty() {
        return Err("the lasso has an empty prefix or cycle".into());
    }
    let unreadable = || "a polygon of the problem has a number that is not finite".to_string();
    let workspace = rows_of_shape(&problem.workspace).ok_or_else(unreadable)?;
    fn named_rows<'a>(
        of: impl Iterator<Item = &'a crate::spec::Region>,
    ) -> Option<Vec<(&'a str, Vec<Row>)>> {
        of.map(|r| Some((r.name.as_str(), rows_of_shape(&r.shape)?)))
            .collect()
    }
    let obstacles = named_rows(problem.obstacles.iter()).ok_or_else(unreadable)?;
    let regions = named_rows(problem.formula_regions()).ok_or_else(unreadable)?;
    let cells: Vec<Hull> = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .enumerate()
        .map(|(k, c)| Hull::read(c).map_err(|why| format!("cell {k} is malformed: {why}")))
        .collect::<Result<_, _>>()?;
    let mut letters: Vec<Letter> = Vec::with_capacity(cells.len());
    for (k, cell) in cells.iter().enumerate() {
        if cell.against(&workspace) != Some(true) {
            return Err(format!("cell {k} leaves the workspace"));
        }
        if let Some((name, _)) = obstacles
            .iter()
            .find(|(_, rows)| cell.against(rows) != Some(false))
        {
            return Err(format!("cell {k} meets obstacle {name}"));
        }
        let mut letter = Letter::new();
        for (name, rows) in &regions {
            match cell.against(rows) {
                Some(true) => {
                    letter.insert(name.to_string());
                }
                Some(false) => {}
                None => {
                    return Err(format!(
                        "cell {k} is partly inside {name}, so it has no single label"
                    ))
                }
            }
        }
        letters.push(letter);
    }
    let start =
        exact_point(problem.start()).ok_or("the start is not a finite point of the plane")?;
    if !cells[0].holds(&start) {
        return Err("the lasso does not begin in the start's cell".into());
    }
    let n = cells.len();
    let first_of_cycle = lasso.prefix.len();
    for k in 0..n {
        let next = if k + 1 < n { k + 1 } else { first_of_cycle };
        let (a, b) = (&cells[k], &cells[next]);
        if !(a.within_closure_of(b) || b.within_closure_of(a)) {
            return Err(format!("cells {k} and {next} are not adjacent"));
        }
    }
    let cycle = letters.split_off(first_of_cycle);
    if Lasso::new(letters, cycle).satisfies(&problem.formula) {
        Ok(())
    } else {
        Err("the lasso's word does not satisfy the formula".into())
    }
}

/// A line of the arrangement, scaled so its first nonzero coefficient is 1.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Line {
    a: [R; 2],
    c: R,
}

/// A polytope's rows as (line, orientation): the row's excess is the
/// line's times the orientation's sign. A row with no line is constant.
enum Side {
    Line(usize, bool),
    Always(bool),
}

struct Arrangement {
    lines: Vec<Line>,
}

impl Arrangement {
    fn side(&mut self, row: &Row) -> Side {
        let lead = if row.a[0].is_zero() {
            &row.a[1]
        } else {
            &row.a[0]
        };
        if lead.is_zero() {
            return Side::Always(!row.c.is_negative());
        }
        let line = Line {
            a: [&row.a[0] / lead, &row.a[1] / lead],
            c: &row.c / lead,
        };
        let id = match self.lines.iter().position(|l| *l == line) {
            Some(id) => id,
            None => {
                self.lines.push(line);
                self.lines.len() - 1
            }
        };
        Side::Line(id, lead.is_positive())
    }
}

/// Signs of a polytope's rows against a sign vector of the lines: whether
/// every row holds (`a . y <= c`) and whether some row is violated.
fn holds_all(sides: &[Side], signs: &[i8]) -> bool {
    sides.iter().all(|s| match s {
        Side::Always(holds) => *holds,
        Side::Line(id, up) => {
            let sign = if *up { signs[*id] } else { -signs[*id] };
            sign <= 0
        }
    })
}

/// A close floating-point value (NaN when out of range).
fn to_f64(v: &R) -> f64 {
    use num_traits::ToPrimitive;
    v.to_f64().unwrap_or(f64::NAN)
}

fn sign(v: &R) -> i8 {
    if v.is_positive() {
        1
    } else if v.is_negative() {
        -1
    } else {
        0
    }
}

/// Whether some path from the start satisfies the formula in a world of
/// polygons; `None` when it is not in the plane or too large to check.
pub(super) fn realizable(problem: &Problem) -> Option<bool> {
    if problem.dims != 2 {
        return None;
    }
    let mut arrangement = Arrangement { lines: Vec::new() };
    let mut sides_of = |s: &Shape| -> Option<Vec<Side>> {
        Some(
            rows_of_shape(s)?
                .iter()
                .map(|r| arrangement.side(r))
                .collect(),
        )
    };
    let workspace = sides_of(&problem.workspace)?;
    let obstacles: Vec<Vec<Side>> = problem
        .obstacles
        .iter()
        .map(|o| sides_of(&o.shape))
        .collect::<Option<_>>()?;
    let regions: Vec<(&str, Vec<Side>)> = problem
        .formula_regions()
        .map(|r| Some((r.name.as_str(), sides_of(&r.shape)?)))
        .collect::<Option<_>>()?;
    let lines = arrangement.lines;
    if lines.len() > MAX_LINES {
        return None;
    }
    let excess = |l: &Line, p: &Point| &l.a[0] * &p[0] + &l.a[1] * &p[1] - &l.c;
    // The sign of a line at a point: in floating point when the value is
    // far above its rounding error (relative 2^-50 per term), else exactly.
    let approx: Vec<[f64; 3]> = lines
        .iter()
        .map(|l| [to_f64(&l.a[0]), to_f64(&l.a[1]), to_f64(&l.c)])
        .collect();
    let side = |k: usize, p: &Point, q: &[f64; 2]| -> i8 {
        let [a0, a1, c] = approx[k];
        let value = a0 * q[0] + a1 * q[1] - c;
        let scale = (a0 * q[0]).abs() + (a1 * q[1]).abs() + c.abs();
        if value.abs() > 1e-10 * scale {
            if value > 0.0 {
                1
            } else {
                -1
            }
        } else {
            sign(&excess(&lines[k], p))
        }
    };
    let signs_at = |p: &Point| -> Vec<i8> {
        let q = [to_f64(&p[0]), to_f64(&p[1])];
        (0..lines.len()).map(|k| side(k, p, &q)).collect()
    };
    let in_y = |signs: &[i8]| holds_all(&workspace, signs);
    // Vertices inside Y, with the lines through each.
    let mut vertices: HashMap<Point, BTreeSet<usize>> = HashMap::new();
    // Y's rows in floating point, to skip crossings clearly outside it.
    let y_rows: Vec<[f64; 3]> = rows_of_shape(&problem.workspace)?
        .iter()
        .map(|r| [to_f64(&r.a[0]), to_f64(&r.a[1]), to_f64(&r.c)])
        .collect();
    let clearly_outside_y = |i: usize, j: usize| {
        let ([g0, g1, gc], [h0, h1, hc]) = (approx[i], approx[j]);
        let det = g0 * h1 - g1 * h0;
        let size = (g0 * h1).abs() + (g1 * h0).abs();
        if det.abs().is_nan() || det.abs() <= 1e-6 * size {
            return false;
        }
        let q = [(gc * h1 - hc * g1) / det, (g0 * hc - h0 * gc) / det];
        y_rows.iter().any(|[a0, a1, c]| {
            let scale = (a0 * q[0]).abs() + (a1 * q[1]).abs() + c.abs();
            a0 * q[0] + a1 * q[1] - c > 1e-6 * scale
        })
    };
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            if clearly_outside_y(i, j) {
                continue;
            }
            let (g, h) = (&lines[i], &lines[j]);
            let det = &g.a[0] * &h.a[1] - &g.a[1] * &h.a[0];
            if det.is_zero() {
                continue;
            }
            let p = [
                (&g.c * &h.a[1] - &h.c * &g.a[1]) / &det,
                (&g.a[0] * &h.c - &h.a[0] * &g.c) / &det,
            ];
            vertices.entry(p).or_default().extend([i, j]);
        }
    }
    let mut ids: HashMap<Vec<i8>, usize> = HashMap::new();
    let mut cells: Vec<Vec<i8>> = Vec::new();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    let mut id_of = |signs: Vec<i8>, cells: &mut Vec<Vec<i8>>| -> usize {
        *ids.entry(signs.clone()).or_insert_with(|| {
            cells.push(signs);
            cells.len() - 1
        })
    };
    for (v, through) in &vertices {
        let at: Vec<i8> = signs_at(v);
        if !in_y(&at) {
            continue;
        }
        // Rays along each line through v, in angular order.
        let mut rays: Vec<Point> = through
            .iter()
            .flat_map(|&l| {
                let t = [-lines[l].a[1].clone(), lines[l].a[0].clone()];
                let back = [-t[0].clone(), -t[1].clone()];
                [t, back]
            })
            .collect();
        let half = |d: &Point| d[1].is_negative() || (d[1].is_zero() && d[0].is_negative());
        let origin = [R::zero(), R::zero()];
        rays.sort_by(|a, b| match (half(a), half(b)) {
            (false, true) => Ordering::Less,
            (true, false) => Ordering::Greater,
            _ => sign(&cross(&origin, b, a)).cmp(&0),
        });
        let toward = |d: &Point| -> Vec<i8> {
            lines
                .iter()
                .zip(&at)
                .map(|(l, &s)| {
                    if s != 0 {
                        s
                    } else {
                        sign(&(&l.a[0] * &d[0] + &l.a[1] * &d[1]))
                    }
                })
                .collect()
        };
        let vertex = id_of(at.clone(), &mut cells);
        let edges: Vec<usize> = rays.iter().map(|d| id_of(toward(d), &mut cells)).collect();
        let n = rays.len();
        for k in 0..n {
            let (d1, d2) = (&rays[k], &rays[(k + 1) % n]);
            let wedge = [&d1[0] + &d2[0], &d1[1] + &d2[1]];
            let face = id_of(toward(&wedge), &mut cells);
            pairs.extend([
                (vertex, edges[k]),
                (vertex, face),
                (edges[k], face),
                (edges[(k + 1) % n], face),
            ]);
        }
        if cells.len() > super::grid::LIMIT {
            return None;
        }
    }
    let free: Vec<bool> = cells
        .iter()
        .map(|s| in_y(s) && !obstacles.iter().any(|o| holds_all(o, s)))
        .collect();
    let start = exact_point(problem.start())?;
    let start_signs: Vec<i8> = signs_at(&start);
    if !in_y(&start_signs) || obstacles.iter().any(|o| holds_all(o, &start_signs)) {
        return Some(false);
    }
    let start = *ids.get(&start_signs)?;
    let mut moves: Vec<Vec<usize>> = (0..cells.len()).map(|c| vec![c]).collect();
    for (a, b) in pairs {
        if free[a] && free[b] && a != b {
            moves[a].push(b);
            moves[b].push(a);
        }
    }
    let mut names: Vec<&str> = regions.iter().map(|r| r.0).collect();
    names.sort_unstable();
    names.dedup();
    let holds = |cell: usize, k: usize| {
        regions
            .iter()
            .filter(|r| r.0 == names[k])
            .any(|r| holds_all(&r.1, &cells[cell]))
    };
    super::tableau::exists_accepting_run(
        &problem.formula,
        &names,
        &holds,
        &|c| moves[c].clone(),
        start,
        super::grid::LIMIT,
    )
}
