//! Direct search (DSM): every point against every other, O(N²), rows filled in parallel.
//!
//! The paper's baseline (Zheng et al. 2012, section 2.3, Figure 2). Also home of [`fill_rows`], the padded-row
//! filler the other searches in this module family share.

use super::{NeighbourList, NeighbourSearch, Points};
use rayon::prelude::*;

/// Fill `out` with `n` rows in parallel: `row_fn(i, row)` writes as many of point `i`'s neighbours as fit in `row`
/// and returns the true count. Rows that overflow the current width are redone with a wider layout.
///
/// The first try uses the widest row of the previous result (not the previous width), so one crowded search does
/// not leave every later search with huge rows; shrinking the width keeps the allocation.
pub(super) fn fill_rows<F>(n: usize, out: &mut NeighbourList, min_len: usize, row_fn: F)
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
pub(super) fn push(row: &mut [u32], count: &mut usize, j: usize) {
    if *count < row.len() {
        row[*count] = j as u32;
    }
    *count += 1;
}

/// Direct search method: no structure at all. Rows list neighbours in ascending index.
#[derive(Debug, Default, Clone)]
pub struct Direct;

impl NeighbourSearch for Direct {
    fn name(&self) -> &'static str {
        "direct"
    }
    fn search(&mut self, points: Points<'_>, radius: f64, out: &mut NeighbourList) {
        let n = points.len();
        let r2 = radius * radius;
        fill_rows(n, out, 16, |i, row| {
            let (xi, yi) = (points.x[i], points.y[i]);
            let mut count = 0;
            for j in 0..n {
                let dx = xi - points.x[j];
                let dy = yi - points.y[j];
                if j != i && dx * dx + dy * dy <= r2 {
                    push(row, &mut count, j);
                }
            }
            count
        });
    }
}

/// Bounding box `(xmin, xmax, ymin, ymax)` of the points with finite coordinates, `None` if there are none.
/// Points with a non-finite coordinate have no neighbours under [`Points::within`] (every difference with them is
/// NaN or infinite), so the structured searches leave them out and give them empty rows.
pub(super) fn finite_bounds(points: Points<'_>) -> Option<(f64, f64, f64, f64)> {
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (&x, &y) in points.x.iter().zip(points.y) {
        if x.is_finite() && y.is_finite() {
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            ymin = ymin.min(y);
            ymax = ymax.max(y);
        }
    }
    (xmin <= xmax).then_some((xmin, xmax, ymin, ymax))
}

#[inline(always)]
pub(super) fn is_finite_point(points: Points<'_>, i: usize) -> bool {
    points.x[i].is_finite() && points.y[i].is_finite()
}
