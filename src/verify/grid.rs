//! A brute-force decision on the full grid of every box coordinate (cells of
//! every dimension, closure adjacency), with verify's own tableau for the
//! formula (`tableau`, not the producer's translator), used to re-check
//! refutations. Limited in size: beyond it a refutation is reported as
//! not checked, never as checked.

use crate::geometry::BoxRegion;
use crate::ltl::Formula;

/// Grid cells, and product nodes of the tableau, beyond which the re-check is not attempted.
pub const LIMIT: usize = 4_000_000;

/// A box world.
pub struct World<'a> {
    /// Y.
    pub workspace: &'a BoxRegion,
    /// Named regions.
    pub regions: Vec<(&'a str, &'a BoxRegion)>,
    /// Obstacles.
    pub obstacles: Vec<&'a BoxRegion>,
    /// Start position.
    pub start: &'a [f64],
}

/// Whether some path from the start satisfies `formula`; `None` when the
/// grid is too large to check.
pub fn realizable(world: &World, formula: &Formula) -> Option<bool> {
    let y = world.workspace;
    let d = y.dims();
    if !y.contains(world.start) || world.obstacles.iter().any(|o| o.contains(world.start)) {
        return Some(false);
    }
    let axes: Vec<Vec<f64>> = (0..d)
        .map(|j| {
            let mut c: Vec<f64> = std::iter::once(y)
                .chain(world.regions.iter().map(|r| r.1))
                .chain(world.obstacles.iter().copied())
                .flat_map(|b| [b.lo[j], b.hi[j]])
                .filter(|v| y.lo[j] <= *v && *v <= y.hi[j])
                .collect();
            c.sort_by(f64::total_cmp);
            c.dedup();
            c
        })
        .collect();
    // Axis j has 2 m_j - 1 elements: points at even indices, open intervals at odd.
    let sizes: Vec<usize> = axes.iter().map(|c| 2 * c.len() - 1).collect();
    let cells = sizes
        .iter()
        .try_fold(1usize, |acc, &s| acc.checked_mul(s))?;
    if cells > LIMIT {
        return None;
    }
    let coordinate = |j: usize, e: usize| {
        if e.is_multiple_of(2) {
            axes[j][e / 2]
        } else {
            0.5 * (axes[j][e / 2] + axes[j][e / 2 + 1])
        }
    };
    let decode = |mut flat: usize| -> Vec<usize> {
        (0..d)
            .map(|j| {
                let e = flat % sizes[j];
                flat /= sizes[j];
                e
            })
            .collect()
    };
    let encode = |e: &[usize]| {
        e.iter()
            .enumerate()
            .rev()
            .fold(0, |acc, (j, &x)| acc * sizes[j] + x)
    };
    let midpoint = |e: &[usize]| -> Vec<f64> { (0..d).map(|j| coordinate(j, e[j])).collect() };
    let free: Vec<bool> = (0..cells)
        .map(|f| {
            let m = midpoint(&decode(f));
            !world.obstacles.iter().any(|o| o.contains(&m))
        })
        .collect();
    let start: Vec<usize> = (0..d)
        .map(|j| {
            let s = world.start[j];
            match axes[j].binary_search_by(|c| c.total_cmp(&s)) {
                Ok(k) => 2 * k,
                Err(k) => 2 * k - 1,
            }
        })
        .collect();
    let mut atoms: Vec<&str> = world.regions.iter().map(|r| r.0).collect();
    atoms.sort_unstable();
    atoms.dedup();
    let holds: Vec<Vec<bool>> = atoms
        .iter()
        .map(|p| {
            let boxes: Vec<&BoxRegion> = world
                .regions
                .iter()
                .filter(|r| r.0 == *p)
                .map(|r| r.1)
                .collect();
            (0..cells)
                .map(|f| boxes.iter().any(|b| b.contains(&midpoint(&decode(f)))))
                .collect()
        })
        .collect();
    // Neighbours by closure: every axis moves down (interval to end point)
    // or every axis moves up (point to interval), at least one axis moving;
    // and the cell itself (the word is read up to stuttering).
    let moves = |cell: usize| -> Vec<usize> {
        let e = decode(cell);
        let mut moves = vec![cell];
        for up in [false, true] {
            let movable: Vec<usize> = (0..d).filter(|&j| e[j].is_multiple_of(2) == up).collect();
            for mask in 1..(1usize << movable.len()) {
                for signs in 0..(1usize << mask.count_ones()) {
                    let mut next = e.clone();
                    let mut ok = true;
                    let mut bit = 0;
                    for (k, &j) in movable.iter().enumerate() {
                        if mask & (1 << k) == 0 {
                            continue;
                        }
                        let step: i64 = if signs & (1 << bit) == 0 { -1 } else { 1 };
                        bit += 1;
                        let x = e[j] as i64 + step;
                        if x < 0 || x >= sizes[j] as i64 {
                            ok = false;
                            break;
                        }
                        next[j] = x as usize;
                    }
                    if ok {
                        let f = encode(&next);
                        if free[f] {
                            moves.push(f);
                        }
                    }
                }
            }
        }
        moves
    };
    super::tableau::exists_accepting_run(
        formula,
        &atoms,
        &|cell, k| holds[k][cell],
        &moves,
        encode(&start),
        LIMIT,
    )
}
