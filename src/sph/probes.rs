//! Probes: what a flume reports. Each reads the current state only; none changes it. What each kind is to the
//! outside (name, unit, group, location, description) is declared here once, for every adapter.

use super::flume::Flume;
use super::params::WallId;
use super::runup::{shoreline_height, RunupLine, Shoreline};
use serde::Serialize;

/// What a probe measures.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ProbeKind {
    /// Surge front (m): x of the leading fluid particle within 2h of the bed, from the back (left) wall, plus
    /// dx/2 so that it is the fluid's edge (the column's width at t = 0). 0 when no fluid is near the bed.
    SurgeFront,
    /// Column height (m) at the back wall: y of the highest fluid particle within 2h of the left wall, plus dx/2;
    /// 0 when none is there.
    ColumnHeight,
    /// Pressure (Pa) at a point: Shepard interpolation of fluid pressures within 2h, each carried to the point
    /// hydrostatically, `p_b + ρ_b g·(r − r_b)` (after Adami et al. 2012), so a point on a wall reads the wall
    /// pressure and not that of the fluid half a support away. 0 when no fluid is within reach. With
    /// `diameter_m > 0` the sensor has a face: the mean of the point pressure over the face, a segment along the
    /// wall the point is on (`face`), by the midpoint rule at no more than dx/4 apart.
    Pressure {
        x_m: f64,
        y_m: f64,
        diameter_m: f64,
        /// Unit vector along the face (the wall's tangent); unused for a point sensor.
        face: [f64; 2],
        /// How the pressure is estimated.
        estimator: PressureEstimator,
    },
    /// Normal force of the fluid on a wall (N per metre of flume width), positive pushing into the wall: the sum
    /// of every fluid–wall pair force (pressure, viscosity, repulsion) on that wall's boundary particles.
    WallForce { wall: WallId },
    /// Free-surface elevation η (m) above the still level at abscissa `x_m`: the highest point on the vertical
    /// line where the kernel-interpolated fluid fraction `Σ_b (m/ρ_b) W(r − r_b)` is ≥ 0.5 (found by marching down
    /// in steps of h, then bisection to 1e-3 dx), minus the still level. A dry line reads the bed, −d. Keep gauges
    /// more than 2h from walls, where the fraction is truncated.
    SurfaceElevation { x_m: f64 },
    /// Force of the fluid on the paddle (N per metre of width), positive pushing it back: the wall force of its
    /// particles.
    PaddleForce,
    /// Run-up (m): the height above the still level of the shoreline on the beach (or on the right wall without
    /// a beach), found by `shoreline` (see [`Shoreline`]); −d (the bed) when no water is there.
    Runup { shoreline: Shoreline },
}

/// How a probe turns the flow into one number at a reporting time t. A laboratory sensor reports what it
/// integrated over its sampling interval, not the flow at an instant: in weakly-compressible SPH the loads carry
/// acoustic oscillations of a few steps' period, which values read at instants alias onto the output rate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
#[serde(tag = "sampling", rename_all = "snake_case")]
pub enum Sampling {
    /// The value at t (the kinematic probes; a load probe when asked for).
    #[default]
    Instant,
    /// The time mean over the sampling interval before t, `(1/T) ∫_{t−T}^{t} v dt` (over `[0, t]` while t < T),
    /// with v evaluated after every step and integrated by the trapezoidal rule. The load probes' default, with
    /// T the scene's output interval, so each row of `series.csv` is the mean over the interval it closes.
    Mean { interval_s: f64 },
    /// The time integral from the start, `∫_0^t v dt` (trapezoidal over the steps): the impulse of a force
    /// (N·s/m) or the pressure impulse (Pa·s), which engineers compare when peaks scatter.
    Impulse,
}

/// How a `pressure` probe estimates the pressure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
#[serde(tag = "estimator", rename_all = "snake_case")]
pub enum PressureEstimator {
    /// Shepard interpolation of the fluid's pressure carried hydrostatically to the point (see
    /// [`ProbeKind::Pressure`]).
    #[default]
    Shepard,
    /// What the wall feels: the normal force of the fluid on the wall's boundary particles whose place along the
    /// wall lies within the face (`diameter_m`, at least dx), divided by the face's width. A transducer measures
    /// the force on its membrane; near an impact the fluid's pressure has a steep gradient normal to the wall that
    /// an interpolation over the fluid half a support away misses (the "corrected wall pressure" of the issue).
    WallForce { wall: WallId },
}

/// The unit of an output, SI (forces per metre of flume width in 2D): its symbol, as the wire, `summary.json` and
/// the FMU write it, and its base-unit exponents for an FMU's unit definitions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Unit {
    Metre,
    MetrePerSecond,
    Second,
    Pascal,
    NewtonPerMetre,
    /// A pressure impulse.
    PascalSecond,
    /// A force impulse per metre of width.
    NewtonSecondPerMetre,
}

impl Unit {
    pub fn symbol(self) -> &'static str {
        self.meta().0
    }
    /// Exponents of kg, m and s.
    pub fn si_exponents(self) -> [i32; 3] {
        self.meta().1
    }
    fn meta(self) -> (&'static str, [i32; 3]) {
        match self {
            Unit::Metre => ("m", [0, 1, 0]),
            Unit::MetrePerSecond => ("m/s", [0, 1, -1]),
            Unit::Second => ("s", [0, 0, 1]),
            Unit::Pascal => ("Pa", [1, -1, -2]),
            Unit::NewtonPerMetre => ("N/m", [1, 0, -2]),
            Unit::PascalSecond => ("Pa.s", [1, -1, -1]),
            Unit::NewtonSecondPerMetre => ("N.s/m", [1, 0, -1]),
        }
    }
    /// The unit of this quantity's time integral, for the loads; `None` for another.
    pub fn times_second(self) -> Option<Unit> {
        match self {
            Unit::Pascal => Some(Unit::PascalSecond),
            Unit::NewtonPerMetre => Some(Unit::NewtonSecondPerMetre),
            _ => None,
        }
    }
}

/// Which of the two output families a probe is in: what the water does (its levels and positions) or what it does
/// to the tank (pressures and forces). Adapters group by it, never by kind (the bus's and a recording's `gauges`
/// message carries [`ProbeGroup::Water`], `wall/loads` [`ProbeGroup::Loads`]), so every probe goes out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ProbeGroup {
    Water,
    Loads,
}

/// What each kind is, declared once: everything an adapter says about a probe (name, unit, group, where it
/// measures, description) comes from these matches, so a new kind is added here and in the scene's `ProbeSpec`,
/// nowhere else.
impl ProbeKind {
    /// The kind's name, as a scene's `[[probes]] kind` writes it.
    pub fn name(&self) -> &'static str {
        self.meta().0
    }
    pub fn unit(&self) -> Unit {
        self.meta().1
    }
    pub fn group(&self) -> ProbeGroup {
        self.meta().2
    }
    fn meta(&self) -> (&'static str, Unit, ProbeGroup) {
        use ProbeGroup::*;
        use Unit::*;
        match self {
            ProbeKind::SurgeFront => ("surge_front", Metre, Water),
            ProbeKind::ColumnHeight => ("column_height", Metre, Water),
            ProbeKind::Pressure { .. } => ("pressure", Pascal, Loads),
            ProbeKind::WallForce { .. } => ("wall_force", NewtonPerMetre, Loads),
            ProbeKind::SurfaceElevation { .. } => ("surface_elevation", Metre, Water),
            ProbeKind::PaddleForce => ("paddle_force", NewtonPerMetre, Loads),
            ProbeKind::Runup { .. } => ("runup", Metre, Water),
        }
    }

    /// A reference point for listings: the measuring point, the line it reads along (the bed, y = 0; the back
    /// wall, x = 0), or nothing.
    pub fn location(&self) -> (Option<f64>, Option<f64>) {
        match *self {
            ProbeKind::Pressure { x_m, y_m, .. } => (Some(x_m), Some(y_m)),
            ProbeKind::SurgeFront => (None, Some(0.0)),
            ProbeKind::ColumnHeight => (Some(0.0), None),
            ProbeKind::WallForce { .. } | ProbeKind::PaddleForce | ProbeKind::Runup { .. } => {
                (None, None)
            }
            ProbeKind::SurfaceElevation { x_m } => (Some(x_m), None),
        }
    }

    /// The wall a force probe reads.
    pub fn wall(&self) -> Option<WallId> {
        match *self {
            ProbeKind::WallForce { wall } => Some(wall),
            ProbeKind::PaddleForce => Some(WallId::Paddle),
            ProbeKind::SurgeFront
            | ProbeKind::ColumnHeight
            | ProbeKind::Pressure { .. }
            | ProbeKind::SurfaceElevation { .. }
            | ProbeKind::Runup { .. } => None,
        }
    }

    /// One line for a reader (the FMU's variable descriptions), without the unit.
    pub fn description(&self) -> String {
        match *self {
            ProbeKind::SurfaceElevation { x_m } => format!(
                "Free-surface elevation above the still level at x = {x_m} m (from the back wall)"
            ),
            ProbeKind::Pressure { x_m, y_m, .. } => {
                format!("Pressure at (x, y) = ({x_m}, {y_m}) m")
            }
            ProbeKind::WallForce { wall } => format!(
                "Normal force on the {} wall per metre of width, positive into the wall",
                wall.name()
            ),
            ProbeKind::PaddleForce => {
                "Force of the fluid on the paddle per metre of width, positive pushing it back"
                    .into()
            }
            ProbeKind::Runup { shoreline } => match shoreline {
                Shoreline::MinDepth { min_depth_m } => format!(
                    "Run-up: the shoreline on the beach or far wall, where the water is {min_depth_m} m deep, above the still level"
                ),
                Shoreline::HighestParticle => {
                    "Run-up: highest water on the beach or far wall above the still level".into()
                }
            },
            ProbeKind::SurgeFront => "Surge front from the back wall".into(),
            ProbeKind::ColumnHeight => "Fluid column height at the back wall".into(),
        }
    }
}

/// A named probe.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Probe {
    pub name: String,
    #[serde(flatten)]
    pub kind: ProbeKind,
    #[serde(flatten)]
    pub sampling: Sampling,
}

impl Probe {
    /// See [`ProbeKind::location`].
    pub fn location(&self) -> (Option<f64>, Option<f64>) {
        self.kind.location()
    }
    /// The unit of the value: the kind's, times seconds for an impulse (only the loads sample so).
    pub fn unit(&self) -> Unit {
        let u = self.kind.unit();
        match self.sampling {
            Sampling::Impulse => u.times_second().unwrap_or(u),
            Sampling::Instant | Sampling::Mean { .. } => u,
        }
    }
    /// The kind's description with how the probe samples.
    pub fn description(&self) -> String {
        let what = self.kind.description();
        match self.sampling {
            Sampling::Instant => what,
            Sampling::Mean { interval_s } => {
                format!("{what}: the mean over the last {interval_s} s")
            }
            Sampling::Impulse => format!("{what}: its time integral from t = 0"),
        }
    }
    /// `instant`, `mean` or `impulse`.
    pub fn sampling_name(&self) -> &'static str {
        match self.sampling {
            Sampling::Instant => "instant",
            Sampling::Mean { .. } => "mean",
            Sampling::Impulse => "impulse",
        }
    }
    pub fn kind_name(&self) -> &'static str {
        self.kind.name()
    }
}

/// The probes' values at one time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observation {
    pub t_s: f64,
    pub values: Vec<f64>,
}

impl Flume {
    /// Evaluate every probe now: the instant value, or, for a probe that samples over time, what the flume's
    /// sensors integrated (see [`Sampling`]). A sampling probe the flume was not made with
    /// ([`Flume::with_sensors`]) reads its instant value.
    pub fn observe(&self, probes: &[Probe]) -> Observation {
        Observation {
            t_s: self.time(),
            values: probes
                .iter()
                .map(|p| self.sensed(p).unwrap_or_else(|| self.measure(&p.kind)))
                .collect(),
        }
    }

    /// Evaluate one probe now.
    pub fn measure(&self, kind: &ProbeKind) -> f64 {
        let ps = self.particles();
        let fluid = ps.n_boundary..ps.len();
        let (dx, h) = (self.params().dx_m, self.params().h_m);
        let band = 2.0 * h;
        match *kind {
            ProbeKind::SurgeFront => fluid
                .filter(|&i| ps.y[i] < band)
                .map(|i| ps.x[i] + 0.5 * dx)
                .fold(0.0, f64::max),
            ProbeKind::ColumnHeight => fluid
                .filter(|&i| ps.x[i] < band)
                .map(|i| ps.y[i] + 0.5 * dx)
                .fold(0.0, f64::max),
            ProbeKind::Pressure {
                x_m,
                y_m,
                diameter_m,
                face,
                estimator: PressureEstimator::Shepard,
            } => self.sensor_pressure(x_m, y_m, diameter_m, face),
            ProbeKind::Pressure {
                x_m,
                y_m,
                diameter_m,
                estimator: PressureEstimator::WallForce { wall },
                ..
            } => {
                let d = diameter_m.max(self.params().dx_m);
                let along = |i: usize| match wall {
                    WallId::Bed => ps.x[i] - x_m,
                    _ => ps.y[i] - y_m,
                };
                self.wall_force_where(wall, |b| (-0.5 * d..0.5 * d).contains(&along(b))) / d
            }
            ProbeKind::WallForce { wall } => self.wall_force(wall),
            ProbeKind::PaddleForce => self.wall_force(WallId::Paddle),
            ProbeKind::Runup { shoreline } => {
                let tank = &self.geometry().tank;
                let line = match &tank.beach {
                    Some(b) => RunupLine::beach(b.x_toe_m, b.tan_beta),
                    None => RunupLine::right_wall(tank.length_m),
                };
                let m = self.params().particle_mass();
                let points = fluid.map(|i| (ps.x[i], ps.y[i], m / ps.rho[i]));
                // With no water on the line (a dry beach), the run-up reads the bed at the toe: −d.
                shoreline_height(shoreline, &line, points, dx, h).unwrap_or(0.0)
                    - self.geometry().still_level_m()
            }
            ProbeKind::SurfaceElevation { x_m } => {
                self.surface_at(x_m) - self.geometry().still_level_m()
            }
        }
    }

    /// Kernel-interpolated fluid fraction at a point.
    fn fluid_fraction(&self, px: f64, py: f64) -> f64 {
        let ps = self.particles();
        let nb = ps.n_boundary;
        let k = self.model().kernel();
        let r2max = k.support() * k.support();
        let m = self.params().particle_mass();
        let mut phi = 0.0;
        self.cells().for_each_candidate(px, py, |j| {
            if j >= nb {
                let (dx, dy) = (px - ps.x[j], py - ps.y[j]);
                let r2 = dx * dx + dy * dy;
                if r2 < r2max {
                    phi += k.w(r2.sqrt()) * m / ps.rho[j];
                }
            }
        });
        phi
    }

    /// Height of the free surface above the bed at `x` (see [`ProbeKind::SurfaceElevation`]).
    fn surface_at(&self, x: f64) -> f64 {
        let h = self.params().h_m;
        let mut y = self.geometry().tank.height_m;
        while y > 0.0 && self.fluid_fraction(x, y) < 0.5 {
            y -= h;
        }
        if y <= 0.0 {
            return 0.0;
        }
        // φ(y) ≥ 0.5 > φ(y + h): bisect.
        let (mut lo, mut hi) = (y, y + h);
        while hi - lo > 1e-3 * self.params().dx_m {
            let mid = 0.5 * (lo + hi);
            if self.fluid_fraction(x, mid) >= 0.5 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// A pressure sensor's reading now: the point's, or the mean over its face.
    fn sensor_pressure(&self, x: f64, y: f64, diameter_m: f64, face: [f64; 2]) -> f64 {
        if diameter_m <= 0.0 {
            return self.pressure_at(x, y);
        }
        let n = (diameter_m / (0.25 * self.params().dx_m)).ceil().max(1.0) as usize;
        let sum: f64 = (0..n)
            .map(|k| {
                let s = diameter_m * ((k as f64 + 0.5) / n as f64 - 0.5);
                self.pressure_at(x + s * face[0], y + s * face[1])
            })
            .sum();
        sum / n as f64
    }

    fn pressure_at(&self, px: f64, py: f64) -> f64 {
        let ps = self.particles();
        let nb = ps.n_boundary;
        let k = self.model().kernel();
        let r2max = k.support() * k.support();
        let [gx, gy] = self.params().gravity_m_s2;
        let m = self.params().particle_mass();
        let (mut num, mut den) = (0.0, 0.0);
        // The cell list was built with a radius above 2h + the particles' travel since, so its 3×3 cells hold
        // every fluid particle now within 2h of the point. Candidates come in cell order: a fixed sum order.
        self.cells().for_each_candidate(px, py, |j| {
            if j < nb {
                return;
            }
            let (dx, dy) = (px - ps.x[j], py - ps.y[j]);
            let r2 = dx * dx + dy * dy;
            if r2 < r2max {
                let wv = k.w(r2.sqrt()) * m / ps.rho[j];
                num += wv * (ps.p[j] + ps.rho[j] * (gx * dx + gy * dy));
                den += wv;
            }
        });
        if den > 0.0 {
            num / den
        } else {
            0.0
        }
    }

    fn wall_force(&self, wall: WallId) -> f64 {
        self.wall_force_where(wall, |_| true)
    }

    /// The normal force of the fluid on the boundary particles `b` of `wall` for which `keep(b)`.
    fn wall_force_where(&self, wall: WallId, keep: impl Fn(usize) -> bool) -> f64 {
        let ps = self.particles();
        let nb = ps.n_boundary;
        let m = self.params().particle_mass();
        // The pair loop's view of the current state, made for the pairs needed only (sensors read it every step).
        let st = |i: usize| self.pair_state(i);
        let (mut fx, mut fy) = (0.0, 0.0);
        for b in (0..nb).filter(|&b| ps.boundary_wall[b] == wall && keep(b)) {
            let sb = st(b);
            for &a in self.neighbours().row(b) {
                let a = a as usize;
                if a < nb {
                    continue;
                }
                let t = self.model().fluid_pair(&st(a), &sb, b, nb);
                // The wall feels the opposite of what fluid particle a feels from b.
                fx -= m * t.ax;
                fy -= m * t.ay;
            }
        }
        let n = wall.outward_normal();
        fx * n[0] + fy * n[1]
    }
}
