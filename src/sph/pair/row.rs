//! The per-row physics: what one particle receives from its neighbour row, `LANES` neighbours at a time, for
//! the rates ([`PairTerms`]), Antuono's density gradient, and particle shifting ([`ShiftSums`]). The hot loop:
//! multiversioned AVX-512 and AVX2 builds, chosen at run time.

use super::gather;
use super::model::PairModel;
use super::state::{field, Lanes, PairState, LANES};
use crate::sph::kernel::KernelKind;

/// One pair's contribution to particle a.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairTerms {
    pub drho: f64,
    pub ax: f64,
    pub ay: f64,
    pub visc: f64,
}

/// What particle shifting reads of a row when the force pass gathers it ([`PairModel::fluid_row_and_shift`]):
/// the first two sums of [`ShiftSums`], over every neighbour.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FoldedShiftSums {
    /// M, as [`ShiftSums::m_all`].
    pub m_all: [f64; 3],
    /// ∇C, as [`ShiftSums::grad_c`].
    pub grad_c: [f64; 2],
}

/// Sums over one fluid particle's neighbours for particle shifting.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShiftSums {
    /// M = Σ V_b (r_b − r_a) ⊗ ∇_a W_ab over every neighbour (xx, xy, yy): I inside the fluid, singular at its
    /// surface (wall particles fill space).
    pub m_all: [f64; 3],
    /// ∇C_a = Σ_b V_b ∇_a W_ab over every neighbour (1/m).
    pub grad_c: [f64; 2],
    /// M over fluid neighbours only (xx, xy, yy), to renormalise `grad_fluid`.
    pub m_fluid: [f64; 3],
    /// Σ V_b (φ_b − φ_a) ∇_a W_ab over fluid neighbours for φ = vx, vy, ρ (the gradients before renormalising).
    pub grad_fluid: [[f64; 2]; 3],
}

impl PairModel {
    /// Everything fluid particle `a` receives from boundary particle `b`, gravity excluded: the pair loop's
    /// arithmetic for a row of one. (Density diffusion acts between fluid particles only, so no density
    /// gradient enters.)
    pub fn fluid_pair(
        &self,
        a: &PairState,
        b: &PairState,
        b_index: usize,
        n_boundary: usize,
    ) -> PairTerms {
        debug_assert!(
            b_index < n_boundary,
            "fluid_pair is for boundary neighbours"
        );
        self.fluid_row_with::<false, _>(a, &[b_index as u32], |_| b, n_boundary)
            .0
    }

    /// Sum of [`PairTerms`] over one neighbour row, gravity excluded.
    #[inline(always)]
    pub fn fluid_row(
        &self,
        a: &PairState,
        row: &[u32],
        st: &[PairState],
        n_boundary: usize,
    ) -> PairTerms {
        self.fluid_row_with::<false, _>(a, row, |b| &st[b], n_boundary)
            .0
    }

    /// [`PairModel::fluid_row`], and with it what particle shifting needs of the row when the shift is folded
    /// into the force pass ([`FoldedShiftSums`]).
    #[inline(always)]
    pub fn fluid_row_and_shift(
        &self,
        a: &PairState,
        row: &[u32],
        st: &[PairState],
        n_boundary: usize,
    ) -> (PairTerms, FoldedShiftSums) {
        self.fluid_row_with::<true, _>(a, row, |b| &st[b], n_boundary)
    }

    #[inline(always)]
    fn fluid_row_with<'s, const SHIFT: bool, S: Fn(usize) -> &'s PairState>(
        &self,
        a: &PairState,
        row: &[u32],
        state: S,
        n_boundary: usize,
    ) -> (PairTerms, FoldedShiftSums) {
        let s = &state;
        match (self.viscous, self.needs_density_gradients(), self.riemann) {
            (true, true, false) => {
                self.row_kernel::<true, true, false, SHIFT>(a, row, s, n_boundary)
            }
            (true, false, false) => {
                self.row_kernel::<true, false, false, SHIFT>(a, row, s, n_boundary)
            }
            (false, true, false) => {
                self.row_kernel::<false, true, false, SHIFT>(a, row, s, n_boundary)
            }
            (false, false, false) => {
                self.row_kernel::<false, false, false, SHIFT>(a, row, s, n_boundary)
            }
            (true, true, true) => self.row_kernel::<true, true, true, SHIFT>(a, row, s, n_boundary),
            (true, false, true) => {
                self.row_kernel::<true, false, true, SHIFT>(a, row, s, n_boundary)
            }
            (false, true, true) => {
                self.row_kernel::<false, true, true, SHIFT>(a, row, s, n_boundary)
            }
            (false, false, true) => {
                self.row_kernel::<false, false, true, SHIFT>(a, row, s, n_boundary)
            }
        }
    }

    #[inline(always)]
    fn row_kernel<
        's,
        const VISCOUS: bool,
        const RENORM: bool,
        const RIEMANN: bool,
        const SHIFT: bool,
    >(
        &self,
        a: &PairState,
        row: &[u32],
        state: &impl Fn(usize) -> &'s PairState,
        n_boundary: usize,
    ) -> (PairTerms, FoldedShiftSums) {
        let k = self.kernel;
        match k.kind() {
            KernelKind::CubicSpline => row_sum::<VISCOUS, RENORM, RIEMANN, SHIFT, _, _>(
                self,
                a,
                row,
                state,
                n_boundary,
                &|r, ir| k.f_cubic(r, ir),
            ),
            KernelKind::WendlandC2 => row_sum::<VISCOUS, RENORM, RIEMANN, SHIFT, _, _>(
                self,
                a,
                row,
                state,
                n_boundary,
                &|r, _| k.f_wendland(r),
            ),
        }
    }

    /// Density rate of an evolving boundary particle from one neighbour (fluid only).
    #[inline(always)]
    pub(super) fn boundary_pair(
        &self,
        a: &PairState,
        b: &PairState,
        b_index: usize,
        n_boundary: usize,
    ) -> f64 {
        if b_index < n_boundary {
            return 0.0;
        }
        let dx = a.x - b.x;
        let dy = a.y - b.y;
        let r2 = dx * dx + dy * dy;
        if r2 >= self.support_sq || r2 == 0.0 {
            return 0.0;
        }
        let f = self.kernel.f(r2.sqrt());
        self.mass * f * ((a.vx - b.vx) * dx + (a.vy - b.vy) * dy)
    }

    /// Σ over a row of fluid neighbours of M = Σ V_b (r_b − r_a) ⊗ r_ab F = −Σ V_b F r_ab ⊗ r_ab (symmetric:
    /// xx, xy, yy) and G = Σ V_b (ρ_b − ρ_a) F r_ab.
    #[inline(always)]
    pub(super) fn gradient_row(
        &self,
        a: &PairState,
        row: &[u32],
        st: &[PairState],
        nb: usize,
    ) -> [f64; 5] {
        let k = self.kernel;
        match k.kind() {
            KernelKind::CubicSpline => {
                gradient_sum(self, a, row, st, nb, &|r, ir| k.f_cubic(r, ir))
            }
            KernelKind::WendlandC2 => gradient_sum(self, a, row, st, nb, &|r, _| k.f_wendland(r)),
        }
    }

    /// What particle shifting needs of one fluid particle's row (see [`ShiftSums`]); the fluid sums only
    /// `with_gradients` (else zero).
    pub fn shift_row(
        &self,
        a: &PairState,
        row: &[u32],
        st: &[PairState],
        nb: usize,
        with_gradients: bool,
    ) -> ShiftSums {
        let k = self.kernel;
        let cubic = |r, ir| k.f_cubic(r, ir);
        let wendland = |r, _| k.f_wendland(r);
        let t = match (k.kind(), with_gradients) {
            (KernelKind::CubicSpline, false) => shift_sum::<false, _>(self, a, row, st, nb, &cubic),
            (KernelKind::CubicSpline, true) => shift_sum::<true, _>(self, a, row, st, nb, &cubic),
            (KernelKind::WendlandC2, false) => {
                shift_sum::<false, _>(self, a, row, st, nb, &wendland)
            }
            (KernelKind::WendlandC2, true) => shift_sum::<true, _>(self, a, row, st, nb, &wendland),
        };
        ShiftSums {
            m_all: [t[0], t[1], t[2]],
            grad_c: [t[3], t[4]],
            m_fluid: [t[5], t[6], t[7]],
            grad_fluid: [[t[8], t[9]], [t[10], t[11]], [t[12], t[13]]],
        }
    }
}

/// The linearised Riemann problem of one pair along its line (Zhang, Hu & Adams 2017, eqs. 12–16): left state a,
/// right state b, `du` = U_a − U_b (> 0: approaching), ρ̄ and c̄ the pair's mean density and sound speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interface {
    /// The interface pressure P* (Pa): the mean, plus [`Interface::dissipation`].
    pub p_star: f64,
    /// The limited dissipation `½ β ρ̄ (U_a − U_b)`, β = min(η max(U_a − U_b, 0), c̄) (Pa): zero for a pair that
    /// separates.
    pub dissipation: f64,
    /// U* less the mean normal velocity (m/s): `(p_a − p_b) / (2 ρ̄ c̄)`.
    pub u_star: f64,
}

#[inline(always)]
pub fn riemann_interface(p_a: f64, p_b: f64, rho_bar: f64, du: f64, c: f64, eta: f64) -> Interface {
    let beta = (eta * du.max(0.0)).min(c);
    let dissipation = 0.5 * beta * rho_bar * du;
    Interface {
        p_star: 0.5 * (p_a + p_b) + dissipation,
        dissipation,
        u_star: (p_a - p_b) / (2.0 * rho_bar * c),
    }
}

/// Each accumulator's lanes summed, lane 0 first: a fixed order, so the total depends only on the row.
#[inline(always)]
fn lane_totals<const N: usize>(acc: &[[f64; LANES]; N]) -> [f64; N] {
    let mut t = [0.0; N];
    for l in 0..LANES {
        for (t, acc) in t.iter_mut().zip(acc) {
            *t += acc[l];
        }
    }
    t
}

/// The rows of the lane arrays of the two smaller passes, [`gradient_sum`] and [`shift_sum`] (a layout of their
/// own, filled lane by lane; each pass fills the rows it reads).
mod pass_field {
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const VX: usize = 2;
    pub const VY: usize = 3;
    pub const RHO: usize = 4;
    /// 1 / ρ.
    pub const INV_RHO: usize = 5;
    /// The neighbour's volume m/ρ, 0 on padding.
    pub const VOLUME: usize = 6;
    /// 1 for a fluid neighbour, 0 for a boundary particle and on padding.
    pub const FLUID: usize = 7;
    pub const COUNT: usize = 8;
}

/// [`PairModel::gradient_row`], `LANES` neighbours at a time as in [`row_sum`] (same padding, same fixed order).
#[allow(clippy::needless_range_loop)]
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx512dq", "x86_64+avx2+avx"))]
fn gradient_sum<K: Fn(f64, f64) -> f64>(
    m: &PairModel,
    a: &PairState,
    row: &[u32],
    st: &[PairState],
    n_boundary: usize,
    kernel_f: &K,
) -> [f64; 5] {
    let mut acc = [[0.0f64; LANES]; 5];
    for chunk in row.chunks(LANES) {
        let mut b = [[0.0f64; LANES]; pass_field::COUNT];
        for l in 0..LANES {
            let (s, fluid) = match chunk.get(l) {
                Some(&j) => (&st[j as usize], (j as usize >= n_boundary) as u8 as f64),
                None => (a, 0.0),
            };
            b[pass_field::X][l] = s.x;
            b[pass_field::Y][l] = s.y;
            b[pass_field::RHO][l] = s.rho;
            b[pass_field::INV_RHO][l] = s.inv_rho;
            b[pass_field::FLUID][l] = fluid;
        }
        for l in 0..LANES {
            let dx = a.x - b[pass_field::X][l];
            let dy = a.y - b[pass_field::Y][l];
            let r = (dx * dx + dy * dy).max(1e-300).sqrt();
            let vf =
                b[pass_field::FLUID][l] * m.mass * b[pass_field::INV_RHO][l] * kernel_f(r, 1.0 / r);
            acc[0][l] -= vf * dx * dx;
            acc[1][l] -= vf * dx * dy;
            acc[2][l] -= vf * dy * dy;
            let dr = vf * (b[pass_field::RHO][l] - a.rho);
            acc[3][l] += dr * dx;
            acc[4][l] += dr * dy;
        }
    }
    lane_totals(&acc)
}

/// [`PairModel::shift_row`], `LANES` neighbours at a time as in [`row_sum`] (same padding, same fixed order).
/// The fluid sums (entries 5–13) only `GRADIENTS`.
#[allow(clippy::needless_range_loop)]
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx512dq", "x86_64+avx2+avx"))]
fn shift_sum<const GRADIENTS: bool, K: Fn(f64, f64) -> f64>(
    m: &PairModel,
    a: &PairState,
    row: &[u32],
    st: &[PairState],
    n_boundary: usize,
    kernel_f: &K,
) -> [f64; 14] {
    let mut acc = [[0.0f64; LANES]; 14];
    for chunk in row.chunks(LANES) {
        let mut b = [[0.0f64; LANES]; pass_field::COUNT];
        for l in 0..LANES {
            let (s, any, fluid) = match chunk.get(l) {
                Some(&j) => (
                    &st[j as usize],
                    1.0,
                    (j as usize >= n_boundary) as u8 as f64,
                ),
                None => (a, 0.0, 0.0),
            };
            b[pass_field::X][l] = s.x;
            b[pass_field::Y][l] = s.y;
            b[pass_field::VX][l] = s.vx;
            b[pass_field::VY][l] = s.vy;
            b[pass_field::RHO][l] = s.rho;
            b[pass_field::VOLUME][l] = any * m.mass * s.inv_rho;
            b[pass_field::FLUID][l] = fluid;
        }
        for l in 0..LANES {
            let dx = a.x - b[pass_field::X][l];
            let dy = a.y - b[pass_field::Y][l];
            let r = (dx * dx + dy * dy).max(1e-300).sqrt();
            // F is zero beyond the support, so the list's skin adds nothing.
            let vf = b[pass_field::VOLUME][l] * kernel_f(r, 1.0 / r);
            let (xx, xy, yy) = (vf * dx * dx, vf * dx * dy, vf * dy * dy);
            acc[0][l] -= xx;
            acc[1][l] -= xy;
            acc[2][l] -= yy;
            acc[3][l] += vf * dx;
            acc[4][l] += vf * dy;
            if !GRADIENTS {
                continue;
            }
            let f = b[pass_field::FLUID][l];
            acc[5][l] -= f * xx;
            acc[6][l] -= f * xy;
            acc[7][l] -= f * yy;
            let vff = f * vf;
            for (q, v, own) in [
                (8, pass_field::VX, a.vx),
                (10, pass_field::VY, a.vy),
                (12, pass_field::RHO, a.rho),
            ] {
                let d = vff * (b[v][l] - own);
                acc[q][l] += d * dx;
                acc[q + 1][l] += d * dy;
            }
        }
    }
    lane_totals(&acc)
}

/// Sum over one neighbour row, `LANES` neighbours at a time with no branches, so that the lanes vectorise; the
/// AVX-512 and AVX2 builds are chosen at run time (portable binaries). Every build does the same IEEE operations
/// in the same order (no fused multiply–add: Rust never contracts), and lane sums are combined in a fixed
/// order, so the result depends only on the row: not on the thread count nor on the CPU's vector width.
// Index loops over lanes on purpose: that is the shape the vectoriser needs.
#[allow(clippy::needless_range_loop)]
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx512dq", "x86_64+avx2+avx"))]
fn row_sum<
    's,
    const VISCOUS: bool,
    const RENORM: bool,
    const RIEMANN: bool,
    const SHIFT: bool,
    S: Fn(usize) -> &'s PairState,
    K: Fn(f64, f64) -> f64,
>(
    m: &PairModel,
    a: &PairState,
    row: &[u32],
    state: &S,
    n_boundary: usize,
    kernel_f: &K,
) -> (PairTerms, FoldedShiftSums) {
    let ga = [a.grad_rho[0] as f64, a.grad_rho[1] as f64];
    // Riemann pairs read pressures, not p/ρ² (recovered to within rounding).
    let p_a = a.p_over_rho2 * a.rho * a.rho;
    let mut acc = [[0.0f64; LANES]; 4];
    // Particle shifting's M (xx, xy, yy) and ∇C (x, y), when folded: V_b F r_ab over every neighbour.
    let mut shift = [[0.0f64; LANES]; 5];
    // One array per field (see `gather`: whole cache lines transposed where AVX2 is present), zeroed once a row,
    // not once a chunk: the gather writes every lane of every row that this loop reads (the density-gradient
    // rows only when they are read), so no value carries from one chunk to the next.
    let mut b: Lanes = [[0.0f64; LANES]; field::COUNT];
    let simd = gather::Simd::detect();
    for chunk in row.chunks(LANES) {
        // Padding lanes hold particle a itself with no kind: dx = dy = 0 makes every one of their terms exactly
        // zero.
        gather::gather(
            simd,
            a,
            chunk,
            state,
            n_boundary,
            m.n_repulsive,
            RENORM || RIEMANN,
            &mut b,
        );
        let r0_sq = m.r0 * m.r0;
        let hydro = if m.hydrostatic_diffusion {
            m.rho0_over_c0_sq
        } else {
            0.0
        };
        for l in 0..LANES {
            let dx = a.x - b[field::X][l];
            let dy = a.y - b[field::Y][l];
            let r2 = dx * dx + dy * dy;
            let r = r2.max(1e-300).sqrt();
            let inv_r = 1.0 / r;
            let f = kernel_f(r, inv_r);
            let dvx = a.vx - b[field::VX][l];
            let dvy = a.vy - b[field::VY][l];
            let vdotr = dvx * dx + dvy * dy;
            let inv = 1.0 / (r2 + m.eta_sq);
            let inv_rho_sum = 1.0 / (a.rho + b[field::RHO][l]);
            let mf = m.mass * f;
            // Continuity, with δ-SPH between fluid particles (Fourtakas: less the hydrostatic difference;
            // Antuono: less the mean of the two renormalised gradients along r_ab).
            let d = if RENORM {
                a.rho
                    - b[field::RHO][l]
                    - 0.5
                        * ((ga[0] + b[field::GRAD_RHO_X][l]) * dx
                            + (ga[1] + b[field::GRAD_RHO_Y][l]) * dy)
            } else {
                a.rho - b[field::RHO][l] - hydro * (m.gravity[0] * dx + m.gravity[1] * dy)
            };
            let diffusion =
                b[field::FLUID][l] * m.diffusion * d * r2 * inv * mf * b[field::INV_RHO][l];
            // Riemann pairs (Zhang, Hu & Adams 2017). A wall neighbour is the right state with the wall's
            // mirrored velocity (2 u_w − v_a): its normal velocity jump is 2 (v_a − u_w)·n along the wall's normal
            // n (carried in the density-gradient rows of boundary particles), and its dissipation acts along −n,
            // so water sliding along a wall is not braked; in continuity the mirrored velocity doubles the
            // kinematic term, and the wall's own pressure (hydrostatic under Adami's walls) enters U* as the
            // fluid's does, so the fluid's truncated sum is completed at the wall.
            let (drho, p_pair, wall_dissipation) = if RIEMANN {
                let (rho_b, inv_rho_b) = (b[field::RHO][l], b[field::INV_RHO][l]);
                let p_b = b[field::P_OVER_RHO2][l] * rho_b * rho_b;
                let fluid = b[field::FLUID][l];
                let wall = 1.0 - fluid;
                let normal_jump = dvx * b[field::GRAD_RHO_X][l] + dvy * b[field::GRAD_RHO_Y][l];
                let du = fluid * (-vdotr * inv_r) + wall * 2.0 * normal_jump;
                let rho_bar = 0.5 * (a.rho + rho_b);
                let s = riemann_interface(p_a, p_b, rho_bar, du, m.c0, m.riemann_eta);
                // 2 ρ_a V_b (v_a − v*)·∇_a W_ab = ρ_a V_b f (k v_ab·r_ab + 2 r ΔU*), k = 1 (fluid), 2 (wall).
                let v_b = mf * inv_rho_b;
                let drho = a.rho * v_b * ((1.0 + wall) * vdotr + 2.0 * r * s.u_star);
                let two_over = 2.0 * a.inv_rho * inv_rho_b;
                (
                    drho + diffusion,
                    two_over * (s.p_star - wall * s.dissipation),
                    wall * two_over * s.dissipation,
                )
            } else {
                (
                    mf * vdotr + diffusion,
                    a.p_over_rho2 + b[field::P_OVER_RHO2][l],
                    0.0,
                )
            };
            // Pressure and Monaghan's Π (approaching pairs only: min(μ, 0)), Lo & Shao laminar viscosity.
            // (μ also sets the viscous time-step limit, so it stays without viscosity.)
            let mu = m.h * vdotr * inv;
            // Monaghan (1994) repulsion from the seed's wall particles inside r0. 1/r is capped at 100/r0 so
            // that padding lanes (r = 0) stay finite; a real pair never comes that close.
            let inv_r_rep = inv_r.min(100.0 / m.r0);
            let inv_r2_rep = inv_r_rep * inv_r_rep;
            let q2 = r0_sq * inv_r2_rep;
            let q4 = q2 * q2;
            let near = if r2 < r0_sq {
                b[field::REPULSIVE][l]
            } else {
                0.0
            };
            let fr = near * m.repulsion * (q4 * q4 * q4 - q4) * inv_r2_rep;
            acc[0][l] += drho;
            if RIEMANN {
                // A wall's dissipation along −n (mf < 0).
                acc[1][l] += mf * wall_dissipation * r * b[field::GRAD_RHO_X][l];
                acc[2][l] += mf * wall_dissipation * r * b[field::GRAD_RHO_Y][l];
            }
            if VISCOUS {
                let pij = p_pair - m.alpha * m.c0 * mu.min(0.0) * 2.0 * inv_rho_sum;
                let lam = mf * m.nu4 * r2 * inv * inv_rho_sum;
                acc[1][l] += (fr - mf * pij) * dx + lam * dvx;
                acc[2][l] += (fr - mf * pij) * dy + lam * dvy;
            } else {
                let pij = p_pair;
                acc[1][l] += (fr - mf * pij) * dx;
                acc[2][l] += (fr - mf * pij) * dy;
            }
            // Only pairs within the support count towards the viscous time-step limit.
            acc[3][l] = acc[3][l].max(if r2 < m.support_sq { mu.abs() } else { 0.0 });
            if SHIFT {
                let vf = mf * b[field::INV_RHO][l];
                let (vfx, vfy) = (vf * dx, vf * dy);
                shift[0][l] -= vfx * dx;
                shift[1][l] -= vfx * dy;
                shift[2][l] -= vfy * dy;
                shift[3][l] += vfx;
                shift[4][l] += vfy;
            }
        }
    }
    let mut t = PairTerms::default();
    for l in 0..LANES {
        t.drho += acc[0][l];
        t.ax += acc[1][l];
        t.ay += acc[2][l];
        t.visc = t.visc.max(acc[3][l]);
    }
    let sums = if SHIFT {
        let [xx, xy, yy, gx, gy] = lane_totals(&shift);
        FoldedShiftSums {
            m_all: [xx, xy, yy],
            grad_c: [gx, gy],
        }
    } else {
        FoldedShiftSums::default()
    };
    (t, sums)
}
