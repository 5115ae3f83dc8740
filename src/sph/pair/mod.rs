//! Pair interactions: continuity (with δ-SPH), momentum (pressure, artificial and laminar viscosity, wall
//! repulsion). Gather form: each particle sums over its own neighbour row, in row order, so results do not
//! depend on the thread count.

mod gather;
use super::kernel::{Kernel, KernelKind};
use super::methods::{BoundaryMethod, DensityDiffusion};
use super::nnps::NeighbourList;
use super::params::Params;
use super::particles::Particles;
use rayon::prelude::*;

/// Time derivatives: acceleration (m/s²) and density rate (kg/m³/s), one slot per particle.
#[derive(Clone, Debug, Default)]
pub struct Rates {
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub drho: Vec<f64>,
}

impl Rates {
    pub fn resize(&mut self, n: usize) {
        self.ax.resize(n, 0.0);
        self.ay.resize(n, 0.0);
        self.drho.resize(n, 0.0);
    }
}

/// One particle's state as the pair loop reads it, packed into one 64-byte cache line so that a neighbour costs
/// one memory access instead of six (struct-of-arrays stays the storage; this is rebuilt each force pass).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct PairState {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub rho: f64,
    /// p / ρ² (m²/s² per kg/m³... i.e. Pa·m⁶/kg²)
    pub p_over_rho2: f64,
    /// 1 / ρ (m³/kg)
    pub inv_rho: f64,
    /// Renormalised density gradient (kg/m⁴), for Antuono's δ-SPH only (else zero). f32 so that it fits the
    /// line's last 8 bytes: the pair loop then reads it with the rest, and it only enters a small correction.
    pub grad_rho: [f32; 2],
}

// One neighbour, one cache line.
const _: () = assert!(std::mem::size_of::<PairState>() == 64);

/// Pack the particles' state for a force pass (after the pressure update).
pub fn pack(ps: &Particles, out: &mut Vec<PairState>) {
    out.resize(ps.len(), PairState::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(i, s)| {
            let rho = ps.rho[i];
            let inv_rho = 1.0 / rho;
            *s = PairState {
                x: ps.x[i],
                y: ps.y[i],
                vx: ps.vx[i],
                vy: ps.vy[i],
                rho,
                p_over_rho2: ps.p[i] * inv_rho * inv_rho,
                inv_rho,
                grad_rho: [0.0; 2],
            };
        });
}

/// Extremes gathered with the rates, for the time step.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RateStats {
    /// Largest |a|² of a fluid particle (m²/s⁴) and that particle's index.
    pub max_accel_sq: (f64, usize),
    /// Largest |h v_ab·r_ab / (r² + η²)| over fluid pairs (m/s) and the fluid particle's index.
    pub max_visc: (f64, usize),
    /// Fluid particles held at rest ahead of the wave front (given no rates).
    pub held: usize,
}

fn max_by_value(a: (f64, usize), b: (f64, usize)) -> (f64, usize) {
    // Deterministic: larger value wins, ties go to the lower index; NaN wins so it is reported.
    if a.0.is_nan() || b.0.is_nan() {
        return if a.0.is_nan() && (!b.0.is_nan() || a.1 <= b.1) {
            a
        } else {
            b
        };
    }
    if a.0 > b.0 || (a.0 == b.0 && a.1 <= b.1) {
        a
    } else {
        b
    }
}

/// Constants of the pair loop, resolved once from [`Params`].
#[derive(Clone, Copy, Debug)]
pub struct PairModel {
    kernel: Kernel,
    support_sq: f64,
    h: f64,
    mass: f64,
    c0: f64,
    alpha: f64,
    nu4: f64,
    eta_sq: f64,
    gravity: [f64; 2],
    /// `2 δ h c0`, or 0 without diffusion.
    diffusion: f64,
    /// Subtract the hydrostatic density difference (Fourtakas et al. 2019).
    hydrostatic_diffusion: bool,
    /// Subtract the renormalised density gradients instead (Antuono et al. 2010).
    renormalised_diffusion: bool,
    /// `ρ0 / c0²`.
    rho0_over_c0_sq: f64,
    /// Boundary particles with index below this repel fluid (the seed's wall line); 0 for DBC.
    n_repulsive: usize,
    repulsion: f64,
    r0: f64,
    /// Whether evolving boundary particles need a density rate (not when their pressure is extrapolated).
    boundary_continuity: bool,
    /// Whether the pair loop has viscosity terms: a scene with α = 0 and ν = 0 gets one without them.
    viscous: bool,
}

/// One pair's contribution to particle a.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairTerms {
    pub drho: f64,
    pub ax: f64,
    pub ay: f64,
    pub visc: f64,
}

impl PairModel {
    pub fn new(params: &Params, n_repulsive: usize) -> Self {
        let h = params.h_m;
        let (diffusion, hydro, renormalised) = match params.density_diffusion {
            DensityDiffusion::None => (0.0, false, false),
            DensityDiffusion::MolteniColagrossi2009 { delta } => {
                (2.0 * delta * h * params.c0_m_s, false, false)
            }
            DensityDiffusion::Fourtakas2019 { delta } => {
                (2.0 * delta * h * params.c0_m_s, true, false)
            }
            DensityDiffusion::Antuono2010 { delta } => {
                (2.0 * delta * h * params.c0_m_s, false, true)
            }
        };
        let n_repulsive = match params.boundary {
            BoundaryMethod::MirrorParticles { .. } => n_repulsive,
            BoundaryMethod::DynamicBoundary { .. } => 0,
        };
        PairModel {
            kernel: Kernel::new(params.kernel, h),
            support_sq: 4.0 * h * h,
            h,
            mass: params.particle_mass(),
            c0: params.c0_m_s,
            alpha: params.artificial_viscosity_alpha,
            nu4: 4.0 * params.kinematic_viscosity_m2_s,
            eta_sq: 0.01 * h * h,
            gravity: params.gravity_m_s2,
            diffusion,
            hydrostatic_diffusion: hydro,
            renormalised_diffusion: renormalised,
            rho0_over_c0_sq: params.rho0_kg_m3 / (params.c0_m_s * params.c0_m_s),
            n_repulsive,
            repulsion: params.repulsion_m2_s2,
            r0: params.dx_m,
            boundary_continuity: params.boundary.boundary_continuity(),
            viscous: params.artificial_viscosity_alpha != 0.0
                || params.kinematic_viscosity_m2_s != 0.0,
        }
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Whether the rates need [`PairModel::density_gradients`] first.
    pub fn needs_density_gradients(&self) -> bool {
        self.renormalised_diffusion && self.diffusion != 0.0
    }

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
        self.fluid_row_with(a, &[b_index as u32], |_| b, n_boundary)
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
        self.fluid_row_with(a, row, |b| &st[b], n_boundary)
    }

    #[inline(always)]
    fn fluid_row_with<'s>(
        &self,
        a: &PairState,
        row: &[u32],
        state: impl Fn(usize) -> &'s PairState,
        n_boundary: usize,
    ) -> PairTerms {
        match (self.viscous, self.needs_density_gradients()) {
            (true, true) => self.row_kernel::<true, true>(a, row, &state, n_boundary),
            (true, false) => self.row_kernel::<true, false>(a, row, &state, n_boundary),
            (false, true) => self.row_kernel::<false, true>(a, row, &state, n_boundary),
            (false, false) => self.row_kernel::<false, false>(a, row, &state, n_boundary),
        }
    }

    #[inline(always)]
    fn row_kernel<'s, const VISCOUS: bool, const RENORM: bool>(
        &self,
        a: &PairState,
        row: &[u32],
        state: &impl Fn(usize) -> &'s PairState,
        n_boundary: usize,
    ) -> PairTerms {
        let k = self.kernel;
        match k.kind() {
            KernelKind::CubicSpline => {
                row_sum::<VISCOUS, RENORM, _, _>(self, a, row, state, n_boundary, &|r, ir| {
                    k.f_cubic(r, ir)
                })
            }
            KernelKind::WendlandC2 => {
                row_sum::<VISCOUS, RENORM, _, _>(self, a, row, state, n_boundary, &|r, _| {
                    k.f_wendland(r)
                })
            }
        }
    }

    /// The renormalised density gradient ⟨∇ρ⟩_a = L_a Σ_b V_b (ρ_b − ρ_a) ∇_a W_ab of every fluid particle, with
    /// L_a = [Σ_b V_b (r_b − r_a) ⊗ ∇_a W_ab]⁻¹ (Antuono et al. 2010), over fluid neighbours only, as the
    /// diffusion term is. Where L_a is near singular (a particle with too few neighbours, its condition
    /// 4 det/trace² below 1/10) the plain SPH gradient is kept. Boundary slots get zero.
    pub fn density_gradients(
        &self,
        ps: &Particles,
        st: &mut [PairState],
        nl: &NeighbourList,
        scratch: &mut Vec<[f32; 2]>,
    ) {
        let nb = ps.n_boundary;
        let n = ps.len();
        scratch.resize(n, [0.0; 2]);
        {
            let st: &[PairState] = st;
            scratch[nb..]
                .par_iter_mut()
                .enumerate()
                .with_min_len(256)
                .for_each(|(k, g)| {
                    let a = nb + k;
                    let [mxx, mxy, myy, gx, gy] = self.gradient_row(&st[a], nl.row(a), st, nb);
                    let [gx, gy] = renormalised([mxx, mxy, myy], [gx, gy]);
                    *g = [gx as f32, gy as f32];
                });
        }
        st[nb..n]
            .par_iter_mut()
            .zip(&scratch[nb..])
            .with_min_len(4096)
            .for_each(|(s, g)| s.grad_rho = *g);
    }

    /// Density rate of an evolving boundary particle from one neighbour (fluid only).
    #[inline(always)]
    fn boundary_pair(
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

    /// Rates of every fluid and evolving boundary particle with `x ≤ x_held` (f64::INFINITY: all); those beyond
    /// get zero rates, gravity included, so that they stay exactly as they are. Mirror slots are left at zero.
    /// Σ over a row of fluid neighbours of M = Σ V_b (r_b − r_a) ⊗ r_ab F = −Σ V_b F r_ab ⊗ r_ab (symmetric:
    /// xx, xy, yy) and G = Σ V_b (ρ_b − ρ_a) F r_ab.
    #[inline(always)]
    fn gradient_row(&self, a: &PairState, row: &[u32], st: &[PairState], nb: usize) -> [f64; 5] {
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

    /// `st` carries the density gradients when [`PairModel::needs_density_gradients`].
    pub fn rates(
        &self,
        ps: &Particles,
        st: &[PairState],
        nl: &NeighbourList,
        x_held: f64,
        out: &mut Rates,
    ) -> RateStats {
        let nb = ps.n_boundary;
        let ne = ps.n_evolving;
        let (g0, g1) = (self.gravity[0], self.gravity[1]);
        let init = || ((f64::MIN, usize::MAX), (f64::MIN, usize::MAX), 0usize);
        let (acc, visc, held) = out.ax[nb..]
            .par_iter_mut()
            .zip(out.ay[nb..].par_iter_mut())
            .zip(out.drho[nb..].par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .fold(init, |(acc, visc, held), (k, ((ax, ay), drho))| {
                let a = nb + k;
                let sa = &st[a];
                if sa.x > x_held {
                    (*ax, *ay, *drho) = (0.0, 0.0, 0.0);
                    return (acc, visc, held + 1);
                }
                let s = self.fluid_row(sa, nl.row(a), st, nb);
                *ax = s.ax + g0;
                *ay = s.ay + g1;
                *drho = s.drho;
                (
                    max_by_value(acc, (*ax * *ax + *ay * *ay, a)),
                    max_by_value(visc, (s.visc, a)),
                    held,
                )
            })
            .reduce(init, |x, y| {
                (max_by_value(x.0, y.0), max_by_value(x.1, y.1), x.2 + y.2)
            });
        let ne = if self.boundary_continuity { ne } else { 0 };
        out.drho[..ne]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(a, d)| {
                let sa = &st[a];
                if sa.x > x_held {
                    *d = 0.0;
                    return;
                }
                *d = nl
                    .row(a)
                    .iter()
                    .map(|&b| self.boundary_pair(sa, &st[b as usize], b as usize, nb))
                    .sum();
            });
        RateStats {
            max_accel_sq: acc,
            max_visc: visc,
            held,
        }
    }
}

/// Neighbours evaluated together in the pair loop.
pub const LANES: usize = 8;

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

/// L G with L = M⁻¹ for a symmetric 2 × 2 M = (xx, xy, yy), or G itself where M is near singular (its condition
/// 4 det/trace² below 1/10): the renormalised gradient of Antuono's δ-SPH and of particle shifting.
pub fn renormalised([mxx, mxy, myy]: [f64; 3], [gx, gy]: [f64; 2]) -> [f64; 2] {
    let (det, tr) = (mxx * myy - mxy * mxy, mxx + myy);
    if det > 0.025 * tr * tr {
        [(myy * gx - mxy * gy) / det, (mxx * gy - mxy * gx) / det]
    } else {
        [gx, gy]
    }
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
        let mut b = [[0.0f64; LANES]; 5];
        for l in 0..LANES {
            let (s, fluid) = match chunk.get(l) {
                Some(&j) => (&st[j as usize], (j as usize >= n_boundary) as u8 as f64),
                None => (a, 0.0),
            };
            b[0][l] = s.x;
            b[1][l] = s.y;
            b[2][l] = s.rho;
            b[3][l] = s.inv_rho;
            b[4][l] = fluid;
        }
        for l in 0..LANES {
            let dx = a.x - b[0][l];
            let dy = a.y - b[1][l];
            let r = (dx * dx + dy * dy).max(1e-300).sqrt();
            let vf = b[4][l] * m.mass * b[3][l] * kernel_f(r, 1.0 / r);
            acc[0][l] -= vf * dx * dx;
            acc[1][l] -= vf * dx * dy;
            acc[2][l] -= vf * dy * dy;
            let dr = vf * (b[2][l] - a.rho);
            acc[3][l] += dr * dx;
            acc[4][l] += dr * dy;
        }
    }
    lane_totals(&acc)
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
        let mut b = [[0.0f64; LANES]; 7];
        for l in 0..LANES {
            let (s, any, fluid) = match chunk.get(l) {
                Some(&j) => (
                    &st[j as usize],
                    1.0,
                    (j as usize >= n_boundary) as u8 as f64,
                ),
                None => (a, 0.0, 0.0),
            };
            b[0][l] = s.x;
            b[1][l] = s.y;
            b[2][l] = s.vx;
            b[3][l] = s.vy;
            b[4][l] = s.rho;
            b[5][l] = any * m.mass * s.inv_rho;
            b[6][l] = fluid;
        }
        for l in 0..LANES {
            let dx = a.x - b[0][l];
            let dy = a.y - b[1][l];
            let r = (dx * dx + dy * dy).max(1e-300).sqrt();
            // F is zero beyond the support, so the list's skin adds nothing.
            let vf = b[5][l] * kernel_f(r, 1.0 / r);
            let (xx, xy, yy) = (vf * dx * dx, vf * dx * dy, vf * dy * dy);
            acc[0][l] -= xx;
            acc[1][l] -= xy;
            acc[2][l] -= yy;
            acc[3][l] += vf * dx;
            acc[4][l] += vf * dy;
            if !GRADIENTS {
                continue;
            }
            let f = b[6][l];
            acc[5][l] -= f * xx;
            acc[6][l] -= f * xy;
            acc[7][l] -= f * yy;
            let vff = f * vf;
            for (q, v) in [(8, 2), (10, 3), (12, 4)] {
                let d = vff * (b[v][l] - [a.vx, a.vy, a.rho][v - 2]);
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
    S: Fn(usize) -> &'s PairState,
    K: Fn(f64, f64) -> f64,
>(
    m: &PairModel,
    a: &PairState,
    row: &[u32],
    state: &S,
    n_boundary: usize,
    kernel_f: &K,
) -> PairTerms {
    let ga = [a.grad_rho[0] as f64, a.grad_rho[1] as f64];
    let mut acc = [[0.0f64; LANES]; 4];
    for chunk in row.chunks(LANES) {
        // One array per field (see `gather`: whole cache lines transposed where AVX2 is present). Padding lanes
        // hold particle a itself with no kind: dx = dy = 0 makes every one of their terms exactly zero.
        let mut b = [[0.0f64; LANES]; 11];
        gather::gather(a, chunk, state, n_boundary, m.n_repulsive, RENORM, &mut b);
        let r0_sq = m.r0 * m.r0;
        let hydro = if m.hydrostatic_diffusion {
            m.rho0_over_c0_sq
        } else {
            0.0
        };
        for l in 0..LANES {
            let dx = a.x - b[0][l];
            let dy = a.y - b[1][l];
            let r2 = dx * dx + dy * dy;
            let r = r2.max(1e-300).sqrt();
            let inv_r = 1.0 / r;
            let f = kernel_f(r, inv_r);
            let dvx = a.vx - b[2][l];
            let dvy = a.vy - b[3][l];
            let vdotr = dvx * dx + dvy * dy;
            let inv = 1.0 / (r2 + m.eta_sq);
            let inv_rho_sum = 1.0 / (a.rho + b[4][l]);
            let mf = m.mass * f;
            // Continuity, with δ-SPH between fluid particles (Fourtakas: less the hydrostatic difference;
            // Antuono: less the mean of the two renormalised gradients along r_ab).
            let d = if RENORM {
                a.rho - b[4][l] - 0.5 * ((ga[0] + b[9][l]) * dx + (ga[1] + b[10][l]) * dy)
            } else {
                a.rho - b[4][l] - hydro * (m.gravity[0] * dx + m.gravity[1] * dy)
            };
            let drho = mf * vdotr + b[7][l] * m.diffusion * d * r2 * inv * mf * b[6][l];
            // Pressure and Monaghan's Π (approaching pairs only: min(μ, 0)), Lo & Shao laminar viscosity.
            // (μ also sets the viscous time-step limit, so it stays without viscosity.)
            let mu = m.h * vdotr * inv;
            // Monaghan (1994) repulsion from the seed's wall particles inside r0. 1/r is capped at 100/r0 so
            // that padding lanes (r = 0) stay finite; a real pair never comes that close.
            let inv_r_rep = inv_r.min(100.0 / m.r0);
            let inv_r2_rep = inv_r_rep * inv_r_rep;
            let q2 = r0_sq * inv_r2_rep;
            let q4 = q2 * q2;
            let near = if r2 < r0_sq { b[8][l] } else { 0.0 };
            let fr = near * m.repulsion * (q4 * q4 * q4 - q4) * inv_r2_rep;
            acc[0][l] += drho;
            if VISCOUS {
                let pij =
                    a.p_over_rho2 + b[5][l] - m.alpha * m.c0 * mu.min(0.0) * 2.0 * inv_rho_sum;
                let lam = mf * m.nu4 * r2 * inv * inv_rho_sum;
                acc[1][l] += (fr - mf * pij) * dx + lam * dvx;
                acc[2][l] += (fr - mf * pij) * dy + lam * dvy;
            } else {
                let pij = a.p_over_rho2 + b[5][l];
                acc[1][l] += (fr - mf * pij) * dx;
                acc[2][l] += (fr - mf * pij) * dy;
            }
            // Only pairs within the support count towards the viscous time-step limit.
            acc[3][l] = acc[3][l].max(if r2 < m.support_sq { mu.abs() } else { 0.0 });
        }
    }
    let mut t = PairTerms::default();
    for l in 0..LANES {
        t.drho += acc[0][l];
        t.ax += acc[1][l];
        t.ay += acc[2][l];
        t.visc = t.visc.max(acc[3][l]);
    }
    t
}
