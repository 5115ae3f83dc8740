//! Neighbour-search benchmarks: the time of one search against the number of points, for every method in
//! [`crate::sph::nnps::METHODS`], and the log–log chart of it (after Figure 2 of Zheng et al. 2012).
//!
//! This module is the caller's clock (`std::time::Instant`), not the core's. Benchmarks, not tests: figures go to
//! `BENCHMARKS.md` with the command that made them.

use crate::sph::nnps::{by_name, NeighbourList, NeighbourSearch, Points, METHODS};
use crate::studies::chart::{curve, decades, loglog, Frame};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Lattice spacing of the benchmark layouts (m): the seed's dam-break dx.
pub const SPACING: f64 = 0.005;

/// Point layouts for the benchmarks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A square lattice with a small deterministic jitter.
    Uniform,
    /// A dam break after release: a column twice as high as wide plus a thin jet along the bed, four column
    /// widths long (about a sixth of the points), in a mostly empty bounding box.
    Dambreak,
}

/// Every layout's name.
pub const LAYOUTS: &[&str] = &["uniform", "dambreak"];

impl Layout {
    pub fn parse(name: &str) -> Option<Layout> {
        match name {
            "uniform" => Some(Layout::Uniform),
            "dambreak" => Some(Layout::Dambreak),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Layout::Uniform => "uniform",
            Layout::Dambreak => "dambreak",
        }
    }
}

/// Deterministic jitter in `[-0.05, 0.05)` spacings for point `i`, coordinate `k`: SplitMix64 seeded by the
/// index, so the layout is the same everywhere.
fn jitter(i: usize, k: u64) -> f64 {
    use crate::sph::rng::SplitMix64;
    let seed = (i as u64)
        .wrapping_mul(2)
        .wrapping_add(k)
        .wrapping_mul(SplitMix64::GAMMA);
    (SplitMix64(seed).next_f64() - 0.5) * 0.1
}

/// Exactly `n` points of `kind` with spacing [`SPACING`], and the search radius 2 × 1.3 × spacing (support 2h of
/// h = 1.3 dx).
pub fn layout(kind: Layout, n: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let s = SPACING;
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut put = |i: usize, j: usize| {
        let k = x.len();
        x.push((i as f64 + jitter(k, 0)) * s);
        y.push((j as f64 + jitter(k, 1)) * s);
    };
    match kind {
        Layout::Uniform => {
            let cols = ((n as f64).sqrt().ceil() as usize).max(1);
            for k in 0..n {
                put(k % cols, k / cols);
            }
        }
        Layout::Dambreak => {
            // Column c wide × 2c high; jet 4c long × max(2, c/10) thick: 2c² + 0.4c² = n.
            let c = ((n as f64 / 2.4).sqrt().round() as usize).max(1);
            let thick = (c / 10).max(2);
            let n_jet = (n / 6).min(n);
            let n_col = n - n_jet;
            for k in 0..n_col {
                put(k % c, k / c);
            }
            for k in 0..n_jet {
                put(c + k / thick, k % thick);
            }
        }
    }
    (x, y, 2.0 * 1.3 * s)
}

/// One measurement of one method.
#[derive(Clone, Debug, Serialize)]
pub struct NnpsResult {
    pub method: String,
    /// Number of points.
    pub n: usize,
    pub layout: String,
    /// Median over the timed searches (after one untimed warm-up).
    pub seconds_per_search: f64,
    /// Directed neighbour pairs found.
    pub pairs: usize,
}

impl NnpsResult {
    /// One readable line.
    pub fn line(&self) -> String {
        format!(
            "{}: {} points ({}), {:.6} s per search ({:.3} ms), {} pairs ({:.1} per point), {} threads",
            self.method,
            self.n,
            self.layout,
            self.seconds_per_search,
            self.seconds_per_search * 1e3,
            self.pairs,
            self.pairs as f64 / self.n.max(1) as f64,
            rayon::current_num_threads()
        )
    }
}

fn unknown_method(method: &str) -> String {
    format!("unknown method '{method}' (valid: {})", METHODS.join(", "))
}

/// Time searches after an untimed warm-up, as many as `repeats` says given the warm-up's seconds (at least one);
/// returns (median seconds, pairs).
fn time_searches(
    search: &mut dyn NeighbourSearch,
    x: &[f64],
    y: &[f64],
    radius: f64,
    repeats: impl Fn(f64) -> usize,
) -> (f64, usize) {
    let pts = Points::new(x, y);
    let mut out = NeighbourList::new();
    let t0 = Instant::now();
    search.search(pts, radius, &mut out);
    let warm = t0.elapsed().as_secs_f64();
    let mut times: Vec<f64> = (0..repeats(warm).max(1))
        .map(|_| {
            let t0 = Instant::now();
            search.search(pts, radius, &mut out);
            t0.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let k = times.len();
    let median = if k % 2 == 1 {
        times[k / 2]
    } else {
        0.5 * (times[k / 2 - 1] + times[k / 2])
    };
    (median, out.pairs())
}

/// Median time of `repeats` searches by `method` on `n` points of `layout` (`uniform` or `dambreak`), after one
/// untimed warm-up search.
pub fn measure(
    method: &str,
    layout_name: &str,
    n: usize,
    repeats: usize,
) -> Result<NnpsResult, String> {
    let kind = Layout::parse(layout_name).ok_or_else(|| {
        format!(
            "unknown layout '{layout_name}' (valid: {})",
            LAYOUTS.join(", ")
        )
    })?;
    let mut search = by_name(method).ok_or_else(|| unknown_method(method))?;
    let (x, y, radius) = layout(kind, n);
    let (seconds, pairs) = time_searches(search.as_mut(), &x, &y, radius, |_| repeats);
    Ok(NnpsResult {
        method: method.to_string(),
        n: x.len(),
        layout: kind.name().to_string(),
        seconds_per_search: seconds,
        pairs,
    })
}

/// Particle counts of the chart: 1,000 to 1,000,000, with the paper's 205,000.
pub const CHART_NS: &[usize] = &[
    1_000, 2_000, 5_000, 10_000, 20_000, 50_000, 100_000, 205_000, 500_000, 1_000_000,
];

/// The O(N²) methods (`direct`, `brute-force`) are not run at an N where one search would take longer than this,
/// extrapolated as N² from their last point; the extrapolation is not plotted.
pub const MAX_SEARCH_S: f64 = 10.0;

/// One method's curve on the chart.
#[derive(Clone, Debug, Serialize)]
pub struct Curve {
    pub method: String,
    pub points: Vec<NnpsResult>,
    /// Least-squares slope of log t against log N over 10,000 ≤ N ≤ 1,000,000 (`None` with fewer than 2 points).
    pub slope_10k_1m: Option<f64>,
    /// Time of one search of 205,000 points (`None` if not run).
    pub seconds_at_205k: Option<f64>,
}

/// Least-squares slope of `ln t` against `ln n`.
pub fn loglog_slope(points: &[(f64, f64)]) -> Option<f64> {
    crate::cases::analysis::line_slope(points.iter().map(|&(n, t)| (n.ln(), t.ln())))
}

/// Measure every method on the uniform layout over [`CHART_NS`]; `progress` gets each result as it comes.
pub fn measure_curves(mut progress: impl FnMut(&NnpsResult)) -> Vec<Curve> {
    let mut curves = Vec::new();
    for &method in METHODS {
        let mut search = by_name(method).expect("listed method exists");
        let mut points: Vec<NnpsResult> = Vec::new();
        for &n in CHART_NS {
            let quadratic = method == "direct" || method == "brute-force";
            if let (true, Some(last)) = (quadratic, points.last()) {
                let ratio = n as f64 / last.n as f64;
                if last.seconds_per_search * ratio * ratio > MAX_SEARCH_S {
                    break;
                }
            }
            let (x, y, radius) = layout(Layout::Uniform, n);
            // Median of 7 for fast searches, 3 for slow ones, 1 beyond 3 s.
            let repeats = |warm: f64| {
                if warm < 0.5 {
                    7
                } else if warm < 3.0 {
                    3
                } else {
                    1
                }
            };
            let (seconds, pairs) = time_searches(search.as_mut(), &x, &y, radius, repeats);
            let r = NnpsResult {
                method: method.to_string(),
                n,
                layout: "uniform".to_string(),
                seconds_per_search: seconds,
                pairs,
            };
            progress(&r);
            points.push(r);
        }
        let fit: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| (10_000..=1_000_000).contains(&p.n))
            .map(|p| (p.n as f64, p.seconds_per_search))
            .collect();
        curves.push(Curve {
            method: method.to_string(),
            slope_10k_1m: loglog_slope(&fit),
            seconds_at_205k: points
                .iter()
                .find(|p| p.n == 205_000)
                .map(|p| p.seconds_per_search),
            points,
        });
    }
    curves
}

/// `sphflume chart nnps`: measure every method, write the SVG chart at `out` and its data beside it (`.json`),
/// and print each method's slope from 10k to 1M and its time at N = 205,000.
pub fn chart_cli(out: &Path) -> Result<(), String> {
    let threads = rayon::current_num_threads();
    // Other work on the machine skews the timings: record the load average around the run.
    let load = || {
        std::fs::read_to_string("/proc/loadavg")
            .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
            .unwrap_or_else(|_| "unknown".into())
    };
    let load_before = load();
    eprintln!("measuring on {threads} threads (uniform layout), load average {load_before}...");
    let curves = measure_curves(|r| eprintln!("  {}", r.line()));
    let load_after = load();
    write_chart(&curves, threads, out)?;
    let data = out.with_extension("json");
    let json = serde_json::json!({
        "threads": threads,
        "load_average_before": load_before,
        "load_average_after": load_after,
        "curves": curves,
    });
    std::fs::write(
        &data,
        serde_json::to_string_pretty(&json).expect("serialises"),
    )
    .map_err(|e| format!("{}: {e}", data.display()))?;
    println!(
        "{:<12} {:>14} {:>16}  (seed: IOPS 4.2 s at 205,000 on a 1.83 GHz PC)",
        "method", "slope 10k-1M", "s at N=205,000"
    );
    for c in &curves {
        let slope = c.slope_10k_1m.map_or("-".into(), |s| format!("{s:.3}"));
        let t = c
            .seconds_at_205k
            .map_or("not run".into(), |t| format!("{t:.6}"));
        let upto = c.points.last().map_or(0, |p| p.n);
        println!(
            "{:<12} {slope:>14} {t:>16}  (measured up to N = {upto})",
            c.method
        );
    }
    println!("load average (1, 5, 15 min) before {load_before}, after {load_after}");
    println!("chart: {}", out.display());
    println!("data: {}", data.display());
    Ok(())
}

/// Colours of the curves, one per method in [`METHODS`] order.
const COLOURS: &[(u8, u8, u8)] = &[
    (0, 0, 0),
    (31, 119, 180),
    (44, 160, 44),
    (255, 127, 14),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
];

/// Draw the curves as a log–log SVG chart (time of one search against N) at `out`.
pub fn write_chart(curves: &[Curve], threads: usize, out: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let e = |e: &dyn std::fmt::Display| format!("chart: {e}");
    let times = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.seconds_per_search));
    let (tmin, tmax) = times.fold((f64::MAX, f64::MIN), |(a, b), t| (a.min(t), b.max(t)));
    if tmin > tmax {
        return Err("chart: no measurements".into());
    }
    let caption =
        format!("Time of one neighbour search, uniform layout, radius 2.6 dx ({threads} threads)");
    let frame = Frame {
        caption: &caption,
        caption_px: 20,
        x: 7e2f64..1.5e6f64,
        y: decades(tmin, tmax),
        x_desc: "N (particles)",
        y_desc: "seconds per search",
        legend: SeriesLabelPosition::UpperLeft,
    };
    loglog(out, &frame, &e, |chart| {
        for (k, c) in curves.iter().enumerate() {
            let (r, g, b) = COLOURS[k % COLOURS.len()];
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .map(|p| (p.n as f64, p.seconds_per_search))
                .collect();
            let label = match c.slope_10k_1m {
                Some(s) => format!("{} (slope {s:.2})", c.method),
                None => c.method.clone(),
            };
            curve(chart, pts, RGBColor(r, g, b), 2, 3, label, &e)?;
        }
        // The seed's one published figure: 4.2 s for 205,000 particles on a 1.83 GHz PC.
        let seed = RGBColor(120, 120, 120);
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (205_000.0, 4.2),
                7,
                seed.filled(),
            )))
            .map_err(|x| e(&x))?
            .label("seed IOPS, 205,000 in 4.2 s (1.83 GHz PC)")
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 5, seed.filled()));
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_have_exactly_n_points_and_the_stated_radius() {
        for kind in [Layout::Uniform, Layout::Dambreak] {
            for n in [1, 7, 1000, 12_345] {
                let (x, y, r) = layout(kind, n);
                assert_eq!((x.len(), y.len()), (n, n), "{kind:?} {n}");
                assert!((r - 2.6 * SPACING).abs() < 1e-15);
            }
        }
        // The dam break is a column plus a long bed jet: its box is far wider than the uniform one's.
        let (xu, _, _) = layout(Layout::Uniform, 10_000);
        let (xd, yd, _) = layout(Layout::Dambreak, 10_000);
        let width = |x: &[f64]| x.iter().cloned().fold(f64::MIN, f64::max);
        assert!(width(&xd) > 2.0 * width(&xu));
        let low = yd.iter().filter(|&&y| y < 10.0 * SPACING).count();
        assert!(low > 10_000 / 6, "jet along the bed: {low}");
    }

    #[test]
    fn measure_counts_the_pairs_of_the_oracle_and_rejects_unknown_names() {
        let a = measure("cell-list", "dambreak", 3000, 1).unwrap();
        let b = measure("brute-force", "dambreak", 3000, 1).unwrap();
        assert_eq!(a.pairs, b.pairs);
        // About π·2.6² ≈ 21 neighbours inside the lattice, fewer at its edges.
        let per = a.pairs as f64 / a.n as f64;
        assert!((12.0..22.0).contains(&per), "{per}");
        assert!(a.seconds_per_search > 0.0);
        assert!(measure("mihai", "uniform", 100, 1)
            .unwrap_err()
            .contains("cell-list"));
        assert!(measure("tree", "sloshing", 100, 1)
            .unwrap_err()
            .contains("dambreak"));
    }

    #[test]
    fn loglog_slope_recovers_a_power_law() {
        let pts: Vec<(f64, f64)> = [1e4f64, 1e5, 1e6]
            .iter()
            .map(|&n| (n, 3e-9 * n * n.sqrt()))
            .collect();
        assert!((loglog_slope(&pts).unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(loglog_slope(&pts[..1]), None);
    }

    #[test]
    fn chart_svg_has_text_and_one_curve_per_method() {
        let pt = |n: usize, t: f64| NnpsResult {
            method: "m".into(),
            n,
            layout: "uniform".into(),
            seconds_per_search: t,
            pairs: 0,
        };
        let curves: Vec<Curve> = ["alpha-method", "beta-method"]
            .iter()
            .map(|m| Curve {
                method: m.to_string(),
                points: vec![pt(1000, 1e-4), pt(1_000_000, 0.1)],
                slope_10k_1m: Some(1.0),
                seconds_at_205k: None,
            })
            .collect();
        let dir = std::env::temp_dir().join(format!("sphflume-chart-{}", std::process::id()));
        let path = dir.join("c.svg");
        write_chart(&curves, 2, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert!(svg.contains("<text"), "no text elements");
        assert!(svg.contains("alpha-method (slope 1.00)") && svg.contains("beta-method"));
        assert!(svg.contains("seconds per search"));
        assert!(svg.matches("<polyline").count() >= 2);
    }
}
