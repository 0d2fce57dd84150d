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

/// `1 / i!` for `i = 13, 12, ..., 1` (the Horner order).
const INV_FACTORIALS: [f64; 13] = [
    1.0 / 6_227_020_800.0,
    1.0 / 479_001_600.0,
    1.0 / 39_916_800.0,
    1.0 / 3_628_800.0,
    1.0 / 362_880.0,
    1.0 / 40_320.0,
    1.0 / 5_040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    1.0 / 2.0,
    1.0,
];

/// $e^x$ for $x \le 0$ (and for $x$ a few units in the last place above 0,
/// from rounding), to a few units in the last place; arguments below
/// $-700$ give $e^{-700}$ (under $10^{-304}$, zero next to any kernel near
/// its peak).
///
/// $x = k \ln 2 + r$ with $k$ the nearest integer to $x / \ln 2$ and
/// $|r| \le \ln 2 / 2$; $e^r$ is its Taylor polynomial of degree 13
/// (truncation below $r^{14} / 14! < 5 \cdot 10^{-18}$ relative), and $2^k$ is
/// put into the exponent bits. Only adds, multiplies and bit operations,
/// without branches, so a loop over a buffer is vectorised; deterministic.
#[inline]
pub(crate) fn exp_nonpositive(x: f64) -> f64 {
    let x = if x < FLOOR { FLOOR } else { x };
    let shifted = x * LOG2_E + ROUND;
    let k = shifted - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = INV_FACTORIALS[0];
    for &c in &INV_FACTORIALS[1..] {
        p = p * r + c;
    }
    p = p * r + 1.0;
    // The low bits of `shifted` hold k (two's complement); k + 1023 is in
    // [13, 1023] here, a normal exponent.
    let biased = shifted
        .to_bits()
        .wrapping_sub(ROUND.to_bits())
        .wrapping_add(1023);
    p * f64::from_bits(biased << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_exp_to_a_few_ulp() {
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
        assert!(worst < 4.0 * f64::EPSILON, "{worst:e}");
        assert_eq!(exp_nonpositive(0.0).to_bits(), 1.0_f64.to_bits());
        // Rounding can make the relative exponent a few ulp positive.
        for x in [1e-300, 1e-16, 4e-15, 1e-12] {
            assert!(
                (exp_nonpositive(x) - x.exp()).abs() <= 2.0 * f64::EPSILON,
                "{x:e}"
            );
        }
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
