//! The exponential of two arguments at once, in the two lanes of an SSE2 register: the start of
//! the even-diagonal recurrence needs exactly two (`h` at the peak and the first ratio), and as
//! two libm calls they cost ~130 instructions with the register spills around the calls; this
//! inlined form is ~45 for both.
//!
//! Why not `wide::f64x2::exp` (the same reduction and polynomial): that one selects its way
//! through overflow, underflow and NaN on every call and rounds `x/ln 2` with a software
//! `round_ties_even` on baseline x86-64, ~75 instructions more per call. With it in place of this
//! function, `Cascade::step` (four calls) takes ~21 % longer, the closed-loop RHS ~8 % and the
//! paper's adaptive study ~7 % (`min_timing` minima of alternated builds). The benchmark
//! `exp_two_lanes` in `benches/rbf.rs` compares the functions directly (this one ~1.7× faster
//! than `wide`'s per pair, ~1.3× faster than two libm calls).
//!
//! Method (Cody-Waite reduction, as in fdlibm's `e_exp.c`): `x = k ln 2 + r` with `k` the
//! integer nearest `x / ln 2` and `|r| ≤ ln 2 / 2`, `ln 2` split into a 32-bit head (so `k ln2_hi`
//! is exact) and a tail; `eʳ` by its Taylor polynomial of degree 13 (truncation below 5e-18
//! relative on the interval), evaluated by Estrin's scheme (a short dependency chain) with the
//! leading 1 added last; `2ᵏ` applied by adding `k` to the exponent field. Arguments with
//! `|x| > 708` (overflow, underflow to subnormals, ±∞) and NaN go to libm, so every result is
//! libm's there. Accuracy: within 1 ulp of the correctly rounded value (tested against libm).

use wide::bytemuck::cast;
use wide::{f64x2, u64x2};

/// 1.5·2⁵²: adding it rounds a double of magnitude < 2⁵¹ to an integer, which then sits in the
/// low mantissa bits.
pub(crate) const SHIFT: f64 = 6_755_399_441_055_744.0;
/// fdlibm's `ln2_hi` (`0x3FE62E42FEE00000`, 21 trailing zero bits) and `ln2_lo`.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
/// Beyond this the result leaves the normal range (or nearly): libm handles it.
const LIMIT: f64 = 708.0;

/// `(e^{x₀}, e^{x₁})`.
#[inline(always)]
pub(crate) fn exp2x(x: f64x2) -> f64x2 {
    // `!(|x| ≤ LIMIT)` also catches NaN.
    if !x.abs().simd_le(f64x2::splat(LIMIT)).all() {
        let [a, b] = x.to_array();
        return f64x2::from([a.exp(), b.exp()]);
    }
    let shift = f64x2::splat(SHIFT);
    let t = x * f64x2::splat(std::f64::consts::LOG2_E) + shift;
    let k = t - shift;
    let r = (x - k * f64x2::splat(LN2_HI)) - k * f64x2::splat(LN2_LO);
    let c = |v: f64| f64x2::splat(v);
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    // eʳ − 1 = r + r²(1/2 + r/6) + r⁴(…) + r⁸(…), Estrin's pairs.
    let p23 = c(1.0 / 2.0) + r * c(1.0 / 6.0);
    let p45 = c(1.0 / 24.0) + r * c(1.0 / 120.0);
    let p67 = c(1.0 / 720.0) + r * c(1.0 / 5_040.0);
    let p89 = c(1.0 / 40_320.0) + r * c(1.0 / 362_880.0);
    let p1011 = c(1.0 / 3_628_800.0) + r * c(1.0 / 39_916_800.0);
    let p1213 = c(1.0 / 479_001_600.0) + r * c(1.0 / 6_227_020_800.0);
    let q0 = r + r2 * p23;
    let q1 = p45 + r2 * p67;
    let q2 = p89 + r2 * p1011;
    let s0 = q0 + r4 * q1;
    let s1 = q2 + r4 * p1213;
    let p = c(1.0) + (s0 + r8 * s1);
    // 2ᵏ eʳ: k (|k| ≤ 1022) is the low bits of t − SHIFT's bit pattern; eʳ ∈ [0.70, 1.42], so
    // adding k to its exponent field stays in the normal range.
    let k_bits = cast::<f64x2, u64x2>(t) - cast::<f64x2, u64x2>(shift);
    cast::<u64x2, f64x2>(cast::<f64x2, u64x2>(p) + (k_bits << 52))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (same sign, finite).
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn agrees_with_libm_within_one_ulp() {
        // A deterministic sweep over the vector path's range, plus the interval ends.
        let mut worst = (0u64, 0.0);
        let mut exact = 0usize;
        let n = 200_000;
        for i in 0..=n {
            let x = -LIMIT + 2.0 * LIMIT * i as f64 / n as f64;
            for x in [x, x * 1e-3, x * 1e-9] {
                let y = exp2x(f64x2::from([x, -x])).to_array();
                for (v, xv) in y.into_iter().zip([x, -x]) {
                    let d = ulps(v, xv.exp());
                    exact += usize::from(d == 0);
                    if d > worst.0 {
                        worst = (d, xv);
                    }
                }
            }
        }
        assert!(worst.0 <= 1, "{} ulp at x = {}", worst.0, worst.1);
        // Mostly bit-equal to libm (which is itself within ~0.5 ulp).
        assert!(exact as f64 > 0.9 * (6 * (n + 1)) as f64, "{exact}");
    }

    #[test]
    fn special_values_match_libm() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            LIMIT,
            -LIMIT,
            708.5,
            709.7,
            709.8,
            -745.0,
            -746.0,
            -720.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            1e-300,
        ] {
            let [a, b] = exp2x(f64x2::from([x, 0.5])).to_array();
            assert!(ulps(a, x.exp()) <= 1, "exp({x}) = {a}, libm {}", x.exp());
            assert!(ulps(b, 0.5f64.exp()) <= 1);
        }
        assert_eq!(exp2x(f64x2::splat(0.0)).to_array(), [1.0, 1.0]);
        let [n, one] = exp2x(f64x2::from([f64::NAN, 0.0])).to_array();
        assert!(n.is_nan());
        assert_eq!(one, 1.0);
    }
}
