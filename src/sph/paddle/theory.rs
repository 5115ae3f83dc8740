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
        PaddleType::Flap => {
            let kd = k * depth;
            4.0 * (kd.sinh() / kd) * (kd * kd.sinh() - kd.cosh() + 1.0)
                / ((2.0 * kd).sinh() + 2.0 * kd)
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
pub fn biesel_height_over_stroke(k: f64, depth: f64) -> f64 {
    let kd2 = 2.0 * k * depth;
    2.0 * (kd2.cosh() - 1.0) / (kd2.sinh() + kd2)
}
