//! Monaghan's classic linked list (Monaghan & Lattanzio 1985): square cells of the search radius, a head-of-cell
//! array and a next-pointer array threading the points of each cell; a point scans its own and the 8 adjacent
//! cells. Unlike the production [`super::CellList`] the points are not reordered, so the walk jumps through memory.

use super::direct::is_finite_point;
use super::{fill_rows, push};
use super::{Grid, NeighbourList, NeighbourSearch, Points};

const NIL: u32 = u32::MAX;

/// Head-of-cell + next-pointer linked list; buffers are kept between calls.
#[derive(Debug, Default, Clone)]
pub struct LinkList {
    grid: Grid,
    /// First point of each cell (`NIL` if empty).
    head: Vec<u32>,
    /// Next point in the same cell (`NIL` at the end).
    next: Vec<u32>,
}

impl LinkList {
    pub fn new() -> Self {
        Self::default()
    }

    fn build(&mut self, points: Points<'_>, radius: f64) {
        let n = points.len();
        self.grid = Grid::new(points, radius);
        self.head.clear();
        self.head.resize(self.grid.cells(), NIL);
        self.next.clear();
        self.next.resize(n, NIL);
        for i in 0..n {
            if !is_finite_point(points, i) {
                continue;
            }
            let (cx, cy) = self.grid.cell_xy(points.x[i], points.y[i]);
            let c = cy * self.grid.nx + cx;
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
            let (cx, cy) = this.grid.cell_xy(xi, yi);
            let mut count = 0;
            for gy in cy.saturating_sub(1)..=(cy + 1).min(this.grid.ny - 1) {
                for gx in cx.saturating_sub(1)..=(cx + 1).min(this.grid.nx - 1) {
                    let mut j = this.head[gy * this.grid.nx + gx];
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
