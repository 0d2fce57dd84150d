//! A branch-free `exp` for non-positive arguments that the compiler vectorises.

/// `1.5 * 2^52`: adding and subtracting it rounds to the nearest integer
/// (ties to even) for arguments below `2^51` in magnitude.
const ROUND: f64 = 6_755_399_441_055_744.0;
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// `ln 2` split so that `k * LN2_HI` is exact for `|k| < 2^11` (fdlibm's split).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// Arguments below this are clamped to it: `e^-700 < 10^-304`.
const FLOOR: f64 = -700.0;

/// Coefficients of $r^{11}, \dots, r^1$ (the constant is 1)
/// of the degree-11 Chebyshev fit of $e^r$ on $[-\ln 2 / 2, \ln 2 / 2]$,
/// rounded to `f64`: the polynomial is within $1.7 \cdot 10^{-17}$ of $e^r$
/// (relative) on that interval (the Taylor polynomial of the same degree is
/// off by $6 \cdot 10^{-15}$ at the ends).
const COEFFICIENTS: [f64; 11] = [
    2.511_003_760_596_377_7e-8,
    2.763_263_963_904_103e-7,
    2.755_724_091_857_897e-6,
    2.480_148_548_232_849_4e-5,
    1.984_126_989_004_711_3e-4,
    1.388_888_895_231_477_5e-3,
    8.333_333_333_319_601e-3,
    4.166_666_666_648_81e-2,
    1.666_666_666_666_668e-1,
    5.000_000_000_000_019e-1,
    1.0,
];

/// $e^x$ for $x \le 0$, to a few units in the last place (also for
/// $0 < x \le 700$, where $k + 1023 \le 2033$ is still a normal exponent:
/// the pair factors $e^{\pm Q b_j}$ of the fast window use that); arguments below
/// $-700$ give $e^{-700}$ (under $10^{-304}$, zero next to any kernel near
/// its peak).
///
/// $x = k \ln 2 + r$ with $k$ the nearest integer to $x / \ln 2$ and
/// $|r| \le \ln 2 / 2$; $e^r$ is a polynomial of degree 11 ([`COEFFICIENTS`],
/// within $1.7 \cdot 10^{-17}$ relative), and $2^k$ is put into the exponent
/// bits. Only adds, multiplies and bit operations,
/// without branches, so a loop over a buffer is vectorised; deterministic.
#[inline(always)]
pub(crate) fn exp_nonpositive(x: f64) -> f64 {
    let x = if x < FLOOR { FLOOR } else { x };
    let shifted = x * LOG2_E + ROUND;
    let k = shifted - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Estrin's scheme for the terms from r^2 on: a dependency chain of about
    // seven operations instead of Horner's 22, so that the out-of-order core
    // overlaps the kernels of a window (Horner made the loop latency-bound);
    // `1 + (r + tail)` keeps the rounding of the small terms out of the sum.
    // `c1` is 1 exactly.
    let [c11, c10, c9, c8, c7, c6, c5, c4, c3, c2, _] = COEFFICIENTS;
    let r2 = r * r;
    let r4 = r2 * r2;
    let q1 = (c4 + c5 * r) + (c6 + c7 * r) * r2;
    let q2 = (c8 + c9 * r) + (c10 + c11 * r) * r2;
    let tail = ((c2 + c3 * r) + (q1 + q2 * r4) * r2) * r2;
    let p = 1.0 + (r + tail);
    // The low bits of `shifted` hold k (two's complement); k + 1023 is in
    // [13, 2033] for x <= 700, a normal exponent.
    let biased = shifted
        .to_bits()
        .wrapping_sub(ROUND.to_bits())
        .wrapping_add(1023);
    p * f64::from_bits(biased << 52)
}

/// $(e^x, e^{-x})$ for $|x| \le 700$ (the caller guarantees it: the fast
/// window's $|Q b_j|$ is at most 600 by construction), each to a few units in the last
/// place, for about the cost of one [`exp_nonpositive`] and without a
/// division: with $x = k \ln 2 + r$ as there, the polynomial's even and odd
/// parts $E(r)$, $r O(r)$ give $e^{\pm r} = E(r) \pm r O(r)$ (the fit is on
/// an interval symmetric about 0, so $e^{-r}$ is as accurate as $e^r$), and
/// $2^{\pm k}$ go into the exponent bits. Branch-free, vectorised; deterministic.
#[inline(always)]
pub(crate) fn exp_pair(x: f64) -> (f64, f64) {
    let shifted = x * LOG2_E + ROUND;
    let k = shifted - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let [c11, c10, c9, c8, c7, c6, c5, c4, c3, c2, _] = COEFFICIENTS;
    let z = r * r;
    let (z2, z4) = (z * z, (z * z) * (z * z));
    // E - 1 = z (c2 + c4 z + ... + c10 z^4), r O - r = r z (c3 + ... + c11 z^4),
    // each by Estrin's scheme.
    let even = z * (((c2 + c4 * z) + z2 * (c6 + c8 * z)) + z4 * c10);
    let odd = (r * z) * (((c3 + c5 * z) + z2 * (c7 + c9 * z)) + z4 * c11);
    let plus = 1.0 + (r + (odd + even));
    let minus = 1.0 + (even - (r + odd));
    // k is in [-1010, 1010]: both biased exponents are normal.
    let bits = shifted.to_bits().wrapping_sub(ROUND.to_bits());
    let up = f64::from_bits(bits.wrapping_add(1023) << 52);
    let down = f64::from_bits(1023_u64.wrapping_sub(bits) << 52);
    (plus * up, minus * down)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_exp_to_two_ulp() {
        let mut worst: f64 = 0.0;
        for i in 0..=200_000 {
            let x = -700.0 * f64::from(i) / 200_000.0;
            let (fast, reference) = (exp_nonpositive(x), x.exp());
            worst = worst.max(((fast - reference) / reference).abs());
        }
        // Fine grid near 0, where the kernels near their peak are evaluated.
        for i in 0..=100_000 {
            let x = -2.0 * f64::from(i) / 100_000.0;
            let (fast, reference) = (exp_nonpositive(x), x.exp());
            worst = worst.max(((fast - reference) / reference).abs());
        }
        // Positive arguments (the pair factors of the fast window, |x| < 40
        // in practice).
        for i in 0..=100_000 {
            let x = 40.0 * f64::from(i) / 100_000.0;
            let (fast, reference) = (exp_nonpositive(x), x.exp());
            worst = worst.max(((fast - reference) / reference).abs());
        }
        // Measured 2.2e-16: about one unit in the last place.
        assert!(worst < 2.0 * f64::EPSILON, "{worst:e}");
        assert_eq!(exp_nonpositive(0.0).to_bits(), 1.0_f64.to_bits());
        // The evaluation takes the linear coefficient to be 1.
        assert_eq!(COEFFICIENTS[10].to_bits(), 1.0_f64.to_bits());
        // Rounding can make the relative exponent a few ulp positive.
        for x in [1e-300, 1e-16, 4e-15, 1e-12] {
            assert!(
                (exp_nonpositive(x) - x.exp()).abs() <= 2.0 * f64::EPSILON,
                "{x:e}"
            );
        }
    }

    #[test]
    fn the_pair_matches_std_exp_to_two_ulp() {
        let mut worst: f64 = 0.0;
        for i in -100_000..=100_000 {
            let x = 50.0 * f64::from(i) / 100_000.0;
            let (up, down) = exp_pair(x);
            for (fast, reference) in [(up, x.exp()), (down, (-x).exp())] {
                worst = worst.max(((fast - reference) / reference).abs());
            }
        }
        for x in [-700.0, -699.5, -600.0, 600.0, 699.5, 700.0] {
            let (up, down) = exp_pair(x);
            worst = worst.max(((up - x.exp()) / x.exp()).abs());
            worst = worst.max(((down - (-x).exp()) / (-x).exp()).abs());
        }
        // Measured 2.2e-16.
        assert!(worst < 2.0 * f64::EPSILON, "{worst:e}");
        assert_eq!(exp_pair(0.0), (1.0, 1.0));
    }

    #[test]
    fn clamps_below_the_floor() {
        assert_eq!(
            exp_nonpositive(-1e6).to_bits(),
            exp_nonpositive(FLOOR).to_bits()
        );
        assert!(exp_nonpositive(-1e6) > 0.0 && exp_nonpositive(-1e6) < 1e-304);
        assert!(exp_nonpositive(f64::NEG_INFINITY) > 0.0);
    }
}
