//! The production search: a cell-linked list with cells of the search radius, points counting-sorted by cell,
//! rows filled in parallel (Monaghan & Lattanzio 1985's linked list, in the sorted form of Ihmsen et al. 2011).
//!
//! In 2D with row-major cells the three cells of one grid row are contiguous in the sorted order, so a point scans
//! three contiguous ranges instead of nine cells. Buffers are kept between calls: no allocation once grown.

use super::{Grid, NeighbourList, NeighbourSearch, Points};
use rayon::prelude::*;

/// Cell grid over a set of points; see the module docs.
#[derive(Debug, Default, Clone)]
pub struct CellList {
    grid: Grid,
    /// Cell of each point (row-major index).
    cell_of: Vec<u32>,
    /// `cell_start[c]..cell_start[c + 1]` indexes `order` for the points in cell `c`.
    cell_start: Vec<u32>,
    /// Point indices sorted by cell (stable: within a cell, ascending index).
    order: Vec<u32>,
}

impl CellList {
    pub fn new() -> Self {
        Self::default()
    }

    /// Points sorted by cell (stable), valid after [`CellList::build`].
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Bin the points into cells of at least `radius`. Non-finite coordinates land in cell 0 and match nothing.
    pub fn build(&mut self, points: Points<'_>, radius: f64) {
        let n = points.len();
        self.grid = Grid::new(points, radius);
        let ncell = self.grid.cells();

        self.cell_of.resize(n, 0);
        let grid = self.grid;
        self.cell_of
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(i, c)| {
                let (cx, cy) = grid.cell_xy(points.x[i], points.y[i]);
                *c = (cy * grid.nx + cx) as u32;
            });

        // Counting sort, stable.
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.resize(n, 0);
        // Reuse `cell_start` shifted by one as the running insertion cursor, then shift back.
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            let k = self.cell_start[c];
            self.order[k as usize] = i as u32;
            self.cell_start[c] += 1;
        }
        for c in (1..=ncell).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
    }

    /// Call `f(j)` for every point in the 3 × 3 cells around `(x, y)`: a superset of the points within the build
    /// radius of it. Points beyond the grid are clamped to its edge cells, which is still a superset.
    #[inline]
    pub fn for_each_candidate(&self, x: f64, y: f64, f: impl FnMut(usize)) {
        if self.order.is_empty() {
            return;
        }
        let (cx, cy) = self.grid.cell_xy(x, y);
        self.scan(cx, cy, f);
    }

    /// The 3 × 3 cells around cell `(cx, cy)`: in row-major order the three cells of a grid row are contiguous in
    /// `order`, so this is three contiguous ranges.
    #[inline(always)]
    fn scan(&self, cx: usize, cy: usize, mut f: impl FnMut(usize)) {
        let nx = self.grid.nx;
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
        for gy in cy.saturating_sub(1)..=(cy + 1).min(self.grid.ny - 1) {
            let start = self.cell_start[gy * nx + x0] as usize;
            let end = self.cell_start[gy * nx + x1 + 1] as usize;
            for &j in &self.order[start..end] {
                f(j as usize);
            }
        }
    }

    /// Fill `out` with every point's neighbours within `radius` (which must not exceed the radius given to
    /// [`CellList::build`]). Rows list neighbours in cell order.
    pub fn fill(&self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        let r2 = radius * radius;
        super::fill_rows(points.len(), out, 256, |i, row| {
            self.fill_row(points, r2, i, row)
        });
    }

    /// Neighbours of point `i` written into `row` (as many as fit); returns the true count.
    #[inline]
    fn fill_row(&self, points: Points<'_>, r2: f64, i: usize, row: &mut [u32]) -> usize {
        let c = self.cell_of[i] as usize;
        let (xi, yi) = (points.x[i], points.y[i]);
        let mut count = 0;
        self.scan(c % self.grid.nx, c / self.grid.nx, |j| {
            let dx = xi - points.x[j];
            let dy = yi - points.y[j];
            if j != i && dx * dx + dy * dy <= r2 {
                if count < row.len() {
                    row[count] = j as u32;
                }
                count += 1;
            }
        });
        count
    }
}

impl NeighbourSearch for CellList {
    fn name(&self) -> &'static str {
        "cell-list"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        self.build(points, radius);
        self.fill(points, radius, out);
    }
}
