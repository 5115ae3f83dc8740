//! The seed's validation cases as functions of a scene: each runs the flume and measures what its validation
//! test asserts, against `shared/reference/`. The tests in `tests/validation.rs` and the speed–accuracy sweeps
//! call the same functions, so a sweep's error is the test's metric.

pub mod analysis;

use crate::scene::Scene;
use crate::sph::paddle::dispersion_k;
use crate::sph::{Flume, ProbeKind, SimError};
use analysis::*;
use std::path::{Path, PathBuf};

const G: f64 = 9.81;

/// Why a case could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error("{path}: {source} (the reference data live in ../shared/reference)")]
    Reference {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{0}")]
    Setup(String),
}

/// Read a reference file under `reference_dir`.
pub fn reference(reference_dir: &Path, rel: &str) -> Result<String, CaseError> {
    let path = reference_dir.join(rel);
    std::fs::read_to_string(&path).map_err(|source| CaseError::Reference { path, source })
}

/// Every probe sampled every `dt_out` to `t_end`: times, one column per probe, and the steps taken.
pub fn sample(
    scene: &Scene,
    dt_out: f64,
    t_end: f64,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, u64), SimError> {
    sample_with(scene, dt_out, t_end, |_| {})
}

/// [`sample`], handing the flume to `at_sample` after each sample, for measures that no probe kind makes.
pub fn sample_with(
    scene: &Scene,
    dt_out: f64,
    t_end: f64,
    mut at_sample: impl FnMut(&Flume),
) -> Result<(Vec<f64>, Vec<Vec<f64>>, u64), SimError> {
    let mut flume = scene.flume();
    let mut t = vec![];
    let mut cols = vec![vec![]; scene.probes.len()];
    let n = (t_end / dt_out).round() as usize;
    for k in 0..=n {
        flume.advance_to((k as f64 * dt_out).min(t_end))?;
        let o = flume.observe(&scene.probes);
        t.push(o.t_s);
        for (c, v) in cols.iter_mut().zip(o.values) {
            c.push(v);
        }
        at_sample(&flume);
    }
    Ok((t, cols, flume.stats().steps))
}

/// `(T, Z)` points of a Martin & Moyce table. The n² = 1 file lists up to three transcriptions of T per Z:
/// their mean is used, as its header says.
pub fn martin_moyce(text: &str, t_first: bool) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .filter_map(|l| {
            let v: Vec<Option<f64>> = l.split(',').map(|s| s.trim().parse().ok()).collect();
            if t_first {
                Some((v.first().copied()??, v.get(1).copied()??))
            } else {
                let ts: Vec<f64> = v.get(1..)?.iter().flatten().copied().collect();
                (!ts.is_empty()).then(|| {
                    (
                        ts.iter().sum::<f64>() / ts.len() as f64,
                        v[0].unwrap_or(f64::NAN),
                    )
                })
            }
        })
        .collect()
}

/// The dam break's surge front against Martin & Moyce (1952).
#[derive(Clone, Debug)]
pub struct DamBreak {
    /// n² (column height over width).
    pub n2: f64,
    /// Best gate shift ΔT, RMS error there, and unshifted.
    pub shift: f64,
    pub error: f64,
    pub unshifted: f64,
    /// Time steps the run took (the sweep's cost column beside wall time).
    pub steps: u64,
}

/// Run a dam-break scene (column of width a, height n² a) and compare its surge front with Martin & Moyce:
/// `n² = 1` reads `martin_moyce_1952_n1_front.csv`, `n² = 2` Table 2.
pub fn dam_break(scene: &Scene, reference_dir: &Path) -> Result<DamBreak, CaseError> {
    dam_break_sampled(scene, reference_dir, None)
}

/// [`dam_break`] with the front sampled every `dt_out_s` seconds (default: every 0.02 in T). Each sample is a
/// landing point of the step, so a coarser one lets a fixed step run unclipped (the stability map's).
pub fn dam_break_sampled(
    scene: &Scene,
    reference_dir: &Path,
    dt_out_s: Option<f64>,
) -> Result<DamBreak, CaseError> {
    let block = scene
        .geometry
        .fluid
        .first()
        .ok_or_else(|| CaseError::Setup("no fluid block".into()))?;
    let a = block.width_m;
    let n2 = (block.height_m / a).round();
    let (file, t_first) = match n2 as i64 {
        1 => ("dam_break/martin_moyce_1952_n1_front.csv", false),
        2 => ("dam_break/martin_moyce_1952_n2_front.csv", true),
        _ => {
            return Err(CaseError::Setup(format!(
                "Martin & Moyce have n² = 1 and 2; this column has n² = {:.2}",
                block.height_m / a
            )))
        }
    };
    let exp = martin_moyce(&reference(reference_dir, file)?, t_first);
    let t_scale = (n2 * G / a).sqrt();
    let mut flume = scene.flume();
    let mut sim = vec![];
    let dt_out = dt_out_s.unwrap_or(0.02 / t_scale);
    let mut k = 0;
    while (k as f64) * dt_out * t_scale <= 3.4 {
        flume.advance_to(k as f64 * dt_out)?;
        sim.push((
            flume.time() * t_scale,
            flume.measure(&ProbeKind::SurgeFront) / a,
        ));
        k += 1;
    }
    let (shift, error, unshifted) = best_gate_shift(&sim, &exp);
    Ok(DamBreak {
        n2,
        shift,
        error,
        unshifted,
        steps: flume.stats().steps,
    })
}

/// The solitary wave's figures.
#[derive(Clone, Debug)]
pub struct Solitary {
    pub celerity_m_s: f64,
    pub celerity_theory_m_s: f64,
    /// Relative celerity error.
    pub celerity_error: f64,
    /// Crest elevation at the three gauges (m).
    pub crests_m: [f64; 3],
    /// Height loss between the first and last gauge (relative).
    pub height_loss: f64,
    /// RMS of the profile at `profile_time_s` against Boussinesq, relative to H, over |x − x_c| < 2/k.
    pub profile_rms: f64,
    /// Simulated crest position minus theory's at `profile_time_s` (m).
    pub crest_offset_m: f64,
    pub profile_time_s: f64,
    pub steps: u64,
}

/// A Goring solitary wave of height H in depth d (from the scene's paddle motion and still level) with its
/// first three probes as gauges (the first and third 2 m apart, as the seed's): crest celerity between the first
/// and third against √(g(d + H)); height loss between them; the profile at `profile_time_s` against
/// `H sech²(k(x − x_c))` with x_c taken from the simulation (the comparison is of shape; the crest's offset
/// from theory is reported separately). Runs until the crest has passed the third gauge.
pub fn solitary(scene: &Scene, profile_time_s: f64) -> Result<Solitary, CaseError> {
    let (h, d) = match scene.paddle_motion {
        crate::sph::PaddleMotion::SolitaryGoring1978 {
            wave_height_m,
            depth_m,
        } => (
            wave_height_m,
            depth_m.unwrap_or(scene.geometry.still_level_m()),
        ),
        _ => {
            return Err(CaseError::Setup(
                "the paddle must make a solitary wave".into(),
            ))
        }
    };
    if scene.probes.len() < 3 {
        return Err(CaseError::Setup(
            "three surface-elevation gauges are needed".into(),
        ));
    }
    let x_paddle = scene
        .geometry
        .tank
        .paddle
        .as_ref()
        .map_or(0.0, |p| p.x_rest_m);
    let gauges: Vec<f64> = scene.probes[..3]
        .iter()
        .map(|p| p.location().0.unwrap_or(0.0))
        .collect();
    let k = (3.0 * h / (4.0 * d * d * d)).sqrt();
    let c_theory = (G * (d + h)).sqrt();
    let lead = 3.8 / (k * c_theory);
    let t_end =
        (lead + (gauges[2] - x_paddle) / c_theory + 3.0 / (k * c_theory)).max(profile_time_s);
    let xs: Vec<f64> = (0..)
        .map(|i| x_paddle + 0.5 + 0.5 * scene.params.dx_m * i as f64)
        .take_while(|&x| x < scene.geometry.tank.length_m - 0.1)
        .collect();
    let mut flume = scene.flume();
    let (mut t, mut g) = (vec![], vec![vec![]; 3]);
    let dt_out = 0.005;
    let mut eta = vec![];
    let n = (t_end / dt_out).ceil() as usize;
    let i_profile = (profile_time_s / dt_out).round() as usize;
    for i in 0..=n {
        flume.advance_to(i as f64 * dt_out)?;
        let o = flume.observe(&scene.probes[..3]);
        t.push(o.t_s);
        for (c, v) in g.iter_mut().zip(o.values) {
            c.push(v);
        }
        if i == i_profile {
            eta = xs
                .iter()
                .map(|&x| flume.measure(&ProbeKind::SurfaceElevation { x_m: x }))
                .collect();
        }
    }
    let crests: Vec<(f64, f64)> = g.iter().map(|e| crest(&t, e)).collect();
    let c = (gauges[2] - gauges[0]) / (crests[2].0 - crests[0].0);
    let ic = (0..eta.len())
        .max_by(|&a, &b| eta[a].total_cmp(&eta[b]))
        .ok_or_else(|| CaseError::Setup("no profile".into()))?;
    let xc = xs[ic];
    let (mut se, mut m) = (0.0, 0);
    for (&x, &e) in xs.iter().zip(&eta) {
        if (k * (x - xc)).abs() < 2.0 {
            se += (e - h / (k * (x - xc)).cosh().powi(2)).powi(2);
            m += 1;
        }
    }
    // The crest leaves the paddle's rest position when the drive's phase k(ct − X) − 3.8 passes 0.
    let xc_theory = x_paddle + c_theory * (profile_time_s - lead);
    Ok(Solitary {
        celerity_m_s: c,
        celerity_theory_m_s: c_theory,
        celerity_error: (c - c_theory) / c_theory,
        crests_m: [crests[0].1, crests[1].1, crests[2].1],
        height_loss: (crests[0].1 - crests[2].1) / crests[0].1,
        profile_rms: (se / m.max(1) as f64).sqrt() / h,
        crest_offset_m: xc - xc_theory,
        profile_time_s,
        steps: flume.stats().steps,
    })
}

/// Regular waves' figures.
#[derive(Clone, Debug)]
pub struct Regular {
    pub celerity_m_s: f64,
    /// Linear dispersion's celerity, and the relative error against it (the target).
    pub celerity_theory_m_s: f64,
    pub celerity_error: f64,
    /// Stokes third order's celerity at the measured amplitude, and the error against it (reported only).
    pub celerity_stokes3_m_s: f64,
    pub celerity_error_stokes3: f64,
    /// Mean horizontal velocity of the water well below the trough (below d − H) between the first and last
    /// incident gauges over the incident window (m/s): in a closed flume the waves' mass transport returns as a
    /// current under them, which carries the wave back. Beside it the theory's `−Q/d`, Q = ω a²/(2 tanh kd)
    /// (linear Stokes drift, a the measured amplitude).
    pub mean_current_m_s: f64,
    pub return_current_theory_m_s: f64,
    /// The current as the wave feels it, weighted by `cosh 2k(z + d)` over the water that stays wet (below d −
    /// H/2), after Stewart & Joshi (1974): the mean current is sheared (weaker under the trough), and the wave's
    /// Doppler shift is k times this weighted mean. The celerity relative to it, against Stokes third order, is
    /// the solver's own dispersion error (reported only).
    pub wave_weighted_current_m_s: f64,
    pub celerity_error_stokes3_relative_to_current: f64,
    /// Mean zero-crossing height at each incident gauge (m), and the worst relative error against the target.
    pub heights_m: Vec<f64>,
    pub height_error: f64,
    /// Height lost per wavelength (relative), from a fit of ln H against x.
    pub decay_per_wavelength: f64,
    /// Twice the first harmonic's amplitude at each incident gauge (m), and the height it loses per wavelength
    /// (the same fit). Unlike the zero-crossing height it leaves out the free second harmonic's beating with the
    /// bound one, which modulates the train along the flume.
    pub first_harmonic_heights_m: Vec<f64>,
    pub decay_per_wavelength_first_harmonic: f64,
    pub wavelength_m: f64,
    /// Mean second-harmonic amplitude (m) against Stokes second order, and the relative error.
    pub second_harmonic_m: f64,
    pub second_harmonic_stokes_m: f64,
    pub second_harmonic_error: f64,
    /// Reflection coefficient of what lies beyond the last two gauges, and the separated amplitudes (m).
    pub reflection: f64,
    pub incident_m: f64,
    pub reflected_m: f64,
    pub steps: u64,
}

/// Regular waves from a `regular_biesel` paddle. The probes are the incident gauges (at least two, the first
/// and last spanning about a wavelength, read over `incident_window_s`), then the last two, a pair spaced near
/// L/4 for the two-gauge reflection (read over `reflection_window_s`).
pub fn regular(
    scene: &Scene,
    incident_window_s: (f64, f64),
    reflection_window_s: (f64, f64),
) -> Result<Regular, CaseError> {
    let (h, period, d) = match scene.paddle_motion {
        crate::sph::PaddleMotion::RegularBiesel {
            wave_height_m,
            period_s,
            depth_m,
            ..
        } => (
            wave_height_m,
            period_s,
            depth_m.unwrap_or(scene.geometry.still_level_m()),
        ),
        _ => {
            return Err(CaseError::Setup(
                "the paddle must make regular waves".into(),
            ))
        }
    };
    let n_inc = scene.probes.len().saturating_sub(2);
    if n_inc < 2 {
        return Err(CaseError::Setup("at least four gauges are needed".into()));
    }
    let omega = 2.0 * std::f64::consts::PI / period;
    let k = dispersion_k(omega, d, G);
    let wavelength = 2.0 * std::f64::consts::PI / k;
    let t_end = incident_window_s.1.max(reflection_window_s.1);
    let xs: Vec<f64> = scene
        .probes
        .iter()
        .map(|p| p.location().0.unwrap_or(0.0))
        .collect();
    let (t0, t1) = incident_window_s;
    let (x_first, x_last) = (xs[0].min(xs[n_inc - 1]), xs[0].max(xs[n_inc - 1]));
    let still = scene.geometry.still_level_m();
    let (mut current_sum, mut current_n) = (0.0, 0usize);
    let mut weighted_sum = 0.0;
    let (t, cols, steps) = sample_with(scene, 0.01, t_end, |f| {
        if !(t0..=t1).contains(&f.time()) {
            return;
        }
        let p = f.particles();
        let (mut su, mut n, mut suw, mut sw) = (0.0, 0usize, 0.0, 0.0);
        for i in p.n_boundary..p.len() {
            if (x_first..=x_last).contains(&p.x[i]) && p.y[i] < still - 0.5 * h {
                let w = (2.0 * k * p.y[i]).cosh();
                suw += w * p.vx[i];
                sw += w;
                if p.y[i] < still - h {
                    su += p.vx[i];
                    n += 1;
                }
            }
        }
        if n > 0 {
            current_sum += su / n as f64;
            weighted_sum += suw / sw;
            current_n += 1;
        }
    })?;
    let mean_current = current_sum / current_n.max(1) as f64;
    let weighted_current = weighted_sum / current_n.max(1) as f64;
    let inc: Vec<[Complex; 2]> = cols[..n_inc]
        .iter()
        .map(|e| harmonics(&t, e, omega, t0, t1))
        .collect();
    // Phase lag of the first harmonic between the first and last incident gauges, on the branch nearest theory.
    let c_theory = omega / k;
    let guess = k * (xs[n_inc - 1] - xs[0]);
    let mut dphi = carg(inc[0][0]) - carg(inc[n_inc - 1][0]);
    while dphi < guess - std::f64::consts::PI {
        dphi += 2.0 * std::f64::consts::PI;
    }
    while dphi > guess + std::f64::consts::PI {
        dphi -= 2.0 * std::f64::consts::PI;
    }
    let c = omega * (xs[n_inc - 1] - xs[0]) / dphi;
    let heights: Vec<f64> = cols[..n_inc]
        .iter()
        .map(|e| zero_crossing_height(&t, e, t0, t1).unwrap_or(0.0))
        .collect();
    let height_error =
        heights
            .iter()
            .map(|&x| (x - h) / h)
            .fold(0.0f64, |m, e| if e.abs() > m.abs() { e } else { m });
    let nf = n_inc as f64;
    let first_harmonic_heights: Vec<f64> = inc.iter().map(|z| 2.0 * cabs(z[0])).collect();
    let decay = |hs: &[f64]| 1.0 - (log_slope(&xs[..n_inc], hs) * wavelength).exp();
    // Stokes third order (e.g. Dean & Dalrymple 1991; ω² carries twice this factor): a wave of amplitude a runs faster than linear theory
    // by (ka)²(9 − 8 cosh² kd + 8 cosh⁴ kd)/(16 sinh⁴ kd), about (ka)²/2 in deep water; a from the mean measured
    // height. Reported beside the linear target, which the tests assert.
    let a_measured = heights.iter().sum::<f64>() / (2.0 * nf);
    let (ch2, sh4) = ((k * d).cosh().powi(2), (k * d).sinh().powi(4));
    let c_stokes3 = c_theory
        * (1.0 + (k * a_measured).powi(2) * (9.0 - 8.0 * ch2 + 8.0 * ch2 * ch2) / (16.0 * sh4));
    let return_current = -omega * a_measured * a_measured / (2.0 * (k * d).tanh() * d);
    let c_relative = c - weighted_current;
    let sigma = (k * d).tanh();
    let a2_stokes = k * h * h / 16.0 * (3.0 - sigma * sigma) / sigma.powi(3);
    let a2 = inc.iter().map(|z| cabs(z[1])).sum::<f64>() / nf;
    let (r0, r1) = reflection_window_s;
    let z1 = harmonics(&t, &cols[n_inc], omega, r0, r1)[0];
    let z2 = harmonics(&t, &cols[n_inc + 1], omega, r0, r1)[0];
    let (a_i, a_r) = two_gauge_reflection(z1, z2, xs[n_inc], xs[n_inc + 1], k);
    Ok(Regular {
        celerity_m_s: c,
        celerity_theory_m_s: c_theory,
        celerity_error: (c - c_theory) / c_theory,
        celerity_stokes3_m_s: c_stokes3,
        celerity_error_stokes3: (c - c_stokes3) / c_stokes3,
        mean_current_m_s: mean_current,
        return_current_theory_m_s: return_current,
        wave_weighted_current_m_s: weighted_current,
        celerity_error_stokes3_relative_to_current: (c_relative - c_stokes3) / c_stokes3,
        decay_per_wavelength: decay(&heights),
        decay_per_wavelength_first_harmonic: decay(&first_harmonic_heights),
        heights_m: heights,
        first_harmonic_heights_m: first_harmonic_heights,
        height_error,
        wavelength_m: wavelength,
        second_harmonic_m: a2,
        second_harmonic_stokes_m: a2_stokes,
        second_harmonic_error: (a2 - a2_stokes) / a2_stokes,
        reflection: a_r / a_i,
        incident_m: a_i,
        reflected_m: a_r,
        steps,
    })
}

/// A closed tank's free sloshing in its first mode.
#[derive(Clone, Debug)]
pub struct Sloshing {
    /// Mean zero up-crossing period at each probe (s), over the free oscillation.
    pub periods_s: Vec<f64>,
    /// Linear theory's first-mode period: ω² = g k tanh kd, k = π/W, W the fluid's width, d its depth.
    pub period_theory_s: f64,
    /// The probes' errors against it, relative.
    pub period_errors: Vec<f64>,
    /// Half the largest crest-to-trough range over the free oscillation at each probe (m).
    pub amplitudes_m: Vec<f64>,
    /// The mode's k d.
    pub kd: f64,
    /// Time steps taken.
    pub steps: u64,
}

/// Run a sloshing scene (one fluid block between the paddle and the far wall, surface-elevation probes) to its
/// end time and measure the period of the free oscillation after `free_from_s`, when the paddle stands still.
pub fn sloshing(scene: &Scene, free_from_s: f64) -> Result<Sloshing, CaseError> {
    let [block] = &scene.geometry.fluid[..] else {
        return Err(CaseError::Setup("one fluid block is needed".into()));
    };
    if scene.probes.is_empty() {
        return Err(CaseError::Setup(
            "a surface_elevation probe is needed".into(),
        ));
    }
    let (w, d) = (block.width_m, block.height_m);
    let k = std::f64::consts::PI / w;
    let g = scene.params.gravity_m_s2[0].hypot(scene.params.gravity_m_s2[1]);
    let period_theory_s = 2.0 * std::f64::consts::PI / (g * k * (k * d).tanh()).sqrt();
    let t_end = scene.end_time_s;
    let (t, cols, steps) = sample(scene, scene.output_interval_s, t_end)?;
    let periods_s: Vec<f64> = cols
        .iter()
        .map(|e| zero_crossing_period(&t, e, free_from_s, t_end).unwrap_or(f64::NAN))
        .collect();
    let amplitudes_m = cols
        .iter()
        .map(|e| {
            let free = t
                .iter()
                .zip(e)
                .filter(|(&t, _)| t >= free_from_s)
                .map(|(_, &v)| v);
            let (lo, hi) = free.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
            0.5 * (hi - lo)
        })
        .collect();
    Ok(Sloshing {
        period_errors: periods_s
            .iter()
            .map(|p| (p - period_theory_s) / period_theory_s)
            .collect(),
        periods_s,
        period_theory_s,
        amplitudes_m,
        kd: k * d,
        steps,
    })
}

/// Maximum run-up (m above the still level) of a scene with a `runup` probe, run to its end time.
pub fn max_runup(scene: &Scene, dt_out: f64) -> Result<(f64, f64), CaseError> {
    let i = scene
        .probes
        .iter()
        .position(|p| p.kind_name() == "runup")
        .ok_or_else(|| CaseError::Setup("a runup probe is needed".into()))?;
    let (t, cols, _) = sample(scene, dt_out, scene.end_time_s)?;
    let (j, r) = cols[i]
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |m, (j, &r)| if r > m.1 { (j, r) } else { m });
    Ok((r, t[j]))
}

/// Su & Mirie (1980) third-order run-up `R/d` at ε = H/d, from `wall_runup/vertical_wall_runup_table.csv`.
pub fn su_mirie(reference_dir: &Path, eps: f64) -> Result<f64, CaseError> {
    let table = reference(reference_dir, "wall_runup/vertical_wall_runup_table.csv")?;
    table
        .lines()
        .filter(|l| l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse().unwrap_or(f64::NAN))
                .collect::<Vec<f64>>()
        })
        .find(|r| (r[0] - eps).abs() < 1e-9)
        .map(|r| r[3])
        .ok_or_else(|| CaseError::Setup(format!("H/d = {eps} is not in the Su & Mirie table")))
}

/// Non-breaking beach run-up and profiles against Synolakis (1987).
#[derive(Clone, Debug)]
pub struct Beach {
    pub runup_over_d: f64,
    pub law_over_d: f64,
    pub runup_error: f64,
    /// Simulated time of the laboratory's t = 0 (s) and its τ.
    pub t_lab0_s: f64,
    /// (τ, RMS of η/d, points) per laboratory profile.
    pub profiles: Vec<(u32, f64, usize)>,
    pub steps: u64,
}

/// The non-breaking solitary wave on the plane beach: maximum run-up against the run-up law
/// `R/d = 2.831 √(cot β) (H/d)^(5/4)`, and profiles at τ = t √(g/d) = 30 … 70 against the laboratory's. Time
/// origin: the laboratory's t = 0 has the crest at X₀ + L offshore of the shoreline (X₀ = d cot β,
/// L = arccosh(√20)/k); the simulated crest leaves the paddle at 3.8/(kc) and runs at c over the flat bed.
pub fn beach(scene: &Scene, reference_dir: &Path) -> Result<Beach, CaseError> {
    let d = scene.geometry.still_level_m();
    let beach = scene
        .geometry
        .tank
        .beach
        .ok_or_else(|| CaseError::Setup("the scene has no beach".into()))?;
    let h = match scene.paddle_motion {
        crate::sph::PaddleMotion::SolitaryGoring1978 { wave_height_m, .. } => wave_height_m,
        _ => {
            return Err(CaseError::Setup(
                "the paddle must make a solitary wave".into(),
            ))
        }
    };
    let eps = h / d;
    let cot = 1.0 / beach.tan_beta;
    let x_shore = beach.x_toe_m + d * cot;
    let x_paddle = scene
        .geometry
        .tank
        .paddle
        .as_ref()
        .map_or(0.0, |p| p.x_rest_m);
    let k = (3.0 * eps / 4.0).sqrt() / d;
    let c = (G * d * (1.0 + eps)).sqrt();
    let l = (20f64.sqrt()).acosh() / k;
    let x_crest0 = x_shore - (d * cot + l);
    let t_lab0 = 3.8 / (k * c) + (x_crest0 - x_paddle) / c;
    let mut flume = scene.flume();
    let mut rmax = f64::MIN;
    let mut profiles = vec![];
    let dt_out = 0.01;
    let mut step = 0usize;
    let mut taus = [30u32, 40, 50, 60, 70].into_iter().peekable();
    while let Some(&tau) = taus.peek() {
        let t_target = t_lab0 + tau as f64 / (G / d).sqrt();
        let t = (step as f64 * dt_out).min(t_target);
        flume.advance_to(t)?;
        rmax = rmax.max(flume.measure(&ProbeKind::Runup));
        if t < t_target {
            step += 1;
            continue;
        }
        let lab = reference(
            reference_dir,
            &format!("beach_runup/synolakis_hd0.0185_tau{tau}.txt"),
        )?;
        let (mut se, mut n) = (0.0, 0);
        for line in lab.lines().filter(|l| !l.starts_with('#')) {
            let v: Vec<f64> = line
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            if v.len() < 2 {
                continue;
            }
            let x = x_shore - v[0] * d;
            if x <= x_paddle + 0.1 || x >= scene.geometry.tank.length_m {
                continue;
            }
            // A dry line reads the bed at y = 0; on the beach the dry surface is the beach itself.
            let bed = ((x - beach.x_toe_m).max(0.0) * beach.tan_beta - d) / d;
            let eta = (flume.measure(&ProbeKind::SurfaceElevation { x_m: x }) / d).max(bed);
            se += (eta - v[1]).powi(2);
            n += 1;
        }
        profiles.push((tau, (se / n.max(1) as f64).sqrt(), n));
        taus.next();
    }
    let law = 2.831 * cot.sqrt() * eps.powf(1.25);
    Ok(Beach {
        runup_over_d: rmax / d,
        law_over_d: law,
        runup_error: (rmax / d - law) / law,
        t_lab0_s: t_lab0,
        profiles,
        steps: flume.stats().steps,
    })
}
