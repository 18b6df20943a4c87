//! A brute-force realizability oracle, written separately from `abstraction`
//! and `product`: the full grid of every box coordinate with every face,
//! containment by the cell's midpoint, closure adjacency by enumerating the
//! 3^d neighbouring elements, and Büchi emptiness by the Emerson-Lei fixpoint
//! on the product with a degeneralized automaton.

use std::collections::{HashMap, VecDeque};

use chainsynth::automaton::{degeneralize, translate};
use chainsynth::geometry::BoxRegion;
use chainsynth::spec::Problem;

fn boxes(p: &Problem) -> (BoxRegion, Vec<(String, BoxRegion)>, Vec<BoxRegion>) {
    let b = |s: &chainsynth::geometry::Shape| s.as_box().expect("oracle worlds are boxes").clone();
    (
        b(&p.workspace),
        p.regions
            .iter()
            .map(|r| (r.name.clone(), b(&r.shape)))
            .collect(),
        p.obstacles.iter().map(|o| b(&o.shape)).collect(),
    )
}

/// Whether the problem is realizable, by brute force.
pub fn realizable(p: &Problem) -> bool {
    let (y, regions, obstacles) = boxes(p);
    let d = y.dims();
    let start = p.start();
    if !y.contains(start) || obstacles.iter().any(|o| o.contains(start)) {
        return false;
    }
    // Grid coordinates per axis, clipped to Y.
    let coords: Vec<Vec<f64>> = (0..d)
        .map(|j| {
            let mut c: Vec<f64> = std::iter::once(&y)
                .chain(regions.iter().map(|(_, b)| b))
                .chain(&obstacles)
                .flat_map(|b| [b.lo[j], b.hi[j]])
                .filter(|&v| y.lo[j] <= v && v <= y.hi[j])
                .collect();
            c.sort_by(f64::total_cmp);
            c.dedup();
            c
        })
        .collect();
    // Element e on axis j: even e is the point coords[e/2], odd e the open interval after it.
    let elements: Vec<usize> = coords.iter().map(|c| 2 * c.len() - 1).collect();
    let midpoint = |j: usize, e: usize| {
        if e.is_multiple_of(2) {
            coords[j][e / 2]
        } else {
            (coords[j][e / 2] + coords[j][e / 2 + 1]) / 2.0
        }
    };
    let point = |cell: &[usize]| -> Vec<f64> { (0..d).map(|j| midpoint(j, cell[j])).collect() };
    let free = |cell: &[usize]| {
        let m = point(cell);
        !obstacles.iter().any(|o| o.contains(&m))
    };
    let start_cell: Vec<usize> = (0..d)
        .map(|j| {
            (0..elements[j])
                .find(|&e| {
                    if e.is_multiple_of(2) {
                        start[j] == coords[j][e / 2]
                    } else {
                        coords[j][e / 2] < start[j] && start[j] < coords[j][e / 2 + 1]
                    }
                })
                .expect("start inside Y")
        })
        .collect();
    let neighbours = |cell: &[usize]| -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for combo in 0..3usize.pow(d as u32) {
            let mut shift = combo;
            let mut next = cell.to_vec();
            let (mut up, mut down, mut valid) = (false, false, true);
            for j in 0..d {
                let s = (shift % 3) as i64 - 1;
                shift /= 3;
                if s == 0 {
                    continue;
                }
                let e = cell[j] as i64 + s;
                if e < 0 || e >= elements[j] as i64 {
                    valid = false;
                    break;
                }
                // From an interval to its end point goes down; from a point up.
                if !cell[j].is_multiple_of(2) {
                    down = true;
                } else {
                    up = true;
                }
                next[j] = e as usize;
            }
            if valid && !(up && down) && free(&next) {
                out.push(next);
            }
        }
        out
    };
    let automaton = degeneralize(&translate(&p.formula));
    let accepting = automaton.accepting_states.clone().expect("state-based");
    let label_holds = |cell: &[usize], prop: &str| {
        let m = point(cell);
        regions.iter().any(|(n, b)| n == prop && b.contains(&m))
    };
    // Explicit product over (cell, state).
    let mut index: HashMap<(Vec<usize>, usize), usize> = HashMap::new();
    let mut nodes: Vec<(Vec<usize>, usize)> = Vec::new();
    let mut succ: Vec<Vec<usize>> = Vec::new();
    let first = (start_cell, automaton.initial);
    index.insert(first.clone(), 0);
    nodes.push(first);
    let mut k = 0;
    while k < nodes.len() {
        let (cell, q) = nodes[k].clone();
        let mut out = Vec::new();
        let moves: Vec<Vec<usize>> = neighbours(&cell);
        for e in &automaton.edges[q] {
            let enabled = e.guard.literals().iter().all(|&(ap, positive)| {
                label_holds(&cell, &automaton.propositions[ap as usize]) == positive
            });
            if !enabled {
                continue;
            }
            for m in &moves {
                let key = (m.clone(), e.target);
                let id = *index.entry(key.clone()).or_insert_with(|| {
                    nodes.push(key);
                    nodes.len() - 1
                });
                out.push(id);
            }
        }
        succ.push(out);
        k += 1;
    }
    // Emerson-Lei: keep the nodes that can reach, in one or more steps inside
    // the set, an accepting node of the set; iterate to the greatest fixpoint.
    let n = nodes.len();
    let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (v, out) in succ.iter().enumerate() {
        for &w in out {
            pred[w].push(v);
        }
    }
    let mut z = vec![true; n];
    loop {
        let mut reach = vec![false; n];
        let mut queue: VecDeque<usize> = VecDeque::new();
        for v in 0..n {
            if z[v] && accepting[nodes[v].1] {
                queue.push_back(v);
            }
        }
        // reach[v]: v has an edge into a node that is accepting or reaches one.
        while let Some(w) = queue.pop_front() {
            for &v in &pred[w] {
                if z[v] && !reach[v] {
                    reach[v] = true;
                    queue.push_back(v);
                }
            }
        }
        let next: Vec<bool> = (0..n).map(|v| z[v] && reach[v]).collect();
        if next == z {
            return z.iter().any(|&b| b);
        }
        z = next;
    }
}
