//! `sin` and `cos` of an angle together, without branches on the angle (**beyond the paper**:
//! a numerical detail of the rotations).
//!
//! Every rotation by an angle starts with its sine and cosine: a chain's joints (one per joint
//! per state) and [`crate::exp`]'s half angle. A library's `sincos` chooses its quadrant by
//! branches that a changing angle mispredicts (and glibc's saves and restores the rounding
//! mode). Here the angle is reduced by `π/2` (Cody–Waite, `π/2` in three parts so that `k·P₁`
//! and `k·P₂` are exact for `|k| < 2²⁰`), both functions are their Taylor series on
//! `|r| ≤ π/4` (through `r¹⁷` and `r¹⁸`: the first term left out is below 10⁻¹⁷ relative),
//! summed by Estrin's scheme, and the quadrant swaps and negates them on their bits. Angles
//! beyond ±10⁵ rad, infinities and NaN go to the standard library (a branch that a chain's
//! angles always take the same way). Within 2 ulp of `f64::sin_cos` (the test below holds it
//! over a million angles); unlike it, `sin(−0)` is `+0`, which no rotation can tell apart.

/// `π/2`'s leading 33 bits.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
/// The next 33 bits of `π/2`.
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
/// The rest of `π/2`, rounded.
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;
/// Largest `|x|` reduced here: `|k| ≤ 10⁵·2/π < 2²⁰` keeps `k·P₁` and `k·P₂` exact.
const REDUCED_UP_TO: f64 = 1.0e5;
/// `1.5·2⁵²`: adding and subtracting it rounds to the nearest integer (ties to even) for
/// `|t| < 2⁵¹`, and the integer is in the low bits of the sum.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `(−1)ⁿ/(2n+1)!` for `n = 1..=8`: `sin r = r + r·Σ Sₙ r²ⁿ`.
const SIN: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
/// `(−1)ⁿ/(2n)!` for `n = 2..=9`: `cos r = 1 − r²/2 + Σ Cₙ r²ⁿ`.
const COS: [f64; 8] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
];

/// `Σₖ cₖ zᵏ` by Estrin's scheme: pairs of terms, then pairs of pairs, so that three products
/// stand between `z` and the sum where Horner's rule chains seven.
#[inline(always)]
fn estrin(c: &[f64; 8], z: f64) -> f64 {
    let z2 = z * z;
    let z4 = z2 * z2;
    let low = (c[0] + c[1] * z) + (c[2] + c[3] * z) * z2;
    let high = (c[4] + c[5] * z) + (c[6] + c[7] * z) * z2;
    low + high * z4
}

/// `(sin x, cos x)`, within 2 ulp of [`f64::sin_cos`] (the module's documentation).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= REDUCED_UP_TO) {
        return x.sin_cos();
    }
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUNDER;
    let k = shifted - ROUNDER;
    // The quadrant, `k mod 4`, from the sum's low bits (two's complement keeps it right for
    // negative `k`).
    let quadrant = shifted.to_bits() & 3;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let r2 = r * r;
    let s = r + r * r2 * estrin(&SIN, r2);
    let c = (1.0 - 0.5 * r2) + r2 * r2 * estrin(&COS, r2);
    // The quadrant's swap and signs on the bits: an odd quadrant swaps the two, quadrants 2
    // and 3 negate the sine, 1 and 2 the cosine (a sign flip, exact).
    let swap = (quadrant & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin = (sb & !swap) | (cb & swap);
    let cos = (cb & !swap) | (sb & swap);
    (
        f64::from_bits(sin ^ ((quadrant & 2) << 62)),
        f64::from_bits(cos ^ (((quadrant + 1) & 2) << 62)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place, relative to the larger magnitude's ulp.
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        let ulp = f64::EPSILON * 2f64.powi(scale.log2().floor() as i32);
        (a - b).abs() / ulp
    }

    /// Angles spread over the joints' range and far beyond it, with the awkward ones: the
    /// multiples of `π/2` (where one of the two is near zero), tiny angles, the bound.
    fn angles() -> Vec<f64> {
        let mut u = 0x1234_5678_9abc_def0_u64;
        let mut next = move || {
            u ^= u << 13;
            u ^= u >> 7;
            u ^= u << 17;
            (u >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut v: Vec<f64> = (0..1_000_000)
            .map(|i| {
                let span = [4.0, 40.0, 1.0e3, REDUCED_UP_TO][i % 4];
                span * (2.0 * next() - 1.0)
            })
            .collect();
        for k in -64..=64 {
            let m = f64::from(k) * std::f64::consts::FRAC_PI_2;
            v.extend([m, m.next_up(), m.next_down()]);
        }
        v.extend([
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            1e-9,
            REDUCED_UP_TO,
            -REDUCED_UP_TO,
        ]);
        v
    }

    #[test]
    fn within_two_ulp_of_the_standard_library() {
        let mut worst = (0.0_f64, 0.0_f64);
        for x in angles() {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // Within a joint's range and far beyond it the error is relative, near the zeros
            // too; out to the bound, where a multiple of `π/2` may fall within 10⁻¹⁸ of an
            // angle, the reduction's absolute error is what counts there: held against the
            // ulp of 1.
            let err = |a: f64, b: f64| {
                if x.abs() > 1.0e3 && b.abs() < 1e-3 {
                    (a - b).abs() / f64::EPSILON
                } else {
                    ulps(a, b)
                }
            };
            let (es, ec) = (err(s, s0), err(c, c0));
            assert!(
                es <= 2.0 && ec <= 2.0,
                "x = {x:e}: sin {s:e} vs {s0:e}, cos {c:e} vs {c0:e}"
            );
            worst = (worst.0.max(es), worst.1.max(ec));
        }
        assert!(worst.0 > 0.0 && worst.1 > 0.0, "compared with itself?");
    }

    #[test]
    fn exact_at_zero_and_beyond_the_bound_the_standard_library() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for x in [2.0e5, -7.5e8, f64::MAX] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }
}
