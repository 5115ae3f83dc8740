//! Smoothing kernels in 2D, both with compact support 2h.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which smoothing kernel to use.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Cubic B-spline (Monaghan & Lattanzio 1985), the seed paper's kernel; 2D normalisation 10/(7π h²).
    #[default]
    CubicSpline,
    /// Wendland C2 (Wendland 1995), smoother and free of pairing instability; 2D normalisation 7/(4π h²).
    WendlandC2,
}

/// A kernel with its smoothing length baked in. `W(r)` and `F(r) = (dW/dr)/r`, so that
/// `∇_a W_ab = F(r) (r_a − r_b)`.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    kind: KernelKind,
    h: f64,
    inv_h: f64,
    sigma: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64) -> Self {
        let sigma = match kind {
            KernelKind::CubicSpline => 10.0 / (7.0 * PI * h * h),
            KernelKind::WendlandC2 => 7.0 / (4.0 * PI * h * h),
        };
        Kernel {
            kind,
            h,
            inv_h: 1.0 / h,
            sigma,
        }
    }
    pub fn kind(&self) -> KernelKind {
        self.kind
    }
    /// Smoothing length h (m).
    pub fn h(&self) -> f64 {
        self.h
    }
    /// Support radius 2h (m).
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r) (1/m²).
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    self.sigma * 0.25 * t * t * t
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    self.sigma * t * t * t * t * (2.0 * q + 1.0)
                } else {
                    0.0
                }
            }
        }
    }

    /// F(r) = (dW/dr)/r (1/m⁴) of the cubic spline, given r and 1/r, without branches (the pair loop's form,
    /// whatever `kind` says: the loop picks once), from `W = σ((2−q)₊³/4 − (1−q)₊³)`; zero at and beyond 2h.
    #[inline(always)]
    pub fn f_cubic(&self, r: f64, inv_r: f64) -> f64 {
        let q = r * self.inv_h;
        let t1 = (1.0 - q).max(0.0);
        let t2 = (2.0 - q).max(0.0);
        self.sigma * self.inv_h * self.inv_h * (3.0 * t1 * t1 - 0.75 * t2 * t2) * (self.h * inv_r)
    }

    /// F(r) of Wendland C2, without branches, whatever `kind` says.
    #[inline(always)]
    pub fn f_wendland(&self, r: f64) -> f64 {
        let t = (1.0 - 0.5 * r * self.inv_h).max(0.0);
        -5.0 * self.sigma * self.inv_h * self.inv_h * t * t * t
    }

    /// F(r) = (dW/dr)/r (1/m⁴); zero outside the support. Valid at r = 0 (finite limit).
    #[inline(always)]
    pub fn f(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let s = self.sigma * self.inv_h * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    s * (-3.0 + 2.25 * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -0.75 * s * t * t / q
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    -5.0 * s * t * t * t
                } else {
                    0.0
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pair loop's branch-free F for the kernel's kind.
    fn f_branchless(k: &Kernel, r: f64, inv_r: f64) -> f64 {
        match k.kind() {
            KernelKind::CubicSpline => k.f_cubic(r, inv_r),
            KernelKind::WendlandC2 => k.f_wendland(r),
        }
    }

    /// ∫ W dA = 1, by a fine midpoint rule in polar coordinates.
    fn integral(k: &Kernel) -> f64 {
        let n = 20000;
        let dr = k.support() / n as f64;
        (0..n)
            .map(|i| (i as f64 + 0.5) * dr)
            .map(|r| k.w(r) * 2.0 * PI * r * dr)
            .sum()
    }

    #[test]
    fn kernels_are_normalised_in_2d() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 0.013);
            let s = integral(&k);
            assert!((s - 1.0).abs() < 1e-6, "{kind:?}: ∫W = {s}");
        }
    }

    #[test]
    fn gradient_matches_finite_difference_and_vanishes_at_support() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 0.01);
            for i in 1..40 {
                let r = i as f64 * 0.0005;
                let e = 1e-7;
                let dwdr = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                let f = k.f(r) * r;
                assert!(
                    (dwdr - f).abs() <= 1e-5 * k.w(0.0) / k.h(),
                    "{kind:?} r={r}: {dwdr} vs {f}"
                );
                // The pair loop's branch-free form is the same function.
                let fb = f_branchless(&k, r, 1.0 / r) * r;
                assert!(
                    (fb - f).abs() <= 1e-12 * k.w(0.0) / k.h(),
                    "{kind:?} r={r}: {fb} vs {f}"
                );
            }
            assert_eq!(k.w(k.support()), 0.0);
            assert_eq!(k.f(k.support()), 0.0);
            assert_eq!(f_branchless(&k, k.support(), 1.0 / k.support()), 0.0);
            assert_eq!(
                f_branchless(&k, 1.5 * k.support(), 1.0 / (1.5 * k.support())),
                0.0
            );
        }
    }
}
