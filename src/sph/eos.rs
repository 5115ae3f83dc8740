//! The equation of state: Tait's p(ρ) = B ((ρ/ρ0)^γ − 1) with B = ρ0 c0² / γ, and its inverse. The flume's
//! pressure stage, its walls and the initial hydrostatic layout all take it from here.

use super::params::Params;

impl Params {
    /// Tait coefficient B = ρ0 c0² / γ (Pa).
    pub fn tait_b(&self) -> f64 {
        self.rho0_kg_m3 * self.c0_m_s * self.c0_m_s / self.gamma
    }
    /// Tait equation of state p(ρ) (Pa).
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        tait_pressure(rho, self.rho0_kg_m3, self.tait_b(), self.gamma)
    }
    /// Inverse of the equation of state, ρ(p).
    pub fn density_at(&self, p: f64) -> f64 {
        self.rho0_kg_m3 * (1.0 + p / self.tait_b()).max(0.0).powf(1.0 / self.gamma)
    }
}

/// Tait: `p = B ((ρ/ρ0)^γ − 1)`; γ = 7 takes the fast integer power. (B resolved once by the caller, for loops.)
#[inline(always)]
pub fn tait_pressure(rho: f64, rho0: f64, b: f64, gamma: f64) -> f64 {
    let r = rho / rho0;
    let rg = if gamma == 7.0 {
        let r2 = r * r;
        r2 * r2 * r2 * r
    } else {
        r.powf(gamma)
    };
    b * (rg - 1.0)
}
