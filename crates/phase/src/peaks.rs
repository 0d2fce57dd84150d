//! Peak-interpolated phase and reference-coordinate selection.

use std::f64::consts::TAU;

use crate::{
    Error, Result,
    input::{check_finite, check_times},
};

/// Phase linear in time between consecutive peaks `p_0 < p_1 < ...`:
///
/// $$\phi(t) = 2\pi\left(i + \frac{t - p_i}{p_{i+1} - p_i}\right), \quad p_i \le t \le p_{i+1}$$
///
/// so the peaks sit at `2 pi i`; before `p_0` and after the last peak the
/// phase is extrapolated with the rate of the nearest cycle.
///
/// Errors: [`Error::Empty`] for no samples, [`Error::TooFewPeaks`] below 2
/// peaks, finiteness and strict-increase errors for `t` and `peak_times`.
pub fn peak_interpolated_phase(t: &[f64], peak_times: &[f64]) -> Result<Vec<f64>> {
    if t.is_empty() {
        return Err(Error::Empty { name: "t" });
    }
    if peak_times.len() < 2 {
        return Err(Error::TooFewPeaks {
            found: peak_times.len(),
            required: 2,
        });
    }
    check_finite("t", t)?;
    check_times("peak_times", peak_times)?;
    let last = peak_times.len() - 2;
    Ok(t.iter()
        .map(|&ti| {
            // Cycle i with p_i <= t < p_{i+1}, clamped to the first and last cycle.
            let i = peak_times
                .partition_point(|&p| p <= ti)
                .saturating_sub(1)
                .min(last);
            let (a, b) = (peak_times[i], peak_times[i + 1]);
            TAU * (i as f64 + (ti - a) / (b - a))
        })
        .collect())
}

/// Index of the reference coordinate: the one with the largest detrended
/// cyclic amplitude (the first of equals).
///
/// Errors: [`Error::Empty`], [`Error::NonFinite`].
pub fn select_reference(amplitudes: &[f64]) -> Result<usize> {
    if amplitudes.is_empty() {
        return Err(Error::Empty { name: "amplitudes" });
    }
    check_finite("amplitudes", amplitudes)?;
    let mut best = 0;
    for (i, a) in amplitudes.iter().enumerate() {
        if *a > amplitudes[best] {
            best = i;
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_is_the_largest_amplitude() {
        assert_eq!(select_reference(&[0.1, 0.4, 0.4, 0.2]).unwrap(), 1);
        assert_eq!(select_reference(&[3.0]).unwrap(), 0);
        assert!(matches!(select_reference(&[]), Err(Error::Empty { .. })));
        assert!(matches!(
            select_reference(&[1.0, f64::NAN]),
            Err(Error::NonFinite { index: 1, .. })
        ));
    }

    #[test]
    fn peaks_are_checked() {
        let t = [0.0, 1.0];
        assert!(matches!(
            peak_interpolated_phase(&t, &[0.5]),
            Err(Error::TooFewPeaks {
                found: 1,
                required: 2
            })
        ));
        assert!(matches!(
            peak_interpolated_phase(&t, &[0.5, 0.5]),
            Err(Error::NonIncreasing { .. })
        ));
        let phi = peak_interpolated_phase(&[0.0, 1.0, 2.0, 4.0, 6.0], &[1.0, 2.0, 4.0]).unwrap();
        let want = [-TAU, 0.0, TAU, 2.0 * TAU, 3.0 * TAU];
        for (a, b) in phi.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
