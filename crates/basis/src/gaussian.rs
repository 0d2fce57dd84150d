//! Gaussian kernels on a phase interval (paper eq. 9).

use serde::{Deserialize, Serialize};

use crate::{Error, GaussianConfig, Result, WINDOW_EXPONENT, check_len, exp::exp_nonpositive};

/// $N$ Gaussian kernels $\psi_i(s) = e^{-(s - c_i)^2 / (2\sigma^2)}$ with centers
/// uniform on $[s_0, s_1]$ (both ends included; paper eq. 9) and
/// $\sigma = \text{width\\_factor} \cdot \Delta c$, $\Delta c$ the center spacing.
///
/// Used by the start-up and transition systems, indexed by the clock phase.
///
/// **Outside the interval** the raw values keep decaying like Gaussians (and
/// underflow to 0 far away); the normalised values stay well-defined for every
/// finite `s`: they are evaluated relative to the nearest center $c_k$,
/// $\bar\psi_i = e^{-(c_k - c_i)(2s - c_i - c_k) / (2\sigma^2)} / \sum_j (\dots)$,
/// so the nearest kernel contributes exactly 1 to the sum and the result is
/// never NaN; far outside, $\bar\psi$ tends to the unit vector of the end kernel.
///
/// For the real-time path, [`GaussianBasis::window_into`] evaluates only the
/// [`GaussianBasis::window_len`] kernels around `s`: a kernel $j \ge m + 1$
/// indices from the nearest center $c_k$ has
/// $(s - c_i)^2 - (s - c_k)^2 \ge j (j - 1) \Delta c^2$ (inside the interval,
/// where $|s - c_k| \le \Delta c / 2$, and outside it), so with the smallest
/// $m$ for which $m (m + 1) \ge 2\, \text{width\_factor}^2 B$
/// ([`WINDOW_EXPONENT`] $B$, with a margin of $10^{-3}$ relative) every left-out
/// normalised value is below `f64::EPSILON`, and a forcing term from the window
/// is within $2 (N - L)\, \varepsilon\, A \max_i |w_i|$ of the full sum
/// ($L = 19$ of 50 for the default width).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GaussianSpec", into = "GaussianSpec")]
pub struct GaussianBasis {
    config: GaussianConfig,
    s0: f64,
    s1: f64,
    spacing: f64,
    sigma: f64,
    /// $1 / (2\sigma^2)$.
    inv_two_sigma2: f64,
    centers: Vec<f64>,
    /// Kernels evaluated by [`GaussianBasis::window_into`]: $L = \min(N, 2m + 1)$.
    window: usize,
    /// $g_{|j|} = e^{-j^2 \Delta c^2 / (2\sigma^2)}$ at index $L - 1 + j$,
    /// $|j| \le L - 1$ ($2L - 1$ entries, mirrored about $g_0 = 1$), for
    /// [`GaussianBasis::fast_window_into`]; empty where its recurrence could
    /// overflow (very narrow kernels), which then evaluates every kernel.
    offsets: Vec<f64>,
    /// $2 \Delta c / (2\sigma^2) = \Delta c / \sigma^2$.
    ratio_scale: f64,
    /// The window's `exp`s are AVX2 vectors where the processor has them
    /// (same bits).
    simd: cyclic_simd::Dispatch,
}

/// Serialised form of a [`GaussianBasis`]: its configuration and interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GaussianSpec {
    config: GaussianConfig,
    s0: f64,
    s1: f64,
}

impl GaussianBasis {
    /// Builds the basis on $[s_0, s_1]$.
    ///
    /// # Errors
    /// [`Error::TooFewKernels`] if `n_kernels == 0`, [`Error::InvalidInterval`]
    /// unless $s_0 < s_1$ are finite (with a finite length), [`Error::InvalidWidth`]
    /// unless `width_factor` is finite and positive and $\sigma$ is representable.
    pub fn new(config: GaussianConfig, s0: f64, s1: f64) -> Result<Self> {
        let n = config.n_kernels;
        if n == 0 {
            return Err(Error::TooFewKernels {
                found: 0,
                required: 1,
            });
        }
        let length = s1 - s0;
        if !(s0.is_finite() && s1.is_finite() && length.is_finite() && s0 < s1) {
            return Err(Error::InvalidInterval { s0, s1 });
        }
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let spacing = if n == 1 {
            length
        } else {
            length / (n - 1) as f64
        };
        let sigma = config.width_factor * spacing;
        let inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);
        if !(config.width_factor.is_finite()
            && config.width_factor > 0.0
            && sigma.is_finite()
            && inv_two_sigma2.is_finite()
            && inv_two_sigma2 > 0.0)
        {
            return Err(Error::InvalidWidth {
                width: config.width_factor,
            });
        }
        let centers = if n == 1 {
            vec![0.5 * s0 + 0.5 * s1]
        } else {
            #[allow(clippy::cast_precision_loss)]
            (0..n)
                .map(|i| {
                    if i == n - 1 {
                        s1
                    } else {
                        s0 + spacing * i as f64
                    }
                })
                .collect()
        };
        let needed = 2.0 * config.width_factor * config.width_factor * WINDOW_EXPONENT * 1.001;
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let half = (0..n)
            .find(|&m| (m * (m + 1)) as f64 >= needed)
            .unwrap_or(n);
        let window = (2 * half + 1).min(n);
        // Inside the interval |s - c_k| <= spacing / 2, so the ratio exponent
        // is at most spacing^2 / (2 sigma^2) and its (L - 1)-th power's exponent
        // (L - 1) times that; the offsets' exponents are up to (L - 1)^2 times.
        let unit = spacing * spacing * inv_two_sigma2;
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let reach = (window - 1) as f64;
        let offsets = if reach * reach * unit <= 600.0 && n > 1 {
            #[allow(clippy::cast_precision_loss)]
            let half: Vec<f64> = (0..window)
                .map(|j| (-((j * j) as f64) * unit).exp())
                .collect();
            // Mirrored by copies: one `exp` per distance.
            half.iter().rev().chain(&half[1..]).copied().collect()
        } else {
            Vec::new()
        };
        Ok(Self {
            config,
            s0,
            s1,
            spacing,
            sigma,
            inv_two_sigma2,
            centers,
            window,
            offsets,
            ratio_scale: 2.0 * spacing * inv_two_sigma2,
            simd: cyclic_simd::Dispatch::detect(),
        })
    }

    /// Kernel centers $c_i$, uniform on $[s_0, s_1]$.
    #[must_use]
    pub fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// Kernel standard deviation $\sigma$ (same unit as the phase).
    #[must_use]
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Center spacing $\Delta c$.
    #[must_use]
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The interval $(s_0, s_1)$.
    #[must_use]
    pub fn interval(&self) -> (f64, f64) {
        (self.s0, self.s1)
    }

    /// The configuration the basis was built from.
    #[must_use]
    pub fn config(&self) -> &GaussianConfig {
        &self.config
    }

    fn check(&self, s: f64, out: &[f64]) -> Result<()> {
        check_len(out, self.n_kernels())?;
        if s.is_finite() {
            Ok(())
        } else {
            Err(Error::NonFinitePhase { phase: s })
        }
    }

    /// Raw kernel values $\psi_i(s) \in [0, 1]$.
    ///
    /// # Errors
    /// [`Error::BufferLength`] if `out.len() != n_kernels()`,
    /// [`Error::NonFinitePhase`] if `s` is not finite.
    pub fn evaluate_into(&self, s: f64, out: &mut [f64]) -> Result<()> {
        self.check(s, out)?;
        for (o, &c) in out.iter_mut().zip(&self.centers) {
            let d = s - c;
            *o = (-(d * d) * self.inv_two_sigma2).exp();
        }
        Ok(())
    }

    /// Normalised values $\bar\psi_i(s)$, relative to the nearest center (see the
    /// type's docs), finite and summing to 1 for every finite `s`.
    ///
    /// # Errors
    /// As [`GaussianBasis::evaluate_into`].
    pub fn normalized_into(&self, s: f64, out: &mut [f64]) -> Result<()> {
        self.check(s, out)?;
        let k = self.nearest(s);
        let ck = self.centers[k];
        let mut sum = 0.0;
        for (i, (o, &c)) in out.iter_mut().zip(&self.centers).enumerate() {
            // e_i - e_k = -((s - c_i)^2 - (s - c_k)^2) / (2 sigma^2), factored so that
            // it cannot overflow into inf - inf.
            *o = if i == k {
                1.0
            } else {
                (-((ck - c) * (2.0 * s - c - ck)) * self.inv_two_sigma2).exp()
            };
            sum += *o;
        }
        for o in out.iter_mut() {
            *o /= sum;
        }
        Ok(())
    }

    /// The nearest center $k$ of `s` and the scaled offset from it,
    /// $x = (s - c_k) / (\Delta c / 2)$, for sums over many samples by a
    /// [`WindowQuadrature`](crate::WindowQuadrature) (whose
    /// [`window_of`](crate::WindowQuadrature::window_of) gives the same first
    /// kernel as [`GaussianBasis::window_into`]): within rounding of
    /// $[-1, 1]$ inside the interval, beyond it outside.
    ///
    /// # Errors
    /// [`Error::NonFinitePhase`] if `s` is not finite.
    #[inline(always)]
    pub fn window_offset(&self, s: f64) -> Result<(usize, f64)> {
        if !s.is_finite() {
            return Err(Error::NonFinitePhase { phase: s });
        }
        let k = self.nearest(s);
        Ok((k, 2.0 * (s - self.centers[k]) / self.spacing))
    }

    /// Number $L$ of kernels [`GaussianBasis::window_into`] evaluates.
    #[must_use]
    pub fn window_len(&self) -> usize {
        self.window
    }

    /// The kernels around `s` relative to the nearest one (which is exactly
    /// 1); returns `first`, the index of the window's first kernel:
    /// `out[j]` $= e^{-(c_k - c_i)(2s - c_i - c_k) / (2\sigma^2)}$ for
    /// $i = \text{first} + j < N$, $j < L$. The normalised features are
    /// `out[j]` divided by the sum of `out`; every kernel outside the window
    /// has a normalised value below `f64::EPSILON` (see the type's docs).
    /// Allocation-free; the `exp` is a vectorised polynomial within one unit in
    /// the last place.
    ///
    /// # Errors
    /// [`Error::BufferLength`] if `out.len() != window_len()`,
    /// [`Error::NonFinitePhase`] if `s` is not finite.
    pub fn window_into(&self, s: f64, out: &mut [f64]) -> Result<usize> {
        check_len(out, self.window)?;
        if !s.is_finite() {
            return Err(Error::NonFinitePhase { phase: s });
        }
        let n = self.n_kernels();
        let k = self.nearest(s);
        let first = crate::interval_window_start(k, n, self.window);
        let ck = self.centers[k];
        let centers = self.centers.get(first..first + self.window).unwrap_or(&[]);
        let scale = self.inv_two_sigma2;
        self.simd.run(
            #[inline(always)]
            || {
                for (o, &c) in out.iter_mut().zip(centers) {
                    // As `normalized_into`, factored so that it cannot overflow.
                    *o = exp_nonpositive(-((ck - c) * (2.0 * s - c - ck)) * scale);
                }
            },
        );
        Ok(first)
    }

    /// The window of [`GaussianBasis::window_into`] from two `exp`s and a
    /// recurrence, for the real-time path; the same `first`, and each value
    /// $\psi$ within $48\,\varepsilon\,(1 + |\ln\psi|)$ relative of
    /// `window_into`'s (about $10^{-14}$ near the peak; both round their
    /// exponents their own way, and `exp` turns an exponent's rounding into
    /// relative error; the test `fast_gaussian_window_matches_exact_window`
    /// checks it over the interval for several widths, measured worst 40.5).
    ///
    /// With the nearest center $c_k$, $t = s - c_k$ and $c_{k+j} = c_k + j
    /// \Delta c$, the exponent is $j \Delta c (2t - j \Delta c) / (2\sigma^2)$,
    /// so `out` holds $r^{j} g_{|j|}$ with $r = e^{\pm t \Delta c / \sigma^2}$
    /// (one `exp` per direction, powers by repeated multiplication) and the
    /// precomputed $g_j = e^{-j^2 \Delta c^2 / (2\sigma^2)}$. Each power adds
    /// at most one rounding and the ratio's own error (a few ulp) $|j| \le L - 1$
    /// times; inside the interval $|t| \le \Delta c / 2$ bounds every power
    /// well inside the `f64` range. Outside $[s_0, s_1]$, and for kernels too
    /// narrow for that bound, it is [`GaussianBasis::window_into`].
    ///
    /// # Errors
    /// As [`GaussianBasis::window_into`].
    pub fn fast_window_into(&self, s: f64, out: &mut [f64]) -> Result<usize> {
        self.fast_window_inline(s, out)
    }

    /// [`GaussianBasis::fast_window_into`] inlined into the caller: for a
    /// per-sample loop compiled for wider vectors
    /// ([`cyclic_simd::vectorized`]), which then takes the window's loops with
    /// it (the same bits). A real-time step calls the out-of-line one, so its
    /// other paths keep their code.
    ///
    /// # Errors
    /// As [`GaussianBasis::window_into`].
    #[inline(always)]
    pub fn fast_window_inline(&self, s: f64, out: &mut [f64]) -> Result<usize> {
        if self.offsets.is_empty() || !(s >= self.s0 && s <= self.s1) {
            return self.window_into(s, out);
        }
        check_len(out, self.window)?;
        let n = self.n_kernels();
        let k = self.nearest(s);
        let first = crate::interval_window_start(k, n, self.window);
        let x = self.ratio_scale * (s - self.centers[k]);
        let up = exp_nonpositive(x);
        let down = exp_nonpositive(-x);
        // The powers r^|j| first (two chains of products, in order), then
        // each times its g_|j| (independent lanes; g_0 = 1 leaves the
        // nearest kernel's 1 exact): the same operations on each value as
        // forming `power * g` beside the chain.
        let (left, right) = out.split_at_mut(k - first);
        let mut power = 1.0;
        for o in left.iter_mut().rev() {
            power *= down;
            *o = power;
        }
        if let Some((middle, right)) = right.split_first_mut() {
            *middle = 1.0;
            let mut power = 1.0;
            for o in right {
                power *= up;
                *o = power;
            }
        }
        let from = self.window - 1 - (k - first);
        let offsets = self.offsets.get(from..).unwrap_or(&[]);
        for (o, &g) in out.iter_mut().zip(offsets) {
            *o *= g;
        }
        Ok(first)
    }

    /// Index of the center nearest to `s` (uniform spacing).
    #[inline(always)]
    fn nearest(&self, s: f64) -> usize {
        let n = self.n_kernels();
        if n == 1 {
            return 0;
        }
        #[allow(clippy::cast_precision_loss)]
        let last = (n - 1) as f64;
        // Clamped first, then rounded: the same index as rounding first,
        // since `last` is a whole number.
        round_clamped((s - self.s0) / self.spacing, last).min(n - 1)
    }
}

/// `x.clamp(0, last).round()` as an index for `last` a whole number below
/// 2^52: truncation and the exact remainder, rounding halves up as
/// [`f64::round`] does (which the default `x86-64` target calls out of line);
/// NaN gives 0, as `f64::round(NaN) as usize` does.
#[inline(always)]
fn round_clamped(x: f64, last: f64) -> usize {
    let x = x.clamp(0.0, last);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // in [0, last]
    let k = x as usize;
    #[allow(clippy::cast_precision_loss)] // k <= last < 2^52
    let rest = x - k as f64;
    k + usize::from(rest >= 0.5)
}

impl TryFrom<GaussianSpec> for GaussianBasis {
    type Error = Error;
    fn try_from(spec: GaussianSpec) -> Result<Self> {
        Self::new(spec.config, spec.s0, spec.s1)
    }
}

impl From<GaussianBasis> for GaussianSpec {
    fn from(basis: GaussianBasis) -> Self {
        Self {
            config: basis.config,
            s0: basis.s0,
            s1: basis.s1,
        }
    }
}

crate::impl_basis!(GaussianBasis);

#[cfg(test)]
mod tests {
    use super::{GaussianBasis, round_clamped};
    use crate::{GaussianConfig, exp::exp_nonpositive};

    /// The fast window as the recurrence forms it value by value:
    /// `power *= r; out = power * g` walking out from the nearest kernel.
    fn recurrence_window(basis: &GaussianBasis, s: f64, out: &mut [f64]) -> usize {
        let (n, l) = (basis.centers.len(), basis.window);
        let k = basis.nearest(s);
        let first = k.saturating_sub(l / 2).min(n - l);
        let x = basis.ratio_scale * (s - basis.centers[k]);
        let g = |j: usize| basis.offsets[l - 1 + j];
        out[k - first] = 1.0;
        for (r, step) in [(exp_nonpositive(x), 1_isize), (exp_nonpositive(-x), -1)] {
            let mut power = 1.0;
            let mut i = (k - first) as isize + step;
            let mut j = 1;
            while (0..l as isize).contains(&i) {
                power *= r;
                out[i as usize] = power * g(j);
                i += step;
                j += 1;
            }
        }
        first
    }

    /// The powers formed first and multiplied by their offsets after give
    /// the bits of the value-by-value recurrence, at phases across the
    /// interval (every nearest kernel, the window clamped at both ends) for
    /// several widths and kernel counts.
    #[test]
    fn fast_window_has_the_recurrence_bits() {
        for (n_kernels, width_factor) in [(50, 1.0), (25, 1.0), (50, 0.6), (12, 1.4), (7, 2.0)] {
            let config = GaussianConfig {
                n_kernels,
                width_factor,
            };
            let basis = GaussianBasis::new(config, -1.0, 5.5).unwrap();
            assert!(!basis.offsets.is_empty());
            let l = basis.window_len();
            let (mut fast, mut plain) = (vec![0.0; l], vec![0.0; l]);
            for step in 0..=3000 {
                let s = -1.0 + 6.5 * f64::from(step) / 3000.0;
                let first = basis.fast_window_into(s, &mut fast).unwrap();
                assert_eq!(first, recurrence_window(&basis, s, &mut plain));
                for (a, b) in fast.iter().zip(&plain) {
                    assert_eq!(a.to_bits(), b.to_bits(), "s {s}, {n_kernels} kernels");
                }
            }
        }
    }

    #[test]
    fn round_clamped_is_clamp_then_round() {
        let last = 49.0;
        let mut xs = vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            -0.5,
            48.5,
            49.5,
            1e300,
        ];
        for k in -3..55 {
            let k = f64::from(k);
            for d in [0.0, 0.5, -0.5, 0.25, 0.75, 1e-9, -1e-9] {
                xs.push(k + d);
            }
        }
        // Either side of every half from 0.5 up (positive, so the next
        // bit pattern below is the next number below).
        for k in 0..55 {
            let half = f64::from(k) + 0.5;
            xs.extend([
                f64::from_bits(half.to_bits() - 1),
                f64::from_bits(half.to_bits() + 1),
            ]);
        }
        for x in xs {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let want = x.round().clamp(0.0, last) as usize;
            assert_eq!(round_clamped(x, last), want, "x = {x:e}");
        }
    }
}
