//! Inner and Outer Particle Search (IOPS) of Zheng et al. (2012), section 2.3, and a variant with direct marking.
//!
//! The bounding box is tiled by about m = √(N/2) square-ish *inner grids*; each has an *outer grid*, the inner grid
//! expanded by the search radius on every side, so outer grids overlap. A point's neighbours all lie in the outer
//! grid of its inner grid, so its search scans only that outer grid's points.
//!
//! - [`Iops`] (`iops`) marks as the paper describes: every point is tested against each of the m inner grids and
//!   each of the m outer grids, 2·N·m tests, then each point scans ≈ N/m points, N²/m in all. With
//!   m = √(N/2) both terms are of order N^1.5.
//! - [`IopsDirect`] (`iops-direct`) computes each point's inner grid by integer division and its outer-grid
//!   memberships from the few grids around it (at most 4: grids are kept at least twice the padded radius wide),
//!   so marking costs O(N); the scan is still N²/m.
//!
//! Both assign the same inner grid and outer lists (the division is corrected against the same edges the paper's
//! tests use), so they return identical rows. Grid edges are padded by a relative 1e-6 of the radius plus 1e-12
//! of the largest coordinate, which keeps every pair that [`Points::within`] accepts inside the outer grid.

use super::direct::{finite_bounds, is_finite_point};
use super::{fill_rows, push};
use super::{NeighbourList, NeighbourSearch, Points};
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

/// The tiling: inner-grid edges and the outer-grid pad.
#[derive(Debug, Default, Clone)]
struct Tiles {
    /// Inner-grid edges: column `a` spans `ex[a]..ex[a + 1]` (`mx + 1` values), rows likewise.
    ex: Vec<f64>,
    ey: Vec<f64>,
    /// Radius plus rounding margin: the outer grid is the inner one grown by `pad` on each side.
    pad: f64,
}

#[derive(Debug, Default, Clone)]
struct Grids {
    tiles: Tiles,
    /// Inner grid of each point (`NONE` for non-finite points).
    inner_of: Vec<u32>,
    /// Points of each outer grid, ascending.
    outer: Vec<Vec<u32>>,
}

impl Tiles {
    fn mx(&self) -> usize {
        self.ex.len() - 1
    }
    fn my(&self) -> usize {
        self.ey.len() - 1
    }

    /// The paper's inner test for column `a` (the outermost columns are open-ended, so every point has one).
    #[inline(always)]
    fn in_inner_x(&self, a: usize, x: f64) -> bool {
        (a == 0 || self.ex[a] <= x) && (a + 1 == self.mx() || x < self.ex[a + 1])
    }
    #[inline(always)]
    fn in_inner_y(&self, b: usize, y: f64) -> bool {
        (b == 0 || self.ey[b] <= y) && (b + 1 == self.my() || y < self.ey[b + 1])
    }
    #[inline(always)]
    fn in_outer_x(&self, a: usize, x: f64) -> bool {
        self.ex[a] - self.pad <= x && x <= self.ex[a + 1] + self.pad
    }
    #[inline(always)]
    fn in_outer_y(&self, b: usize, y: f64) -> bool {
        self.ey[b] - self.pad <= y && y <= self.ey[b + 1] + self.pad
    }
}

impl Grids {
    /// Lay out the inner grids over the points' bounding box.
    fn layout(&mut self, points: Points<'_>, radius: f64) {
        let n_finite = (0..points.len())
            .filter(|&i| is_finite_point(points, i))
            .count();
        let (xmin, xmax, ymin, ymax) = finite_bounds(points).unwrap_or((0.0, 0.0, 0.0, 0.0));
        let big = xmin.abs().max(xmax.abs()).max(ymin.abs()).max(ymax.abs());
        self.tiles.pad = radius * (1.0 + 1e-6) + big * 1e-12;
        let (w, h) = (xmax - xmin, ymax - ymin);
        let m = ((n_finite as f64 / 2.0).sqrt().round() as usize).max(1);
        // Square-ish tiles: mx / my ≈ w / h with mx · my ≈ m.
        let mut mx = if h > 0.0 {
            ((m as f64 * w / h).sqrt().round() as usize).clamp(1, m)
        } else {
            m
        };
        let mut my = ((m as f64 / mx as f64).round() as usize).max(1);
        // Keep every grid wider than twice the pad, so an outer grid reaches only into its neighbours.
        let cap = |len: f64| ((len / (2.0 * self.tiles.pad * 1.01)) as usize).max(1);
        mx = mx.min(cap(w));
        my = my.min(cap(h));
        self.tiles.ex.clear();
        self.tiles
            .ex
            .extend((0..mx).map(|a| xmin + w * a as f64 / mx as f64));
        self.tiles.ex.push(xmax);
        self.tiles.ey.clear();
        self.tiles
            .ey
            .extend((0..my).map(|b| ymin + h * b as f64 / my as f64));
        self.tiles.ey.push(ymax);
        let ng = mx * my;
        self.outer.resize_with(ng, Vec::new);
        self.outer.truncate(ng);
        self.inner_of.clear();
        self.inner_of.resize(points.len(), NONE);
    }

    /// Marking as in the paper: each point against each inner grid, each outer grid against each point.
    fn mark_by_testing(&mut self, points: Points<'_>) {
        let mx = self.tiles.mx();
        let ng = mx * self.tiles.my();
        let this = &self.tiles;
        let mut inner_of = std::mem::take(&mut self.inner_of);
        inner_of
            .par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, g_of)| {
                if !is_finite_point(points, i) {
                    return;
                }
                let (x, y) = (points.x[i], points.y[i]);
                // Every grid is tested (no early exit), as in the paper's 2·N·m count.
                let mut found = NONE;
                for g in 0..ng {
                    if this.in_inner_x(g % mx, x) && this.in_inner_y(g / mx, y) && found == NONE {
                        found = g as u32;
                    }
                }
                *g_of = found;
            });
        let mut outer = std::mem::take(&mut self.outer);
        let this = &self.tiles;
        outer.par_iter_mut().enumerate().for_each(|(g, list)| {
            list.clear();
            let (a, b) = (g % mx, g / mx);
            for i in 0..points.len() {
                let (x, y) = (points.x[i], points.y[i]);
                if this.in_outer_x(a, x) && this.in_outer_y(b, y) {
                    list.push(i as u32);
                }
            }
        });
        self.inner_of = inner_of;
        self.outer = outer;
    }

    /// Direct marking: inner grid by integer division, outer grids from the neighbouring columns and rows.
    fn mark_directly(&mut self, points: Points<'_>) {
        let (mx, my) = (self.tiles.mx(), self.tiles.my());
        let (x0, y0) = (self.tiles.ex[0], self.tiles.ey[0]);
        let sx = (self.tiles.ex[mx] - x0) / mx as f64;
        let sy = (self.tiles.ey[my] - y0) / my as f64;
        let (ix, iy) = (
            if sx > 0.0 { 1.0 / sx } else { 0.0 },
            if sy > 0.0 { 1.0 / sy } else { 0.0 },
        );
        let this = &self.tiles;
        // Column (or row) by division, corrected against the edges so that it agrees with the inner test.
        let col = |x: f64| {
            let mut a = (((x - x0) * ix).max(0.0) as usize).min(mx - 1);
            while a > 0 && x < this.ex[a] {
                a -= 1;
            }
            while a + 1 < mx && x >= this.ex[a + 1] {
                a += 1;
            }
            a
        };
        let row = |y: f64| {
            let mut b = (((y - y0) * iy).max(0.0) as usize).min(my - 1);
            while b > 0 && y < this.ey[b] {
                b -= 1;
            }
            while b + 1 < my && y >= this.ey[b + 1] {
                b += 1;
            }
            b
        };
        let mut inner_of = std::mem::take(&mut self.inner_of);
        inner_of
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(i, g_of)| {
                if is_finite_point(points, i) {
                    *g_of = (row(points.y[i]) * mx + col(points.x[i])) as u32;
                }
            });
        let mut outer = std::mem::take(&mut self.outer);
        outer.iter_mut().for_each(Vec::clear);
        for (i, &g) in inner_of.iter().enumerate() {
            if g == NONE {
                continue;
            }
            let (x, y) = (points.x[i], points.y[i]);
            let (a, b) = (g as usize % mx, g as usize / mx);
            // Grids are wider than 2·pad, so only the adjacent columns and rows can reach this point.
            for gb in b.saturating_sub(1)..=(b + 1).min(my - 1) {
                if !self.tiles.in_outer_y(gb, y) {
                    continue;
                }
                for ga in a.saturating_sub(1)..=(a + 1).min(mx - 1) {
                    if self.tiles.in_outer_x(ga, x) {
                        outer[gb * mx + ga].push(i as u32);
                    }
                }
            }
        }
        self.inner_of = inner_of;
        self.outer = outer;
    }

    /// Each point scans the outer grid of its inner grid.
    fn fill(&self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        let r2 = radius * radius;
        fill_rows(points.len(), out, 64, |i, row| {
            let g = self.inner_of[i];
            if g == NONE {
                return 0;
            }
            let (xi, yi) = (points.x[i], points.y[i]);
            let mut count = 0;
            for &j in &self.outer[g as usize] {
                let j = j as usize;
                let dx = xi - points.x[j];
                let dy = yi - points.y[j];
                if j != i && dx * dx + dy * dy <= r2 {
                    push(row, &mut count, j);
                }
            }
            count
        });
    }

    /// Number of inner grids in the last layout (for tests and reports).
    fn count(&self) -> usize {
        self.outer.len()
    }
}

/// IOPS with the paper's marking (each point tested against every inner and outer grid).
#[derive(Debug, Default, Clone)]
pub struct Iops {
    grids: Grids,
}

impl Iops {
    /// Number of inner grids used by the last search.
    pub fn grid_count(&self) -> usize {
        self.grids.count()
    }
}

impl NeighbourSearch for Iops {
    fn name(&self) -> &'static str {
        "iops"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        self.grids.layout(points, radius);
        self.grids.mark_by_testing(points);
        self.grids.fill(points, radius, out);
    }
}

/// IOPS with direct marking (inner grid by integer division, outer grids from the adjacent ones).
#[derive(Debug, Default, Clone)]
pub struct IopsDirect {
    grids: Grids,
}

impl IopsDirect {
    /// Number of inner grids used by the last search.
    pub fn grid_count(&self) -> usize {
        self.grids.count()
    }
}

impl NeighbourSearch for IopsDirect {
    fn name(&self) -> &'static str {
        "iops-direct"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        self.grids.layout(points, radius);
        self.grids.mark_directly(points);
        self.grids.fill(points, radius, out);
    }
}
