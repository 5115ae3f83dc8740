//! The pair loop's gather: a chunk of neighbours' [`PairState`]s turned from one cache line per particle into
//! one lane array per field, which the loop's arithmetic then reads as whole vectors.
//!
//! Written lane by lane, the compiler builds each field's vector from eight 8-byte stores that one 32- or 64-byte
//! load then reads back: a store-to-load forwarding failure per field and chunk, which stalled the pair loop (the
//! largest cost in a profile of the breaking beach). With AVX2 the lines are loaded whole and transposed in
//! registers (four particles at a time: 4 × 4 doubles, then the two f32 gradient components), and each field is
//! stored as a whole vector, so the loop's loads forward. The values are the same bits either way, so results
//! do not depend on which path ran. `std::arch` is used because no kept crate offers this transpose on stable
//! Rust (`std::simd` is unstable).

use super::state::{field, Lanes, PairState, LANES};

/// Whether the CPU has AVX2, detected at run time: only [`Simd::detect`] makes one, so a `Simd` that says so is
/// proof for the transposed gather. Detected once a row, not once a chunk (the detection's cached test was 2 % of
/// a profile of the force pass).
#[derive(Clone, Copy, Debug)]
pub struct Simd {
    avx2: bool,
}

impl Simd {
    #[inline(always)]
    pub fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        Simd { avx2 }
    }
}

/// Fill `b` from the states of `chunk`'s neighbours (`state(j)`); padding lanes (beyond the chunk) hold `a` with
/// both flags zero. `renorm`: also the density gradients (else those rows are left as they are).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // one per input of the gather; grouping them would only rename them
pub fn gather<'s, S: Fn(usize) -> &'s PairState>(
    simd: Simd,
    a: &PairState,
    chunk: &[u32],
    state: &S,
    n_boundary: usize,
    n_repulsive: usize,
    renorm: bool,
    b: &mut Lanes,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if simd.avx2 {
            let mut s = [a as *const PairState; LANES];
            for (p, &j) in s.iter_mut().zip(chunk) {
                *p = state(j as usize);
            }
            // SAFETY: AVX2 is present (`simd` says so, and only run-time detection makes one). Every pointer in
            // `s` is to a live `PairState` (`a`, or one `state` lends for this call), 64-byte aligned by its type,
            // so the two aligned 32-byte loads of each line stay inside it; `avx2::flags` reads `LANES` indices
            // only when the chunk holds that many.
            unsafe {
                avx2::transpose(&s, b, renorm);
                if chunk.len() == LANES {
                    avx2::flags(chunk, n_boundary, n_repulsive, b);
                } else {
                    flags(chunk, n_boundary, n_repulsive, b);
                }
            }
            return;
        }
    }
    fields(a, chunk, state, renorm, b);
    flags(chunk, n_boundary, n_repulsive, b);
}

/// The portable gather of the states' fields ([`field::X`] to [`field::INV_RHO`], and the density gradient's
/// rows with `renorm`), lane by lane.
#[allow(clippy::needless_range_loop)] // lanes index several arrays at once
#[inline(always)]
fn fields<'s, S: Fn(usize) -> &'s PairState>(
    a: &PairState,
    chunk: &[u32],
    state: &S,
    renorm: bool,
    b: &mut Lanes,
) {
    for l in 0..LANES {
        let s: &PairState = match chunk.get(l) {
            Some(&j) => state(j as usize),
            None => a,
        };
        for (k, v) in [
            (field::X, s.x),
            (field::Y, s.y),
            (field::VX, s.vx),
            (field::VY, s.vy),
            (field::RHO, s.rho),
            (field::P_OVER_RHO2, s.p_over_rho2),
            (field::INV_RHO, s.inv_rho),
        ] {
            b[k][l] = v;
        }
        if renorm {
            b[field::GRAD_RHO_X][l] = s.grad_rho[0] as f64;
            b[field::GRAD_RHO_Y][l] = s.grad_rho[1] as f64;
        }
    }
}

/// The rows [`field::FLUID`] and [`field::REPULSIVE`]: 1 for a fluid neighbour and for one of the repulsive wall
/// particles, 0 otherwise and on padding.
#[inline(always)]
fn flags(chunk: &[u32], n_boundary: usize, n_repulsive: usize, b: &mut Lanes) {
    let (mut fluid, mut rep) = ([0.0; LANES], [0.0; LANES]);
    for (l, &j) in chunk.iter().enumerate().take(LANES) {
        let j = j as usize;
        fluid[l] = (j >= n_boundary) as u8 as f64;
        rep[l] = (j < n_repulsive) as u8 as f64;
    }
    b[field::FLUID] = fluid;
    b[field::REPULSIVE] = rep;
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{field, Lanes, PairState, LANES};
    use std::arch::x86_64::*;

    /// Transpose four cache lines at a time into the lane arrays.
    ///
    /// # Safety
    /// AVX2 must be available, and each pointer must point to a live `PairState` (64-byte aligned by its type).
    #[inline(always)]
    pub unsafe fn transpose(s: &[*const PairState; LANES], b: &mut Lanes, renorm: bool) {
        for q in (0..LANES).step_by(4) {
            // Each line: [x, y, vx, vy] then [ρ, p/ρ², 1/ρ, (∇ρ x, ∇ρ y as f32)].
            let lo = |k: usize| _mm256_load_pd(s[q + k] as *const f64);
            let hi = |k: usize| _mm256_load_pd((s[q + k] as *const f64).add(4));
            let [x, y, vx, vy] = transpose4(lo(0), lo(1), lo(2), lo(3));
            let [rho, pr2, irho, grad] = transpose4(hi(0), hi(1), hi(2), hi(3));
            for (k, v) in [
                (field::X, x),
                (field::Y, y),
                (field::VX, vx),
                (field::VY, vy),
                (field::RHO, rho),
                (field::P_OVER_RHO2, pr2),
                (field::INV_RHO, irho),
            ] {
                put(&mut b[k], q, v);
            }
            if renorm {
                // grad as 8 f32: [g0x, g0y, g1x, g1y, g2x, g2y, g3x, g3y] → x's in the low half, y's in the high.
                let g = _mm256_permutevar8x32_ps(
                    _mm256_castpd_ps(grad),
                    _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7),
                );
                let gx = _mm256_cvtps_pd(_mm256_castps256_ps128(g));
                let gy = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(g));
                put(&mut b[field::GRAD_RHO_X], q, gx);
                put(&mut b[field::GRAD_RHO_Y], q, gy);
            }
        }
    }

    /// The flag rows of [`super::flags`] for a full chunk, compared as doubles (exact: indices are below 2^32).
    ///
    /// # Safety
    /// AVX2 must be available and `chunk` must hold `LANES` indices.
    #[inline(always)]
    pub unsafe fn flags(chunk: &[u32], n_boundary: usize, n_repulsive: usize, b: &mut Lanes) {
        debug_assert_eq!(chunk.len(), LANES);
        let one = _mm256_set1_pd(1.0);
        let (nb, nr) = (
            _mm256_set1_pd(n_boundary as f64),
            _mm256_set1_pd(n_repulsive as f64),
        );
        for q in (0..LANES).step_by(4) {
            // u32 → f64: flip the sign bit, convert as i32 (j − 2³¹), add 2³¹ back.
            // A plain read, as in `put`: `_mm_loadu_si128` is `ptr::read_unaligned`, bounced through the stack.
            let j: __m128i = std::mem::transmute(*(chunk.as_ptr().add(q) as *const [u32; 4]));
            let j = _mm_xor_si128(j, _mm_set1_epi32(i32::MIN));
            let j = _mm256_add_pd(_mm256_cvtepi32_pd(j), _mm256_set1_pd(2147483648.0));
            let fluid = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(j, nb), one);
            let rep = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(j, nr), one);
            put(&mut b[field::FLUID], q, fluid);
            put(&mut b[field::REPULSIVE], q, rep);
        }
    }

    /// `v` into `row[q..q + 4]` by a plain store. `_mm256_storeu_pd` is `ptr::write_unaligned`, which a debug
    /// build (the dev profile, the README's) checks through `copy_nonoverlapping` from a stack copy of `v`: a
    /// store and a reload more per row and chunk (with the two changes beside it, 11–16 % of the force stage:
    /// BENCHMARKS.md).
    ///
    /// # Safety
    /// `q + 4 <= LANES`.
    #[inline(always)]
    unsafe fn put(row: &mut [f64; LANES], q: usize, v: __m256d) {
        debug_assert!(q + 4 <= LANES);
        *(row.as_mut_ptr().add(q) as *mut [f64; 4]) = std::mem::transmute::<__m256d, [f64; 4]>(v);
    }

    /// Rows r0…r3 of a 4 × 4 matrix of doubles to its columns.
    ///
    /// # Safety
    /// AVX must be available (AVX2 implies it).
    #[inline(always)]
    unsafe fn transpose4(r0: __m256d, r1: __m256d, r2: __m256d, r3: __m256d) -> [__m256d; 4] {
        let t0 = _mm256_unpacklo_pd(r0, r1); // [a0 b0 a2 b2]
        let t1 = _mm256_unpackhi_pd(r0, r1); // [a1 b1 a3 b3]
        let t2 = _mm256_unpacklo_pd(r2, r3); // [c0 d0 c2 d2]
        let t3 = _mm256_unpackhi_pd(r2, r3); // [c1 d1 c3 d3]
        [
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
            _mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::rng::SplitMix64;

    /// Both paths give the same lane arrays, bit for bit: full and partial chunks, fluid, wall and repulsive
    /// neighbours, with and without the density gradients. (On a CPU without AVX2 both calls take the scalar
    /// path and the test checks nothing more than that it runs.)
    #[test]
    fn transposed_and_scalar_gathers_agree_bit_for_bit() {
        let mut rng = SplitMix64(11);
        let states: Vec<PairState> = (0..40)
            .map(|_| {
                let mut v = || rng.next_f64() * 2.0 - 1.0;
                PairState {
                    x: v(),
                    y: v(),
                    vx: v(),
                    vy: v(),
                    rho: 1000.0 + v(),
                    p_over_rho2: v(),
                    inv_rho: v(),
                    grad_rho: [v() as f32, v() as f32],
                }
            })
            .collect();
        let a = states[0];
        let state = |j: usize| &states[j];
        let (n_boundary, n_repulsive) = (12, 5);
        for len in [LANES, 5, 1, 0] {
            let chunk: Vec<u32> = (0..len as u32).map(|k| (7 * k + 3) % 40).collect();
            for renorm in [false, true] {
                let (mut fast, mut slow): (Lanes, Lanes) = (
                    [[f64::NAN; LANES]; field::COUNT],
                    [[f64::NAN; LANES]; field::COUNT],
                );
                gather(
                    Simd::detect(),
                    &a,
                    &chunk,
                    &state,
                    n_boundary,
                    n_repulsive,
                    renorm,
                    &mut fast,
                );
                fields(&a, &chunk, &state, renorm, &mut slow);
                flags(&chunk, n_boundary, n_repulsive, &mut slow);
                let rows = if renorm {
                    field::COUNT
                } else {
                    field::GRAD_RHO_X
                };
                for k in 0..rows {
                    for l in 0..LANES {
                        assert_eq!(
                            fast[k][l].to_bits(),
                            slow[k][l].to_bits(),
                            "row {k}, lane {l}, chunk of {len}, renorm {renorm}"
                        );
                    }
                }
                // The flags themselves: lane 0 of a full chunk is index 3 (a repulsive wall particle).
                if len == LANES {
                    let flags = |l: usize| (slow[field::FLUID][l], slow[field::REPULSIVE][l]);
                    assert_eq!(flags(0), (0.0, 1.0));
                    assert_eq!(flags(2), (1.0, 0.0)); // index 17: fluid
                }
            }
        }
    }
}
