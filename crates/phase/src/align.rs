//! Start alignment across demonstrations.

use std::f64::consts::TAU;

use crate::{Error, Result, input::check_finite};

/// Result of [`align_starts`].
#[derive(Debug, Clone, PartialEq)]
pub struct StartAlignment {
    /// Whole turns `k_m` to add to demonstration `m` (its phase gains `2 pi k_m`).
    pub turns: Vec<i64>,
    /// Circular mean `c` of the start phases (rad, in `(-pi, pi]`).
    pub circular_mean: f64,
    /// Mean of the shifted starts `theta_m(0) + 2 pi k_m` (rad): the initial
    /// phase of a reproduction.
    pub mean_initial_phase: f64,
}

/// Aligns the start phases `s_m` of several demonstrations.
///
/// With the circular mean $c = \operatorname{atan2}(\sum_m \sin s_m, \sum_m \cos s_m)$,
/// each start is shifted by whole turns, $k_m = \operatorname{round}((c - s_m) / 2\pi)$,
/// so that $|s_m + 2\pi k_m - c| \le \pi$; the mean initial phase is the
/// arithmetic mean of the shifted starts. Starts clustered around `+-pi`
/// therefore give a mean near `pi` (or `-pi`), not the meaningless 0 of a
/// plain average. If the starts cancel (resultant length below `1e-12 M`),
/// `c` is the first start.
///
/// Errors: [`Error::Empty`] without starts, [`Error::NonFinite`].
pub fn align_starts(starts: &[f64]) -> Result<StartAlignment> {
    if starts.is_empty() {
        return Err(Error::Empty { name: "starts" });
    }
    check_finite("starts", starts)?;
    let m = starts.len() as f64;
    let sin: f64 = starts.iter().map(|s| s.sin()).sum();
    let cos: f64 = starts.iter().map(|s| s.cos()).sum();
    let circular_mean = if (sin * sin + cos * cos).sqrt() < 1e-12 * m {
        super::protophase::wrap(starts[0])
    } else {
        sin.atan2(cos)
    };
    let turns: Vec<i64> = starts
        .iter()
        .map(|s| ((circular_mean - s) / TAU).round() as i64)
        .collect();
    let mean_initial_phase = starts
        .iter()
        .zip(&turns)
        .map(|(s, &k)| s + TAU * k as f64)
        .sum::<f64>()
        / m;
    Ok(StartAlignment {
        turns,
        circular_mean,
        mean_initial_phase,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn starts_near_pi_average_to_pi() {
        let starts = [PI - 0.1, -PI + 0.1, PI - 0.05, -PI + 0.05 + 4.0 * TAU];
        let a = align_starts(&starts).unwrap();
        assert!((a.mean_initial_phase.abs() - PI).abs() < 1e-12);
        for (s, k) in starts.iter().zip(&a.turns) {
            assert!((s + TAU * *k as f64 - a.circular_mean).abs() <= PI);
        }
        assert!(align_starts(&[]).is_err());
        assert!(align_starts(&[f64::INFINITY]).is_err());
    }
}
