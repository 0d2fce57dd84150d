//! Exact discretization of the linear transformation systems with a
//! first-order-hold forcing term.
//!
//! The equations and the algorithm are documented on [`ExactStep`].

use crate::{
    error::{Error, Result, positive, time_step},
    state::DofState,
    system::DampedSystem,
};

/// Number of Taylor terms of `phi_1`, `phi_2` on the scaled step: with
/// `|X|_1 <= 1/2` the remainder is below `0.5^18 / 18! < 1e-21`.
const TAYLOR_TERMS: usize = 18;

/// Number of power-series terms of `C(z)` and `S(z)` for `|z| < 1`: the
/// remainder is below `1 / 22! < 1e-21`.
const SERIES_TERMS: usize = 10;

/// Precomputed exact one-step map of a damped (eq. 2) or undamped (eq. 7)
/// transformation system with a first-order-hold forcing term.
///
/// Both transformation systems are linear in the error coordinate
/// `e = y - g` (goal `g` moving with constant velocity `g'`, so `e' = y' - g'`):
///
/// $$\ddot e = -\frac{\alpha\beta}{\tau^2} e - \frac{\alpha}{\tau} \dot e + \frac{f}{\tau^2}
///   \quad \text{(damped, eq. 2)}, \qquad
///   \ddot e = -\frac{1}{\tau^2} e + \frac{\hat f}{\tau^2} \quad \text{(undamped, eq. 7)}.$$
///
/// In the scaled time `s = t / tau` with the state `x = (e, tau e')` both read
/// `x' = N x + b f` with `b = (0, 1)` and the companion matrix
///
/// $$N = \begin{pmatrix} 0 & 1 \\\\ -\kappa & -\gamma \end{pmatrix}, \quad
///   (\kappa, \gamma) = (\alpha\beta, \alpha) \text{ (damped)}, \ (1, 0) \text{ (undamped)}.$$
///
/// Over one step of `theta = dt / tau` with `tau` constant and the forcing term
/// held linearly in time (first-order hold, `f(s) = f_n + (s / theta)(f_{n+1} - f_n)`)
/// the variation-of-constants formula is exact:
///
/// $$x_{n+1} = \Phi x_n + \Gamma_0 f_n + \Gamma_1 (f_{n+1} - f_n), \quad
///   \Phi = e^{N\theta}, \quad
///   \Gamma_0 = \int_0^\theta e^{N r} b \\, dr, \quad
///   \Gamma_1 = \int_0^\theta e^{N r} \frac{\theta - r}{\theta} b \\, dr.$$
///
/// `Phi` is evaluated in closed form, valid in all regimes: with
/// `m = -gamma theta / 2` and `z = (gamma^2 / 4 - kappa) theta^2`,
///
/// $$e^{N\theta} = e^m \left( C(z) I + S(z) (N\theta - m I) \right), \quad
///   C(z) = \cosh\sqrt z, \quad S(z) = \frac{\sinh\sqrt z}{\sqrt z},$$
///
/// entire functions of `z` (summed as power series for `|z| < 1`, `cos`/`sin`
/// of `sqrt(-z)` when under-damped or undamped, the two real exponentials when
/// over-damped; `z = 0` exactly at critical damping, `beta = alpha / 4`).
/// For the undamped system `Phi` is the rotation by `theta`, so the discrete
/// system conserves the energy `e^2 + (tau e')^2` up to rounding for any `dt`.
///
/// The integrals are computed without cancellation by scaling and doubling:
/// their power series `Gamma_0 = theta phi_1(N theta) b`,
/// `Gamma_1 = theta phi_2(N theta) b` (`phi_1(X) = sum X^j / (j+1)!`,
/// `phi_2(X) = sum X^j / (j+2)!`) are summed on `theta / 2^k` with
/// `|N theta / 2^k|_1 <= 1/2`, then doubled `k` times with
///
/// $$G(2h) = (I + \Phi(h)) G(h), \quad K(2h) = (I + \Phi(h)) K(h) + h G(h),$$
///
/// where `G(h) = int_0^h e^{N r} b dr` and `K(h) = int_0^h e^{N r} (h - r) b dr`
/// (so `Gamma_1 = K(theta) / theta`), and `Phi(h)` in closed form at every level.
/// This is the block squaring of the augmented exponential
/// `exp([[N, b, 0], [0, 0, 1/theta], [0, 0, 0]] theta)`.
///
/// The step is exact to rounding for the unforced and for the linearly forced
/// system, for any `dt` (also `dt > tau`), and second order in `dt` for smooth
/// forcing. Prefer it to [`crate::Integrator`] whenever `tau` (and the gains)
/// are fixed over a step, which holds for both of our systems: a step is nine
/// multiplications (about the cost of a semi-implicit Euler step) and needs the
/// forcing term once per step, since `f_{n+1}` of one step is `f_n` of the next.
///
/// The matrices depend on `tau` and `dt` only (and on the gains, fixed at
/// construction); [`ExactStep::update`] recomputes them when either changes
/// and is one comparison otherwise. [`ExactStep::advance`] works in `(e, e')`
/// (the matrices are converted from the scaled coordinates once), is
/// allocation-free and infallible.
///
/// ```
/// use cyclic_dynamics::{DampedSystem, DofState, ExactStep, TransformationSystem};
/// let system = DampedSystem::default();
/// let (tau, dt) = (0.3, 0.01);
/// let step = ExactStep::for_system(&system, tau, dt)?;
/// let mut state = DofState::at_rest(1.0);
/// // Forcing term at the start and at the end of the step.
/// step.advance(&mut state, 0.0, 0.0, 0.5, 0.6);
/// let a = system.acceleration(state, 0.0, 0.0, tau, 0.6);
/// assert!(state.y < 1.0 && state.v < 0.0 && a.is_finite());
/// # Ok::<(), cyclic_dynamics::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactStep {
    /// Scaled stiffness `kappa` (`alpha beta`, or `1` undamped).
    kappa: f64,
    /// Scaled damping `gamma` (`alpha`, or `0` undamped).
    gamma: f64,
    /// Time constant `tau` (seconds).
    tau: f64,
    /// Time step `dt` (seconds).
    dt: f64,
    /// State transition `Phi` in `(e, e')` coordinates, row-major.
    phi: [[f64; 2]; 2],
    /// Zero-order-hold input vector `Gamma_0` in `(e, e')` coordinates.
    gamma0: [f64; 2],
    /// First-order-hold correction `Gamma_1` in `(e, e')` coordinates.
    gamma1: [f64; 2],
}

impl ExactStep {
    /// The exact step of the damped system (eq. 2) with gains `alpha`, `beta`
    /// (positive, finite), time constant `tau` and time step `dt` (seconds,
    /// positive, finite).
    pub fn damped(alpha: f64, beta: f64, tau: f64, dt: f64) -> Result<Self> {
        let system = DampedSystem::new(alpha, beta)?;
        Self::for_system(&system, tau, dt)
    }

    /// The exact step of a validated [`DampedSystem`].
    pub fn for_system(system: &DampedSystem, tau: f64, dt: f64) -> Result<Self> {
        Self::build(system.alpha() * system.beta(), system.alpha(), tau, dt)
    }

    /// The exact step of the undamped system (eq. 7), `kappa = 1`, `gamma = 0`:
    /// `Phi` is a rotation by `dt / tau` in `(e, tau e')`.
    pub fn undamped(tau: f64, dt: f64) -> Result<Self> {
        Self::build(1.0, 0.0, tau, dt)
    }

    /// Validates and precomputes.
    fn build(kappa: f64, gamma: f64, tau: f64, dt: f64) -> Result<Self> {
        let mut step = Self {
            kappa,
            gamma,
            tau: f64::NAN,
            dt: f64::NAN,
            phi: [[1.0, 0.0], [0.0, 1.0]],
            gamma0: [0.0; 2],
            gamma1: [0.0; 2],
        };
        step.recompute(tau, dt)?;
        Ok(step)
    }

    /// Sets `tau` and `dt`, recomputing the matrices only if either differs
    /// (bitwise) from the current value; otherwise this is one comparison.
    ///
    /// `Err` if `tau` or `dt` is not positive and finite
    /// ([`Error::InvalidTau`], [`Error::InvalidTimeStep`]) or the scaled step
    /// overflows ([`Error::StepOutOfRange`]); `self` is then unchanged.
    pub fn update(&mut self, tau: f64, dt: f64) -> Result<()> {
        if tau.to_bits() == self.tau.to_bits() && dt.to_bits() == self.dt.to_bits() {
            return Ok(());
        }
        self.recompute(tau, dt)
    }

    /// Validates `tau` and `dt` and recomputes the matrices; `self` is
    /// unchanged on `Err`.
    fn recompute(&mut self, tau: f64, dt: f64) -> Result<()> {
        let tau = positive(tau, |value| Error::InvalidTau { value })?;
        let dt = time_step(dt)?;
        let theta = dt / tau;
        let norm = self.kappa.max(1.0 + self.gamma);
        let quarter = 0.25 * self.gamma * self.gamma;
        if !(theta * norm).is_finite() || !quarter.is_finite() || !self.kappa.is_finite() {
            return Err(Error::StepOutOfRange { dt, tau });
        }
        let (phi, gamma0, gamma1) = discretize(self.kappa, self.gamma, theta, norm);
        // Back from (e, tau e') to (e, e').
        self.phi = [[phi[0][0], phi[0][1] * tau], [phi[1][0] / tau, phi[1][1]]];
        self.gamma0 = [gamma0[0], gamma0[1] / tau];
        self.gamma1 = [gamma1[0], gamma1[1] / tau];
        self.tau = tau;
        self.dt = dt;
        Ok(())
    }

    /// Advances `state` by `dt` for a goal at `goal` at the start of the step
    /// moving with velocity `goal_vel` (so at `goal + goal_vel dt` at its end)
    /// and the forcing term `f_now` at the start and `f_next` at the end of the
    /// step (`f` of eq. 4, or `f_hat` of eq. 7 for the undamped system).
    ///
    /// $$e_n = y_n - g_n, \quad \dot e_n = \dot y_n - \dot g, \quad
    ///   (e, \dot e)_{n+1} = \Phi (e, \dot e)_n + \Gamma_0 f_n + \Gamma_1 (f_{n+1} - f_n),$$
    /// $$y_{n+1} = g_n + \dot g \\, dt + e_{n+1}, \quad \dot y_{n+1} = \dot g + \dot e_{n+1}.$$
    ///
    /// The acceleration at the new state is the system's
    /// [`crate::TransformationSystem::acceleration`] with `f_next`.
    /// The state keeps the position `y` itself, so the error `e = y - g` is
    /// resolved to `eps |g|` (absolutely), not relative to a small `e`.
    /// Allocation-free; non-finite inputs give a non-finite state.
    pub fn advance(&self, state: &mut DofState, goal: f64, goal_vel: f64, f_now: f64, f_next: f64) {
        let e = state.y - goal;
        let w = state.v - goal_vel;
        let df = f_next - f_now;
        let [[p00, p01], [p10, p11]] = self.phi;
        let e_next = p00 * e + p01 * w + self.gamma0[0] * f_now + self.gamma1[0] * df;
        let w_next = p10 * e + p11 * w + self.gamma0[1] * f_now + self.gamma1[1] * df;
        state.y = (goal + goal_vel * self.dt) + e_next;
        state.v = goal_vel + w_next;
    }

    /// Time constant `tau` (seconds) of the current matrices.
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Time step `dt` (seconds) of the current matrices.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// State transition `Phi = exp(M dt)` acting on `(e, e')`, row-major.
    pub fn phi(&self) -> [[f64; 2]; 2] {
        self.phi
    }

    /// Input vector `Gamma_0` of the forcing term at the start of the step,
    /// acting on `(e, e')`.
    pub fn gamma0(&self) -> [f64; 2] {
        self.gamma0
    }

    /// Input vector `Gamma_1` of the forcing term's increment over the step,
    /// acting on `(e, e')`.
    pub fn gamma1(&self) -> [f64; 2] {
        self.gamma1
    }
}

/// `Phi`, `Gamma_0`, `Gamma_1` in scaled coordinates `(e, tau e')` for the
/// scaled step `theta`; `norm = |N|_1 = max(kappa, 1 + gamma)`.
fn discretize(
    kappa: f64,
    gamma: f64,
    theta: f64,
    norm: f64,
) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    // Halve (exactly) until |N h|_1 <= 1/2.
    let mut h = theta;
    let mut levels = 0_u32;
    while h * norm > 0.5 {
        h *= 0.5;
        levels += 1;
    }
    let (mut g, mut k) = taylor(kappa, gamma, h);
    for _ in 0..levels {
        let p = transition(kappa, gamma, h);
        let pg = mat_vec(&p, &g);
        let pk = mat_vec(&p, &k);
        k = [k[0] + pk[0] + h * g[0], k[1] + pk[1] + h * g[1]];
        g = [g[0] + pg[0], g[1] + pg[1]];
        h *= 2.0;
    }
    let phi = transition(kappa, gamma, theta);
    (phi, g, [k[0] / theta, k[1] / theta])
}

/// `G(h) = h phi_1(N h) b` and `K(h) = h^2 phi_2(N h) b` by Horner's scheme
/// on their Taylor series, for `|N h|_1 <= 1/2`.
fn taylor(kappa: f64, gamma: f64, h: f64) -> ([f64; 2], [f64; 2]) {
    // Coefficients 1/(j+1)! and 1/(j+2)!, j = 0..TAYLOR_TERMS.
    let mut c1 = [0.0; TAYLOR_TERMS];
    let mut c2 = [0.0; TAYLOR_TERMS];
    let mut factorial = 1.0;
    for j in 0..TAYLOR_TERMS {
        factorial *= (j + 1) as f64;
        c1[j] = 1.0 / factorial;
        c2[j] = 1.0 / (factorial * (j + 2) as f64);
    }
    // X v for X = N h, N = [[0, 1], [-kappa, -gamma]].
    let x = |v: [f64; 2]| [h * v[1], h * (-kappa * v[0] - gamma * v[1])];
    let mut g = [0.0, c1[TAYLOR_TERMS - 1]];
    let mut k = [0.0, c2[TAYLOR_TERMS - 1]];
    for j in (0..TAYLOR_TERMS - 1).rev() {
        let (xg, xk) = (x(g), x(k));
        g = [xg[0], xg[1] + c1[j]];
        k = [xk[0], xk[1] + c2[j]];
    }
    ([h * g[0], h * g[1]], [h * h * k[0], h * h * k[1]])
}

/// Closed-form `exp(N h) = e^m (C(z) I + S(z) (N h - m I))`,
/// `m = -gamma h / 2`, `z = (gamma^2 / 4 - kappa) h^2`.
fn transition(kappa: f64, gamma: f64, h: f64) -> [[f64; 2]; 2] {
    let half = 0.5 * gamma;
    let d = half * half - kappa;
    let m = -half * h;
    let z = d * h * h;
    let (a, b) = if z.abs() < 1.0 {
        let (c, s) = series(z);
        let scale = m.exp();
        (scale * c, scale * s)
    } else if z > 0.0 {
        // Over-damped: real roots lambda_slow = -kappa / (gamma/2 + sqrt(d))
        // (written without cancellation) and lambda_fast = -(gamma/2 + sqrt(d)).
        let root = d.sqrt();
        let r = root * h;
        let slow = (-kappa / (half + root) * h).exp();
        let ratio = (-2.0 * r).exp();
        (
            0.5 * slow * (1.0 + ratio),
            -0.5 * slow * (-2.0 * r).exp_m1() / r,
        )
    } else {
        // Under-damped or undamped: complex roots m / h +- i sqrt(-d).
        // sqrt(-d) h rather than sqrt(-z): z may overflow where this does not.
        let w = (-d).sqrt() * h;
        let scale = m.exp();
        (scale * w.cos(), scale * (w.sin() / w))
    };
    // N h - m I = [[gamma h / 2, h], [-kappa h, -gamma h / 2]].
    let hb = h * b;
    [[a + half * hb, hb], [-kappa * hb, a - half * hb]]
}

/// `C(z) = cosh(sqrt z)` and `S(z) = sinh(sqrt z) / sqrt z` by their power
/// series `sum z^j / (2j)!`, `sum z^j / (2j+1)!` (Horner), for `|z| < 1`.
fn series(z: f64) -> (f64, f64) {
    let mut c = 0.0;
    let mut s = 0.0;
    for j in (0..=SERIES_TERMS).rev() {
        // Horner: term ratio of z^j/(2j)! to z^(j-1)/(2j-2)! is z/((2j-1)(2j)).
        let n = 2 * j;
        c = 1.0 + c * z / (((n + 1) * (n + 2)) as f64);
        s = 1.0 + s * z / (((n + 2) * (n + 3)) as f64);
    }
    (c, s)
}

/// `p v` for a 2x2 matrix.
fn mat_vec(p: &[[f64; 2]; 2], v: &[f64; 2]) -> [f64; 2] {
    [
        p[0][0] * v[0] + p[0][1] * v[1],
        p[1][0] * v[0] + p[1][1] * v[1],
    ]
}
