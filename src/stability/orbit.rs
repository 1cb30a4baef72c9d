//! The periodic steady state of a model whose equations change with the blade azimuth (forward
//! flight, cyclic pitch): the orbit `x*(t + T) = x*(t)`, `T = 2 pi/Omega`, found by shooting, and
//! the first-order Jacobian about it that the Floquet analysis integrates.
//!
//! # Method
//!
//! The state is `x = [q, q']` with `x' = f(t, x) = [q', a(t, q, q')]`, `a = M^-1 F` (the
//! generated accelerations, no external force). Shooting solves `r(x0) = phi_T(x0) - x0 = 0` for
//! the initial state by Newton's method: `phi_T` and its derivative, the monodromy matrix
//! `Phi(T)`, come from one dop853 integration of the state with its variational equations
//! `Phi' = A(t) Phi`, `Phi(0) = I`, so the Newton matrix is `Phi(T) - I`; a step is halved while it
//! does not reduce `|r|` ([`ShootingOptions`]). The monodromy is kept for the next steps while they
//! contract the residual fourfold, each then one plain period (the chord method: the
//! variational equations cost `2N` more Jacobian columns per step), and computed again at the
//! solution, so the returned monodromy is the orbit's. Unlike integrating to a steady state, shooting also
//! converges to an unstable orbit (the Floquet analysis then says so); it fails only where a
//! multiplier is 1 (a fold of the orbit), with [`OrbitError::Singular`].
//!
//! `A(t) = [[0, I], [M^-1 (dF/dq - (dM/dq) a), M^-1 dF/dq']]`: `dF/dq` and `dF/dq'` are the
//! generated exact Jacobians; the term `(dM/dq_j) a` (zero at an equilibrium, where `a = 0`) is a
//! central difference of the generated mass matrix with the step
//! [`MASS_STEP`]` (1 + |q_j|)`, accurate to about `1e-10` of `|M| |a|`; for a Pitt–Peters
//! inflow state it is exactly zero (no body moves with it, its mass is a constant) and not formed.
//!
//! The starting guess is the equilibrium of `F(0, q, 0) = 0` (the hover coning) when Newton's
//! method finds one, else rest.

use blade_core::Model;
use nalgebra::{DMatrix, DVector};

use crate::modal::{equilibrium, NewtonOptions};
use crate::ode::{Dop853, FnSystem, OdeSystem, RhsError, Switched};

/// Relative step of the central difference of the mass matrix in [`state_jacobian`].
pub const MASS_STEP: f64 = 6e-6;

/// Settings of the shooting solve. Defaults: `|r|_inf <= 1e-10 (1 + |x0|_inf)`, at most 30
/// Newton iterations, step halving down to `1/1024`, dop853 at `rtol = 1e-12`, `atol = 1e-14`,
/// at most 10^6 steps per period, the monodromy at the solution ([`Monodromy::AtSolution`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ShootingOptions {
    /// Convergence: `|phi_T(x0) - x0|_inf <= tolerance (1 + |x0|_inf)`.
    pub tolerance: f64,
    /// Most Newton iterations.
    pub max_iterations: usize,
    /// Smallest damping factor of a step.
    pub min_step: f64,
    /// Relative tolerance of the integration.
    pub rtol: f64,
    /// Absolute tolerance of the integration.
    pub atol: f64,
    /// Most integration steps per period.
    pub max_steps: usize,
    /// Which monodromy the orbit reports.
    pub monodromy: Monodromy,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        ShootingOptions { tolerance: 1e-10, max_iterations: 30, min_step: 1.0 / 1024.0, rtol: 1e-12, atol: 1e-14, max_steps: 1_000_000, monodromy: Monodromy::AtSolution }
    }
}

/// Which monodromy matrix a shooting solve reports with its orbit ([`Orbit::monodromy`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Monodromy {
    /// The orbit's own: when the last steps were chord steps, the variational equations are
    /// integrated once more at the solution (the default).
    #[default]
    AtSolution,
    /// The last one integrated, at an iterate whose chord steps reached the solution: the orbit's
    /// own to first order in the distance between the two, one variational period cheaper. For a
    /// caller that only steps from the orbit (the trim's evaluations, whose Floquet analysis then
    /// integrates the trimmed orbit's own).
    Nearby,
}

/// Why no periodic orbit was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// Newton's method did not reach the tolerance.
    #[error("the periodic response did not converge: after {iterations} shooting iterations |x(T) - x(0)| = {residual:.3e} (tolerance {tolerance:.1e}); the orbit may not exist (a flap divergence?) or the start is too far from it")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Last residual `|phi_T(x0) - x0|_inf`.
        residual: f64,
        /// The tolerance it had to meet (absolute).
        tolerance: f64,
    },
    /// `Phi(T) - I` is singular: a characteristic multiplier is 1.
    #[error("the periodic response is not isolated: Phi(T) - I is singular after {iterations} shooting iterations (a characteristic multiplier equals 1)")]
    Singular {
        /// Iterations taken.
        iterations: usize,
    },
    /// The integration over a period failed.
    #[error("the integration over one period failed: {0}")]
    Integration(String),
    /// The rotor speed gives no period.
    #[error("the rotor speed must be positive for a periodic response, got {} rad/s", blade_core::Num(*omega))]
    NoPeriod {
        /// The rotor speed (rad/s).
        omega: f64,
    },
}

/// A periodic orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    /// `x*(0) = [q, q']`.
    pub x0: Vec<f64>,
    /// The rotor speed (rad/s).
    pub omega: f64,
    /// `|phi_T(x0) - x0|_inf` at the solution.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// The monodromy matrix `Phi(T)` about the orbit (with [`Monodromy::Nearby`], or from
    /// [`refine_orbit`], about a nearby one).
    pub monodromy: DMatrix<f64>,
}

impl Orbit {
    /// The period `2 pi/Omega` (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }
}

/// The generated accelerations `a(t, q, q')` without external force.
fn accelerations(model: &dyn Model, t: f64, q: &[f64], qd: &[f64]) -> Result<Vec<f64>, RhsError> {
    let n = q.len();
    let mut a = vec![0.0; n];
    model.acceleration(t, q, qd, &vec![0.0; n], &mut a).map_err(|e| RhsError::new(e.to_string()))?;
    Ok(a)
}

/// `x' = f(t, x)`.
pub fn state_rate(model: &dyn Model, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RhsError> {
    let n = x.len() / 2;
    let a = accelerations(model, t, &x[..n], &x[n..])?;
    dx[..n].copy_from_slice(&x[n..]);
    dx[n..].copy_from_slice(&a);
    Ok(())
}

/// `A(t) = df/dx` at `x` (see the module documentation).
///
/// # Errors
/// Where `M` is singular or the accelerations fail (an [`RhsError`] naming the instant).
pub fn state_jacobian(model: &dyn Model, t: f64, x: &[f64]) -> Result<DMatrix<f64>, RhsError> {
    let n = x.len() / 2;
    let (q, qd) = (&x[..n], &x[n..]);
    let dense = |fill: &dyn Fn(&mut [f64])| {
        let mut v = vec![0.0; n * n];
        fill(&mut v);
        DMatrix::from_column_slice(n, n, &v)
    };
    let mass = dense(&|m| model.mass_matrix(t, q, m));
    let fq = dense(&|j| model.forces_jacobian_q(t, q, qd, j));
    let fqd = dense(&|j| model.forces_jacobian_qdot(t, q, qd, j));
    let a = DVector::from_vec(accelerations(model, t, q, qd)?);
    let mut stiffness = fq;
    if a.amax() > 0.0 {
        let mut shifted = q.to_vec();
        let roles = &model.info().roles;
        for j in 0..n {
            // No body moves with a Pitt–Peters inflow state and its own mass is a constant: `M` does
            // not depend on it (two mass matrices saved per state and evaluation).
            if roles.is_inflow_state(j) {
                continue;
            }
            let h = MASS_STEP * (1.0 + q[j].abs());
            shifted[j] = q[j] + h;
            let up = dense(&|m| model.mass_matrix(t, &shifted, m));
            shifted[j] = q[j] - h;
            let down = dense(&|m| model.mass_matrix(t, &shifted, m));
            shifted[j] = q[j];
            let column = (up - down) * &a / (2.0 * h);
            let mut s = stiffness.column_mut(j);
            s -= column;
        }
    }
    let lu = mass.lu();
    let (Some(mk), Some(mc)) = (lu.solve(&stiffness), lu.solve(&fqd)) else {
        return Err(RhsError::new(format!("the mass matrix is singular at t = {t:.6} s")));
    };
    let mut out = DMatrix::<f64>::zeros(2 * n, 2 * n);
    out.view_mut((0, n), (n, n)).copy_from(&DMatrix::identity(n, n));
    out.view_mut((n, 0), (n, n)).copy_from(&mk);
    out.view_mut((n, n), (n, n)).copy_from(&mc);
    Ok(out)
}

/// `system`, whose state leads with the model's `[q, q']`, with the model's switching functions
/// of that state ([`Model::switching`]: the sections' chordwise velocities, whose sign changes
/// are the kinks of reverse flow), so that the integrator ends its steps at their crossings.
pub fn with_switching<'a, S: OdeSystem>(model: &'a dyn Model, system: S) -> Switched<S, StateSwitching<'a>> {
    let n = model.info().dof();
    Switched::new(
        system,
        model.switching_count(),
        Box::new(move |t: f64, x: &[f64], g: &mut [f64]| {
            model.switching(t, &x[..n], &x[n..2 * n], g);
            Ok(())
        }),
    )
}

/// The switching functions of a model's state `[q, q', ...]` ([`with_switching`]).
pub type StateSwitching<'a> = Box<dyn Fn(f64, &[f64], &mut [f64]) -> Result<(), RhsError> + 'a>;

/// An estimate of the largest `|lambda|` of `a` (the fastest mode, rad/s) by 40 steps of the
/// power iteration from a fixed start: within a small factor, which is all the bound on the
/// period needs, and `O(n^2)` where the eigenvalues would be `O(n^3)`.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let mut v = nalgebra::DVector::from_fn(n, |i, _| 1.0 + (i % 7) as f64 / 7.0);
    let mut log_growth = 0.0;
    let steps = 40;
    for _ in 0..steps {
        let norm = v.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return if norm == 0.0 { 0.0 } else { f64::INFINITY };
        }
        v /= norm;
        v = a * &v;
        log_growth += v.norm().ln();
    }
    (log_growth / steps as f64).exp()
}

/// A model's state `x = [q, q']` (`dim` values) followed by `width` columns of its variational
/// equations `Phi' = A(t) Phi`, `A = df/dx` at `x` ([`state_jacobian`]), as one system: one
/// evaluation of `A` per right side for all the columns. Its switching functions are the model's
/// of `x`; where one changes sign and the forces jump (`f+ != f-`), the columns cross with the
/// saltation matrix `S = I + (f+ - f-) n^T / (n . f- + g_t)` (`n = dg/dx`, `g_t = dg/dt`, by
/// central differences of the switching function): the perturbed trajectories cross the
/// surface `g = 0` earlier or later, and the jump of `f` acts on them for that time. Where `f`
/// is continuous (a kink only) `S = I` to rounding.
pub struct Variational<'a> {
    model: &'a dyn Model,
    dim: usize,
    width: usize,
}

impl<'a> Variational<'a> {
    /// The state of `model` and `width` columns.
    pub fn new(model: &'a dyn Model, width: usize) -> Self {
        Variational { model, dim: 2 * model.info().dof(), width }
    }
}

impl OdeSystem for Variational<'_> {
    fn dim(&self) -> usize {
        self.dim * (1 + self.width)
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let dim = self.dim;
        let (x, phi) = y.split_at(dim);
        let (dx, dphi) = dy.split_at_mut(dim);
        state_rate(self.model, t, x, dx)?;
        columns_rate(&state_jacobian(self.model, t, x)?, phi, dphi);
        Ok(())
    }

    fn switching_count(&self) -> usize {
        self.model.switching_count()
    }

    fn switching(&self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        let n = self.dim / 2;
        self.model.switching(t, &y[..n], &y[n..2 * n], g);
        Ok(())
    }

    fn cross(&self, t: f64, y: &mut [f64], k: usize, before: &[f64], after: &[f64]) -> Result<bool, RhsError> {
        let (dim, n) = (self.dim, self.dim / 2);
        let jump: Vec<f64> = (0..dim).map(|i| after[i] - before[i]).collect();
        let scale = before[..dim].iter().chain(&after[..dim]).fold(0.0f64, |m, v| m.max(v.abs()));
        if jump.iter().all(|d| d.abs() <= 1e-12 * scale) {
            return Ok(false);
        }
        let mut g = vec![0.0; self.model.switching_count()];
        let mut at = |t: f64, x: &[f64]| -> f64 {
            self.model.switching(t, &x[..n], &x[n..], &mut g);
            g[k]
        };
        let mut x = y[..dim].to_vec();
        let mut normal = vec![0.0; dim];
        for j in 0..dim {
            let h = 1e-7 * (1.0 + x[j].abs());
            let keep = x[j];
            x[j] = keep + h;
            let up = at(t, &x);
            x[j] = keep - h;
            let down = at(t, &x);
            x[j] = keep;
            normal[j] = (up - down) / (2.0 * h);
        }
        let h = 1e-7 * (1.0 + t.abs());
        let rate = (at(t + h, &x) - at(t - h, &x)) / (2.0 * h);
        let crossing = normal.iter().zip(&before[..dim]).map(|(a, b)| a * b).sum::<f64>() + rate;
        let size = normal.iter().zip(&before[..dim]).fold(rate.abs(), |m, (a, b)| m.max((a * b).abs()));
        if crossing.is_nan() || crossing.abs() <= 1e-9 * size {
            // A grazing crossing: the saltation is unbounded; leave the columns.
            return Ok(false);
        }
        for c in 0..self.width {
            let col = &mut y[dim + c * dim..dim + (c + 1) * dim];
            let along = normal.iter().zip(col.iter()).map(|(a, b)| a * b).sum::<f64>() / crossing;
            for (v, d) in col.iter_mut().zip(&jump) {
                *v += d * along;
            }
        }
        Ok(true)
    }
}

/// `dX = A X` for the columns of `X` stored one after another in `x` (`A` is `dim x dim`; `x` and
/// `dx` hold whole columns).
pub(crate) fn columns_rate(a: &DMatrix<f64>, x: &[f64], dx: &mut [f64]) {
    let dim = a.nrows();
    for (col, dcol) in x.chunks_exact(dim).zip(dx.chunks_exact_mut(dim)) {
        for (i, d) in dcol.iter_mut().enumerate() {
            *d = (0..dim).map(|j| a[(i, j)] * col[j]).sum();
        }
    }
}

/// `x(t)` and `Phi(t)` over one period from `x0` at the instants `tspan`: each entry is the state
/// followed by `Phi` column-major.
pub fn integrate_with_variations(model: &dyn Model, x0: &[f64], tspan: &[f64], options: &ShootingOptions) -> Result<Vec<Vec<f64>>, OrbitError> {
    let dim = x0.len();
    let system = Variational::new(model, dim);
    let mut y0 = x0.to_vec();
    y0.extend((0..dim * dim).map(|k| if k % (dim + 1) == 0 { 1.0 } else { 0.0 }));
    let sol = Dop853::new().rtol(options.rtol).atol(options.atol).max_steps(options.max_steps).solve(&system, tspan, &y0).map_err(|f| OrbitError::Integration(f.to_string()))?;
    Ok(sol.iter().map(|(_, y)| y.to_vec()).collect())
}

/// The periodic orbit of `model` (its rotor-speed parameter already set to `omega`) by shooting,
/// started from the equilibrium of `F(0, q, 0) = 0` if Newton's method finds one, else from rest.
///
/// # Errors
/// [`OrbitError`].
pub fn periodic_orbit(model: &dyn Model, omega: f64, options: &ShootingOptions) -> Result<Orbit, OrbitError> {
    let n = model.info().dof();
    let start: Vec<f64> = match equilibrium(model, &NewtonOptions::default()) {
        Ok(e) => e.q.into_iter().chain(std::iter::repeat_n(0.0, n)).collect(),
        Err(_) => crate::modal::equilibrium::rest(model).into_iter().chain(std::iter::repeat_n(0.0, n)).collect(),
    };
    periodic_orbit_from(model, omega, start, options)
}

/// [`periodic_orbit`] started from the state `start = [q, q']`.
///
/// # Errors
/// [`OrbitError`].
pub fn periodic_orbit_from(model: &dyn Model, omega: f64, start: Vec<f64>, options: &ShootingOptions) -> Result<Orbit, OrbitError> {
    if !(omega > 0.0 && omega.is_finite()) {
        return Err(OrbitError::NoPeriod { omega });
    }
    let dim = start.len();
    let period = 2.0 * std::f64::consts::PI / omega;
    let tspan = [0.0, period];
    let mut x = start;
    let shoot = |x: &[f64]| -> Result<(DVector<f64>, DMatrix<f64>), OrbitError> {
        let end = integrate_with_variations(model, x, &tspan, options)?.pop().ok_or_else(|| OrbitError::Integration("no output".into()))?;
        let r = DVector::from_iterator(dim, (0..dim).map(|i| end[i] - x[i]));
        let phi = DMatrix::from_column_slice(dim, dim, &end[dim..]);
        Ok((r, phi))
    };
    let once = |x: &[f64]| flow_residual(model, x, omega, options);
    let (mut r, mut phi) = shoot(&x)?;
    // Whether `phi` was computed at the current `x` (a chord step keeps the last one).
    let mut fresh = true;
    let mut lu = (&phi - DMatrix::<f64>::identity(dim, dim)).lu();
    for it in 0..=options.max_iterations {
        let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tolerance = options.tolerance * scale;
        let norm = r.amax();
        if !norm.is_finite() {
            return Err(OrbitError::Integration(format!("non-finite state after one period from x0 = {x:?}")));
        }
        if norm <= tolerance {
            if !fresh && options.monodromy == Monodromy::AtSolution {
                // The monodromy at the solution itself (and the residual it gives).
                let (rf, pf) = shoot(&x)?;
                if rf.amax() <= tolerance {
                    return Ok(Orbit { x0: x, omega, residual: rf.amax(), iterations: it, monodromy: pf });
                }
                (r, phi, fresh) = (rf, pf, true);
                lu = (&phi - DMatrix::<f64>::identity(dim, dim)).lu();
                continue;
            }
            return Ok(Orbit { x0: x, omega, residual: norm, iterations: it, monodromy: phi });
        }
        if it == options.max_iterations {
            return Err(OrbitError::NotConverged { iterations: it, residual: norm, tolerance });
        }
        let Some(step) = lu.solve(&(-&r)) else {
            return Err(OrbitError::Singular { iterations: it });
        };
        if !step.iter().all(|s| s.is_finite()) {
            return Err(OrbitError::Singular { iterations: it });
        }
        // A chord step (the last monodromy, one plain period) is kept when it contracts the
        // residual fourfold; otherwise, and for a fresh monodromy, the damped Newton step.
        if !fresh {
            let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, d)| a + d).collect();
            match once(&trial) {
                Ok(rt) if rt.amax() <= 0.25 * norm => {
                    x = trial;
                    r = rt;
                    continue;
                }
                _ => {
                    let (rf, pf) = shoot(&x)?;
                    (r, phi, fresh) = (rf, pf, true);
                    lu = (&phi - DMatrix::<f64>::identity(dim, dim)).lu();
                    continue;
                }
            }
        }
        let mut lambda = 1.0;
        loop {
            let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, d)| a + lambda * d).collect();
            match once(&trial) {
                Ok(rt) if rt.amax() < norm => {
                    x = trial;
                    r = rt;
                    fresh = false;
                    break;
                }
                _ => {}
            }
            lambda *= 0.5;
            if lambda < options.min_step {
                return Err(OrbitError::NotConverged { iterations: it + 1, residual: norm, tolerance });
            }
        }
    }
    unreachable!("the loop returns at max_iterations")
}

/// The periodic orbit near `near` (an orbit at nearby parameters, or a chord-step estimate of
/// this one) by chord iterations: each step `x0 += (I - Phi)^-1 (phi_T(x0) - x0)` with `near`'s
/// monodromy `Phi`, one plain period per step (no variational equations). Each step that does
/// not reach the tolerance must contract the residual at least fourfold; the result keeps `near`'s monodromy, which is this
/// orbit's only to first order in the distance between the two (a caller that needs this orbit's
/// own integrates it: the trim's Floquet analysis does).
///
/// # Errors
/// [`OrbitError::NotConverged`] when a step contracts the residual less than fourfold or the
/// iterations run out (the caller's cue to shoot with fresh monodromies,
/// [`periodic_orbit_from`]); [`OrbitError::Singular`], [`OrbitError::Integration`].
pub fn refine_orbit(model: &dyn Model, near: &Orbit, options: &ShootingOptions) -> Result<Orbit, OrbitError> {
    let omega = near.omega;
    let dim = near.x0.len();
    let lu = (DMatrix::<f64>::identity(dim, dim) - &near.monodromy).lu();
    let mut x = near.x0.clone();
    let residual = |x: &[f64]| flow_residual(model, x, omega, options);
    let mut r = residual(&x)?;
    let mut last = f64::INFINITY;
    for it in 0..=options.max_iterations {
        let tolerance = options.tolerance * (1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let norm = r.amax();
        if norm <= tolerance {
            return Ok(Orbit { x0: x, omega, residual: norm, iterations: it, monodromy: near.monodromy.clone() });
        }
        if !norm.is_finite() || norm > 0.25 * last || it == options.max_iterations {
            return Err(OrbitError::NotConverged { iterations: it, residual: norm, tolerance });
        }
        let step = lu.solve(&r).ok_or(OrbitError::Singular { iterations: it })?;
        for (xi, d) in x.iter_mut().zip(step.iter()) {
            *xi += d;
        }
        last = norm;
        r = residual(&x)?;
    }
    unreachable!("the loop returns at max_iterations")
}

/// The orbit's state at `samples` equally spaced instants of one period, from `t = 0` (the
/// instant `T` left out): `(t_s, x(t_s))`.
///
/// # Errors
/// [`OrbitError::Integration`].
pub fn sample(model: &dyn Model, orbit: &Orbit, samples: usize, options: &ShootingOptions) -> Result<Vec<(f64, Vec<f64>)>, OrbitError> {
    let n = model.info().dof();
    let period = orbit.period();
    let tspan: Vec<f64> = (0..=samples).map(|s| period * s as f64 / samples as f64).collect();
    let system = with_switching(model, FnSystem::new(2 * n, |t: f64, x: &[f64], dx: &mut [f64]| state_rate(model, t, x, dx)));
    let sol = Dop853::new().rtol(options.rtol).atol(options.atol).max_steps(options.max_steps).solve(&system, &tspan, &orbit.x0).map_err(|f| OrbitError::Integration(f.to_string()))?;
    Ok(sol.iter().take(samples).map(|(t, x)| (t, x.to_vec())).collect())
}

/// The state after one period `2 pi/omega` from `x0` (no variational equations).
///
/// # Errors
/// [`OrbitError::Integration`].
pub fn flow(model: &dyn Model, x0: &[f64], omega: f64, options: &ShootingOptions) -> Result<Vec<f64>, OrbitError> {
    let n = model.info().dof();
    let system = with_switching(model, FnSystem::new(2 * n, |t: f64, x: &[f64], dx: &mut [f64]| state_rate(model, t, x, dx)));
    let sol = Dop853::new().rtol(options.rtol).atol(options.atol).max_steps(options.max_steps).solve(&system, &[0.0, 2.0 * std::f64::consts::PI / omega], x0).map_err(|f| OrbitError::Integration(f.to_string()))?;
    sol.iter().last().map(|(_, x)| x.to_vec()).ok_or_else(|| OrbitError::Integration("no output".into()))
}

/// The shooting residual `phi_T(x0) - x0` after one period (no variational equations).
///
/// # Errors
/// [`OrbitError::Integration`].
pub fn flow_residual(model: &dyn Model, x0: &[f64], omega: f64, options: &ShootingOptions) -> Result<DVector<f64>, OrbitError> {
    let end = flow(model, x0, omega, options)?;
    Ok(DVector::from_iterator(x0.len(), end.iter().zip(x0).map(|(e, x)| e - x)))
}

/// The harmonics of the orbit's coordinates: `q_i(t) = c0 + sum_k (c_k cos(k psi) + s_k sin(k psi))`,
/// `psi = Omega t`, from `samples` equally spaced instants of one period (a discrete Fourier sum,
/// exact for harmonics below `samples/2`). `out[i]` is `[c0, c1, s1, c2, s2, ...]` up to `harmonics`.
pub fn harmonics(model: &dyn Model, orbit: &Orbit, harmonics: usize, samples: usize, options: &ShootingOptions) -> Result<Vec<Vec<f64>>, OrbitError> {
    let n = model.info().dof();
    let samples = samples.max(2 * harmonics + 2);
    let states: Vec<Vec<f64>> = sample(model, orbit, samples, options)?.into_iter().map(|(_, x)| x).collect();
    Ok((0..n).map(|i| super::loads::fourier(&states[..samples].iter().map(|x| x[i]).collect::<Vec<f64>>(), harmonics)).collect())
}
