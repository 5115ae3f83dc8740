//! Monaghan's classic linked list (Monaghan & Lattanzio 1985): square cells of the search radius, a head-of-cell
//! array and a next-pointer array threading the points of each cell; a point scans its own and the 8 adjacent
//! cells. Unlike the production [`super::CellList`] the points are not reordered, so the walk jumps through memory.

use super::direct::{finite_bounds, is_finite_point};
use super::{fill_rows, push};
use super::{NeighbourList, NeighbourSearch, Points};

const NIL: u32 = u32::MAX;

/// Head-of-cell + next-pointer linked list; buffers are kept between calls.
#[derive(Debug, Default, Clone)]
pub struct LinkList {
    xmin: f64,
    ymin: f64,
    inv_cell: f64,
    nx: usize,
    ny: usize,
    /// First point of each cell (`NIL` if empty).
    head: Vec<u32>,
    /// Next point in the same cell (`NIL` at the end).
    next: Vec<u32>,
}

impl LinkList {
    pub fn new() -> Self {
        Self::default()
    }

    #[inline(always)]
    fn cell_xy(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = (((x - self.xmin) * self.inv_cell) as usize).min(self.nx - 1);
        let cy = (((y - self.ymin) * self.inv_cell) as usize).min(self.ny - 1);
        (cx, cy)
    }

    fn build(&mut self, points: Points<'_>, radius: f64) {
        let n = points.len();
        let (xmin, xmax, ymin, ymax) = finite_bounds(points).unwrap_or((0.0, 0.0, 0.0, 0.0));
        // A hair above the radius so that a pair at exactly the cut-off is never two cells apart; cells grow
        // (still correct) if the grid would outnumber the points by far.
        let mut cell = radius.max(f64::MIN_POSITIVE) * (1.0 + 1e-9);
        let (w, h) = (xmax - xmin, ymax - ymin);
        let max_cells = (4 * n + 1024) as f64;
        if (w / cell + 1.0) * (h / cell + 1.0) > max_cells {
            cell = cell.max(((w + cell) * (h + cell) / max_cells).sqrt() * 1.01);
        }
        self.xmin = xmin;
        self.ymin = ymin;
        self.inv_cell = 1.0 / cell;
        self.nx = ((w * self.inv_cell) as usize + 1).max(1);
        self.ny = ((h * self.inv_cell) as usize + 1).max(1);
        self.head.clear();
        self.head.resize(self.nx * self.ny, NIL);
        self.next.clear();
        self.next.resize(n, NIL);
        for i in 0..n {
            if !is_finite_point(points, i) {
                continue;
            }
            let (cx, cy) = self.cell_xy(points.x[i], points.y[i]);
            let c = cy * self.nx + cx;
            self.next[i] = self.head[c];
            self.head[c] = i as u32;
        }
    }
}

impl NeighbourSearch for LinkList {
    fn name(&self) -> &'static str {
        "link-list"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        self.build(points, radius);
        let r2 = radius * radius;
        let this = &*self;
        fill_rows(points.len(), out, 256, |i, row| {
            if !is_finite_point(points, i) {
                return 0;
            }
            let (xi, yi) = (points.x[i], points.y[i]);
            let (cx, cy) = this.cell_xy(xi, yi);
            let mut count = 0;
            for gy in cy.saturating_sub(1)..=(cy + 1).min(this.ny - 1) {
                for gx in cx.saturating_sub(1)..=(cx + 1).min(this.nx - 1) {
                    let mut j = this.head[gy * this.nx + gx];
                    while j != NIL {
                        let ju = j as usize;
                        let dx = xi - points.x[ju];
                        let dy = yi - points.y[ju];
                        if ju != i && dx * dx + dy * dy <= r2 {
                            push(row, &mut count, ju);
                        }
                        j = this.next[ju];
                    }
                }
            }
            count
        });
    }
}
