//! Floquet analysis of the periodic linearisation: the monodromy matrix, the
//! characteristic multipliers and exponents, and the frequencies resolved by the
//! eigenvectors' harmonic content.
//!
//! # Method
//!
//! The state `x = [dq, dq']` obeys `x' = A(t) x` with `A` of period
//! `T = 2 pi/Omega` ([`super::steady::Periodic::state_matrix`], from the
//! generated mass matrix and exact Jacobians; about a periodic orbit `x*(t)`,
//! [`super::orbit::state_jacobian`] at the orbit's state, the orbit integrated
//! with the columns). The fundamental matrix `Phi(t)`,
//! `Phi(0) = I`, is integrated over one period by dop853 at `rtol = 1e-12`,
//! `atol = 1e-14` ([`FloquetOptions`]): its columns in
//! [`FloquetOptions::column_groups`] groups (default 2, the cores of the machine
//! it was tuned on), the groups in parallel (rayon), each group one system whose
//! right side evaluates `A(t)` once for all its columns; the monodromy matrix is
//! `Phi(T)`. (The error control then acts on a group's columns together; each
//! column is still held to the tolerances.) The grouping is a fixed setting, not the
//! number of threads, so that the result is the same bits whatever the thread count. Its eigenvalues `rho` are the
//! characteristic multipliers; the exponents `eta = ln(rho)/T` have the real part
//! `ln|rho|/T` without ambiguity (what decides stability) and the imaginary part
//! `arg(rho)/T + m Omega` for an unknown integer `m`.
//!
//! **A rotor of identical blades** ([`Symmetry::Auto`], the default). With `Nb` equally
//! spaced blades whose per-blade factors are equal, shifting time by one pitch `tau = T/Nb`
//! moves every blade onto the next one's azimuth and leaves the fixed frame (hub, airframe,
//! inflow states, free stream) as it was: `A(t + tau) = P A(t) P^T` with `P` the permutation
//! that gives blade `k` the coordinates of the blade at `phase_k + 2 pi/Nb`, and about an orbit
//! `x*(t + tau) = P x*(t)`. Then `Phi(t + tau) = P Phi(t) P^T Phi(tau)`, so
//! `Phi(t + k tau) = P^k Phi(t) B^k` with `B = P^T Phi(tau)`, and the monodromy is `B^Nb`: one
//! pitch is integrated instead of the period (Nb times fewer steps), with
//! `ceil(samples/Nb)` instants in it for the harmonic content. This is the symmetry D. A. Peters
//! uses in "Fast Floquet theory and trim for multi-bladed rotorcraft" (JAHS 39(4), 1994); the
//! relations above are derived here from `Psi(t) = P^T Phi(t + tau) Phi(tau)^-1 P`, which
//! solves `Psi' = A Psi` with `Psi(0) = I`. Before the shortcut is used, the steady state and
//! `A` are checked to repeat after `tau` with the blades permuted (to `1e-8`); a dissimilar
//! blade, unequal spacing or anything else that breaks the symmetry integrates the whole
//! period ([`Floquet::blade_symmetry`] says which was done).
//!
//! **Resolving `m`.** With the principal exponent `eta_0` and eigenvector `v`,
//! `x(t) = Phi(t) v = e^{eta_0 t} p(t)` with `p` periodic; `p`'s Fourier
//! coefficients `c_m` (from `Phi` at [`FloquetOptions::samples`] instants) say
//! at which of the frequencies `Im eta_0 + m Omega` the response lives. For a
//! rotor the response is first taken to multiblade coordinates
//! (`z(t) = T1(t)^-1 q(t)`), so the chosen harmonic is the fixed-frame one, the
//! frequency multiblade coordinates would give; `m` is the harmonic of the
//! largest kinetic-energy share (the transformed mass matrix's diagonal, as in
//! [`super::rotor_modes`]). For an isotropic rotor `z(t)` is a single exponential and
//! the choice is exact; with dissimilar blades it is the dominant component,
//! and the others (sidebands at `m Omega` apart) are what dissimilarity adds.

use blade_core::{Fixed, Num};
use nalgebra::{Complex, DMatrix};
use rayon::prelude::*;

use super::mbc::{MbcCoordinate, Transform};
use super::rotor_modes::{name_modes, plain_coordinates, RotorMode};
use super::orbit::{columns_rate, spectral_radius, state_jacobian, Variational};
use super::steady::{Periodic, PeriodicError, Steady};
use crate::ode::{Dop853, FnSystem, OdeSystem, RhsError};

/// Settings of the monodromy integration. Defaults: `rtol = 1e-12`, `atol = 1e-14`,
/// 64 samples per period for the harmonic content, at most 10^6 steps per column, the
/// columns in 2 groups, at most 1000 cycles of the fastest mode per period.
#[derive(Debug, Clone, PartialEq)]
pub struct FloquetOptions {
    /// Relative tolerance of dop853.
    pub rtol: f64,
    /// Absolute tolerance (the columns start as unit vectors).
    pub atol: f64,
    /// Instants per period at which `Phi(t)` is kept for the harmonic content.
    pub samples: usize,
    /// Most steps per column.
    pub max_steps: usize,
    /// Groups of columns integrated as one system each (in parallel); at least 1. The result
    /// depends on it at rounding level (the error control of a group), never on the thread count.
    pub column_groups: usize,
    /// Most cycles of the fastest mode one period may span: the monodromy integration's cost
    /// grows with them (at a near-zero rotor speed without bound), so a period longer than this
    /// is refused before anything is integrated ([`FloquetError::PeriodTooLong`]).
    pub max_cycles: f64,
    /// Whether the monodromy of a rotor with identical, equally spaced blades is taken from one
    /// `Nb`-th of the period and the blade permutation ([`Symmetry`]).
    pub symmetry: Symmetry,
}

impl Default for FloquetOptions {
    fn default() -> Self {
        FloquetOptions { rtol: 1e-12, atol: 1e-14, samples: 64, max_steps: 1_000_000, column_groups: 2, max_cycles: 1000.0, symmetry: Symmetry::Auto }
    }
}

/// The rotor's `Nb`-fold symmetry in the Floquet analysis (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Symmetry {
    /// Used when the model is a rotor of equally spaced blades with equal per-blade factors
    /// and the linearisation is found symmetric after `T/Nb` (the default); otherwise the
    /// whole period is integrated.
    #[default]
    Auto,
    /// Always the whole period.
    Off,
}

/// Why the Floquet analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloquetError {
    /// The linearisation failed.
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    /// A column's integration failed.
    #[error("the monodromy integration of column {column} failed: {message}")]
    Integration {
        /// The column.
        column: usize,
        /// What the integrator reported.
        message: String,
    },
    /// The eigenproblem of the monodromy matrix could not be solved.
    #[error("the eigenvalues of the monodromy matrix could not be computed (non-finite entries?)")]
    Eigen,
    /// One period spans too many cycles of the fastest mode to be integrated.
    #[error("at Omega = {} rad/s one period ({period:.4e} s) spans about {cycles:.3e} cycles of the fastest mode ({} Hz); the Floquet analysis integrates at most {limit:.0}: analyse rotor speeds above {slowest:.4e} rad/s", Num(*omega), Fixed(*hz, 3))]
    PeriodTooLong {
        /// The rotor speed (rad/s).
        omega: f64,
        /// The period (s).
        period: f64,
        /// Cycles of the fastest mode in one period.
        cycles: f64,
        /// The fastest mode's frequency estimate (Hz).
        hz: f64,
        /// The limit ([`FloquetOptions::max_cycles`]).
        limit: f64,
        /// The slowest rotor speed within the limit (rad/s).
        slowest: f64,
    },
}


/// The result of a Floquet analysis.
#[derive(Debug, Clone)]
pub struct Floquet {
    /// The monodromy matrix `Phi(T)`.
    pub monodromy: DMatrix<f64>,
    /// All `2n` characteristic multipliers (the eigenvalues of the monodromy matrix).
    pub multipliers: Vec<Complex<f64>>,
    /// The modes with the resolved exponents: `real_part = ln|rho|/T`, `imag_part` the
    /// fixed-frame frequency (rad/s).
    pub modes: Vec<RotorMode>,
    /// The period (s).
    pub period: f64,
    /// Whether the monodromy came from one `Nb`-th of the period and the blade permutation
    /// ([`Symmetry::Auto`] on a symmetric rotor).
    pub blade_symmetry: bool,
}

/// The state permutation `sigma` of a rotor's time shift by `T/Nb` (`(P x)_i = x_{sigma(i)}`:
/// blade `k`'s coordinates take those of the blade one pitch ahead, `phase_k + 2 pi/Nb`; the
/// fixed-frame coordinates stay), when the blades are equally spaced and their per-blade
/// factors equal; `None` otherwise.
pub(crate) fn blade_permutation(p: &Periodic<'_>) -> Option<(usize, Vec<usize>)> {
    let info = p.model.info();
    let rotor = info.rotor?;
    let nb = rotor.blades;
    if nb < 2 || rotor.phases.len() != nb || rotor.blade_coordinates.len() != nb {
        return None;
    }
    let params = p.model.params();
    for name in rotor.per_blade {
        let factor = |k: usize| info.parameter_index(&format!("{name}_factor_{k}")).map(|i| params[i]);
        let first = factor(1)?;
        if (2..=nb).any(|k| factor(k) != Some(first)) {
            return None;
        }
    }
    let pitch = std::f64::consts::TAU / nb as f64;
    let ahead: Vec<usize> = (0..nb)
        .map(|k| {
            let target = rotor.phases[k] + pitch;
            (0..nb).find(|&j| {
                let d = (rotor.phases[j] - target).rem_euclid(std::f64::consts::TAU);
                d.min(std::f64::consts::TAU - d) < 1e-9
            })
        })
        .collect::<Option<_>>()?;
    let n = info.dof();
    let mut sigma: Vec<usize> = (0..n).collect();
    for (k, coords) in rotor.blade_coordinates.iter().enumerate() {
        let to = rotor.blade_coordinates[ahead[k]];
        if to.len() != coords.len() {
            return None;
        }
        for (&i, &j) in coords.iter().zip(to.iter()) {
            sigma[i] = j;
        }
    }
    Some((nb, sigma.iter().copied().chain(sigma.iter().map(|&j| j + n)).collect()))
}

/// Whether the linearisation repeats after `tau` with the blades permuted: the steady state
/// `x*(tau) = P x*(0)` and `A(tau) = P A(0) P^T`, to `1e-8` (relative).
fn is_symmetric(p: &Periodic<'_>, sigma: &[usize], tau: f64, end: &[f64]) -> bool {
    let permute = |x: &[f64]| -> Vec<f64> { sigma.iter().map(|&j| x[j]).collect() };
    let close = |a: &[f64], b: &[f64]| {
        let scale = 1.0 + a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-8 * scale)
    };
    let (a0, at) = match &p.steady {
        Steady::Orbit(o) => {
            if !close(end, &permute(&o.x0)) {
                return false;
            }
            match (state_jacobian(p.model, 0.0, &o.x0), state_jacobian(p.model, tau, end)) {
                (Ok(a0), Ok(at)) => (a0, at),
                _ => return false,
            }
        }
        Steady::Equilibrium(_) => {
            let x = p.initial_state();
            if !close(&x, &permute(&x)) {
                return false;
            }
            match (p.state_matrix(0.0), p.state_matrix(tau)) {
                (Ok(a0), Ok(at)) => (a0, at),
                _ => return false,
            }
        }
    };
    let dim = sigma.len();
    let rotated = DMatrix::from_fn(dim, dim, |i, j| a0[(sigma[i], sigma[j])]);
    let scale = a0.amax().max(at.amax());
    (at - rotated).amax() <= 1e-8 * scale
}

/// Runs the Floquet analysis of `p`.
///
/// # Errors
/// [`FloquetError`].
pub fn floquet(p: &Periodic<'_>, options: &FloquetOptions) -> Result<Floquet, FloquetError> {
    let n = p.dof();
    let dim = 2 * n;
    let period = p.period();
    let fastest = match &p.steady {
        Steady::Orbit(o) => state_jacobian(p.model, 0.0, &o.x0).map(|a| spectral_radius(&a)).unwrap_or(0.0),
        Steady::Equilibrium(_) => p.state_matrix(0.0).map(|a| spectral_radius(&a)).unwrap_or(0.0),
    };
    let cycles = period * fastest / (2.0 * std::f64::consts::PI);
    if cycles > options.max_cycles {
        return Err(FloquetError::PeriodTooLong { omega: p.omega, period, cycles, hz: fastest / (2.0 * std::f64::consts::PI), limit: options.max_cycles, slowest: fastest / options.max_cycles });
    }
    let samples = options.samples.max(8);
    // The columns of Phi are split into `column_groups` groups; each group is one system of
    // `dim * width` states sharing one evaluation of A(t) per right side (the generated mass matrix and
    // Jacobians cost far more than the product A X), and the groups run in parallel.
    let groups = options.column_groups.clamp(1, dim);
    let width = dim.div_ceil(groups);
    let column_groups: Vec<std::ops::Range<usize>> = (0..dim).step_by(width).map(|c| c..(c + width).min(dim)).collect();
    // About a periodic orbit, each group also integrates the orbit itself (its first `dim` states),
    // and `A(t)` is the Jacobian at the orbit's state.
    let orbit = match &p.steady {
        Steady::Orbit(o) => Some(o.x0.clone()),
        Steady::Equilibrium(_) => None,
    };
    let lead = if orbit.is_some() { dim } else { 0 };
    // Per column of a group, the column at each instant of `tspan`; and the orbit's state at the last.
    type Group = (Vec<Vec<Vec<f64>>>, Vec<f64>);
    let integrate = |cols: &std::ops::Range<usize>, tspan: &[f64]| -> Result<Group, FloquetError> {
        let w = cols.len();
        // About an orbit, the orbit and the columns as one variational system (its steps end at
        // the crossings of the model's switching functions, reverse flow's kinks and jumps, and
        // the columns cross a jump with its saltation matrix); about an equilibrium, `A(t)` of
        // the linearisation.
        let system: Box<dyn OdeSystem + Sync + '_> = if lead > 0 {
            Box::new(Variational::new(p.model, w))
        } else {
            Box::new(FnSystem::new(dim * w, move |t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), RhsError> {
                columns_rate(&p.state_matrix(t).map_err(|e| RhsError::new(e.to_string()))?, x, dx);
                Ok(())
            }))
        };
        let mut x0 = orbit.clone().unwrap_or_default();
        x0.resize(lead + dim * w, 0.0);
        for (c, col) in cols.clone().enumerate() {
            x0[lead + c * dim + col] = 1.0;
        }
        let sol = Dop853::new().rtol(options.rtol).atol(options.atol).max_steps(options.max_steps).solve(&*system, tspan, &x0).map_err(|f| FloquetError::Integration { column: cols.start, message: f.to_string() })?;
        let end = sol.last_state().map(|x| x[..lead].to_vec()).unwrap_or_default();
        Ok(((0..w).map(|c| sol.iter().map(|(_, x)| x[lead + c * dim..lead + (c + 1) * dim].to_vec()).collect()).collect(), end))
    };
    // Phi(t_s) at the instants `tspan`, and the orbit's state at the last.
    let run = |tspan: &[f64]| -> Result<(Vec<DMatrix<f64>>, Vec<f64>), FloquetError> {
        let parts = column_groups.par_iter().map(|c| integrate(c, tspan)).collect::<Result<Vec<_>, FloquetError>>()?;
        let end = parts[0].1.clone();
        let columns: Vec<Vec<Vec<f64>>> = parts.into_iter().flat_map(|(c, _)| c).collect();
        Ok(((0..tspan.len()).map(|s| DMatrix::from_fn(dim, dim, |i, j| columns[j][s][i])).collect(), end))
    };
    // A rotor of identical blades: Phi over one pitch `tau = T/Nb` and the blade permutation P
    // (`x*(t + tau) = P x*(t)`, `A(t + tau) = P A(t) P^T`) give the rest of the period,
    // `Phi(t + k tau) = P^k Phi(t) B^k` with `B = P^T Phi(tau)`, and the monodromy `B^Nb`.
    let symmetric = match options.symmetry {
        Symmetry::Auto => blade_permutation(p),
        Symmetry::Off => None,
    };
    let mut found = None;
    if let Some((nb, sigma)) = symmetric {
        let per_pitch = samples.div_ceil(nb);
        let tau = period / nb as f64;
        let pitch: Vec<f64> = (0..=per_pitch).map(|s| tau * s as f64 / per_pitch as f64).collect();
        let (phis, end) = run(&pitch)?;
        if is_symmetric(p, &sigma, tau, &end) {
            // B = P^T Phi(tau): (P^T M)_i = M_{sigma^-1(i)}.
            let mut inverse = vec![0; dim];
            for (i, &j) in sigma.iter().enumerate() {
                inverse[j] = i;
            }
            let b = DMatrix::from_fn(dim, dim, |i, j| phis[per_pitch][(inverse[i], j)]);
            let mut all = Vec::with_capacity(nb * per_pitch);
            let mut bk = DMatrix::<f64>::identity(dim, dim);
            // The rows of P^k: (P^k M)_i = M_{sigma^k(i)}.
            let mut rows: Vec<usize> = (0..dim).collect();
            for _ in 0..nb {
                for phi in &phis[..per_pitch] {
                    let m = phi * &bk;
                    all.push(DMatrix::from_fn(dim, dim, |i, j| m[(rows[i], j)]));
                }
                bk = &bk * &b;
                rows = rows.iter().map(|&r| sigma[r]).collect();
            }
            let total = nb * per_pitch;
            let times: Vec<f64> = (0..total).map(|s| period * s as f64 / total as f64).collect();
            found = Some((all, bk, times, true));
        }
    }
    let (phis, monodromy, tspan, blade_symmetry) = match found {
        Some(f) => f,
        None => {
            let tspan: Vec<f64> = (0..=samples).map(|s| period * s as f64 / samples as f64).collect();
            let (mut phis, _) = run(&tspan)?;
            let monodromy = phis.pop().expect("the period's end");
            (phis, monodromy, tspan, false)
        }
    };
    let samples = phis.len();
    let eig = super::rotor_modes::eigen(&monodromy).ok_or(FloquetError::Eigen)?;
    let lambdas = eig.values.clone();
    // Multiblade coordinates for the harmonic content, when the model is a rotor.
    let info = p.model.info();
    let names: Vec<&str> = info.coordinates.iter().map(|c| c.name).collect();
    let transform = info.rotor.map(|r| Transform::new(r, &names, info.roles.inflow_states));
    let coordinates: Vec<MbcCoordinate> = transform.as_ref().map_or_else(|| plain_coordinates(&names, info.roles.inflow_states), |t| t.coordinates.clone());
    let inverse_t1: Vec<DMatrix<f64>> = (0..samples)
        .map(|s| match &transform {
            Some(t) => t.matrices(p.omega * tspan[s])[0].clone().try_inverse().unwrap_or_else(|| DMatrix::identity(n, n)),
            None => DMatrix::identity(n, n),
        })
        .collect();
    let weights: Vec<f64> = {
        let m = p.at(0.0).mass;
        match &transform {
            Some(t) => {
                let t1 = t.matrices(0.0)[0].clone();
                let mz = t1.transpose() * m * t1;
                (0..n).map(|i| mz[(i, i)]).collect()
            }
            None => (0..n).map(|i| m[(i, i)]).collect(),
        }
    };
    let scale = monodromy.amax().max(1.0);
    let mut pairs = Vec::new();
    let multipliers: Vec<Complex<f64>> = lambdas;
    let vectors = super::rotor_modes::eigenvectors(&monodromy, &eig, &multipliers, 1e-8 * scale);
    for (rho, v) in multipliers.iter().zip(vectors) {
        let eta0 = Complex::new(rho.norm().ln(), rho.arg()) / period;
        // z(t_s) e^{-eta0 t_s}: periodic; its harmonics c_m, m = -samples/2 .. samples/2.
        let periodic: Vec<Vec<Complex<f64>>> = (0..samples)
            .map(|s| {
                let x: Vec<Complex<f64>> = (0..dim).map(|i| (0..dim).map(|j| v[j] * phis[s][(i, j)]).sum()).collect();
                let e = (-eta0 * tspan[s]).exp();
                (0..n).map(|i| (0..n).map(|j| x[j] * inverse_t1[s][(i, j)]).sum::<Complex<f64>>() * e).collect()
            })
            .collect();
        let half = (samples / 2) as i64;
        let mut best = (f64::NEG_INFINITY, 0i64, vec![Complex::new(0.0, 0.0); n]);
        for m in -half + 1..half {
            let c: Vec<Complex<f64>> = (0..n)
                .map(|i| {
                    periodic.iter().enumerate().map(|(s, z)| z[i] * Complex::new(0.0, -(m as f64) * 2.0 * std::f64::consts::PI * s as f64 / samples as f64).exp()).sum::<Complex<f64>>() / samples as f64
                })
                .collect();
            let energy: f64 = c.iter().zip(&weights).map(|(x, w)| w.abs() * x.norm_sqr()).sum();
            // Ties (a real multiplier's two equal harmonics) go to the smaller |frequency|.
            let freq = (eta0.im + m as f64 * p.omega).abs();
            let better = energy > best.0 * (1.0 + 1e-9) || (energy >= best.0 * (1.0 - 1e-9) && freq < (eta0.im + best.1 as f64 * p.omega).abs());
            if better {
                best = (energy, m, c);
            }
        }
        let mut eta = eta0 + Complex::new(0.0, best.1 as f64 * p.omega);
        // One of each conjugate pair: the one whose resolved frequency is not negative. A real
        // multiplier has no partner: a negative one (the frequency locked to a half-integer
        // multiple of Omega, as the flapping blade at high advance ratio) gives the frequencies
        // +-Omega/2 with equal content, and it keeps the positive one.
        if eta.im < -1e-9 * scale.max(p.omega) {
            if rho.im.abs() > 1e-12 * rho.norm() {
                continue;
            }
            eta.im = -eta.im;
        }
        let norm = best.2.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let shape = if norm > 0.0 { best.2.iter().map(|x| x / norm).collect() } else { best.2 };
        pairs.push((Complex::new(eta.re, eta.im.max(0.0)), shape));
    }
    let namer = super::rotor_modes::BladeNamer::of(p);
    let modes = name_modes(pairs, &weights, &coordinates, p.omega, namer.as_ref());
    Ok(Floquet { monodromy, multipliers, modes, period, blade_symmetry })
}
