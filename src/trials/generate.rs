//! The instance generator, with the distributions of the benchmark's
//! `Problem::random`: dimension, order and counts uniform in their bounds;
//! each goal and obstacle a box whose two corners per axis are uniform in Y;
//! the start uniform in Y and at rest; the period uniform in its bounds.
//! With chainsynth's `shapes` option, goals and obstacles in the plane are
//! those boxes turned about their centres, or random convex polygons; in
//! space, the boxes turned by random rotations, or random convex polyhedra.

use super::{Shapes, TrialConf};
use crate::geometry::{BoxRegion, Polytope, Shape};
use crate::ltl;
use crate::spec::{Problem, Region};

/// SplitMix64: a small, fast, reproducible generator (the same seed gives the
/// same instances on every machine).
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    /// Uniform integer in [lo, hi] (inclusive).
    pub fn integer(&mut self, lo: usize, hi: usize) -> usize {
        let span = (hi - lo + 1) as u64;
        lo + (self.next_u64() % span) as usize
    }
}

fn random_box(rng: &mut Rng, half: &[f64]) -> BoxRegion {
    let d = half.len();
    let mut lo = Vec::with_capacity(d);
    let mut hi = Vec::with_capacity(d);
    for &h in half {
        let (a, b) = (rng.uniform(-h, h), rng.uniform(-h, h));
        lo.push(a.min(b));
        hi.push(a.max(b));
    }
    BoxRegion::new(lo, hi)
}

/// The polygon with these vertices (counter-clockwise), as `H y <= K` with
/// one row per edge.
fn polygon(vertices: &[[f64; 2]]) -> Polytope {
    let n = vertices.len();
    let (mut h, mut k) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        // The outward normal of a counter-clockwise edge.
        let normal = [b[1] - a[1], a[0] - b[0]];
        k.push(normal[0] * a[0] + normal[1] * a[1]);
        h.push(normal.to_vec());
    }
    Polytope { h, k }
}

/// A uniformly random rotation of space (Shoemake's unit quaternion), as
/// the images of the three axes.
fn random_rotation(rng: &mut Rng) -> [[f64; 3]; 3] {
    let (u1, u2, u3) = (
        rng.uniform(0.0, 1.0),
        rng.uniform(0.0, std::f64::consts::TAU),
        rng.uniform(0.0, std::f64::consts::TAU),
    );
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (w, x, y, z) = (a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos());
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
        ],
        [
            2.0 * (x * y - w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + w * x),
        ],
        [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// The polytope `n . (y - c) <= reach` over the unit normals `n`.
fn around(c: &[f64], normals: &[[f64; 3]], reach: impl Fn(usize) -> f64) -> Polytope {
    let h: Vec<Vec<f64>> = normals.iter().map(|n| n.to_vec()).collect();
    let k = normals
        .iter()
        .enumerate()
        .map(|(i, n)| (0..3).map(|j| n[j] * c[j]).sum::<f64>() + reach(i))
        .collect();
    Polytope { h, k }
}

/// A shape in space: the box turned by a random rotation about its
/// centre, or a random convex polyhedron about the box's centre (a regular
/// tetrahedron's four faces turned at random, then up to four more faces
/// tangent to the same sphere at random normals).
fn random_solid(rng: &mut Rng, b: &BoxRegion, shapes: Shapes) -> Shape {
    let c = b.center();
    let r = random_rotation(rng);
    match shapes {
        Shapes::RotatedBoxes => {
            let halves: Vec<f64> = (0..3).map(|j| 0.5 * (b.hi[j] - b.lo[j])).collect();
            let normals: Vec<[f64; 3]> = r
                .iter()
                .flat_map(|axis| [*axis, axis.map(|v| -v)])
                .collect();
            Shape::from_polytope(around(&c, &normals, |i| halves[i / 2]))
        }
        _ => {
            let radius = 0.25 * (0..3).map(|j| b.hi[j] - b.lo[j]).fold(0.0, f64::max);
            let turn = |v: [f64; 3]| -> [f64; 3] {
                let s = 3f64.sqrt();
                std::array::from_fn(|i| (0..3).map(|j| r[j][i] * v[j] / s).sum())
            };
            let mut normals: Vec<[f64; 3]> = [
                [1.0, 1.0, 1.0],
                [1.0, -1.0, -1.0],
                [-1.0, 1.0, -1.0],
                [-1.0, -1.0, 1.0],
            ]
            .into_iter()
            .map(turn)
            .collect();
            for _ in 0..rng.integer(0, 4) {
                let (z, t) = (
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(0.0, std::f64::consts::TAU),
                );
                let s = (1.0 - z * z).sqrt();
                normals.push([s * t.cos(), s * t.sin(), z]);
            }
            Shape::from_polytope(around(&c, &normals, |_| radius))
        }
    }
}

/// A shape of the kind asked for, from the benchmark's random box.
fn random_shape(rng: &mut Rng, half: &[f64], shapes: Shapes) -> Shape {
    let b = random_box(rng, half);
    if half.len() == 3 && shapes != Shapes::Boxes {
        return random_solid(rng, &b, shapes);
    }
    // Centre and sides in the plane (only the plane draws other shapes).
    let plane = |b: &BoxRegion| (b.center(), b.hi[0] - b.lo[0], b.hi[1] - b.lo[1]);
    match shapes {
        Shapes::Boxes => Shape::Box(b),
        Shapes::RotatedBoxes => {
            let (c, w, h) = plane(&b);
            let angle = rng.uniform(0.0, std::f64::consts::PI);
            let (sin, cos) = angle.sin_cos();
            let corners: Vec<[f64; 2]> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|(sx, sy)| {
                    let (x, y) = (0.5 * sx * w, 0.5 * sy * h);
                    [c[0] + cos * x - sin * y, c[1] + sin * x + cos * y]
                })
                .collect();
            Shape::from_polytope(polygon(&corners))
        }
        Shapes::Polygons => {
            let (c, w, h) = plane(&b);
            let n = rng.integer(3, 6);
            let radius = 0.5 * w.max(h);
            let mut angles: Vec<f64> = (0..n)
                .map(|_| rng.uniform(0.0, std::f64::consts::TAU))
                .collect();
            angles.sort_by(f64::total_cmp);
            let corners: Vec<[f64; 2]> = angles
                .iter()
                .map(|a| [c[0] + radius * a.cos(), c[1] + radius * a.sin()])
                .collect();
            Shape::from_polytope(polygon(&corners))
        }
    }
}

/// A random instance from the configuration, as trial `index` of a run seeded with `seed`.
pub fn generate(conf: &TrialConf, seed: u64, index: usize) -> Problem {
    let mut rng = Rng::new(
        seed.wrapping_mul(0x2545_F491_4F6C_DD1D)
            .wrapping_add(index as u64),
    );
    let d = rng.integer(conf.output_dim_bounds[0], conf.output_dim_bounds[1]);
    let r = rng.integer(
        conf.number_integrators_bounds[0],
        conf.number_integrators_bounds[1],
    );
    let y_half: Vec<f64> = (0..d).map(|j| TrialConf::half_width(&conf.y, j)).collect();
    let u_half: Vec<f64> = (0..d).map(|j| TrialConf::half_width(&conf.u, j)).collect();
    let goals = rng.integer(conf.number_goals_bounds[0], conf.number_goals_bounds[1]);
    let obstacles = rng.integer(
        conf.number_obstacles_bounds[0],
        conf.number_obstacles_bounds[1],
    );
    let period = rng.uniform(conf.period_bounds[0], conf.period_bounds[1]);
    let regions: Vec<Region> = (0..goals)
        .map(|k| Region {
            name: format!("goal_{k}"),
            shape: random_shape(&mut rng, &y_half, conf.shapes),
        })
        .collect();
    let obstacle_regions: Vec<Region> = (0..obstacles)
        .map(|k| Region {
            name: format!("obstacle_{k}"),
            shape: random_shape(&mut rng, &y_half, conf.shapes),
        })
        .collect();
    let mut init: Vec<f64> = y_half.iter().map(|&h| rng.uniform(-h, h)).collect();
    init.resize(d * r, 0.0);
    let goal_names: Vec<String> = regions.iter().map(|g| g.name.clone()).collect();
    let obstacle_names: Vec<String> = obstacle_regions.iter().map(|o| o.name.clone()).collect();
    // Deadlines are drawn last, so that the instance is the one the
    // benchmark's configuration alone would give.
    let (formula, timed) = match conf.deadline_bounds {
        None => (ltl::surveillance(&goal_names, &obstacle_names), vec![]),
        Some([t0, t1]) => (
            ltl::surveillance(&[], &obstacle_names),
            goal_names
                .iter()
                .map(|g| ltl::Timed::Eventually {
                    window: ltl::Window {
                        from: 0.0,
                        to: (rng.uniform(t0, t1) * 100.0).round() / 100.0,
                    },
                    what: ltl::Formula::atom(g),
                })
                .collect(),
        ),
    };
    Problem {
        dims: d,
        order: r,
        input: Shape::Box(BoxRegion::new(
            u_half.iter().map(|h| -h).collect(),
            u_half.clone(),
        )),
        period: Some(period),
        workspace: Shape::Box(BoxRegion::new(
            y_half.iter().map(|h| -h).collect(),
            y_half.clone(),
        )),
        formula,
        timed,
        regions,
        obstacles: obstacle_regions,
        init,
    }
}
