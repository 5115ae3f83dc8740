//! Direct search (DSM): every point against every other, O(N²), rows filled in parallel.
//!
//! The paper's baseline (Zheng et al. 2012, section 2.3, Figure 2).

use super::{fill_rows, push, NeighbourList, NeighbourSearch, Points};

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
