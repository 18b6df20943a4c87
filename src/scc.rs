//! Directed graphs in compressed sparse row form, breadth-first reachability
//! and an iterative Tarjan SCC decomposition; used by `automaton` and `product`.
//!
//! Iterative because petgraph's `tarjan_scc` recurses and overflows the stack
//! near 1e5 nodes; its `kosaraju_scc` is 3x slower (CRATES.md has the figures).

/// A directed graph on nodes `0..n`, in compressed sparse row form.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    offsets: Vec<usize>,
    targets: Vec<usize>,
}

impl Graph {
    /// Builds the graph from one successor list per node.
    pub fn from_adjacency(adjacency: &[Vec<usize>]) -> Graph {
        let mut offsets = Vec::with_capacity(adjacency.len() + 1);
        let mut targets = Vec::new();
        offsets.push(0);
        for succ in adjacency {
            targets.extend_from_slice(succ);
            offsets.push(targets.len());
        }
        Graph { offsets, targets }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Successors of `v`.
    pub fn successors(&self, v: usize) -> &[usize] {
        &self.targets[self.offsets[v]..self.offsets[v + 1]]
    }
}

/// Strongly connected components: `of[v]` is the component of node `v`.
///
/// Components are numbered in the order Tarjan's algorithm completes them, which
/// is a reverse topological order: edges go from higher to lower or equal numbers.
#[derive(Clone, Debug)]
pub struct Components {
    /// Component index of each node (`usize::MAX` for nodes not visited).
    pub of: Vec<usize>,
    /// Number of components.
    pub count: usize,
}

/// Marks the nodes reachable from `start`.
///
/// # Complexity
/// O(n + e).
pub fn reachable(graph: &Graph, start: usize) -> Vec<bool> {
    let mut seen = vec![false; graph.len()];
    let mut queue = vec![start];
    seen[start] = true;
    while let Some(v) = queue.pop() {
        for &w in graph.successors(v) {
            if !seen[w] {
                seen[w] = true;
                queue.push(w);
            }
        }
    }
    seen
}

/// Tarjan's SCC algorithm without recursion, from the given roots.
///
/// # Complexity
/// O(n + e) time, O(n) extra memory.
///
/// # References
/// R. Tarjan, "Depth-first search and linear graph algorithms", SIAM J. Comput. 1972.
pub fn tarjan(graph: &Graph, roots: impl IntoIterator<Item = usize>) -> Components {
    const UNSEEN: usize = usize::MAX;
    let n = graph.len();
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut of = vec![UNSEEN; n];
    let mut stack = Vec::new();
    let mut frames: Vec<(usize, usize)> = Vec::new();
    let mut next_index = 0;
    let mut count = 0;
    for root in roots {
        if index[root] != UNSEEN {
            continue;
        }
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root] = true;
        frames.push((root, 0));
        while let Some(frame) = frames.last_mut() {
            let (v, k) = *frame;
            let succ = graph.successors(v);
            if k < succ.len() {
                frame.1 += 1;
                let w = succ[k];
                if index[w] == UNSEEN {
                    index[w] = next_index;
                    low[w] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    frames.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            frames.pop();
            if low[v] == index[v] {
                loop {
                    let w = stack.pop().expect("v is on the stack");
                    on_stack[w] = false;
                    of[w] = count;
                    if w == v {
                        break;
                    }
                }
                count += 1;
            }
            if let Some(&(parent, _)) = frames.last() {
                low[parent] = low[parent].min(low[v]);
            }
        }
    }
    Components { of, count }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_components_of_a_small_graph() {
        // 0 -> 1 -> 2 -> 0, 2 -> 3, 3 -> 3
        let g = Graph::from_adjacency(&[vec![1], vec![2], vec![0, 3], vec![3]]);
        let c = tarjan(&g, 0..4);
        assert_eq!(c.count, 2);
        assert_eq!(c.of[0], c.of[1]);
        assert_eq!(c.of[1], c.of[2]);
        assert_ne!(c.of[2], c.of[3]);
        assert!(c.of[3] < c.of[0], "reverse topological numbering");
    }

    #[test]
    fn long_paths_do_not_overflow_the_stack() {
        let n = 1_000_000;
        let adjacency: Vec<Vec<usize>> = (0..n)
            .map(|v| if v + 1 < n { vec![v + 1] } else { vec![0] })
            .collect();
        let g = Graph::from_adjacency(&adjacency);
        let c = tarjan(&g, [0]);
        assert_eq!(c.count, 1);
        assert!(reachable(&g, 0).iter().all(|&r| r));
    }

    /// The measurement behind keeping this module instead of petgraph (see
    /// CRATES.md): `cargo test --release --lib scc::tests::against_petgraph
    /// -- --ignored --nocapture` prints one row per graph.
    #[test]
    #[ignore = "a measurement, not a check; run it by name"]
    fn against_petgraph() {
        use petgraph::csr::Csr;
        use std::time::Instant;

        fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
            let mut best = f64::INFINITY;
            let mut out = None;
            for _ in 0..runs {
                let start = Instant::now();
                let value = f();
                best = best.min(start.elapsed().as_secs_f64() * 1e3);
                out = Some(value);
            }
            (best, out.expect("at least one run"))
        }

        // A product-like graph: n nodes, out-degree 4, local edges with a
        // few long jumps, as cells times automaton states give.
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        println!(
            "graph                 nodes     edges   ours ms  kosaraju ms  tarjan ms  csr build ms  graph build ms"
        );
        for (name, n) in [
            ("chain", 200_000),
            ("product", 200_000),
            ("product", 1_000_000),
        ] {
            let adjacency: Vec<Vec<usize>> = (0..n)
                .map(|v| {
                    if name == "chain" {
                        return vec![(v + 1) % n];
                    }
                    (0..4)
                        .map(|k| {
                            let r = next() as usize;
                            if k == 3 {
                                r % n
                            } else {
                                (v + 1 + r % 16) % n
                            }
                        })
                        .collect()
                })
                .collect();
            let edges: usize = adjacency.iter().map(Vec::len).sum();
            let ours = Graph::from_adjacency(&adjacency);
            let (ours_ms, c) = best_of(3, || tarjan(&ours, 0..n));
            let mut sorted: Vec<(u32, u32)> = adjacency
                .iter()
                .enumerate()
                .flat_map(|(v, s)| s.iter().map(move |&w| (v as u32, w as u32)))
                .collect();
            sorted.sort_unstable();
            sorted.dedup();
            let (build_ms, csr) = best_of(3, || {
                Csr::<(), (), petgraph::Directed, u32>::from_sorted_edges(&sorted).unwrap()
            });
            // Csr has no incoming edges, which Kosaraju needs: it runs on Graph.
            let (graph_ms, graph) = best_of(3, || {
                petgraph::Graph::<(), (), petgraph::Directed, u32>::from_edges(&sorted)
            });
            let (kosaraju_ms, k) = best_of(3, || petgraph::algo::kosaraju_scc(&graph));
            // petgraph's Tarjan recurses once per node on a path: a chain of
            // 2e5 nodes overflows a 2 MiB thread stack, so it gets 4 GiB here.
            let (tarjan_ms, t) = std::thread::scope(|scope| {
                std::thread::Builder::new()
                    .stack_size(4 << 30)
                    .spawn_scoped(scope, || {
                        best_of(3, || petgraph::algo::tarjan_scc(&csr).len())
                    })
                    .expect("thread starts")
                    .join()
                    .expect("tarjan_scc finishes")
            });
            assert_eq!(k.len(), c.count);
            assert_eq!(t, c.count);
            println!(
                "{name:<16} {n:>10} {edges:>9} {ours_ms:>9.1} {kosaraju_ms:>12.1} {tarjan_ms:>10.1} {build_ms:>13.1} {graph_ms:>15.1}"
            );
        }
    }
}
