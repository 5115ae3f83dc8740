//! Linear wave theory for a wavemaker: the dispersion relation and the first-order transfer functions (wave
//! height over stroke) of a piston and of a flap hinged at the bed. The drives size their strokes with these.

/// Piston or flap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum PaddleType {
    #[default]
    Piston,
    /// Hinged at the bed: a particle at height y moves by X y/d.
    Flap,
}

/// First-order transfer function H/S of a piston or a bed-hinged flap (Biesel 1951; Dean & Dalrymple 1991).
pub fn transfer_height_over_stroke(kind: PaddleType, k: f64, depth: f64) -> f64 {
    match kind {
        PaddleType::Piston => biesel_height_over_stroke(k, depth),
        // 4 (sinh kd / kd)(kd sinh kd − cosh kd + 1) / (sinh 2kd + 2kd), over e^{2kd} above and below so that
        // it stays finite at any kd (a record's transform reaches kd of thousands).
        PaddleType::Flap => {
            let kd = k * depth;
            let e = (-kd).exp();
            let one_less_e2 = -(-2.0 * kd).exp_m1();
            4.0 / kd * one_less_e2 * (kd * one_less_e2 - (1.0 - e).powi(2))
                / (-2.0 * (-4.0 * kd).exp_m1() + 8.0 * kd * e * e)
        }
    }
}

/// Wavenumber k (1/m) of linear waves of angular frequency ω in depth d: `ω² = g k tanh(k d)` (Newton).
pub fn dispersion_k(omega: f64, depth: f64, g: f64) -> f64 {
    let mut k = omega * omega / g / (omega * omega * depth / g).sqrt().tanh().max(1e-12);
    for _ in 0..50 {
        let t = (k * depth).tanh();
        let f = g * k * t - omega * omega;
        let df = g * t + g * k * depth * (1.0 - t * t);
        let step = f / df;
        k -= step;
        if step.abs() < 1e-14 * k {
            break;
        }
    }
    k
}

/// Biesel's piston transfer function H/S.
/// 2 (cosh 2kd − 1) / (sinh 2kd + 2kd), over e^{2kd} above and below so that it stays finite at any kd.
pub fn biesel_height_over_stroke(k: f64, depth: f64) -> f64 {
    let kd2 = 2.0 * k * depth;
    let m = -(-kd2).exp_m1();
    2.0 * m * m / (-(-2.0 * kd2).exp_m1() + 2.0 * kd2 * (-kd2).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The overflow-safe forms are the textbook ones where those are finite, and reach the deep-water limit
    /// H/S = 2 (both kinds) where those overflow.
    #[test]
    fn transfer_functions_are_the_textbook_ones_and_finite_at_any_kd() {
        for kd in [0.05_f64, 0.3, 1.0, 2.64, 7.0, 30.0] {
            let piston = 2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd);
            let flap = 4.0 * (kd.sinh() / kd) * (kd * kd.sinh() - kd.cosh() + 1.0)
                / ((2.0 * kd).sinh() + 2.0 * kd);
            for (kind, want) in [(PaddleType::Piston, piston), (PaddleType::Flap, flap)] {
                let got = transfer_height_over_stroke(kind, kd, 1.0);
                assert!(
                    (got / want - 1.0).abs() < 1e-9,
                    "{kind:?} kd = {kd}: {got} vs {want}"
                );
            }
        }
        for kd in [800.0, 1e5] {
            for kind in [PaddleType::Piston, PaddleType::Flap] {
                let got = transfer_height_over_stroke(kind, kd, 1.0);
                assert!((got - 2.0).abs() < 3.0 / kd, "{kind:?} kd = {kd}: {got}");
            }
        }
    }
}
