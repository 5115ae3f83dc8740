//! Run-up: where the water's edge is on the beach (or on the right wall without one), by a shoreline rule.
//! Pure functions of the fluid particles' positions and volumes, so that a constructed particle set tests them.

use serde::Serialize;

/// How a `runup` probe finds the shoreline. A laboratory measures run-up with a wire stretched along the slope a
/// little above it (or by eye against a scale): the wire reads the water's edge where the layer first covers it,
/// so a film thinner than the wire's height is not run-up. A particle method represents any layer thinner than
/// its spacing dx by one particle; counting that particle as the shoreline lets a tongue one particle thick set the
/// run-up, at every resolution, which no gauge would see.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "shoreline", rename_all = "snake_case")]
pub enum Shoreline {
    /// What a run-up wire at height `min_depth_m` above the slope reads (the default): the highest point along
    /// the beach under which the fluid layer, measured normal to the beach, is at least `min_depth_m` deep. The
    /// layer's depth at a point s along the beach is the fluid's volume per length there, smoothed along the
    /// beach: `Σ_j V_j W₁(s − s_j)`, V_j = m/ρ_j, s_j the particle's place along the beach (whatever its height
    /// above it), W₁ the one-dimensional cubic spline of smoothing length h. The shoreline is the particle
    /// furthest up the beach at which that depth is reached, plus dx/2 along the beach (the particle's edge);
    /// its height is read on the wire, `min_depth_m` above the surface (`min_depth_m cos β` above the foot), as
    /// a wire calibrated in still water reads the still level where the still surface crosses it. At rest the
    /// probe then reads the still level less the depth the particles miss next to a sloping wall (the lattice
    /// leaves out fluid within dx/2 of the beach: about dx/2 of depth, so −dx/2 … −dx of height on a gentle
    /// slope, vanishing as dx does). At a layer's blunt end the smoothed depth is half the layer's, so a
    /// layer between one and two times `min_depth_m` deep is cut back by up to 2h.
    MinDepth {
        /// Depth (m). Default [`Shoreline::DEFAULT_MIN_DEPTH_M`].
        min_depth_m: f64,
    },
    /// The highest fluid particle within 2h of the beach (or the right wall), plus dx/2: its height, not its
    /// foot on the beach, so a sheet one particle thick counts, lifted by its distance from the surface. The
    /// probe's only rule before 2026-12-24; the vertical-wall run-up against Su & Mirie (1980) uses it, since
    /// their run-up is the crest's height at the wall.
    HighestParticle,
}

impl Shoreline {
    /// 0.01 m: a wire mounted about a centimetre above the slope (its supports keep it off the surface), and two
    /// particle spacings at the breaking beach's dx = 0.005 m, so that a layer must be resolved by more than one
    /// particle to count. A physical length, not a multiple of dx, so that a convergence series measures one
    /// thing at every resolution.
    pub const DEFAULT_MIN_DEPTH_M: f64 = 0.01;
}

impl Default for Shoreline {
    fn default() -> Self {
        Shoreline::MinDepth {
            min_depth_m: Self::DEFAULT_MIN_DEPTH_M,
        }
    }
}

/// The line the run-up is read along: a point on the surface where s = 0 (the beach's toe, or the right wall's
/// foot), its unit tangent up the surface, and its unit normal into the water.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunupLine {
    pub origin: [f64; 2],
    pub tangent: [f64; 2],
    pub normal: [f64; 2],
}

impl RunupLine {
    /// A plane beach rising from `x_toe_m` at slope `tan_beta`.
    pub fn beach(x_toe_m: f64, tan_beta: f64) -> Self {
        let c = 1.0 / (1.0 + tan_beta * tan_beta).sqrt();
        let s = tan_beta * c;
        RunupLine {
            origin: [x_toe_m, 0.0],
            tangent: [c, s],
            normal: [-s, c],
        }
    }
    /// The right wall at x = `length_m`.
    pub fn right_wall(length_m: f64) -> Self {
        RunupLine {
            origin: [length_m, 0.0],
            tangent: [0.0, 1.0],
            normal: [-1.0, 0.0],
        }
    }
    /// (along, normal) coordinates of a point.
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.origin[0], y - self.origin[1]);
        (
            dx * self.tangent[0] + dy * self.tangent[1],
            dx * self.normal[0] + dy * self.normal[1],
        )
    }
}

/// Height (m, above the bed y = 0) of the shoreline on `line` by `rule`, from fluid particles `(x, y, volume)`,
/// spacing `dx` and smoothing length `h`; `None` when no fluid is on the line (a dry beach).
pub fn shoreline_height(
    rule: Shoreline,
    line: &RunupLine,
    fluid: impl Iterator<Item = (f64, f64, f64)>,
    dx: f64,
    h: f64,
) -> Option<f64> {
    let band = 2.0 * h;
    match rule {
        Shoreline::HighestParticle => fluid
            .filter(|&(x, y, _)| {
                let (s, n) = line.local(x, y);
                s >= 0.0 && n < band
            })
            .map(|(_, y, _)| y + 0.5 * dx)
            .reduce(f64::max),
        Shoreline::MinDepth { min_depth_m } => {
            // (s, volume) up the line, in a fixed order whatever order the particles come in.
            let mut along: Vec<(f64, f64)> = fluid
                .filter_map(|(x, y, v)| {
                    let (s, n) = line.local(x, y);
                    (s >= -band && n > -dx).then_some((s, v))
                })
                .collect();
            along.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            // The depth at each particle on the beach, over its neighbours along the line within 2h (two
            // pointers over the sorted list; each sum in list order).
            let (mut top, mut lo, mut hi) = (None, 0, 0);
            for k in 0..along.len() {
                let s = along[k].0;
                while along[lo].0 <= s - band {
                    lo += 1;
                }
                while hi < along.len() && along[hi].0 < s + band {
                    hi += 1;
                }
                let depth: f64 = along[lo..hi]
                    .iter()
                    .map(|&(sj, v)| v * cubic_spline_1d(s - sj, h))
                    .sum();
                if s >= 0.0 && depth >= min_depth_m {
                    top = Some(s);
                }
            }
            // Read where the wire is, `min_depth_m` off the surface: a wire is calibrated in still water, so that
            // where the still surface crosses it reads the still level.
            top.map(|s| {
                let edge = s + 0.5 * dx;
                line.origin[1] + edge * line.tangent[1] + min_depth_m * line.normal[1]
            })
        }
    }
}

/// The one-dimensional cubic spline (Monaghan 1992), normalised to ∫ W dr = 1, support 2h.
fn cubic_spline_1d(r: f64, h: f64) -> f64 {
    let q = r.abs() / h;
    let w = if q < 1.0 {
        1.0 - 1.5 * q * q + 0.75 * q * q * q
    } else if q < 2.0 {
        0.25 * (2.0 - q).powi(3)
    } else {
        0.0
    };
    w * 2.0 / (3.0 * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DX: f64 = 0.005;
    const H: f64 = 1.2 * DX;
    const SLOPE: f64 = 1.0 / 19.85;

    /// `rows` lines of particles parallel to the beach from s = 0 to `s_end`, the first dx/2 off the surface.
    fn layer(line: &RunupLine, s_end: f64, rows: usize) -> Vec<(f64, f64, f64)> {
        let mut ps = vec![];
        let n = (s_end / DX).round() as usize;
        for r in 0..rows {
            for k in 0..n {
                let (s, d) = ((k as f64 + 0.5) * DX, (r as f64 + 0.5) * DX);
                let x = line.origin[0] + s * line.tangent[0] + d * line.normal[0];
                let y = line.origin[1] + s * line.tangent[1] + d * line.normal[1];
                ps.push((x, y, DX * DX));
            }
        }
        ps
    }

    fn height(rule: Shoreline, line: &RunupLine, ps: &[(f64, f64, f64)]) -> Option<f64> {
        shoreline_height(rule, line, ps.iter().copied(), DX, H)
    }

    #[test]
    fn a_sheet_one_particle_thick_is_not_a_shoreline_under_the_default_min_depth() {
        let line = RunupLine::beach(2.0, SLOPE);
        // A thick layer (6 rows, 0.03 m) up to s = 1 m, then a sheet one particle thick on to s = 2 m.
        let mut ps = layer(&line, 1.0, 6);
        ps.extend(
            layer(&line, 2.0, 1)
                .into_iter()
                .filter(|&(x, y, _)| line.local(x, y).0 > 1.0),
        );
        let thick_edge = line.tangent[1] + 0.01 * line.normal[1];
        let r = height(Shoreline::default(), &line, &ps).unwrap();
        // The shoreline is where the thick layer ends, give or take the 2h window it fills into the sheet.
        assert!(
            (r - thick_edge).abs() < 2.0 * H * line.tangent[1] + 1e-12,
            "min-depth shoreline {r} m, thick layer's edge {thick_edge} m"
        );
        // The old rule follows the sheet to its end, 1 m further up the beach (less the wire's lift, 0.2 m of it).
        let old = height(Shoreline::HighestParticle, &line, &ps).unwrap();
        assert!(
            old > thick_edge + 0.8 * line.tangent[1],
            "highest particle {old} m"
        );
    }

    #[test]
    fn a_thick_layer_is_a_shoreline_and_its_edge_is_on_the_beach() {
        let line = RunupLine::beach(2.0, SLOPE);
        // Four rows, 0.02 m: twice the default depth, so the smoothed depth reaches it at the layer's end.
        let ps = layer(&line, 1.5, 4);
        let r = height(Shoreline::default(), &line, &ps).unwrap();
        // The last column's edge, s = 1.5 m, read on the wire 0.01 m above the surface (not at the top of the layer).
        let wire = 1.5 * line.tangent[1] + 0.01 * line.normal[1];
        assert!((r - wire).abs() < 1e-9, "{r} against {wire}");
        // Three rows, 0.015 m: the blunt end is cut back, by no more than 2h.
        let r3 = height(Shoreline::default(), &line, &layer(&line, 1.5, 3)).unwrap();
        assert!(r3 <= r && r3 > r - 2.0 * H * line.tangent[1], "{r3}");
        // A wire higher than the layer sees nothing.
        let deep = Shoreline::MinDepth { min_depth_m: 0.025 };
        assert_eq!(height(deep, &line, &ps), None);
    }

    #[test]
    fn the_shoreline_does_not_depend_on_the_particles_order_and_a_dry_line_has_none() {
        let line = RunupLine::right_wall(1.0);
        let mut ps = layer(&line, 0.3, 6);
        let a = height(Shoreline::default(), &line, &ps);
        ps.reverse();
        assert_eq!(a, height(Shoreline::default(), &line, &ps));
        assert!((a.unwrap() - 0.3).abs() < 1e-9);
        assert_eq!(height(Shoreline::default(), &line, &[]), None);
    }
}
