//! Nearest-neighbour particle search (NNPS).
//!
//! Every search method sits behind [`NeighbourSearch`] and must return exactly the neighbour set of the brute-force
//! oracle [`BruteForce`]: for particle `i`, every `j != i` with `dx*dx + dy*dy <= radius*radius`, where
//! `dx = x[i] - x[j]` and `dy = y[i] - y[j]` are computed in that order (so a pair exactly at the cut-off is a
//! neighbour for every method alike). The order of indices inside a row is each method's own; it is deterministic.

use rayon::prelude::*;

mod cell_list;
mod direct;
mod iops;
mod link_list;
#[cfg(test)]
mod oracle_tests;
mod tree;

pub use cell_list::CellList;
pub use direct::Direct;
pub use iops::{Iops, IopsDirect};
pub use link_list::LinkList;
pub use tree::Tree;

/// Every search method's command-line name, production first.
pub const METHODS: &[&str] = &[
    "cell-list",
    "link-list",
    "tree",
    "iops-direct",
    "iops",
    "direct",
    "brute-force",
];

/// The search method called `name` (one of [`METHODS`]), freshly constructed.
pub fn by_name(name: &str) -> Option<Box<dyn NeighbourSearch>> {
    Some(match name {
        "cell-list" => Box::new(CellList::new()),
        "link-list" => Box::new(LinkList::default()),
        "tree" => Box::new(Tree::default()),
        "iops-direct" => Box::new(IopsDirect::default()),
        "iops" => Box::new(Iops::default()),
        "direct" => Box::new(Direct),
        "brute-force" => Box::new(BruteForce),
        _ => return None,
    })
}

/// Particle positions handed to a search (struct-of-arrays, metres).
#[derive(Clone, Copy, Debug)]
pub struct Points<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
}

impl<'a> Points<'a> {
    pub fn new(x: &'a [f64], y: &'a [f64]) -> Self {
        assert_eq!(x.len(), y.len(), "x and y must have the same length");
        Points { x, y }
    }
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// The one neighbour test every method uses, so that all agree bit for bit at the cut-off.
    #[inline(always)]
    pub fn within(&self, i: usize, j: usize, radius_sq: f64) -> bool {
        let dx = self.x[i] - self.x[j];
        let dy = self.y[i] - self.y[j];
        dx * dx + dy * dy <= radius_sq
    }
}

/// Neighbour rows in a padded layout: row `i` is `indices[i * width .. i * width + counts[i]]`.
///
/// Padded rows let a parallel search fill each row in place (`par_chunks_mut`) with no prefix sum and no
/// allocation once the buffers have grown to the scene's size.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    width: usize,
    counts: Vec<u32>,
    indices: Vec<u32>,
}

impl NeighbourList {
    pub fn new() -> Self {
        Self::default()
    }
    /// Number of rows (particles).
    pub fn len(&self) -> usize {
        self.counts.len()
    }
    pub fn is_empty(&self) -> bool {
        self.counts.is_empty()
    }
    /// Neighbours of particle `i`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> &[u32] {
        let start = i * self.width;
        &self.indices[start..start + self.counts[i] as usize]
    }
    /// Total number of (directed) neighbour pairs.
    pub fn pairs(&self) -> usize {
        self.counts.iter().map(|&c| c as usize).sum()
    }
    /// Largest row length.
    pub fn max_row(&self) -> usize {
        self.counts.iter().copied().max().unwrap_or(0) as usize
    }
    /// Row width currently allocated.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Resize to `n` rows of `width` slots, keeping the allocation where it suffices.
    pub fn reset(&mut self, n: usize, width: usize) {
        self.width = width;
        self.counts.clear();
        self.counts.resize(n, 0);
        self.indices.clear();
        self.indices.resize(n * width, 0);
    }
    /// Mutable access for a search filling rows in parallel: `(width, counts, indices)`.
    pub fn parts_mut(&mut self) -> (usize, &mut [u32], &mut [u32]) {
        (self.width, &mut self.counts, &mut self.indices)
    }
    /// Build from explicit rows (for the simple reference methods).
    pub fn set_rows(&mut self, rows: &[Vec<u32>]) {
        let width = rows.iter().map(Vec::len).max().unwrap_or(0);
        self.reset(rows.len(), width);
        for (i, r) in rows.iter().enumerate() {
            self.counts[i] = r.len() as u32;
            self.indices[i * width..i * width + r.len()].copy_from_slice(r);
        }
    }
    /// Every row sorted ascending: the canonical form for comparing methods.
    pub fn sorted_rows(&self) -> Vec<Vec<u32>> {
        (0..self.len())
            .map(|i| {
                let mut r = self.row(i).to_vec();
                r.sort_unstable();
                r
            })
            .collect()
    }
}

/// Fill `out` with `n` rows in parallel: `row_fn(i, row)` writes as many of point `i`'s neighbours as fit in `row`
/// and returns the true count. Rows that overflow the current width are redone with a wider layout.
///
/// The first try uses the widest row of the previous result (not the previous width), so one crowded search does
/// not leave every later search with huge rows; shrinking the width keeps the allocation.
pub(crate) fn fill_rows<F>(n: usize, out: &mut NeighbourList, min_len: usize, row_fn: F)
where
    F: Fn(usize, &mut [u32]) -> usize + Sync,
{
    let mut width = out.max_row().max(16).next_multiple_of(8);
    loop {
        if out.len() != n || out.width() != width {
            out.reset(n, width);
        }
        let (w, counts, indices) = out.parts_mut();
        let most = counts
            .par_iter_mut()
            .zip(indices.par_chunks_mut(w.max(1)))
            .enumerate()
            .with_min_len(min_len.max(1))
            .map(|(i, (count, row))| {
                let c = row_fn(i, row);
                *count = c.min(w) as u32;
                c
            })
            .max()
            .unwrap_or(0);
        if most <= width {
            return;
        }
        width = most.next_multiple_of(8);
    }
}

/// Push `j` into `row` at `*count` if it fits; always counts it.
#[inline(always)]
pub(crate) fn push(row: &mut [u32], count: &mut usize, j: usize) {
    if *count < row.len() {
        row[*count] = j as u32;
    }
    *count += 1;
}

/// A grid of square cells over the finite points' bounding box, cells a hair above the search radius so that
/// rounding in the cell index can never put a pair at exactly the cut-off two cells apart. Cells grow (still
/// correct, only slower) when the points are spread so thinly that the grid would outnumber them.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Grid {
    pub xmin: f64,
    pub ymin: f64,
    pub inv_cell: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Grid {
    pub fn new(points: Points<'_>, radius: f64) -> Grid {
        let (xmin, xmax, ymin, ymax) =
            direct::finite_bounds(points).unwrap_or((0.0, 0.0, 0.0, 0.0));
        let mut cell = radius.max(f64::MIN_POSITIVE) * (1.0 + 1e-9);
        let max_cells = (4 * points.len() + 1024) as f64;
        let (w, h) = (xmax - xmin, ymax - ymin);
        if (w / cell + 1.0) * (h / cell + 1.0) > max_cells {
            cell = cell.max(((w + cell) * (h + cell) / max_cells).sqrt() * 1.01);
        }
        let inv_cell = 1.0 / cell;
        Grid {
            xmin,
            ymin,
            inv_cell,
            // Capped: a degenerate extent (one side 1e300 m, the other ~0) must not overflow the cell count.
            nx: ((w * inv_cell).min(max_cells) as usize).saturating_add(1),
            ny: ((h * inv_cell).min(max_cells) as usize).saturating_add(1),
        }
    }
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }
    /// The cell of a point, clamped to the grid (non-finite coordinates land in cell 0).
    #[inline(always)]
    pub fn cell_xy(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = (((x - self.xmin) * self.inv_cell).max(0.0) as usize).min(self.nx - 1);
        let cy = (((y - self.ymin) * self.inv_cell).max(0.0) as usize).min(self.ny - 1);
        (cx, cy)
    }
}

/// One neighbour search method. Implementations keep their scratch buffers between calls.
pub trait NeighbourSearch: Send {
    /// The method's command-line name (e.g. `cell-list`).
    fn name(&self) -> &'static str;
    /// Find all neighbours within `radius` (m) of every point and write them to `out`.
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList);
}

/// Brute force over all pairs, O(N²): the oracle every other method is tested against.
#[derive(Debug, Default)]
pub struct BruteForce;

impl NeighbourSearch for BruteForce {
    fn name(&self) -> &'static str {
        "brute-force"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        let r2 = radius * radius;
        let n = points.len();
        let rows: Vec<Vec<u32>> = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| j != i && points.within(i, j, r2))
                    .map(|j| j as u32)
                    .collect()
            })
            .collect();
        out.set_rows(&rows);
    }
}

#[cfg(test)]
pub(crate) mod test_sets {
    /// Deterministic pseudo-random numbers for test layouts, so tests need no extra crate.
    pub use crate::sph::rng::SplitMix64 as SplitMix;

    /// A lattice (pairs exactly at the cut-off when radius is a multiple of the spacing), random points,
    /// and a tight cluster.
    pub fn layouts() -> Vec<(&'static str, Vec<f64>, Vec<f64>, f64)> {
        let mut out = Vec::new();
        let (mut x, mut y) = (vec![], vec![]);
        for j in 0..20 {
            for i in 0..30 {
                x.push(i as f64 * 0.25);
                y.push(j as f64 * 0.25);
            }
        }
        out.push(("lattice", x, y, 0.5));
        let mut rng = SplitMix(7);
        let (mut x, mut y) = (vec![], vec![]);
        for _ in 0..700 {
            x.push(rng.next_f64() * 3.0 - 1.0);
            y.push(rng.next_f64() * 2.0);
        }
        out.push(("random", x, y, 0.17));
        let (mut x, mut y) = (vec![], vec![]);
        for _ in 0..500 {
            x.push(0.3 + rng.next_f64() * 0.01);
            y.push(-0.2 + rng.next_f64() * 0.01);
        }
        for _ in 0..100 {
            x.push(rng.next_f64() * 5.0);
            y.push(rng.next_f64() * 5.0);
        }
        out.push(("clustered", x, y, 0.05));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::test_sets::layouts;
    use super::*;

    #[test]
    fn cell_list_matches_brute_force_on_every_layout() {
        for (name, x, y, radius) in layouts() {
            let pts = Points::new(&x, &y);
            let (mut a, mut b) = (NeighbourList::new(), NeighbourList::new());
            BruteForce.search(pts, radius, &mut a);
            CellList::new().search(pts, radius, &mut b);
            assert!(a.pairs() > 0, "{name}: layout has no pairs");
            assert_eq!(
                a.sorted_rows(),
                b.sorted_rows(),
                "{name}: cell list differs from brute force"
            );
        }
    }

    #[test]
    fn lattice_pairs_at_the_cut_off_are_neighbours() {
        // Spacing 0.25, radius 0.5: an interior point has 12 neighbours at r <= 0.5 (4 at 0.25, 4 at 0.354,
        // 4 at exactly 0.5).
        let (x, y, r) = {
            let l = &layouts()[0];
            (l.1.clone(), l.2.clone(), l.3)
        };
        let mut nl = NeighbourList::new();
        CellList::new().search(Points::new(&x, &y), r, &mut nl);
        let interior = 10 * 30 + 15;
        assert_eq!(nl.row(interior).len(), 12);
    }
}
