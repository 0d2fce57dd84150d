//! von Mises kernels on the phase circle (paper eq. 5).

use serde::{Deserialize, Serialize};

use crate::{
    BasisConfig, Error, Result, check_len,
    exp::{exp_nonpositive, exp_pair},
};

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
    /// The precomputed pair factors of [`VonMisesBasis::fast_window_into`].
    pairs: Pairs,
    /// $N / 2\pi$ and the spacing $2\pi / N$ of uniform centers (no
    /// division per evaluation; the same values as computed in place).
    per_radian: f64,
    spacing: f64,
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
        let pairs = if config.centers.is_none() && window < n {
            Pairs::new(n, h, window / 2)
        } else {
            Pairs::default()
        };
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let (per_radian, spacing) = (
            n as f64 / std::f64::consts::TAU,
            std::f64::consts::TAU / n as f64,
        );
        Ok(Self {
            config,
            h,
            centers,
            cos_half,
            sin_half,
            window,
            pairs,
            per_radian,
            spacing,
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
        let first = if self.window == n {
            0
        } else {
            self.window_start(self.nearest_center(phi).0)
        };
        let half = self.window / 2;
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

    /// The same window as [`VonMisesBasis::window_into`] (same `first`, same
    /// layout, the middle entry exactly 1) for the real-time step, with half
    /// the full `exp` evaluations and no `sin_cos` call or integer division.
    ///
    /// Relative to the nearest center $c_k$, with $\theta = \phi - c_k$
    /// ($|\theta| \le \Delta / 2$), the kernel $j$ places away has the
    /// exponent (relative to kernel $k$)
    ///
    /// $$h(\cos(\theta - j\Delta) - \cos\theta) = -h a_j + u\, a_j + Q\, b_j, \quad
    ///   a_j = 2\sin^2\tfrac{j\Delta}{2}, \ b_j = \sin j\Delta, \
    ///   u = h (1 - \cos\theta), \ Q = h \sin\theta,$$
    ///
    /// so the kernels $k \pm j$ are $e^{-h a_j}\, e^{u a_j}\, e^{\pm Q b_j}$:
    /// $e^{-h a_j}$ is precomputed, $e^{u a_j}$ has a small argument
    /// ($0 \le u\, a_j \le 2h \sin^2(\Delta/4)\, a_j$) and is a Taylor
    /// polynomial, and the pair shares one range reduction and polynomial for
    /// $e^{\pm Q b_j}$ (its even and odd parts).
    /// $\sin\theta$ and $1 - \cos\theta$ are short Taylor polynomials
    /// (to rounding for $|\theta| \le 0.2$, i.e. $N \ge 16$).
    ///
    /// Error bound: the Taylor degree is the smallest for which the
    /// truncation of every $e^{u a_j}$ times the largest value its kernel can
    /// have in the window is below $\varepsilon / 8$ (degree 6 for the
    /// defaults and the preset of Gams et al.); the roundings are then a few units in the last place of
    /// each entry's exponent, $h a_j$ and $Q b_j$, of the same size as those of
    /// [`VonMisesBasis::window_into`]'s $2h(t_k^2 - t_i^2)$. For kernels not
    /// much narrower than the spacing, $h \Delta^2 \le 4$, every normalised
    /// feature is within $(4\sqrt h + 8)\,\varepsilon$ of
    /// [`VonMisesBasis::window_into`]'s (measured $9.3\,\varepsilon$ for the
    /// defaults, $25\,\varepsilon$ for the preset of Gams et al.), and a
    /// forcing term from it within
    /// $(2 (N - L) + 4\sqrt h + 16)\, \varepsilon\, A \max_i |w_i|$ of the
    /// full sum ($2.2 \cdot 10^{-14} A \max_i |w_i|$ for the defaults).
    /// Explicit centers, windows of all $N$ kernels and narrower kernels
    /// ($h \Delta^2 > 4$) fall back to
    /// [`VonMisesBasis::window_into`].
    ///
    /// # Errors
    /// As [`VonMisesBasis::window_into`].
    #[inline]
    pub fn fast_window_into(&self, phi: f64, out: &mut [f64]) -> Result<usize> {
        let pairs = &self.pairs;
        if pairs.degree == 0 {
            return self.window_into(phi, out);
        }
        let (first, u, q) = self.pair_arguments(phi, out)?;
        pair_kernel(pairs, u, q, out);
        Ok(first)
    }

    /// [`VonMisesBasis::fast_window_into`]'s window handed to `then` as
    /// `then(first, window)`, with `then` compiled into the same
    /// vector-dispatched code as the kernel pairs: a consumer of the window
    /// (a weighted sum over it) reads it while it is fresh, with no second
    /// dispatch. The window has the same bits as `fast_window_into` writes;
    /// up to 33 kernels it is formed on the stack (`scratch` is not written),
    /// beyond that and for [`VonMisesBasis::window_into`]'s fallback in
    /// `scratch`.
    ///
    /// # Errors
    /// As [`VonMisesBasis::window_into`] (`scratch` must be one window
    /// long); `then` is not called then.
    // Always inlined: a batch of steady steps calls it in its loop, where
    // the call frame cost about 27 instructions per step.
    #[inline(always)]
    pub fn fast_window_with<R>(
        &self,
        phi: f64,
        scratch: &mut [f64],
        then: impl FnOnce(usize, &[f64]) -> R,
    ) -> Result<R> {
        let pairs = &self.pairs;
        if pairs.degree == 0 {
            let first = self.window_into(phi, scratch)?;
            return Ok(pairs.simd.run(
                #[inline(always)]
                || then(first, scratch),
            ));
        }
        let (first, u, q) = self.pair_arguments(phi, scratch)?;
        // As `pair_kernel`: the degree chosen inside the dispatched code
        // (degree 0 took `window_into` above).
        Ok(pairs.simd.run(
            #[inline(always)]
            || {
                with_pair_degree!(
                    pairs.degree,
                    D => pair_stack_window::<D, R>(pairs, u, q, scratch, first, then),
                    _ => pair_stack_window::<14, R>(pairs, u, q, scratch, first, then)
                )
            },
        ))
    }

    /// The argument checks of [`VonMisesBasis::fast_window_into`] for its
    /// buffer `out`, then the window's first kernel and the pair arguments
    /// $u = h (1 - \cos\theta)$, $Q = h \sin\theta$.
    #[inline(always)]
    fn pair_arguments(&self, phi: f64, out: &[f64]) -> Result<(usize, f64, f64)> {
        check_len(out, self.window)?;
        if !phi.is_finite() {
            return Err(Error::NonFinitePhase { phase: phi });
        }
        let (k, theta) = self.nearest_center(phi);
        let (sin, versine) = small_sin_versine(theta);
        Ok((self.window_start(k), self.h * versine, self.h * sin))
    }

    /// The nearest center $k$ of `phi` and the scaled offset from it,
    /// $x = (\phi - c_k) / (\Delta / 2)$ (within rounding of $[-1, 1]$),
    /// for sums over many phases by a
    /// [`WindowQuadrature`](crate::WindowQuadrature), whose
    /// [`window_of`](crate::WindowQuadrature::window_of) gives the same
    /// first kernel as [`VonMisesBasis::window_into`] (meaningful for
    /// uniform centers).
    ///
    /// # Errors
    /// [`Error::NonFinitePhase`] if `phi` is not finite.
    #[inline(always)]
    pub fn window_offset(&self, phi: f64) -> Result<(usize, f64)> {
        if !phi.is_finite() {
            return Err(Error::NonFinitePhase { phase: phi });
        }
        let (k, theta) = self.nearest_center(phi);
        Ok((k, 2.0 * self.per_radian * theta))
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
    /// phase by index arithmetic, and the phase relative to that center,
    /// $\phi - k \Delta$ (with $k$ before the reduction modulo $N$, so
    /// within $\Delta / 2$ of 0 up to rounding).
    #[inline]
    fn nearest_center(&self, phi: f64) -> (usize, f64) {
        let n = self.n_kernels();
        // Far from the first turns, reduce exactly first (the cast below
        // would saturate).
        let phi = if phi.abs() < 1e9 {
            phi
        } else {
            phi.rem_euclid(std::f64::consts::TAU)
        };
        let x = phi * self.per_radian + 0.5;
        // floor(x) without a libm call: truncate, then step down for negative x.
        #[allow(clippy::cast_possible_truncation)] // |x| < 2^53 here
        let mut k = x as i64;
        #[allow(clippy::cast_precision_loss)]
        if (k as f64) > x {
            k -= 1;
        }
        // The center as `uniform_circle` computes it (for k < N).
        #[allow(clippy::cast_precision_loss)]
        let relative = phi - self.spacing * k as f64;
        #[allow(
            clippy::cast_possible_wrap,
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss
        )]
        let k = if (0..n as i64).contains(&k) {
            k as usize
        } else if k == n as i64 {
            // The common case of a phase just below 2 pi: no division.
            0
        } else {
            k.rem_euclid(n as i64) as usize // in [0, n)
        };
        (k, relative)
    }

    /// The window's first kernel for the nearest center `k < N`:
    /// $(k - m) \bmod N$, without a division.
    #[inline]
    fn window_start(&self, k: usize) -> usize {
        crate::circle_window_start(k, self.n_kernels(), self.window)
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

/// Factors of the kernel pairs $k \pm j$, $j = 1, \dots, m$, of
/// [`VonMisesBasis::fast_window_into`] (see there): $a_j$, $b_j$,
/// $e^{-h a_j}$, and the Taylor degree of $e^{u a_j}$ (0: not usable).
#[derive(Debug, Clone, Default, PartialEq)]
struct Pairs {
    /// Padded with zeros to whole groups of [`PAIR_GROUP`].
    a: Vec<f64>,
    b: Vec<f64>,
    e: Vec<f64>,
    degree: usize,
    /// The pair loop's lanes are AVX2 vectors where the processor has them
    /// (same bits).
    simd: cyclic_simd::Dispatch,
}

/// Widest $h \Delta^2$ for [`VonMisesBasis::fast_window_into`] (defaults:
/// 0.79; the preset of Gams et al.: 1.97).
const NARROW: f64 = 4.0;

/// Taylor degrees [`Pairs`] can use, each with its own monomorphised loop.
const PAIR_DEGREES: [usize; 6] = [4, 6, 8, 10, 12, 14];

impl Pairs {
    /// The factors for `n` uniform kernels of width `h` and a window of
    /// `2 half + 1 < n` kernels.
    fn new(n: usize, h: f64, half: usize) -> Self {
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let spacing = std::f64::consts::TAU / n as f64;
        #[allow(clippy::cast_precision_loss)]
        let angle = |j: usize| j as f64 * spacing;
        let sin2 = |x: f64| x.sin() * x.sin();
        let a: Vec<f64> = (1..=half).map(|j| 2.0 * sin2(0.5 * angle(j))).collect();
        let b: Vec<f64> = (1..=half).map(|j| angle(j).sin()).collect();
        let e: Vec<f64> = a.iter().map(|&a| (-h * a).exp()).collect();
        // Largest u (theta up to half a spacing, with the window's margin)
        // and |Q|.
        let theta = 0.5001 * spacing;
        let u_max = 2.0 * h * sin2(0.5 * theta);
        let q_max = h * theta.sin();
        let nearest = sin2(0.5 * theta);
        // The largest value kernel j can have: it is at least (j - 1/2)
        // spacings from the phase.
        #[allow(clippy::cast_precision_loss)]
        let largest = |j: usize| {
            (-2.0 * h * (sin2(0.5 * (j as f64 - 0.5) * spacing) - nearest))
                .exp()
                .min(1.0)
        };
        // Kernels much narrower than the spacing (h spacing^2 > 4) would add
        // large cancelling exponents; they use `window_into`.
        let in_range = h * spacing * spacing <= NARROW
            && a.iter()
                .zip(&b)
                .all(|(&a, &b)| h * a + q_max * b.abs() <= 600.0 && (-h * a).exp() > 0.0);
        let degree = PAIR_DEGREES
            .into_iter()
            .find(|&d| {
                a.iter().enumerate().all(|(i, &a)| {
                    let z = u_max * a;
                    // z^(d+1) / (d+1)!, the Taylor remainder relative to e^z.
                    #[allow(clippy::cast_precision_loss)]
                    let remainder = (1..=d + 1).fold(1.0, |r, k| r * z / k as f64);
                    remainder * largest(i + 1) <= f64::EPSILON / 8.0
                })
            })
            .filter(|_| in_range && half > 0)
            .unwrap_or(0);
        // Zeros up to whole groups of the pair loop.
        let (mut a, mut b, mut e) = (a, b, e);
        let padded = a.len().next_multiple_of(PAIR_GROUP);
        a.resize(padded, 0.0);
        b.resize(padded, 0.0);
        e.resize(padded, 0.0);
        Self {
            a,
            b,
            e,
            degree,
            simd: cyclic_simd::Dispatch::detect(),
        }
    }
}

/// $1 / k!$, $k = 0, \dots, 14$.
const INV_FACTORIAL: [f64; 15] = {
    let mut c = [1.0; 15];
    let mut k = 1;
    while k < 15 {
        c[k] = c[k - 1] / k as f64;
        k += 1;
    }
    c
};

/// The window around kernel $k$ into `out` ([`centred_pairs`]), kernels
/// $k \pm j$ for $j = 1, \dots, m$: $e^{-h a_j} e^{u a_j} e^{\pm Q b_j}$ with
/// $e^{u a_j}$ to the Taylor degree of `pairs` (a [`PAIR_DEGREES`] entry,
/// each its own monomorphised loop, chosen inside the dispatched code: one
/// call per window) and $e^{\pm Q b_j}$ from one [`exp_pair`], compiled for
/// AVX2 where the processor has it (the same operations on four lanes
/// instead of two: the same bits). A degree of 0 (not usable) writes nothing.
#[inline(always)]
fn pair_kernel(pairs: &Pairs, u: f64, q: f64, out: &mut [f64]) {
    pairs.simd.run(
        #[inline(always)]
        || with_pair_degree!(pairs.degree, D => centred_pairs::<D>(pairs, u, q, out), _ => ()),
    );
}

/// `$body` with the const `$d` set to `$degree` where that is a
/// [`PAIR_DEGREES`] entry (each its own monomorphised code), else `$other`.
macro_rules! with_pair_degree {
    ($degree:expr, $d:ident => $body:expr, _ => $other:expr) => {
        with_pair_degree!(@arms $degree, $d, $body, $other, [4, 6, 8, 10, 12, 14])
    };
    (@arms $degree:expr, $d:ident, $body:expr, $other:expr, [$($n:literal),*]) => {
        match $degree {
            $($n => {
                const $d: usize = $n;
                $body
            })*
            _ => $other,
        }
    };
}
use with_pair_degree;

/// The window of [`pair_loop`] in `out`: its middle entry 1 (kernel $k$),
/// kernel $k + j$ at `m + j` and $k - j$ at `m - j`, `m = out.len() / 2`.
#[inline(always)]
fn centred_pairs<const D: usize>(pairs: &Pairs, u: f64, q: f64, out: &mut [f64]) {
    let (left, right) = out.split_at_mut(out.len() / 2);
    if let Some((middle, right)) = right.split_first_mut() {
        *middle = 1.0;
        pair_loop::<D>(pairs, u, q, left, right);
    }
}

/// `then(first, window)` with the window of [`pair_loop`] (the middle entry
/// 1, kernel $k + j$ at `m + j`, $k - j$ at `m - j`), in the caller's
/// dispatched code: on the stack, each pair stored straight to its two
/// places (the lower half in reverse), so the window is never copied; more
/// than [`MAX_PAIRS`] pairs (or factors too short) go through [`pair_loop`]
/// into `scratch` (one window long).
#[inline(always)]
fn pair_stack_window<const D: usize, R>(
    pairs: &Pairs,
    u: f64,
    q: f64,
    scratch: &mut [f64],
    first: usize,
    then: impl FnOnce(usize, &[f64]) -> R,
) -> R {
    let m = scratch.len() / 2;
    let padded = m.next_multiple_of(PAIR_GROUP);
    if padded > MAX_PAIRS || pairs.a.len() < padded {
        centred_pairs::<D>(pairs, u, q, scratch);
        return then(first, scratch);
    }
    // Kernel k - j at MAX_PAIRS - j, k at MAX_PAIRS, k + j at MAX_PAIRS + j;
    // the padded pairs land outside the window.
    let mut window = [0.0; 2 * MAX_PAIRS + 1];
    window[MAX_PAIRS] = 1.0;
    let (a, b, e) = (&pairs.a[..padded], &pairs.b[..padded], &pairs.e[..padded]);
    for j in 0..padded {
        (window[MAX_PAIRS + 1 + j], window[MAX_PAIRS - 1 - j]) = pair::<D>(a[j], b[j], e[j], u, q);
    }
    then(
        first,
        window.get(MAX_PAIRS - m..=MAX_PAIRS + m).unwrap_or(&[]),
    )
}

/// Pairs per vector group: the loop runs over whole groups, so the
/// compiler's vectors leave no scalar remainder (the factors are padded with
/// zeros, whose kernels are 0 and dropped).
const PAIR_GROUP: usize = 4;

/// Most pairs computed through the stack buffers of [`pair_loop`] (windows
/// up to 33 kernels; wider ones are written in place).
const MAX_PAIRS: usize = 16;

/// The loop of [`pair_kernel`].
#[inline(always)]
fn pair_loop<const D: usize>(pairs: &Pairs, u: f64, q: f64, left: &mut [f64], right: &mut [f64]) {
    let m = right.len().min(left.len());
    let padded = m.next_multiple_of(PAIR_GROUP);
    if padded <= MAX_PAIRS && pairs.a.len() >= padded {
        let mut up = [0.0; MAX_PAIRS];
        let mut down = [0.0; MAX_PAIRS];
        let (a, b, e) = (&pairs.a[..padded], &pairs.b[..padded], &pairs.e[..padded]);
        for j in 0..padded {
            (up[j], down[j]) = pair::<D>(a[j], b[j], e[j], u, q);
        }
        for j in 0..m {
            right[j] = up[j];
            left[m - 1 - j] = down[j];
        }
        return;
    }
    let factors = pairs.a.iter().zip(&pairs.b).zip(&pairs.e);
    // `left` in order of j first, reversed below.
    for ((((&a, &b), &e), r), l) in factors.zip(right.iter_mut()).zip(left.iter_mut()) {
        (*r, *l) = pair::<D>(a, b, e, u, q);
    }
    left.reverse();
}

/// Kernels $k + j$ and $k - j$ from $a_j$, $b_j$ and $e^{-h a_j}$.
#[inline(always)]
fn pair<const D: usize>(a: f64, b: f64, e: f64, u: f64, q: f64) -> (f64, f64) {
    let z = u * a;
    // sum_{k <= D} z^k / k! as 1 + z (1 + z (1/2 + ...)).
    let mut tail = INV_FACTORIAL[D];
    for k in (1..D).rev() {
        tail = tail * z + INV_FACTORIAL[k];
    }
    let scaled = e * (1.0 + z * tail);
    let (up, down) = exp_pair(q * b);
    (scaled * up, scaled * down)
}

/// Largest angle for the Taylor polynomials of [`small_sin_versine`]: there
/// the first terms left out are below $10^{-18}$ relative ($|\theta|$ of
/// [`VonMisesBasis::fast_window_into`] is at most $\pi / N$, so $N \ge 16$).
const SMALL_ANGLE: f64 = 0.2;

/// $(\sin\theta, 1 - \cos\theta)$ without cancellation: Taylor polynomials
/// in $z = \theta^2$ to $\theta^{13}$ and $\theta^{12}$ for
/// $|\theta| \le$ [`SMALL_ANGLE`], evaluated by Estrin's scheme (a short
/// dependency chain: the step waits on it), and
/// $(2 \sin\frac\theta2 \cos\frac\theta2, 2 \sin^2\frac\theta2)$ from `sin_cos` beyond.
#[inline]
fn small_sin_versine(theta: f64) -> (f64, f64) {
    if theta.abs() > SMALL_ANGLE {
        let (s, c) = (0.5 * theta).sin_cos();
        return (2.0 * (s * c), 2.0 * (s * s));
    }
    // sin = theta (1 + z S(z)), versine = z / 2 + z^2 V(z).
    const S: [f64; 6] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5_040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
    ];
    const V: [f64; 6] = [
        -1.0 / 24.0,
        1.0 / 720.0,
        -1.0 / 40_320.0,
        1.0 / 3_628_800.0,
        -1.0 / 479_001_600.0,
        1.0 / 87_178_291_200.0,
    ];
    let z = theta * theta;
    let (z2, z4) = (z * z, (z * z) * (z * z));
    let estrin =
        |c: &[f64; 6]| ((c[0] + c[1] * z) + z2 * (c[2] + c[3] * z)) + z4 * (c[4] + c[5] * z);
    (theta + theta * (z * estrin(&S)), 0.5 * z + z2 * estrin(&V))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispatched_pair_loop_is_the_loop_of_its_degree() {
        let mut basis = VonMisesBasis::new(BasisConfig::default()).unwrap();
        let l = basis.window_len();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        // Near half a spacing from a center: the largest u, where the
        // degrees differ most.
        let phi = 2.0 + 0.49 * basis.spacing;
        let mut by_degree = Vec::new();
        for degree in PAIR_DEGREES {
            basis.pairs.degree = degree;
            let mut out = vec![0.0; l];
            let first = basis.fast_window_into(phi, &mut out).unwrap();
            // The loop of that degree, called directly as built.
            let (k, theta) = basis.nearest_center(phi);
            let (sin, versine) = small_sin_versine(theta);
            let (u, q) = (basis.h * versine, basis.h * sin);
            let mut expected = vec![0.0; l];
            let (left, rest) = expected.split_at_mut(l / 2);
            let (middle, right) = rest.split_first_mut().unwrap();
            *middle = 1.0;
            let pairs = &basis.pairs;
            match degree {
                4 => pair_loop::<4>(pairs, u, q, left, right),
                6 => pair_loop::<6>(pairs, u, q, left, right),
                8 => pair_loop::<8>(pairs, u, q, left, right),
                10 => pair_loop::<10>(pairs, u, q, left, right),
                12 => pair_loop::<12>(pairs, u, q, left, right),
                _ => pair_loop::<14>(pairs, u, q, left, right),
            }
            assert_eq!(bits(&out), bits(&expected), "degree {degree}");
            assert_eq!(first, basis.window_start(k));
            by_degree.push(bits(&out));
        }
        // The degrees are told apart (4 is too short here).
        assert_ne!(by_degree[0], by_degree[1]);
        // Degree 0: the plain window.
        basis.pairs.degree = 0;
        let (mut fast, mut plain) = (vec![0.0; l], vec![0.0; l]);
        let first = basis.fast_window_into(phi, &mut fast).unwrap();
        assert_eq!(first, basis.window_into(phi, &mut plain).unwrap());
        assert_eq!(bits(&fast), bits(&plain));
    }

    #[test]
    fn the_window_handed_on_has_the_bits_of_the_written_window() {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        // The defaults, the preset of Gams et al., a window wider than the
        // stack's (39 kernels), few pairs, the fallbacks (too narrow; all
        // kernels; explicit centers).
        let configs = [
            (50, 1.0),
            (50, 2.5),
            (200, 1.0),
            (20, 1.0),
            (50, 100.0),
            (5, 1.0),
        ]
        .map(|(n_kernels, width_factor)| BasisConfig {
            n_kernels,
            width_factor,
            centers: None,
        });
        let explicit = BasisConfig {
            n_kernels: 4,
            width_factor: 1.0,
            centers: Some(vec![0.0, 1.0, 2.5, 4.0]),
        };
        let mut paths = [false; 3];
        for config in configs.into_iter().chain([explicit]) {
            let basis = VonMisesBasis::new(config).unwrap();
            let l = basis.window_len();
            // On the stack, in the scratch, through `window_into`.
            let path = match basis.pairs.degree {
                0 => 2,
                _ if l > 2 * MAX_PAIRS + 1 => 1,
                _ => 0,
            };
            paths[path] = true;
            for i in -700..700 {
                // Phases on and between the centers, past 2 pi and negative.
                let phi = 0.0137 * f64::from(i) + 1e-3 * f64::from(i % 7);
                let mut written = vec![0.0; l];
                let first = basis.fast_window_into(phi, &mut written).unwrap();
                let mut scratch = vec![f64::NAN; l];
                let (handed, window) = basis
                    .fast_window_with(phi, &mut scratch, |first, w| (first, bits(w)))
                    .unwrap();
                assert_eq!((handed, window), (first, bits(&written)), "{phi}, L {l}");
            }
            // The checks of `fast_window_into`, and `then` is not called.
            let mut short = vec![0.0; l + 1];
            assert!(
                basis
                    .fast_window_with(0.1, &mut short, |_, _| unreachable!())
                    .is_err()
            );
            let mut scratch = vec![0.0; l];
            let nan = basis.fast_window_with(f64::NAN, &mut scratch, |_, _| unreachable!());
            assert!(nan.is_err());
        }
        assert_eq!(paths, [true; 3]);
    }

    #[test]
    fn pair_degrees_of_the_presets() {
        let degree = |n_kernels, width_factor| {
            VonMisesBasis::new(BasisConfig {
                n_kernels,
                width_factor,
                centers: None,
            })
            .unwrap()
            .pairs
            .degree
        };
        // The defaults (h = N = 50) and the preset of Gams et al. (h = 125).
        assert_eq!(degree(50, 1.0), 6);
        assert_eq!(degree(50, 2.5), 6);
        // Too narrow (h spacing^2 = 79): the plain window.
        assert_eq!(degree(50, 100.0), 0);
        // Every kernel in the window: the plain window.
        assert_eq!(degree(5, 1.0), 0);
    }

    #[test]
    fn small_sin_and_versine_match_std_to_an_ulp() {
        for i in -2000..=2000 {
            let theta = SMALL_ANGLE * f64::from(i) / 2000.0;
            let (sin, versine) = small_sin_versine(theta);
            let half = (0.5 * theta).sin();
            let exact = 2.0 * half * half;
            assert!(
                (sin - theta.sin()).abs() <= f64::EPSILON * theta.abs().max(1e-300),
                "{theta}"
            );
            assert!(
                (versine - exact).abs() <= 2.0 * f64::EPSILON * exact.max(1e-300),
                "{theta}"
            );
        }
        // Beyond the Taylor range: from sin_cos.
        let (sin, versine) = small_sin_versine(0.7);
        assert!((sin - 0.7_f64.sin()).abs() < 1e-16);
        assert!((versine - (1.0 - 0.7_f64.cos())).abs() < 1e-16);
    }
}
