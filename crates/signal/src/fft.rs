//! A small radix-2 complex FFT, used for autocorrelations.
//!
//! The autocorrelation sums $s_k = \sum_{i < W - k} y_i\\,y_{i+k}$, $k \le K$,
//! come from the circular ones of $y$ zero-padded to the power of two
//! $n \ge W$: the inverse transform of $|Y|^2$ is
//! $c_k = \sum_i y_i\\,y_{(i+k) \bmod n} = s_k + s_{n-k}$, and the wrapped
//! part $s_{n-k} = \sum_{j < W + k - n} y_j\\,y_{j+n-k}$ (no term at all when
//! $W + k \le n$) is summed directly and taken off. For the rough period's
//! lags $K \le W/3$ that is a short sum, and the transform is half the
//! length a linear correlation by padding to $2W$ would need.
//! Deterministic: fixed butterfly order, twiddles from `sin`/`cos`, the
//! wrapped terms summed in index order.

use std::borrow::Cow;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Transform length whose twiddles are computed once per process and shared
/// (the rough period transforms at most `MAX_ACF_SAMPLES` samples).
const SHARED_SIZE: usize = crate::rough_period::MAX_ACF_SAMPLES;

/// Twiddles of every stage up to length `size` (a power of two): the stage of
/// length `len` holds `exp(-2 pi i k / len)`, `k = 0 .. len/2`, at
/// `len/2 .. len`. A stage's values do not depend on `size`, so the table of
/// a larger size serves every smaller one.
fn twiddles(size: usize) -> (Vec<f64>, Vec<f64>) {
    let mut cos = vec![0.0; size];
    let mut sin = vec![0.0; size];
    let mut len = 2;
    while len <= size {
        for k in 0..len / 2 {
            let angle = 2.0 * PI * k as f64 / len as f64;
            cos[len / 2 + k] = angle.cos();
            sin[len / 2 + k] = angle.sin();
        }
        len <<= 1;
    }
    (cos, sin)
}

/// Bit reversal of `0 .. SHARED_SIZE` over its `log2(SHARED_SIZE)` bits,
/// computed on first use.
fn shared_reversal() -> &'static [u32] {
    static TABLE: OnceLock<Vec<u32>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let shift = usize::BITS - SHARED_SIZE.trailing_zeros();
        (0..SHARED_SIZE)
            .map(|i| (i.reverse_bits() >> shift) as u32)
            .collect()
    })
}

/// The twiddles of [`SHARED_SIZE`], computed on first use.
fn shared_twiddles() -> &'static (Vec<f64>, Vec<f64>) {
    static TABLE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    TABLE.get_or_init(|| twiddles(SHARED_SIZE))
}

/// Reusable buffers and twiddles for autocorrelations of up to `len`
/// samples; a shorter signal uses the leading part (the twiddles of a stage
/// do not depend on the transform length).
pub(crate) struct Autocorrelation {
    size: usize,
    re: Vec<f64>,
    im: Vec<f64>,
    /// A signal backwards, for [`subtract_wrapped`].
    back: Vec<f64>,
    cos: Cow<'static, [f64]>,
    sin: Cow<'static, [f64]>,
}

impl Autocorrelation {
    /// Buffers for signals of up to `len` samples.
    pub(crate) fn new(len: usize) -> Self {
        let size = len.next_power_of_two().max(2);
        let (cos, sin) = if size <= SHARED_SIZE {
            let (c, s) = shared_twiddles();
            (Cow::Borrowed(&c[..size]), Cow::Borrowed(&s[..size]))
        } else {
            let (c, s) = twiddles(size);
            (Cow::Owned(c), Cow::Owned(s))
        };
        Self {
            size,
            re: vec![0.0; size],
            im: vec![0.0; size],
            back: Vec::with_capacity(size),
            cos,
            sin,
        }
    }

    /// Writes `s_k` for `k = 0 .. out.len()` (`y.len()` at most `len`).
    /// Butterflies, power spectrum and scaling are independent lanes: all
    /// compiled for AVX2 where available (see [`cyclic_simd::vectorized`]).
    pub(crate) fn sums(&mut self, y: &[f64], out: &mut [f64]) {
        cyclic_simd::vectorized(
            #[inline(always)]
            || self.sums_baseline(y, out),
        );
    }

    #[inline(always)]
    fn sums_baseline(&mut self, y: &[f64], out: &mut [f64]) {
        let n = self.use_size(y.len());
        self.load_reversed(n, y, &[]);
        self.stages(n, false, n);
        for (r, i) in self.re[..n].iter_mut().zip(self.im[..n].iter_mut()) {
            *r = *r * *r + *i * *i;
            *i = 0.0;
        }
        self.transform(n, true, out.len());
        let scale = 1.0 / n as f64;
        for (o, r) in out.iter_mut().zip(&self.re) {
            *o = r * scale;
        }
        subtract_wrapped(&mut self.back, y, n, out);
    }

    /// Sums of two signals at once: `a` in the real and `b` in the imaginary
    /// part. Both power spectra are real and even, so one forward and one
    /// inverse transform give both autocorrelations:
    /// $|A_k|^2 + |B_k|^2 = \tfrac12(|Z_k|^2 + |Z_{N-k}|^2)$ split as
    /// $|A_k|^2 = \tfrac14|Z_k + \bar Z_{N-k}|^2$, $|B_k|^2 = \tfrac14|Z_k - \bar Z_{N-k}|^2$.
    pub(crate) fn sums_pair(&mut self, a: &[f64], b: &[f64], out_a: &mut [f64], out_b: &mut [f64]) {
        cyclic_simd::vectorized(
            #[inline(always)]
            || self.sums_pair_baseline(a, b, out_a, out_b),
        );
    }

    #[inline(always)]
    fn sums_pair_baseline(&mut self, a: &[f64], b: &[f64], out_a: &mut [f64], out_b: &mut [f64]) {
        let n = self.use_size(a.len().max(b.len()));
        self.load_reversed(n, a, b);
        self.stages(n, false, n);
        // Bins `k` and `n - k` read each other, so they are done together.
        let power = |zr: f64, zi: f64, wr: f64, wi: f64| {
            // A = (Z + conj Z_m) / 2, B = (Z - conj Z_m) / (2 i)
            let (ar, ai) = (0.5 * (zr + wr), 0.5 * (zi + wi));
            let (br, bi) = (0.5 * (zi - wi), -0.5 * (zr - wr));
            (ar * ar + ai * ai, br * br + bi * bi)
        };
        let (re, im) = (&mut self.re[..n], &mut self.im[..n]);
        // Bins 0 and n / 2 are their own partners.
        for k in [0, n / 2] {
            (re[k], im[k]) = power(re[k], im[k], re[k], -im[k]);
        }
        // Bins `k` and `n - k`, `0 < k < n / 2`: the lower half forwards
        // against the upper half backwards (independent lanes).
        let (re_lo, re_hi) = re.split_at_mut(n / 2);
        let (im_lo, im_hi) = im.split_at_mut(n / 2);
        let pairs = re_lo[1..]
            .iter_mut()
            .zip(im_lo[1..].iter_mut())
            .zip(re_hi[1..].iter_mut().rev().zip(im_hi[1..].iter_mut().rev()));
        for ((rk, ik), (rm, im_m)) in pairs {
            let (pa_k, pb_k) = power(*rk, *ik, *rm, -*im_m);
            let (pa_m, pb_m) = power(*rm, *im_m, *rk, -*ik);
            (*rk, *ik) = (pa_k, pb_k);
            (*rm, *im_m) = (pa_m, pb_m);
        }
        self.transform(n, true, out_a.len().max(out_b.len()));
        let scale = 1.0 / n as f64;
        for (o, r) in out_a.iter_mut().zip(&self.re) {
            *o = r * scale;
        }
        for (o, r) in out_b.iter_mut().zip(&self.im) {
            *o = r * scale;
        }
        subtract_wrapped(&mut self.back, a, n, out_a);
        subtract_wrapped(&mut self.back, b, n, out_b);
    }

    /// Transform length for a signal of `len` samples (at most the `len`
    /// given to [`Autocorrelation::new`]).
    #[inline(always)]
    fn use_size(&self, len: usize) -> usize {
        len.next_power_of_two().clamp(2, self.size)
    }

    /// `a` (real part) and `b` (imaginary part), zero-padded to `n` (at
    /// least their lengths), in bit-reversed order with the first stage
    /// applied: the pair at `2q, 2q + 1` holds the samples `r` and
    /// `r + n / 2` (`r` the reversal of `2q`), as their sum and difference.
    #[inline(always)]
    fn load_reversed(&mut self, n: usize, a: &[f64], b: &[f64]) {
        let (re, im) = (&mut self.re[..n], &mut self.im[..n]);
        let table = (n <= SHARED_SIZE).then(shared_reversal);
        let shift_table = (SHARED_SIZE / n.min(SHARED_SIZE)).trailing_zeros();
        let shift = usize::BITS - n.trailing_zeros();
        let half = n / 2;
        let at = |s: &[f64], i: usize| s.get(i).copied().unwrap_or(0.0);
        for (q, (cr, ci)) in re
            .chunks_exact_mut(2)
            .zip(im.chunks_exact_mut(2))
            .enumerate()
        {
            let r = match table {
                Some(t) => (t[2 * q] >> shift_table) as usize,
                None => (2 * q).reverse_bits() >> shift,
            };
            let (a0, a1) = (at(a, r), at(a, r + half));
            let (b0, b1) = (at(b, r), at(b, r + half));
            (cr[0], cr[1]) = (a0 + a1, a0 - a1);
            (ci[0], ci[1]) = (b0 + b1, b0 - b1);
        }
    }

    /// The transform of `re`, `im` (`n` long) in place, its first `needed`
    /// entries (the others are left as they come).
    #[inline(always)]
    fn transform(&mut self, n: usize, inverse: bool, needed: usize) {
        let (re, im) = (&mut self.re[..n], &mut self.im[..n]);
        // Bit-reversal permutation: the swaps `i < j` of the shared table
        // (reversal over SHARED_SIZE bits, shifted down to this length).
        if n <= SHARED_SIZE {
            let shift = (SHARED_SIZE / n).trailing_zeros();
            let rev = shared_reversal();
            for (i, &r) in rev[..n].iter().enumerate() {
                let j = (r >> shift) as usize;
                if i < j {
                    re.swap(i, j);
                    im.swap(i, j);
                }
            }
        } else {
            let shift = usize::BITS - n.trailing_zeros();
            for i in 1..n {
                let j = i.reverse_bits() >> shift;
                if i < j {
                    re.swap(i, j);
                    im.swap(i, j);
                }
            }
        }
        // The first stage's twiddle is 1: sums and differences of pairs.
        for (cr, ci) in re.chunks_exact_mut(2).zip(im.chunks_exact_mut(2)) {
            let (ar, br) = (cr[0], cr[1]);
            let (ai, bi) = (ci[0], ci[1]);
            cr[0] = ar + br;
            cr[1] = ar - br;
            ci[0] = ai + bi;
            ci[1] = ai - bi;
        }
        self.stages(n, inverse, needed);
    }

    /// The stages of lengths `4 ..= n` on bit-reversed input. The
    /// butterflies of a stage are independent lanes, so the wider vectors of
    /// [`cyclic_simd::vectorized`] take fewer instructions for the same bits.
    #[inline(always)]
    fn stages(&mut self, n: usize, inverse: bool, needed: usize) {
        let (re, im) = (&mut self.re[..n], &mut self.im[..n]);
        // The inverse transform is the forward one with real and imaginary
        // parts swapped (`ifft(z) = swap(fft(swap(z)))`, no rounding involved).
        let (re, im) = if inverse { (im, re) } else { (re, im) };
        // The three shortest stages with their lengths known when compiled
        // (unrolled, no loop over two, four or eight butterflies); the same
        // operations as the general loop.
        if n >= 4 {
            short_stage::<4, 2>(re, im, &self.cos[2..4], &self.sin[2..4]);
        }
        if n >= 8 {
            short_stage::<8, 4>(re, im, &self.cos[4..8], &self.sin[4..8]);
        }
        if n >= 16 {
            short_stage::<16, 8>(re, im, &self.cos[8..16], &self.sin[8..16]);
        }
        let mut len = 32;
        while len <= n {
            let half = len / 2;
            // Two stages in one pass where both are whole (all their
            // outputs needed).
            if 2 * len <= n && needed >= 2 * len {
                let (tw_r, tw_i) = (&self.cos[half..len], &self.sin[half..len]);
                let (tw2_r, tw2_i) = (&self.cos[len..2 * len], &self.sin[len..2 * len]);
                two_stages(re, im, [tw_r, tw_i], [tw2_r, tw2_i]);
                len <<= 2;
                continue;
            }
            let (tw_r, tw_i) = (&self.cos[half..len], &self.sin[half..len]);
            // Only the first `needed` entries of each block feed the first
            // `needed` of the result: butterfly `k` gives entries `k` and
            // `half + k`, the first alone when only it is needed.
            let both = needed.saturating_sub(half).min(half);
            let first = needed.min(half);
            for (cr, ci) in re.chunks_exact_mut(len).zip(im.chunks_exact_mut(len)) {
                let (ar, br) = cr.split_at_mut(half);
                let (ai, bi) = ci.split_at_mut(half);
                butterflies(ar, br, ai, bi, tw_r, tw_i, both);
                if first > both {
                    first_halves(
                        &mut ar[both..first],
                        &br[both..first],
                        &mut ai[both..first],
                        &bi[both..first],
                        &tw_r[both..first],
                        &tw_i[both..first],
                    );
                }
            }
            len <<= 1;
        }
    }
}

/// Takes the wrapped part of the circular sums off `out` (`out[k]` holding
/// $c_k$ for `y` zero-padded to `n`, `out` at most `y.len()` long):
/// $s_k = c_k - \sum_{j < W + k - n} y_j\\,y_{j+n-k}$, the terms taken off
/// one by one in order of `j`. For each `j` the lags concerned are
/// consecutive and read `y` backwards from its end, so with `y` reversed
/// into `back` each `j` is one pass of independent lanes.
#[inline(always)]
fn subtract_wrapped(back: &mut Vec<f64>, y: &[f64], n: usize, out: &mut [f64]) {
    let (w, lags) = (y.len(), out.len());
    // Lag `k` wraps when `w + k > n`, i.e. from `n + 1 - w` on.
    let Some(wrapped) = (w + lags).checked_sub(n + 1) else {
        return;
    };
    back.clear();
    back.extend(y.iter().rev().take(wrapped));
    for (j, &yj) in y.iter().enumerate().take(wrapped) {
        // Lags `n + 1 - w + j ..` against `y[w - 1], y[w - 2], ..`.
        let Some(dst) = out.get_mut(n + 1 - w + j..) else {
            return;
        };
        for (o, v) in dst.iter_mut().zip(back.iter()) {
            *o -= yj * v;
        }
    }
}

/// The stage of length `L = 2 H` over all of `re`, `im` (a multiple of
/// `L` long), twiddles `tw_r`, `tw_i` (`H` long), as [`butterflies`] does it.
#[inline(always)]
fn short_stage<const L: usize, const H: usize>(
    re: &mut [f64],
    im: &mut [f64],
    tw_r: &[f64],
    tw_i: &[f64],
) {
    let (Ok(tw_r), Ok(tw_i)) = (<&[f64; H]>::try_from(tw_r), <&[f64; H]>::try_from(tw_i)) else {
        return;
    };
    for (cr, ci) in re.chunks_exact_mut(L).zip(im.chunks_exact_mut(L)) {
        let (ar, br) = cr.split_at_mut(H);
        let (ai, bi) = ci.split_at_mut(H);
        let (Ok(ar), Ok(br), Ok(ai), Ok(bi)) = (
            <&mut [f64; H]>::try_from(ar),
            <&mut [f64; H]>::try_from(br),
            <&mut [f64; H]>::try_from(ai),
            <&mut [f64; H]>::try_from(bi),
        ) else {
            return;
        };
        butterflies(ar, br, ai, bi, tw_r, tw_i, H);
    }
}

/// One butterfly of [`butterflies`]: `(a + w b, a - w b)` with `w = wr - i wi`
/// given as `(wr, -wi)`.
#[inline(always)]
fn butterfly(a: (f64, f64), b: (f64, f64), w: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (wr, wi) = w;
    let tr = b.0 * wr - b.1 * wi;
    let ti = b.0 * wi + b.1 * wr;
    ((a.0 + tr, a.1 + ti), (a.0 - tr, a.1 - ti))
}

/// The stages of lengths `L = 2 H` and `2 L` (twiddles `tw` of `H`,
/// `tw2` of `L` entries) in one pass over the quarters of each block of
/// `2 L`: the same butterflies as stage after stage ([`butterflies`]).
#[inline(always)]
fn two_stages(re: &mut [f64], im: &mut [f64], tw: [&[f64]; 2], tw2: [&[f64]; 2]) {
    let half = tw[0].len();
    let (t2a_r, t2b_r) = tw2[0].split_at(half);
    let (t2a_i, t2b_i) = tw2[1].split_at(half);
    let twiddles = [tw[0], tw[1], t2a_r, t2a_i, t2b_r, t2b_i];
    for (cr, ci) in re
        .chunks_exact_mut(4 * half)
        .zip(im.chunks_exact_mut(4 * half))
    {
        let (r01, r23) = cr.split_at_mut(2 * half);
        let (r0, r1) = r01.split_at_mut(half);
        let (r2, r3) = r23.split_at_mut(half);
        let (i01, i23) = ci.split_at_mut(2 * half);
        let (i0, i1) = i01.split_at_mut(half);
        let (i2, i3) = i23.split_at_mut(half);
        quarters(r0, i0, r1, i1, r2, i2, r3, i3, twiddles);
    }
}

/// The butterflies of [`two_stages`] on one block's quarters `q0 ..= q3`
/// (real and imaginary parts, `H` long). Each quarter is an argument of its
/// own, so the compiler knows they do not overlap and the loop vectorises.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn quarters(
    r0: &mut [f64],
    i0: &mut [f64],
    r1: &mut [f64],
    i1: &mut [f64],
    r2: &mut [f64],
    i2: &mut [f64],
    r3: &mut [f64],
    i3: &mut [f64],
    tw: [&[f64]; 6],
) {
    let half = r0.len();
    let (i0, r1, i1) = (&mut i0[..half], &mut r1[..half], &mut i1[..half]);
    let (r2, i2, r3, i3) = (
        &mut r2[..half],
        &mut i2[..half],
        &mut r3[..half],
        &mut i3[..half],
    );
    let (t_r, t_i, ta_r, ta_i) = (
        &tw[0][..half],
        &tw[1][..half],
        &tw[2][..half],
        &tw[3][..half],
    );
    let (tb_r, tb_i) = (&tw[4][..half], &tw[5][..half]);
    for k in 0..half {
        let w = (t_r[k], -t_i[k]);
        let (a0, a1) = butterfly((r0[k], i0[k]), (r1[k], i1[k]), w);
        let (a2, a3) = butterfly((r2[k], i2[k]), (r3[k], i3[k]), w);
        let (b0, b2) = butterfly(a0, a2, (ta_r[k], -ta_i[k]));
        let (b1, b3) = butterfly(a1, a3, (tb_r[k], -tb_i[k]));
        (r0[k], i0[k], r1[k], i1[k]) = (b0.0, b0.1, b1.0, b1.1);
        (r2[k], i2[k], r3[k], i3[k]) = (b2.0, b2.1, b3.0, b3.1);
    }
}

/// The first outputs `a + w b` of [`butterflies`] alone (the same
/// operations; `b` is left as it is).
#[inline(always)]
fn first_halves(
    ar: &mut [f64],
    br: &[f64],
    ai: &mut [f64],
    bi: &[f64],
    tw_r: &[f64],
    tw_i: &[f64],
) {
    let half = ar.len();
    let (br, ai, bi) = (&br[..half], &mut ai[..half], &bi[..half]);
    let (tw_r, tw_i) = (&tw_r[..half], &tw_i[..half]);
    for k in 0..half {
        let (wr, wi) = (tw_r[k], -tw_i[k]);
        ar[k] += br[k] * wr - bi[k] * wi;
        ai[k] += br[k] * wi + bi[k] * wr;
    }
}

/// One stage's butterflies on the halves `a`, `b` with twiddles
/// `exp(-i angle) = wr - i wi`, the first `count` of them (all slices cut
/// to one length, so the loop vectorises).
#[inline(always)]
fn butterflies(
    ar: &mut [f64],
    br: &mut [f64],
    ai: &mut [f64],
    bi: &mut [f64],
    tw_r: &[f64],
    tw_i: &[f64],
    count: usize,
) {
    let half = count.min(ar.len());
    let ar = &mut ar[..half];
    let (br, ai, bi) = (&mut br[..half], &mut ai[..half], &mut bi[..half]);
    let (tw_r, tw_i) = (&tw_r[..half], &tw_i[..half]);
    for k in 0..half {
        let (wr, wi) = (tw_r[k], -tw_i[k]);
        let tr = br[k] * wr - bi[k] * wi;
        let ti = br[k] * wi + bi[k] * wr;
        br[k] = ar[k] - tr;
        bi[k] = ai[k] - ti;
        ar[k] += tr;
        ai[k] += ti;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `s_k` summed directly, `k < lags`.
    fn direct(y: &[f64], lags: usize) -> Vec<f64> {
        (0..lags)
            .map(|k| (0..y.len() - k).map(|i| y[i] * y[i + k]).sum())
            .collect()
    }

    /// Every sum within `1e-12` of `s_0` (the largest) of the direct one.
    fn assert_close(got: &[f64], y: &[f64]) {
        let want = direct(y, got.len());
        for (k, (g, d)) in got.iter().zip(&want).enumerate() {
            assert!((g - d).abs() <= 1e-12 * want[0], "lag {k}: {g} vs {d}");
        }
    }

    /// A deterministic rough signal: a cycle, a harmonic and a wobble.
    fn signal(len: usize, phase: f64) -> Vec<f64> {
        (0..len)
            .map(|i| {
                let s = i as f64;
                (s * 0.11 + phase).sin() + 0.3 * (s * 0.37).cos() + ((i * 7) % 5) as f64 * 0.05
            })
            .collect()
    }

    #[test]
    fn pair_matches_single() {
        let a: Vec<f64> = (0..30).map(|i| ((i * 7) % 5) as f64 - 2.0).collect();
        let b: Vec<f64> = (0..30).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut ac = Autocorrelation::new(30);
        let (mut sa, mut sb, mut pa, mut pb) =
            (vec![0.0; 30], vec![0.0; 30], vec![0.0; 30], vec![0.0; 30]);
        ac.sums(&a, &mut sa);
        ac.sums(&b, &mut sb);
        ac.sums_pair(&a, &b, &mut pa, &mut pb);
        for k in 0..30 {
            assert!(
                (sa[k] - pa[k]).abs() < 1e-12 * sa[0] && (sb[k] - pb[k]).abs() < 1e-12 * sb[0],
                "{k}"
            );
        }
        assert_close(&pa, &a);
        assert_close(&pb, &b);
    }

    #[test]
    fn matches_direct_sums() {
        let y: Vec<f64> = (0..37).map(|i| ((i * i) % 11) as f64 - 4.0).collect();
        let mut ac = Autocorrelation::new(300); // a shorter signal uses part of it
        let mut out = vec![0.0; 37];
        ac.sums(&y, &mut out);
        assert_close(&out, &y);
    }

    /// The rough period's shapes: windows just below, at and above a power
    /// of two (lags up to a third, so most lags wrap or none do), alone and
    /// paired with a window of another length.
    #[test]
    fn wrapped_lags_match_direct_sums() {
        let mut ac = Autocorrelation::new(1024);
        for len in [32, 33, 63, 64, 65, 120, 241, 483, 512, 513, 935, 967, 1024] {
            let a = signal(len, 0.2);
            let b = signal(len / 2, 1.3);
            let (la, lb) = (len / 3 + 1, len / 2 / 3 + 1);
            let (mut sa, mut sb) = (vec![0.0; la], vec![0.0; lb]);
            ac.sums_pair(&a, &b, &mut sa, &mut sb);
            assert_close(&sa, &a);
            assert_close(&sb, &b);
            let mut single = vec![0.0; la];
            ac.sums(&a, &mut single);
            assert_close(&single, &a);
        }
    }
}
