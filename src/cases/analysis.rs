//! Signal analysis shared by the validation tests and the sweeps: harmonic fits, wave heights, crests, the
//! two-gauge reflection method, and the dam-break front error.

/// A complex number as (re, im).
pub type Complex = (f64, f64);

pub fn cabs(z: Complex) -> f64 {
    z.0.hypot(z.1)
}

pub fn carg(z: Complex) -> f64 {
    z.1.atan2(z.0)
}

fn cis(p: f64) -> Complex {
    (p.cos(), p.sin())
}

fn cmul(a: Complex, b: Complex) -> Complex {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

fn csub(a: Complex, b: Complex) -> Complex {
    (a.0 - b.0, a.1 - b.1)
}

fn cdiv(a: Complex, b: Complex) -> Complex {
    let n = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / n, (a.1 * b.0 - a.0 * b.1) / n)
}

/// Least-squares fit of `c + Σ_n (A_n cos nωt + B_n sin nωt)`, n = 1, 2, over `t0 ≤ t ≤ t1`: the complex
/// amplitudes `Z_n = A_n − i B_n` (so that the harmonic is Re(Z_n e^{inωt})). Fit over whole periods.
pub fn harmonics(t: &[f64], eta: &[f64], omega: f64, t0: f64, t1: f64) -> [Complex; 2] {
    let basis = |t: f64| {
        let (s1, c1) = (omega * t).sin_cos();
        let (s2, c2) = (2.0 * omega * t).sin_cos();
        [1.0, c1, s1, c2, s2]
    };
    let mut a = [[0.0f64; 6]; 5];
    for (&ti, &e) in t.iter().zip(eta) {
        if ti < t0 || ti > t1 {
            continue;
        }
        let b = basis(ti);
        for i in 0..5 {
            for j in 0..5 {
                a[i][j] += b[i] * b[j];
            }
            a[i][5] += b[i] * e;
        }
    }
    // Gauss–Jordan with partial pivoting on the 5 × 5 normal equations: a hand-written solver, as nalgebra
    // would be a dependency for one 5 × 5 system.
    for c in 0..5 {
        let p = (c..5)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .expect("non-empty range");
        a.swap(c, p);
        if a[c][c] == 0.0 {
            return [(f64::NAN, f64::NAN); 2];
        }
        for r in 0..5 {
            if r != c {
                let f = a[r][c] / a[c][c];
                for k in c..6 {
                    a[r][k] -= f * a[c][k];
                }
            }
        }
    }
    let x: Vec<f64> = (0..5).map(|i| a[i][5] / a[i][i]).collect();
    [(x[1], -x[2]), (x[3], -x[4])]
}

/// Mean crest-to-trough height of the whole waves (between zero up-crossings of η − mean) in `[t0, t1]`;
/// `None` without a whole wave.
pub fn zero_crossing_height(t: &[f64], eta: &[f64], t0: f64, t1: f64) -> Option<f64> {
    let (_, ups) = up_crossings(t, eta, t0, t1)?;
    let heights: Vec<f64> = ups
        .windows(2)
        .map(|w| {
            let seg = &eta[w[0]..w[1]];
            seg.iter().cloned().fold(f64::MIN, f64::max)
                - seg.iter().cloned().fold(f64::MAX, f64::min)
        })
        .collect();
    (!heights.is_empty()).then(|| heights.iter().sum::<f64>() / heights.len() as f64)
}

/// The mean of η over the samples in `[t0, t1]`, and the index of the sample just after each up-crossing of
/// η − mean there; `None` without a sample.
fn up_crossings(t: &[f64], eta: &[f64], t0: f64, t1: f64) -> Option<(f64, Vec<usize>)> {
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= t0 && t[i] <= t1).collect();
    if idx.is_empty() {
        return None;
    }
    let mean = idx.iter().map(|&i| eta[i]).sum::<f64>() / idx.len() as f64;
    let ups = idx
        .windows(2)
        .filter(|w| eta[w[0]] - mean < 0.0 && eta[w[1]] - mean >= 0.0)
        .map(|w| w[1])
        .collect();
    Some((mean, ups))
}

/// Mean period (s) of the whole waves in `[t0, t1]`: the span between the first and last zero up-crossings of
/// η − mean (each placed by linear interpolation between samples) over the number of waves; `None` without a
/// whole wave.
pub fn zero_crossing_period(t: &[f64], eta: &[f64], t0: f64, t1: f64) -> Option<f64> {
    let (mean, ups) = up_crossings(t, eta, t0, t1)?;
    let at = |i: usize| {
        let (a, b) = (eta[i - 1] - mean, eta[i] - mean);
        t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a)
    };
    match (ups.first(), ups.last()) {
        (Some(&f), Some(&l)) if ups.len() >= 2 => Some((at(l) - at(f)) / (ups.len() - 1) as f64),
        _ => None,
    }
}

/// Least-squares slope of a line through `(x, y)` points; `None` for fewer than two distinct x.
pub fn line_slope(points: impl IntoIterator<Item = (f64, f64)>) -> Option<f64> {
    let (mut k, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (a, b) in points {
        k += 1.0;
        sx += a;
        sy += b;
        sxx += a * a;
        sxy += a * b;
    }
    let d = k * sxx - sx * sx;
    (d > 0.0).then(|| (k * sxy - sx * sy) / d)
}

/// Least-squares slope of ln y against x (y floored at 1e-12, so that a dead gauge gives a steep slope, not NaN).
pub fn log_slope(x: &[f64], y: &[f64]) -> f64 {
    line_slope(x.iter().zip(y).map(|(&a, &b)| (a, b.max(1e-12).ln()))).unwrap_or(f64::NAN)
}

/// Crest time (s, parabola through the highest sample and its neighbours) and crest elevation of a record.
pub fn crest(t: &[f64], eta: &[f64]) -> (f64, f64) {
    let i = (1..eta.len().saturating_sub(1))
        .max_by(|&a, &b| eta[a].total_cmp(&eta[b]))
        .unwrap_or(0);
    if i == 0 {
        return (f64::NAN, f64::NAN);
    }
    let (a, b, c) = (eta[i - 1], eta[i], eta[i + 1]);
    let den = a - 2.0 * b + c;
    // A peak is a maximum of the parabola within half a sample; otherwise (a flat top, or the record still
    // rising at its end) the highest sample stands.
    let d = if den < 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    let d = if d.abs() <= 0.5 { d } else { 0.0 };
    (t[i] + d * (t[i + 1] - t[i]), b - 0.25 * (a - c) * d)
}

/// Two-gauge separation of incident and reflected waves at one frequency (Goda & Suzuki 1976): from the
/// complex amplitudes `z1, z2` at `x1, x2` and the wavenumber k, with `Z_j = a_I e^{−ikx_j} + a_R e^{ikx_j}`,
/// return `(|a_I|, |a_R|)`. Ill-conditioned when k(x₂ − x₁) is near a multiple of π: space the gauges near L/4.
pub fn two_gauge_reflection(z1: Complex, z2: Complex, x1: f64, x2: f64, k: f64) -> (f64, f64) {
    // a_R = (Z₂ − Z₁ e^{−ik(x₂−x₁)}) / (e^{ikx₂} − e^{ikx₁} e^{−ik(x₂−x₁)}), then a_I from gauge 1.
    let e = cis(-k * (x2 - x1));
    let a_r = cdiv(
        csub(z2, cmul(z1, e)),
        csub(cis(k * x2), cmul(cis(k * x1), e)),
    );
    let a_i = cdiv(csub(z1, cmul(a_r, cis(k * x1))), cis(-k * x1));
    (cabs(a_i), cabs(a_r))
}

/// Linear interpolation in a series of (t, value) sorted by t, clamped to its ends' segments.
pub fn interp(series: &[(f64, f64)], t: f64) -> f64 {
    let i = series
        .partition_point(|p| p.0 <= t)
        .clamp(1, series.len() - 1);
    let (p, q) = (series[i - 1], series[i]);
    p.1 + (q.1 - p.1) * (t - p.0) / (q.0 - p.0)
}

/// RMS of the relative front error `(Z_sim − Z_exp)/Z_exp` over the experiment's points with 0.8 ≤ T ≤ 3, the
/// simulated clock delayed by `shift` (the laboratory gate takes time to lift: 0.1–0.2 in T).
pub fn front_rms_error(sim: &[(f64, f64)], exp: &[(f64, f64)], shift: f64) -> f64 {
    let e: Vec<f64> = exp
        .iter()
        .filter(|(t, _)| (0.8..=3.0).contains(t))
        .map(|&(t, z)| (interp(sim, t - shift) - z) / z)
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

/// The gate shift in `[0, max]` (41 steps) that fits best: (shift, error there). Used to say whether a chosen
/// shift agrees with the run; the comparison itself takes the laboratory's shift, not this one.
pub fn best_gate_shift(sim: &[(f64, f64)], exp: &[(f64, f64)], max: f64) -> (f64, f64) {
    (0..=40)
        .map(|k| k as f64 * max / 40.0)
        .map(|s| (s, front_rms_error(sim, exp, s)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("41 shifts")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_crossing_period_and_height_of_a_sampled_sine() {
        let (period, a) = (0.93, 0.02);
        let t: Vec<f64> = (0..=2000).map(|i| 0.005 * i as f64).collect();
        let eta: Vec<f64> = t
            .iter()
            .map(|&t| 0.01 + a * (2.0 * std::f64::consts::PI * t / period + 0.3).sin())
            .collect();
        let p = zero_crossing_period(&t, &eta, 1.0, 10.0).unwrap();
        assert!((p - period).abs() < 1e-5 * period, "period {p}");
        let h = zero_crossing_height(&t, &eta, 1.0, 10.0).unwrap();
        assert!((h - 2.0 * a).abs() < 1e-3 * a, "height {h}");
        assert_eq!(zero_crossing_period(&t, &eta, 1.0, 1.5), None);
    }

    #[test]
    fn harmonic_fit_and_two_gauge_method_recover_a_synthetic_wave() {
        let (omega, k) = (2.0 * std::f64::consts::PI, 4.0);
        let (ai, ar, a2) = (0.05, 0.004, 0.006);
        let eta = |x: f64, t: f64| {
            ai * (k * x - omega * t).cos()
                + ar * (k * x + omega * t + 0.7).cos()
                + a2 * (2.0 * (k * x - omega * t)).cos()
        };
        let t: Vec<f64> = (0..=400).map(|i| 0.01 * i as f64).collect();
        let (x1, x2) = (1.0, 1.0 + std::f64::consts::PI / (2.0 * k));
        let e1: Vec<f64> = t.iter().map(|&t| eta(x1, t)).collect();
        let e2: Vec<f64> = t.iter().map(|&t| eta(x2, t)).collect();
        let z1 = harmonics(&t, &e1, omega, 0.0, 4.0);
        let z2 = harmonics(&t, &e2, omega, 0.0, 4.0);
        assert!((cabs(z1[1]) - a2).abs() < 1e-9);
        let (i, r) = two_gauge_reflection(z1[0], z2[0], x1, x2, k);
        assert!((i - ai).abs() < 1e-9 && (r - ar).abs() < 1e-9, "{i} {r}");
        let hz = zero_crossing_height(&t, &e1, 0.0, 4.0).unwrap();
        // At one point the reflection modulates the height by up to ±2 a_R; the bound harmonic does not change it.
        assert!((hz - 2.0 * ai).abs() <= 2.0 * ar + 1e-4, "{hz}");
    }

    #[test]
    fn log_slope_recovers_an_exponential_decay() {
        let x = [2.0f64, 2.35, 2.7, 3.0, 3.5];
        let y: Vec<f64> = x.iter().map(|&x| 0.1 * (-0.03 * x).exp()).collect();
        assert!((log_slope(&x, &y) + 0.03).abs() < 1e-12);
        assert!(log_slope(&x, &[0.1, 0.1, 0.0, 0.1, 0.1]).is_finite());
    }
}
