//! A 2-d tree (k-d tree with k = 2): points split recursively at the median of the wider side of their bounding
//! box into leaves of at most [`LEAF`] points; each point walks the tree, skipping every node whose box is farther
//! than the radius. O(N log N) to build, O(log N + neighbours) per query (Bentley 1975; the hierarchical idea of
//! Hernquist & Katz 1989, which the paper cites as O(N log N)).
//!
//! Pruning is exact: the distance to a box is computed with the same subtractions as [`Points::within`] but with a
//! box edge in place of the other point, and rounding is monotone, so a box is skipped only if every point in it
//! would fail the test.

use super::direct::is_finite_point;
use super::{fill_rows, push};
use super::{NeighbourList, NeighbourSearch, Points};

/// Most points in a leaf.
pub const LEAF: usize = 12;
const NIL: u32 = u32::MAX;

#[derive(Debug, Clone, Copy)]
struct Node {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    /// `order[start..end]` are this node's points.
    start: u32,
    end: u32,
    /// Children (`NIL` for a leaf).
    left: u32,
    right: u32,
}

/// 2-d tree over the finite points; buffers are kept between calls.
#[derive(Debug, Default, Clone)]
pub struct Tree {
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl Tree {
    pub fn new() -> Self {
        Self::default()
    }

    /// Depth of the last tree built (root alone = 1).
    pub fn depth(&self) -> usize {
        fn d(nodes: &[Node], k: u32) -> usize {
            if k == NIL {
                return 0;
            }
            let n = &nodes[k as usize];
            1 + d(nodes, n.left).max(d(nodes, n.right))
        }
        if self.nodes.is_empty() {
            0
        } else {
            d(&self.nodes, 0)
        }
    }

    fn build(&mut self, points: Points<'_>) {
        self.order.clear();
        self.order
            .extend((0..points.len() as u32).filter(|&i| is_finite_point(points, i as usize)));
        self.nodes.clear();
        if !self.order.is_empty() {
            let len = self.order.len();
            Self::build_node(points, &mut self.order, 0, len, &mut self.nodes);
        }
    }

    /// Build the node for `order[start..end]`, returning its index.
    fn build_node(
        points: Points<'_>,
        order: &mut [u32],
        start: usize,
        end: usize,
        nodes: &mut Vec<Node>,
    ) -> u32 {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &i in &order[start..end] {
            let (x, y) = (points.x[i as usize], points.y[i as usize]);
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let k = nodes.len() as u32;
        nodes.push(Node {
            x0,
            x1,
            y0,
            y1,
            start: start as u32,
            end: end as u32,
            left: NIL,
            right: NIL,
        });
        if end - start > LEAF {
            let mid = start + (end - start) / 2;
            let slice = &mut order[start..end];
            if x1 - x0 >= y1 - y0 {
                slice.select_nth_unstable_by(mid - start, |&a, &b| {
                    points.x[a as usize].total_cmp(&points.x[b as usize])
                });
            } else {
                slice.select_nth_unstable_by(mid - start, |&a, &b| {
                    points.y[a as usize].total_cmp(&points.y[b as usize])
                });
            }
            let left = Self::build_node(points, order, start, mid, nodes);
            let right = Self::build_node(points, order, mid, end, nodes);
            nodes[k as usize].left = left;
            nodes[k as usize].right = right;
        }
        k
    }

    /// Neighbours of `i` into `row`; returns the true count.
    fn query(&self, points: Points<'_>, r2: f64, i: usize, row: &mut [u32]) -> usize {
        if self.nodes.is_empty() || !is_finite_point(points, i) {
            return 0;
        }
        let (xi, yi) = (points.x[i], points.y[i]);
        let mut count = 0;
        let mut stack = [0u32; 128];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            // Box distance with the same operand order as the pair test: monotone rounding makes it a lower
            // bound of every contained point's computed distance.
            let dx = gap(xi, node.x0, node.x1);
            let dy = gap(yi, node.y0, node.y1);
            if dx * dx + dy * dy > r2 {
                continue;
            }
            if node.left == NIL {
                for &j in &self.order[node.start as usize..node.end as usize] {
                    let j = j as usize;
                    let dx = xi - points.x[j];
                    let dy = yi - points.y[j];
                    if j != i && dx * dx + dy * dy <= r2 {
                        push(row, &mut count, j);
                    }
                }
            } else {
                stack[top] = node.right;
                stack[top + 1] = node.left;
                top += 2;
            }
        }
        count
    }
}

impl NeighbourSearch for Tree {
    fn name(&self) -> &'static str {
        "tree"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        self.build(points);
        let r2 = radius * radius;
        let this = &*self;
        fill_rows(points.len(), out, 256, |i, row| {
            this.query(points, r2, i, row)
        });
    }
}

/// Distance from `v` to the interval [lo, hi] (0 inside), in the pair test's operand order.
#[inline(always)]
fn gap(v: f64, lo: f64, hi: f64) -> f64 {
    if v < lo {
        lo - v
    } else if v > hi {
        v - hi
    } else {
        0.0
    }
}
