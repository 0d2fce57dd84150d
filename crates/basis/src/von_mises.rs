//! von Mises kernels on the phase circle (paper eq. 5).

use serde::{Deserialize, Serialize};

use crate::{BasisConfig, Error, Result, check_len, exp::exp_nonpositive};

/// $N$ von Mises kernels $\psi_i(\phi) = e^{h(\cos(\phi - c_i) - 1)}$ on the phase
/// circle (the paper's eq. 5, whose $h$ is twice ours).
///
/// Built by [`VonMisesBasis::new`], which validates the [`BasisConfig`];
/// deserialisation goes through the same constructor. Evaluation writes into
/// caller buffers and never allocates. The exponent is evaluated in half-angle
/// form, $h(\cos(\phi - c_i) - 1) = -2h\\,t_i^2$ with
/// $t_i = \sin\frac{\phi - c_i}{2} = \sin\frac{\phi}{2}\cos\frac{c_i}{2} - \cos\frac{\phi}{2}\sin\frac{c_i}{2}$,
/// from one `sin_cos` of $\phi / 2$ and the precomputed half-angle cosines and
/// sines of the centers, then one `exp` per kernel. Unlike $\cos\phi\cos c_i +
/// \sin\phi\sin c_i - 1$ this does not cancel near the peak (error $O(h\\,|t|\\,\varepsilon)$
/// instead of $O(h\\,\varepsilon)$), and $\psi_i(c_i) = 1$ exactly.
///
/// Every kernel is $2\pi$-periodic: $\phi$ and $\phi + 2\pi$ flip the sign of
/// every $t_i$ and give the same values up to the rounding of $\phi + 2\pi$
/// itself (measured below $10^{-14}$).
///
/// For the real-time path, [`VonMisesBasis::window_into`] evaluates only the
/// [`VonMisesBasis::window_len`] kernels around the phase (see
/// [`WINDOW_EXPONENT`] for the kernels it leaves out and the error bound).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BasisConfig", into = "BasisConfig")]
pub struct VonMisesBasis {
    config: BasisConfig,
    h: f64,
    centers: Vec<f64>,
    /// $\cos(c_{i \bmod N} / 2)$, $i < N + L - 1$ (periodically extended
    /// for the window of $L$ kernels; the sign of $t_i$ does not matter).
    cos_half: Vec<f64>,
    /// $\sin(c_{i \bmod N} / 2)$, as `cos_half`.
    sin_half: Vec<f64>,
    /// Kernels evaluated by [`VonMisesBasis::window_into`]: $L = 2m + 1 \le N$.
    window: usize,
}

/// Kernels whose value is below $e^{-B}$ times the largest one are left out
/// by [`VonMisesBasis::window_into`], $B = -\ln \varepsilon = 36.04$
/// (`f64::EPSILON`), so every left-out normalised feature is below
/// $\varepsilon = 2.2 \cdot 10^{-16}$.
///
/// Error bound: with $L$ kernels kept of $N$, the left-out normalised mass is
/// below $(N - L)\varepsilon$ and each kept normalised feature is too large
/// by at most that factor, so a forcing term $f = A \sum_i w_i \bar\psi_i$
/// from the window differs from the full sum by at most
/// $2 (N - L)\, \varepsilon\, A \max_i |w_i|$: $1.3 \cdot 10^{-14} A \max_i |w_i|$
/// for the default $N = h = 50$ ($L = 21$), below the rounding of the sums
/// themselves in practice.
///
/// Which kernels: for uniform centers (spacing $\Delta = 2\pi / N$) the
/// nearest center $c_k$ is within $\Delta / 2$ of $\phi$, so $t_k^2 \le
/// \sin^2(\Delta / 4)$, and a kernel $m + 1$ or more indices away is at least
/// $(m + \frac12)\Delta$ away, $t_j^2 \ge \sin^2((m + \frac12)\Delta / 2)$.
/// The window is $k - m, \dots, k + m$ (indices mod $N$) with the smallest
/// $m$ for which $2h(\sin^2((m + \frac12)\Delta / 2) - \sin^2(\Delta / 4)) \ge B$
/// (evaluated with a margin of $10^{-4}\Delta$ for the rounding of $k$).
/// Explicit centers, and kernels too wide for any $m$ with $2m + 1 < N$, use
/// all $N$ kernels ($L = N$).
pub const WINDOW_EXPONENT: f64 = 36.043_653_389_117_15;

impl VonMisesBasis {
    /// Builds the basis.
    ///
    /// # Errors
    /// [`Error::TooFewKernels`] if `n_kernels == 0`, [`Error::InvalidWidth`] unless
    /// `width_factor` is finite and positive (or $h$ overflows),
    /// [`Error::CenterCount`] / [`Error::NonFiniteCenter`] for bad explicit centers.
    pub fn new(config: BasisConfig) -> Result<Self> {
        let n = config.n_kernels;
        if n == 0 {
            return Err(Error::TooFewKernels {
                found: 0,
                required: 1,
            });
        }
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let h = config.width_factor * n as f64;
        if !(config.width_factor.is_finite() && config.width_factor > 0.0 && h.is_finite()) {
            return Err(Error::InvalidWidth {
                width: config.width_factor,
            });
        }
        let centers = match &config.centers {
            Some(c) => {
                if c.len() != n {
                    return Err(Error::CenterCount {
                        found: c.len(),
                        expected: n,
                    });
                }
                if let Some((index, &value)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(Error::NonFiniteCenter { index, value });
                }
                c.clone()
            }
            None => uniform_circle(n),
        };
        let window = if config.centers.is_none() {
            window_len(n, h)
        } else {
            n
        };
        let extended = || (0..n + window - 1).map(|i| 0.5 * centers[i % n]);
        let cos_half = extended().map(f64::cos).collect();
        let sin_half = extended().map(f64::sin).collect();
        Ok(Self {
            config,
            h,
            centers,
            cos_half,
            sin_half,
            window,
        })
    }

    /// Number $L$ of kernels [`VonMisesBasis::window_into`] evaluates
    /// (21 of 50 for the defaults, 13 of 50 for the preset of Gams et al.).
    #[must_use]
    pub fn window_len(&self) -> usize {
        self.window
    }

    /// The kernels around `phi`, relative to the largest; returns `first`,
    /// the index of the window's first kernel.
    ///
    /// `out[j]` $= \psi_{i}(\phi) / \max_l \psi_l(\phi)$ for
    /// $i = (\text{first} + j) \bmod N$, $j < L$ (the largest entry is 1, so
    /// their sum is at least 1); the normalised features are `out[j]` divided
    /// by the sum of `out`, and every kernel outside the window has a
    /// normalised value below `f64::EPSILON` ([`WINDOW_EXPONENT`]).
    /// Allocation-free; the `exp` is a vectorised polynomial accurate to a few
    /// units in the last place.
    ///
    /// # Errors
    /// [`Error::BufferLength`] if `out.len() != window_len()`,
    /// [`Error::NonFinitePhase`] if `phi` is not finite.
    pub fn window_into(&self, phi: f64, out: &mut [f64]) -> Result<usize> {
        check_len(out, self.window)?;
        if !phi.is_finite() {
            return Err(Error::NonFinitePhase { phase: phi });
        }
        let n = self.n_kernels();
        let half = self.window / 2;
        let first = if self.window == n {
            0
        } else {
            (self.nearest_center(phi) + n - half) % n
        };
        let (s, c) = (0.5 * phi).sin_cos();
        let ch = self.cos_half.get(first..first + self.window).unwrap_or(&[]);
        let sh = self.sin_half.get(first..first + self.window).unwrap_or(&[]);
        // Relative to the kernel at the window's middle (the nearest center,
        // the largest kernel up to rounding; with all kernels, the largest):
        // its value is exactly 1 and no entry exceeds 1 by more than rounding.
        let t_ref = if self.window == n {
            ch.iter()
                .zip(sh)
                .map(|(&ch, &sh)| (s * ch - c * sh).abs())
                .fold(f64::INFINITY, f64::min)
        } else {
            ch.get(half)
                .zip(sh.get(half))
                .map_or(0.0, |(&ch, &sh)| s * ch - c * sh)
        };
        let reference = t_ref * t_ref;
        let scale = 2.0 * self.h;
        for ((o, &ch), &sh) in out.iter_mut().zip(ch).zip(sh) {
            let t = s * ch - c * sh;
            *o = exp_nonpositive(scale * (reference - t * t));
        }
        Ok(first)
    }

    /// Kernel centers $c_i$ in rad.
    #[must_use]
    pub fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// Kernel width $h$ (ours; the paper's eq. 5 uses $2h$).
    #[must_use]
    pub fn width(&self) -> f64 {
        self.h
    }

    /// The configuration the basis was built from.
    #[must_use]
    pub fn config(&self) -> &BasisConfig {
        &self.config
    }

    /// Index of the center nearest to `phi` (uniform centers), from the
    /// phase by index arithmetic.
    fn nearest_center(&self, phi: f64) -> usize {
        let n = self.n_kernels();
        // Far from the first turns, reduce exactly first (the cast below
        // would saturate).
        let phi = if phi.abs() < 1e9 {
            phi
        } else {
            phi.rem_euclid(std::f64::consts::TAU)
        };
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let x = phi * (n as f64 / std::f64::consts::TAU) + 0.5;
        // floor(x) without a libm call: truncate, then step down for negative x.
        #[allow(clippy::cast_possible_truncation)] // |x| < 2^53 here
        let mut k = x as i64;
        #[allow(clippy::cast_precision_loss)]
        if (k as f64) > x {
            k -= 1;
        }
        #[allow(
            clippy::cast_possible_wrap,
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss
        )]
        let k = k.rem_euclid(n as i64) as usize; // in [0, n)
        k
    }

    /// Writes $-t_i^2 = (\cos(\phi - c_i) - 1) / 2$ into `out`, after the argument checks.
    fn exponents_into(&self, phi: f64, out: &mut [f64]) -> Result<()> {
        check_len(out, self.n_kernels())?;
        if !phi.is_finite() {
            return Err(Error::NonFinitePhase { phase: phi });
        }
        let (s, c) = (0.5 * phi).sin_cos();
        // `zip` stops at `out`'s N entries: the extension is not used here.
        for ((o, &ch), &sh) in out.iter_mut().zip(&self.cos_half).zip(&self.sin_half) {
            let t = s * ch - c * sh;
            *o = -(t * t);
        }
        Ok(())
    }

    /// Raw kernel values $\psi_i(\phi) = e^{h(\cos(\phi - c_i) - 1)} \in (0, 1]$.
    ///
    /// # Errors
    /// [`Error::BufferLength`] if `out.len() != n_kernels()`,
    /// [`Error::NonFinitePhase`] if `phi` is not finite.
    pub fn evaluate_into(&self, phi: f64, out: &mut [f64]) -> Result<()> {
        self.exponents_into(phi, out)?;
        let two_h = 2.0 * self.h;
        for o in out.iter_mut() {
            *o = (two_h * *o).exp();
        }
        Ok(())
    }

    /// Normalised values $\bar\psi_i(\phi) = \psi_i(\phi) / \sum_j \psi_j(\phi)$.
    ///
    /// Evaluated relative to the largest kernel,
    /// $\bar\psi_i = e^{2h(t_{min}^2 - t_i^2)} / \sum_j e^{2h(t_{min}^2 - t_j^2)}$
    /// (notation of the type's docs), so the sum is at least 1 and the result is
    /// finite even when every raw value underflows (very narrow kernels).
    ///
    /// # Errors
    /// As [`VonMisesBasis::evaluate_into`].
    pub fn normalized_into(&self, phi: f64, out: &mut [f64]) -> Result<()> {
        self.exponents_into(phi, out)?;
        normalize_exponents(out, 2.0 * self.h);
        Ok(())
    }
}

/// The window length $L = 2m + 1$ for $N$ uniform kernels of width $h$
/// ([`WINDOW_EXPONENT`]), or $N$ when no $m$ with $2m + 1 < N$ suffices.
fn window_len(n: usize, h: f64) -> usize {
    #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
    let spacing = std::f64::consts::TAU / n as f64;
    let sin2 = |x: f64| x.sin() * x.sin();
    let nearest = sin2(0.5001 * spacing / 2.0);
    (0..n)
        .map(|m| 2 * m + 1)
        .take_while(|&len| len < n)
        .find(|&len| {
            #[allow(clippy::cast_precision_loss)]
            let far = 0.5 * len as f64 * spacing;
            2.0 * h * (sin2(far / 2.0) - nearest) >= WINDOW_EXPONENT
        })
        .unwrap_or(n)
}

/// $c_i = 2\pi i / N$, $i = 0, \dots, N - 1$.
fn uniform_circle(n: usize) -> Vec<f64> {
    #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
    let step = std::f64::consts::TAU / n as f64;
    #[allow(clippy::cast_precision_loss)]
    (0..n).map(|i| step * i as f64).collect()
}

/// Relative exponents below this are not evaluated: their kernel is set to 0.
/// $e^{-70} < 4 \cdot 10^{-31}$, so each skipped normalised value is below
/// $4 \cdot 10^{-31}$ absolute (the sum is at least 1) and every other value
/// changes by less than $N \cdot 4 \cdot 10^{-31}$ relative: far below the
/// rounding of a sum near 1, so the kept values have in practice the same bits
/// as with every kernel evaluated.
const SKIP_EXPONENT: f64 = -70.0;

/// Replaces exponents $e_i$ (to be multiplied by `scale`) by $e^{scale (e_i - e_{max})} / \sum_j e^{scale (e_j - e_{max})}$,
/// skipping the `exp` of kernels below [`SKIP_EXPONENT`] (with $h = N = 50$
/// those further than about 2 rad from the nearest center, over a third of them).
fn normalize_exponents(out: &mut [f64], scale: f64) {
    let max = out.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for o in out.iter_mut() {
        let d = scale * (*o - max);
        *o = if d < SKIP_EXPONENT { 0.0 } else { d.exp() };
        sum += *o;
    }
    for o in out.iter_mut() {
        *o /= sum;
    }
}

impl TryFrom<BasisConfig> for VonMisesBasis {
    type Error = Error;
    fn try_from(config: BasisConfig) -> Result<Self> {
        Self::new(config)
    }
}

impl From<VonMisesBasis> for BasisConfig {
    fn from(basis: VonMisesBasis) -> Self {
        basis.config
    }
}

crate::impl_basis!(VonMisesBasis);
