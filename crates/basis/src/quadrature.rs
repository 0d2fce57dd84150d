//! Sums over many inputs of a window's features, from a few moments of the
//! inputs' offsets from their nearest centers (von Mises kernels on the
//! circle, Gaussian kernels on an interval).
//!
//! With uniform centers $c_i = i\Delta$, the window around the nearest
//! center $c_k$ of a phase $\phi$ depends on $\phi$ only through the offset
//! $\theta = \phi - c_k \in [-\Delta/2, \Delta/2]$: the normalised feature of
//! the kernel $d$ places from $c_k$ ($|d| \le m$, window entry $a = d + m$) is
//!
//! $$f_a(x) = \frac{e^{h(\cos(\theta - d\Delta) - \cos\theta)}}
//!   {\sum_{|e| \le m} e^{h(\cos(\theta - e\Delta) - \cos\theta)}}, \qquad
//!   x = \frac{\theta}{\Delta / 2} \in [-1, 1],$$
//!
//! whatever $k$. Each $f_a$, and each product $f_a f_b$, is analytic in a
//! neighbourhood of $[-1, 1]$ (a ratio of sums of exponentials whose
//! denominator does not vanish near the interval), so its Chebyshev
//! coefficients decay geometrically and a polynomial of low degree (about
//! 16 for the defaults) matches it to rounding on $[-1, 1]$. So a sum over many phases
//! with the same nearest center, $\sum_s g(x_s)$ for $g = f_a f_b$ (a Gram
//! entry) or $g = y_s f_a$ (a right-hand side), is the sum of the
//! polynomial that interpolates $g$ at $q$ Chebyshev nodes
//! $\xi_j = \cos(\pi (j + \frac12) / q)$:
//!
//! $$\sum_s g(x_s) \approx \sum_{j < q} g(\xi_j)\, w_j, \qquad
//!   w_j = \frac1q \Big(M_0 + 2 \sum_{p = 1}^{q - 1} T_p(\xi_j)\, M_p\Big), \qquad
//!   M_p = \sum_s T_p(x_s),$$
//!
//! with $T_p$ the Chebyshev polynomials (for a right-hand side the moments
//! are $\sum_s y_s T_p(x_s)$), or, the same sum with the transform folded
//! into the node values, $\sum_p c_p M_p$ with $c_p$ the Chebyshev
//! coefficients of the interpolant of $g$ ([`WindowQuadrature`] keeps these
//! for every product and every feature). A sample then costs $q$ Chebyshev
//! values and their sums instead of a window of $L$ kernels and its
//! $L (L + 1) / 2$ products.
//!
//! On an interval ([`GaussianBasis`](crate::GaussianBasis)) the windows at
//! the ends are cut, so a window is a function of the offset and of the
//! nearest center's place in it: one table per place (a class; the
//! interior's is the middle one), the second half of them the first
//! half's mirror images. The offset is $x = (s - c_k) / (\Delta c / 2)$
//! and the features $e^{-(k - i)(k - i + x) / (2 w^2)}$ normalised over the
//! window, independent of the interval.
//!
//! Accuracy: the interpolation error of $g$ at $q$ nodes is at most twice
//! the sum of its Chebyshev coefficients from degree $q$ on. The node counts
//! are the smallest from which the coefficients of every $f_a$
//! ([`WindowQuadrature::rhs_order`]), and a bound on those of every product
//! ([`WindowQuadrature::gram_order`]), are at most [`COEFFICIENT_FLOOR`]
//! three degrees in a row (the features are at most 1; beyond the decay
//! the probe's coefficients are its own rounding): 15 and 17 for the
//! default von Mises basis, 16 and 18 for the default Gaussian one. The tables' series
//! are then within a few units of rounding of the normalised windows and
//! their products (tested for both kinds), and the sums over many samples
//! as close to compensated sums of the windows' products as the windowed
//! sums are, and closer (the regression crate's tests measure both for the
//! von Mises basis at several kernel counts and widths; the Gaussian's
//! through the fitted weights). The tables hold only on $[-1, 1]$: an input
//! further than half a spacing beyond an interval's ends has no class.

use crate::VonMisesBasis;

/// Chebyshev coefficients at most this count as decayed: `f64::EPSILON`
/// (the features are at most 1, so the truncated tail is then of the size
/// of a rounding of each feature).
pub const COEFFICIENT_FLOOR: f64 = f64::EPSILON;

/// Coefficients in a row at most [`COEFFICIENT_FLOOR`] that end the decay.
const DECAYED_RUN: usize = 3;

/// Most nodes a quadrature uses; kernels narrow enough to need more keep
/// their windows ([`VonMisesBasis::window_quadrature`] gives `None`).
pub const MAX_NODES: usize = 32;

/// Nodes of the probe transform that measures the coefficients' decay (at
/// least [`MAX_NODES`] + [`DECAYED_RUN`], so that every count it may choose
/// has its run of decayed coefficients).
const PROBE_NODES: usize = 40;
const _: () = assert!(PROBE_NODES >= MAX_NODES + DECAYED_RUN);

/// A node set: `count` Chebyshev nodes, the window's features at each, and
/// the interpolant's coefficient transform.
struct Nodes {
    count: usize,
    /// `count x L` row-major: $f_a(\xi_j)$.
    features: Vec<f64>,
    /// `count x count` row-major: entry $(j, p)$ is $\frac{2 - [p = 0]}{q} T_p(\xi_j)$,
    /// so that the interpolant of values $g_j$ at the nodes has the Chebyshev
    /// coefficients $c_p = \sum_j (\ldots)_{jp}\, g_j$.
    transform: Vec<f64>,
}

impl Nodes {
    /// `count` nodes of the window whose normalised features at offset `x`
    /// `features(x, out)` writes.
    fn new(count: usize, window: usize, features_at: &mut impl FnMut(f64, &mut [f64])) -> Self {
        let mut features = vec![0.0; count * window];
        for (j, row) in features.chunks_exact_mut(window).enumerate() {
            features_at(node(j, count), row);
        }
        let scale = 1.0 / f64_from(count);
        // T_p(xi_j) = cos(pi p (2j + 1) / (2q)): the angle's numerator
        // reduced exactly mod 4q picks one of 4q cosines.
        let cosines: Vec<f64> = (0..4 * count)
            .map(|k| (std::f64::consts::PI * f64_from(k) / f64_from(2 * count)).cos())
            .collect();
        let mut transform = vec![0.0; count * count];
        for (j, row) in transform.chunks_exact_mut(count).enumerate() {
            for (p, d) in row.iter_mut().enumerate() {
                let factor = if p == 0 { scale } else { 2.0 * scale };
                *d = factor * cosines[(p * (2 * j + 1)) % (4 * count)];
            }
        }
        Self {
            count,
            features,
            transform,
        }
    }

    /// The Chebyshev coefficients of the interpolants of `columns` functions
    /// whose node values are row $j$ of `values` (`count x columns`
    /// row-major): `count x columns` row-major, row $p$ the coefficients of
    /// $T_p$.
    fn coefficients(&self, values: &[f64], columns: usize) -> Vec<f64> {
        let q = self.count;
        let mut out = vec![0.0; q * columns];
        // Compiled for the widest vectors (per-lane sums in node order: the
        // same bits).
        cyclic_simd::vectorized(
            #[inline(always)]
            || {
                for (p, row) in out.chunks_exact_mut(columns).enumerate() {
                    for (j, node_values) in values.chunks_exact(columns).enumerate() {
                        let d = self.transform[j * q + p];
                        for (c, &v) in row.iter_mut().zip(node_values) {
                            *c += d * v;
                        }
                    }
                }
            },
        );
        out
    }
}

/// The quadrature of a basis' window (see the module docs), from
/// [`VonMisesBasis::window_quadrature`] or
/// [`GaussianBasis::window_quadrature`](crate::GaussianBasis::window_quadrature):
/// for each class of windows (one on the circle; on an interval, one per
/// position of the nearest center in its window, as the windows at the
/// ends are cut), the Chebyshev coefficients of each product of two window
/// features (for the Gram entries) and of each feature (for the right-hand
/// sides), interpolated at the nodes, so that a sum over samples is the
/// coefficients times the samples' moments,
///
/// $$\sum_s f_a(x_s) f_b(x_s) \approx \sum_{p < q_G} C_{ab,p} M_p, \qquad
///   \sum_s y_s f_a(x_s) \approx \sum_{p < q_R} A_{a,p} \sum_s y_s T_p(x_s)$$
///
/// (the node form of the module docs with the weights' transform folded into
/// the tables).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowQuadrature {
    key: QuadratureKey,
    gram_order: usize,
    rhs_order: usize,
    classes: Vec<Tables>,
}

/// What a [`WindowQuadrature`]'s tables are of: the kind of basis, its
/// kernel count, window length and width (the von Mises $h$, or the
/// Gaussian's width factor, as bits). Two quadratures with equal keys have
/// the same tables; sums made with one are only meaningful with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct QuadratureKey {
    /// Von Mises kernels on the circle (window indices wrap), else Gaussian
    /// kernels on an interval.
    pub circle: bool,
    /// Number of kernels $N$.
    pub n_kernels: usize,
    /// Window length $L$.
    pub window: usize,
    /// The width's bits.
    pub width_bits: u64,
}

/// One class's tables.
#[derive(Debug, Clone, PartialEq)]
struct Tables {
    /// `gram_order x L (L + 1) / 2` row-major: row $p$ holds $C_{ab,p}$ for
    /// the window's upper triangle row by row ($a \le b$).
    gram: Vec<f64>,
    /// `rhs_order x L` row-major: row $p$ holds $A_{a,p}$.
    rhs: Vec<f64>,
}

impl Tables {
    /// The tables of the reflected window (see [`WindowQuadrature::build`]):
    /// entry $a$ becomes $L - 1 - a$, pair $(a, b)$ becomes
    /// $(L - 1 - b, L - 1 - a)$ (`to_pair`, [`mirrored_pairs`]), and
    /// $T_p(-x) = (-1)^p T_p(x)$.
    fn mirrored(&self, window: usize, to_pair: &[usize]) -> Self {
        let pairs = to_pair.len();
        let sign = |p: usize| if p.is_multiple_of(2) { 1.0 } else { -1.0 };
        let mut gram = vec![0.0; self.gram.len()];
        for (p, (to, from)) in gram
            .chunks_exact_mut(pairs)
            .zip(self.gram.chunks_exact(pairs))
            .enumerate()
        {
            for (&k, &c) in to_pair.iter().zip(from) {
                to[k] = sign(p) * c;
            }
        }
        let mut rhs = vec![0.0; self.rhs.len()];
        for (p, (to, from)) in rhs
            .chunks_exact_mut(window)
            .zip(self.rhs.chunks_exact(window))
            .enumerate()
        {
            for (t, &c) in to.iter_mut().rev().zip(from) {
                *t = sign(p) * c;
            }
        }
        Self { gram, rhs }
    }
}

impl WindowQuadrature {
    /// The tables of `classes` window classes of `window` features on `n`
    /// kernels, `features(x, out)` writing the features at offset `x` of
    /// every computed class side by side (class `c` at `c * window`; on the
    /// circle the one class, on an interval the first half of the classes);
    /// `None` if they vary too fast for [`MAX_NODES`] nodes.
    ///
    /// The classes of an interval mirror each other: the window whose
    /// nearest center is at place $c$ is that of place $L - 1 - c$ reflected,
    /// $f^{(c)}_a(x) = f^{(L-1-c)}_{L-1-a}(-x)$, so the second half's tables
    /// are the first half's with the entries reversed and the odd
    /// coefficients negated (exactly), and only the first half is computed.
    fn build(
        key: QuadratureKey,
        classes: usize,
        mut features: impl FnMut(f64, &mut [f64]),
    ) -> Option<Self> {
        let window = key.window;
        let computed = if key.circle { 1 } else { classes.div_ceil(2) };
        // Every computed class side by side in one row per node.
        let columns = computed * window;
        // One node count for every class: the largest any needs (a mirrored
        // class has the same coefficients' magnitudes).
        let probe = Nodes::new(PROBE_NODES, columns, &mut features);
        let coefficients = probe.coefficients(&probe.features, columns);
        let largest = coefficients
            .chunks_exact(columns)
            .map(|row| row.iter().fold(0.0_f64, |m, c| m.max(c.abs())))
            .collect();
        let decay = Decay { largest };
        let rhs_order = decay.single_nodes()?;
        let gram_order = decay.product_nodes()?;
        let pairs = window * (window + 1) / 2;
        let rhs_nodes = Nodes::new(rhs_order, columns, &mut features);
        let gram_nodes = Nodes::new(gram_order, columns, &mut features);
        let rhs_all = rhs_nodes.coefficients(&rhs_nodes.features, columns);
        let mut tables: Vec<Tables> = (0..computed)
            .map(|class| {
                let own = class * window..(class + 1) * window;
                let mut products = Vec::with_capacity(gram_order * pairs);
                for row in gram_nodes.features.chunks_exact(columns) {
                    let row = &row[own.clone()];
                    for a in 0..window {
                        for b in a..window {
                            products.push(row[a] * row[b]);
                        }
                    }
                }
                Tables {
                    gram: gram_nodes.coefficients(&products, pairs),
                    rhs: rhs_all
                        .chunks_exact(columns)
                        .flat_map(|row| row[own.clone()].iter().copied())
                        .collect(),
                }
            })
            .collect();
        let to_pair = mirrored_pairs(window);
        for class in computed..classes {
            let mirrored = tables[classes - 1 - class].mirrored(window, &to_pair);
            tables.push(mirrored);
        }
        Some(Self {
            key,
            gram_order,
            rhs_order,
            classes: tables,
        })
    }

    /// What the tables are of (see [`QuadratureKey`]).
    #[must_use]
    pub fn key(&self) -> QuadratureKey {
        self.key
    }

    /// Number of kernels $N$.
    #[must_use]
    pub fn n_kernels(&self) -> usize {
        self.key.n_kernels
    }

    /// Window length $L$.
    #[must_use]
    pub fn window_len(&self) -> usize {
        self.key.window
    }

    /// Moments $q_G$ of the Gram entries: $T_0, \dots, T_{q_G - 1}$.
    #[must_use]
    pub fn gram_order(&self) -> usize {
        self.gram_order
    }

    /// Moments $q_R$ of the right-hand sides.
    #[must_use]
    pub fn rhs_order(&self) -> usize {
        self.rhs_order
    }

    /// The window of the samples whose nearest center is `k < N`: its first
    /// kernel (window entry $a$ is kernel $(\text{first} + a) \bmod N$) and
    /// the class of its tables. On the circle every window is centred on its
    /// center (class 0); on an interval the windows at the ends are cut, and
    /// the class is the nearest center's place in its window.
    /// For `k >= N` the window would reach past the kernels: callers pass
    /// a nearest center.
    #[inline(always)]
    #[must_use]
    pub fn window_of(&self, k: usize) -> (usize, usize) {
        let QuadratureKey {
            circle,
            n_kernels: n,
            window,
            ..
        } = self.key;
        debug_assert!(k < n, "center {k} of {n} kernels");
        if circle {
            (crate::circle_window_start(k, n, window), 0)
        } else {
            let first = crate::interval_window_start(k, n, window);
            (first, k - first)
        }
    }

    /// $C_{ab,p}$ of a class (see [`WindowQuadrature::window_of`]): row $p$
    /// (of [`WindowQuadrature::gram_order`]) holds the window's upper
    /// triangle row by row. Empty for a class that does not exist.
    #[must_use]
    pub fn gram_coefficients(&self, class: usize) -> &[f64] {
        self.classes.get(class).map_or(&[], |t| &t.gram)
    }

    /// $A_{a,p}$ of a class: row $p$ (of [`WindowQuadrature::rhs_order`])
    /// holds one coefficient per window entry. Empty for a class that does
    /// not exist.
    #[must_use]
    pub fn rhs_coefficients(&self, class: usize) -> &[f64] {
        self.classes.get(class).map_or(&[], |t| &t.rhs)
    }
}

impl VonMisesBasis {
    /// The key a quadrature of this basis has ([`QuadratureKey`]), or
    /// `None` where it has none by construction (explicit centers, a window
    /// of all $N$ kernels).
    #[must_use]
    pub fn quadrature_key(&self) -> Option<QuadratureKey> {
        let (n, window) = (self.n_kernels(), self.window_len());
        (self.config().centers.is_none() && window < n).then(|| QuadratureKey {
            circle: true,
            n_kernels: n,
            window,
            width_bits: self.width().to_bits(),
        })
    }

    /// The quadrature of the window's features over the offset from the
    /// nearest center (module docs of `quadrature`), or `None` where the
    /// features are not functions of that offset alone or vary too fast
    /// for [`MAX_NODES`] nodes: explicit centers, or a window of all $N$
    /// kernels. Computed on each call (about 70 windows and small
    /// transforms; a learner keeps its own).
    #[must_use]
    pub fn window_quadrature(&self) -> Option<WindowQuadrature> {
        let key = self.quadrature_key()?;
        let (spacing, h) = (
            std::f64::consts::TAU / f64_from(key.n_kernels),
            self.width(),
        );
        let half_spacing = 0.5 * spacing;
        WindowQuadrature::build(key, 1, |x, out| {
            window_features(x * half_spacing, spacing, h, out);
        })
    }
}

impl crate::GaussianBasis {
    /// The key a quadrature of this basis has ([`QuadratureKey`]; the
    /// interval is not part of it), or `None` for a window of all $N$
    /// kernels.
    #[must_use]
    pub fn quadrature_key(&self) -> Option<QuadratureKey> {
        let (n, window) = (self.n_kernels(), self.window_len());
        (window < n).then(|| QuadratureKey {
            circle: false,
            n_kernels: n,
            window,
            width_bits: self.config().width_factor.to_bits(),
        })
    }

    /// The quadrature of the window's features over the offset from the
    /// nearest center (module docs of `quadrature`; one class per place of
    /// the nearest center in its window, as the windows at the interval's
    /// ends are cut), or `None` for a window of all $N$ kernels or kernels
    /// too narrow for [`MAX_NODES`] nodes. The features are those of
    /// [`GaussianBasis::window_into`](crate::GaussianBasis::window_into)
    /// normalised, $e^{-(k - i)(k - i + x) / (2 w^2)}$ over their sum for
    /// kernel $i$ of a window whose nearest center is $k$ (width factor $w$,
    /// offset $x = (s - c_k) / (\Delta c / 2)$): they do not depend on the
    /// interval, so one quadrature serves every interval of a configuration.
    #[must_use]
    pub fn window_quadrature(&self) -> Option<WindowQuadrature> {
        let key = self.quadrature_key()?;
        let window = key.window;
        let scale = 1.0 / (2.0 * self.config().width_factor * self.config().width_factor);
        let reach = window - 1;
        // The exponents depend on the distance d = c - i from the nearest
        // center only: one exp per distance and node, shared by the classes.
        let mut by_distance = vec![0.0; 2 * reach + 1];
        WindowQuadrature::build(key, window, |x, out| {
            for (e, value) in by_distance.iter_mut().enumerate() {
                let d = f64_from(e) - f64_from(reach);
                *value = (-(d * (d + x)) * scale).exp();
            }
            for (class, row) in out.chunks_exact_mut(window).enumerate() {
                for (i, o) in row.iter_mut().enumerate() {
                    *o = by_distance[class + reach - i];
                }
                let sum: f64 = row.iter().sum();
                for o in row.iter_mut() {
                    *o /= sum;
                }
            }
        })
    }
}

/// The decay of the window's Chebyshev coefficients, from transforms of
/// the features at [`PROBE_NODES`] nodes.
struct Decay {
    /// $A_p = \max_a |c_{a, p}|$.
    largest: Vec<f64>,
}

impl Decay {
    /// The node count $q$: the first degree from which [`DECAYED_RUN`]
    /// coefficients of `bound` in a row are at most [`COEFFICIENT_FLOOR`],
    /// if at most [`MAX_NODES`]. (Beyond the decay the probe's coefficients
    /// are its rounding, about $0.1$ to $0.5\,\varepsilon$, so a run of them
    /// and not the last one above the floor marks the end.)
    fn first_decayed(bound: &[f64]) -> Option<usize> {
        (2..=MAX_NODES).find(|&q| {
            bound
                .get(q..q + DECAYED_RUN)
                .is_some_and(|run| run.iter().all(|&c| c <= COEFFICIENT_FLOOR))
        })
    }

    fn single_nodes(&self) -> Option<usize> {
        Self::first_decayed(&self.largest)
    }

    /// From $T_i T_j = (T_{i+j} + T_{|i-j|}) / 2$: the coefficient $p$ of
    /// a product is at most $\frac12 \sum_{i + j = p} A_i A_j +
    /// \frac12 \sum_{|i - j| = p} A_i A_j$.
    fn product_nodes(&self) -> Option<usize> {
        let a = &self.largest;
        let len = a.len();
        let bound: Vec<f64> = (0..len)
            .map(|p| {
                let mut s = 0.0;
                for i in 0..=p {
                    s += 0.5 * a[i] * a[p - i];
                }
                for i in 0..len - p {
                    let j = i + p;
                    let pair = a[i] * a[j];
                    s += if p == 0 { 0.5 * pair } else { pair };
                }
                s
            })
            .collect();
        Self::first_decayed(&bound)
    }
}

/// Where each pair $(a, b)$ of a window's upper triangle (row by row) goes
/// in the reflected window: to pair $(L - 1 - b, L - 1 - a)$.
fn mirrored_pairs(window: usize) -> Vec<usize> {
    let start = |a: usize| a * window - a * (a + 1) / 2;
    let mut to_pair = Vec::with_capacity(window * (window + 1) / 2);
    for a in 0..window {
        for b in a..window {
            to_pair.push(start(window - 1 - b) + (window - 1 - a));
        }
    }
    to_pair
}

/// Chebyshev node $\xi_j = \cos(\pi (j + \frac12) / q)$.
fn node(j: usize, q: usize) -> f64 {
    (std::f64::consts::PI * (f64_from(j) + 0.5) / f64_from(q)).cos()
}

/// The normalised window around a center at offset `theta`, spacing
/// `spacing`, width `h`, into `out` (length $L = 2m + 1$), each exponent
/// relative to the center's in the cancellation-free form
/// $h(\cos(\theta - d\Delta) - \cos\theta) = 2h \sin(\theta - d\Delta/2)\sin(d\Delta/2)$.
fn window_features(theta: f64, spacing: f64, h: f64, out: &mut [f64]) {
    let m = out.len() / 2;
    for (a, o) in out.iter_mut().enumerate() {
        let d = f64_from(a) - f64_from(m);
        let half = 0.5 * d * spacing;
        *o = (2.0 * h * (theta - half).sin() * half.sin()).exp();
    }
    let sum: f64 = out.iter().sum();
    for o in out.iter_mut() {
        *o /= sum;
    }
}

#[allow(clippy::cast_precision_loss)] // small counts, exact
fn f64_from(v: usize) -> f64 {
    v as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BasisConfig;

    fn basis(n: usize, width_factor: f64) -> VonMisesBasis {
        VonMisesBasis::new(BasisConfig {
            n_kernels: n,
            width_factor,
            ..Default::default()
        })
        .unwrap()
    }

    /// $\sum_p c_p T_p(x)$ for row-major coefficients, column `column`.
    fn series(coefficients: &[f64], columns: usize, column: usize, x: f64) -> f64 {
        let (mut previous, mut current) = (1.0, x);
        let mut sum = 0.0;
        for (p, row) in coefficients.chunks_exact(columns).enumerate() {
            let t = match p {
                0 => 1.0,
                1 => x,
                _ => {
                    let next = 2.0 * x * current - previous;
                    (previous, current) = (current, next);
                    next
                }
            };
            sum += row[column] * t;
        }
        sum
    }

    #[test]
    fn node_counts_follow_the_kernels_width() {
        let orders = |n, wf| {
            basis(n, wf)
                .window_quadrature()
                .map(|q| (q.rhs_order(), q.gram_order()))
        };
        assert_eq!(orders(50, 1.0), Some((15, 17)));
        assert_eq!(orders(50, BasisConfig::WIDTH_FACTOR_GAMS), Some((20, 21)));
        assert_eq!(orders(100, 1.0), Some((13, 15)));
        let gaussian = crate::GaussianBasis::new(crate::GaussianConfig::default(), 0.0, 1.0)
            .unwrap()
            .window_quadrature()
            .map(|q| (q.rhs_order(), q.gram_order(), q.window_len()));
        assert_eq!(gaussian, Some((16, 18, 19)));
        // Too narrow for MAX_NODES nodes, a window of every kernel, explicit
        // centers: no quadrature.
        assert_eq!(orders(50, 8.0), None);
        assert_eq!(orders(8, 1.0), None);
        let explicit = VonMisesBasis::new(BasisConfig {
            n_kernels: 50,
            centers: Some((0..50).map(|i| 0.125 * f64::from(i)).collect()),
            ..Default::default()
        })
        .unwrap();
        assert!(explicit.window_quadrature().is_none());
    }

    /// The tables' series match the exact window's normalised features and
    /// their products at offsets across the interval, for several kernel
    /// counts and widths.
    #[test]
    fn the_series_match_the_window_to_rounding() {
        for (n, wf) in [
            (50, 1.0),
            (50, 2.5),
            (25, 1.0),
            (100, 1.0),
            (50, 0.5),
            (30, 3.0),
        ] {
            let b = basis(n, wf);
            let q = b.window_quadrature().unwrap();
            let l = b.window_len();
            let pairs = l * (l + 1) / 2;
            let spacing = std::f64::consts::TAU / f64_from(n);
            let mut psi = vec![0.0; l];
            let (mut single, mut product) = (0.0_f64, 0.0_f64);
            for step in 0..=200 {
                // Inside the interval: at its ends the nearest center is either.
                let x = 0.999 * (-1.0 + 0.01 * f64::from(step));
                // Around center 3, away from the wrap at 0.
                let phi = 3.0 * spacing + x * 0.5 * spacing;
                let (k, offset) = b.window_offset(phi).unwrap();
                let (first, class) = q.window_of(k);
                assert_eq!((first, class), (b.window_into(phi, &mut psi).unwrap(), 0));
                assert!((offset - x).abs() < 1e-12, "{offset} vs {x}");
                let sum: f64 = psi.iter().sum();
                psi.iter_mut().for_each(|v| *v /= sum);
                for (a, &f) in psi.iter().enumerate() {
                    let s = series(q.rhs_coefficients(0), l, a, offset);
                    single = single.max((s - f).abs());
                }
                let mut pair = 0;
                for a in 0..l {
                    for c in a..l {
                        let s = series(q.gram_coefficients(0), pairs, pair, offset);
                        product = product.max((s - psi[a] * psi[c]).abs());
                        pair += 1;
                    }
                }
            }
            // The window itself is a few units of rounding from exact.
            assert!(single < 8.0 * f64::EPSILON, "{n} {wf}: {single:e}");
            assert!(product < 8.0 * f64::EPSILON, "{n} {wf}: {product:e}");
        }
    }

    /// On an interval every class (the cut windows at the ends too) matches
    /// the exact Gaussian window's normalised features and their products,
    /// for samples across the whole interval; the same tables serve every
    /// interval of a configuration.
    #[test]
    fn gaussian_classes_match_the_window_to_rounding() {
        use crate::{GaussianBasis, GaussianConfig};
        for (n, wf) in [(50, 1.0), (30, 0.7), (64, 1.5)] {
            let config = GaussianConfig {
                n_kernels: n,
                width_factor: wf,
            };
            let unit = GaussianBasis::new(config.clone(), 0.0, 1.0).unwrap();
            let q = unit.window_quadrature().unwrap();
            let b = GaussianBasis::new(config, 1.3, 7.9).unwrap();
            assert_eq!(b.window_quadrature().as_ref(), Some(&q));
            let l = b.window_len();
            let pairs = l * (l + 1) / 2;
            let mut psi = vec![0.0; l];
            let (mut single, mut product) = (0.0_f64, 0.0_f64);
            let mut classes = std::collections::BTreeSet::new();
            // Across the interval and up to half a spacing past each end
            // (the end classes' other halves).
            let reach = 0.499 * (7.9 - 1.3) / f64_from(n - 1);
            for step in 0..=3000 {
                let s_value = 1.3 - reach + (6.6 + 2.0 * reach) * f64::from(step) / 3000.0;
                let (k, x) = b.window_offset(s_value).unwrap();
                assert!(x.abs() <= 1.0 + 1e-9, "{s_value}: {x}");
                let (first, class) = q.window_of(k);
                classes.insert(class);
                assert_eq!(first, b.window_into(s_value, &mut psi).unwrap());
                let sum: f64 = psi.iter().sum();
                psi.iter_mut().for_each(|v| *v /= sum);
                for (a, &f) in psi.iter().enumerate() {
                    let s = series(q.rhs_coefficients(class), l, a, x);
                    single = single.max((s - f).abs());
                }
                let mut pair = 0;
                for a in 0..l {
                    for c in a..l {
                        let s = series(q.gram_coefficients(class), pairs, pair, x);
                        product = product.max((s - psi[a] * psi[c]).abs());
                        pair += 1;
                    }
                }
            }
            assert_eq!(classes.len(), l, "{n} {wf}: every class met");
            assert!(single < 8.0 * f64::EPSILON, "{n} {wf}: {single:e}");
            assert!(product < 8.0 * f64::EPSILON, "{n} {wf}: {product:e}");
        }
        // Further than half a spacing past the interval the offset leaves
        // [-1, 1]: no class describes it.
        let b = GaussianBasis::new(GaussianConfig::default(), 0.0, 1.0).unwrap();
        assert!(b.window_offset(1.5).unwrap().1 > 1.0);
        assert!(b.window_offset(f64::NAN).is_err());
    }

    #[test]
    fn offsets_are_within_half_a_spacing_and_refuse_non_finite_phases() {
        let b = basis(50, 1.0);
        let q = b.window_quadrature().unwrap();
        let spacing = std::f64::consts::TAU / 50.0;
        let mut psi = vec![0.0; b.window_len()];
        for step in -500..500 {
            let phi = f64::from(step) * 0.0371;
            let (k, x) = b.window_offset(phi).unwrap();
            assert_eq!(q.window_of(k).0, b.window_into(phi, &mut psi).unwrap());
            assert!(x.abs() <= 1.0 + 1e-9, "{phi}: {x}");
            let back =
                (f64_from(k) * spacing + 0.5 * x * spacing - phi).rem_euclid(std::f64::consts::TAU);
            assert!(back.min(std::f64::consts::TAU - back) < 1e-12, "{phi}");
        }
        assert!(b.window_offset(f64::NAN).is_err());
        assert!(b.window_offset(f64::INFINITY).is_err());
    }
}
