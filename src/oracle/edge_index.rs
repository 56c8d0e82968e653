//! A bounding-box hierarchy over the edges of a cycle, so that the
//! queries of a check (the nearest edges of a point, the edges a winding
//! ray can cross, the edges through a point) examine the edges near the
//! query instead of every edge.
//!
//! The hierarchy is built once per cycle, in `O(n log n)`: the edges'
//! enclosing boxes ([`EdgeBox`], on the binary64 enclosures of the exact
//! points) are split recursively at the median of their centres along the
//! longer side of the centres' box, down to leaves of at most [`LEAF`]
//! edges; each node keeps the union of its edges' boxes. A long edge (a
//! spike, an edge through the centre) only makes its ancestors' boxes
//! large, it is stored once, so the hierarchy has `O(n)` nodes whatever
//! the cycle.
//!
//! A query ([`EdgeIndex::search`]) walks the tree depth first, nearer
//! child first, and skips a node whose box the query rules out. The boxes
//! enclose the edges, so a node ruled out holds no edge the query could
//! need: every answer is the one of a scan over all edges, only cheaper
//! when the query is local (for a loop the size of the exact region, a
//! nearest-edge query meets a few leaves: `O(log n)` instead of `O(n)`).
//! Which edges are examined is the index's business; the callers define
//! their answers so that they do not depend on it (a minimum over every
//! edge, a sum over every edge, an existence).

use super::approx::EdgeBox;

/// The most edges of a leaf.
pub(crate) const LEAF: usize = 4;

#[cfg(test)]
thread_local! {
    /// Tests only: when set, [`EdgeIndex::search`] visits every edge in
    /// index order without pruning (a scan), the reference the indexed
    /// answers must equal.
    static SCAN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Tests only: runs `f` with every search of this thread a plain scan
/// (used by the property tests).
#[cfg(all(test, feature = "proptest"))]
pub(crate) fn scanning<T>(f: impl FnOnce() -> T) -> T {
    SCAN.with(|s| s.set(true));
    let out = f();
    SCAN.with(|s| s.set(false));
    out
}

#[derive(Debug, Clone)]
struct Node {
    bx: EdgeBox,
    /// A leaf: its edges are `order[start..start + count]`; an inner node
    /// (`count == 0`): its children are `start` and `right`.
    start: u32,
    count: u32,
    right: u32,
}

/// The hierarchy of one cycle's edge boxes.
#[derive(Debug, Clone, Default)]
pub(crate) struct EdgeIndex {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

impl EdgeIndex {
    /// The hierarchy over `boxes` (edge `i` has box `boxes[i]`).
    pub(crate) fn new(boxes: &[EdgeBox]) -> EdgeIndex {
        let mut index = EdgeIndex {
            nodes: Vec::with_capacity(2 * boxes.len() / LEAF + 1),
            order: (0..boxes.len() as u32).collect(),
        };
        if !boxes.is_empty() {
            let mut order = std::mem::take(&mut index.order);
            index.build(boxes, &mut order, 0);
            index.order = order;
        }
        index
    }

    /// Builds the subtree of `order[..]` (edges `offset..` of the final
    /// order), returning its node.
    fn build(&mut self, boxes: &[EdgeBox], order: &mut [u32], offset: usize) -> u32 {
        let bx = order
            .iter()
            .map(|&i| boxes[i as usize])
            .reduce(|a, b| a.union(&b))
            .unwrap_or_else(EdgeBox::empty);
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            bx,
            start: offset as u32,
            count: order.len() as u32,
            right: 0,
        });
        if order.len() <= LEAF {
            return id;
        }
        // the longer side of the centres' box; the centres as sums of the
        // box ends (compared by `total_cmp`, so nothing here can panic)
        let centre = |i: u32, k: usize| {
            let b = &boxes[i as usize];
            b.lo_k(k) + b.hi_k(k)
        };
        let spread = |k: usize| {
            let (lo, hi) = order
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &i| {
                    let c = centre(i, k);
                    (l.min(c), h.max(c))
                });
            hi - lo
        };
        let axis = usize::from(spread(1) > spread(0));
        let mid = order.len() / 2;
        order.select_nth_unstable_by(mid, |&a, &b| {
            centre(a, axis).total_cmp(&centre(b, axis)).then(a.cmp(&b))
        });
        let (left, right) = order.split_at_mut(mid);
        self.nodes[id as usize].count = 0;
        let l = self.build(boxes, left, offset);
        let r = self.build(boxes, right, offset + mid);
        let node = &mut self.nodes[id as usize];
        node.start = l;
        node.right = r;
        id
    }

    /// Visits the edges of every leaf whose node boxes `key` accepts, in
    /// depth-first order, the child with the smaller key first. `key`
    /// returns `None` to skip a node (and everything below it) and is asked
    /// again when the node is taken from the stack, so that a bound
    /// tightened meanwhile prunes it; `leaf` is called once per edge of an
    /// accepted leaf. Both receive the query's `state`.
    pub(crate) fn search<S>(
        &self,
        state: &mut S,
        key: impl Fn(&S, &EdgeBox) -> Option<f64>,
        mut leaf: impl FnMut(&mut S, usize),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        #[cfg(test)]
        if SCAN.with(|s| s.get()) {
            // the tests' reference: every edge, in index order, no pruning
            for e in 0..self.order.len() {
                leaf(state, e);
            }
            return;
        }
        // Median splits keep the depth below log2(n) + 1, so the stack
        // (at most one entry per level, plus one) never holds more than
        // 66 nodes for any `u32` count of edges.
        let mut stack = [0u32; 72];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if key(state, &node.bx).is_none() {
                continue;
            }
            if node.count > 0 {
                let (s, c) = (node.start as usize, node.count as usize);
                for &e in &self.order[s..s + c] {
                    leaf(state, e as usize);
                }
                continue;
            }
            let (l, r) = (node.start, node.right);
            let kl = key(state, &self.nodes[l as usize].bx);
            let kr = key(state, &self.nodes[r as usize].bx);
            let (first, second) = match (kl, kr) {
                (Some(a), Some(b)) if b < a => ((r, Some(b)), (l, Some(a))),
                _ => ((l, kl), (r, kr)),
            };
            // the second is pushed first, so the first is taken first
            for (n, k) in [second, first] {
                if k.is_some() && top < stack.len() {
                    stack[top] = n;
                    top += 1;
                }
            }
        }
    }

    /// The depth of the hierarchy (a leaf alone: 1).
    #[cfg(test)]
    pub(crate) fn depth(&self) -> usize {
        fn d(ix: &EdgeIndex, n: u32) -> usize {
            let node = &ix.nodes[n as usize];
            if node.count > 0 {
                1
            } else {
                1 + d(ix, node.start).max(d(ix, node.right))
            }
        }
        if self.nodes.is_empty() {
            0
        } else {
            d(self, 0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oracle::approx::Approx;
    use crate::oracle::geom::{rat, P2};

    fn boxes(pts: &[(i64, i64)]) -> Vec<EdgeBox> {
        let apx: Vec<Approx> = pts
            .iter()
            .map(|&(x, y)| Approx::of(&P2::new(rat(x), rat(y))))
            .collect();
        (0..apx.len())
            .map(|i| EdgeBox::of(&apx[i], &apx[(i + 1) % apx.len()]))
            .collect()
    }

    #[test]
    fn every_edge_is_visited_once_when_nothing_is_pruned() {
        for n in [0, 1, 2, 3, 4, 5, 9, 64, 257, 1000] {
            let pts: Vec<(i64, i64)> = (0..n as i64)
                .map(|i| ((i * 37) % 101, (i * 59) % 103))
                .collect();
            let ix = EdgeIndex::new(&boxes(&pts));
            let mut seen = vec![0usize; n];
            ix.search(&mut seen, |_, _| Some(0.0), |s, e| s[e] += 1);
            assert!(seen.iter().all(|&k| k == 1), "{n}");
            // median splits: the depth is logarithmic
            let bound = if n == 0 {
                0
            } else {
                2 + (n as f64).log2().ceil() as usize
            };
            assert!(ix.depth() <= bound, "{n}: {}", ix.depth());
        }
    }

    #[test]
    fn a_pruned_node_holds_no_edge_the_query_accepts() {
        // the edges whose boxes meet a query box, by the index and by a scan
        let pts: Vec<(i64, i64)> = (0..300i64)
            .map(|i| ((i * 7919) % 211, (i * 104_729) % 197))
            .collect();
        let bx = boxes(&pts);
        let ix = EdgeIndex::new(&bx);
        for q in 0..40i64 {
            let a = Approx::of(&P2::new(rat(q * 5), rat(q * 3)));
            let b = Approx::of(&P2::new(rat(q * 5 + 20), rat(q * 3 + 11)));
            let query = EdgeBox::of(&a, &b);
            let mut got = vec![];
            ix.search(
                &mut got,
                |_, nb| (!nb.apart(&query)).then_some(0.0),
                |g, e| {
                    if !bx[e].apart(&query) {
                        g.push(e)
                    }
                },
            );
            got.sort_unstable();
            let want: Vec<usize> = (0..bx.len()).filter(|&e| !bx[e].apart(&query)).collect();
            assert_eq!(got, want);
        }
    }
}
