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
use super::orbit::{spectral_radius, state_jacobian, state_rate};
use crate::ode::Switched;
use super::steady::{Periodic, PeriodicError, Steady};
use crate::ode::{Dop853, FnSystem, RhsError};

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
}

impl Default for FloquetOptions {
    fn default() -> Self {
        FloquetOptions { rtol: 1e-12, atol: 1e-14, samples: 64, max_steps: 1_000_000, column_groups: 2, max_cycles: 1000.0 }
    }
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
    let tspan: Vec<f64> = (0..=samples).map(|s| period * s as f64 / samples as f64).collect();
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
    let integrate = |cols: &std::ops::Range<usize>| -> Result<Vec<Vec<Vec<f64>>>, FloquetError> {
        let w = cols.len();
        let system = FnSystem::new(lead + dim * w, |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            let (xs, x) = y.split_at(lead);
            let (dxs, dx) = dy.split_at_mut(lead);
            let a = if lead > 0 {
                state_rate(p.model, t, xs, dxs)?;
                state_jacobian(p.model, t, xs)?
            } else {
                p.state_matrix(t).map_err(|e| RhsError::new(e.to_string()))?
            };
            for c in 0..w {
                let (xc, dc) = (&x[c * dim..(c + 1) * dim], &mut dx[c * dim..(c + 1) * dim]);
                for (i, d) in dc.iter_mut().enumerate() {
                    *d = (0..dim).map(|j| a[(i, j)] * xc[j]).sum();
                }
            }
            Ok(())
        });
        // About an orbit, the steps end at the crossings of the model's switching functions of
        // the orbit's state (reverse flow): `A(t)` jumps there and `Phi` has a kink. Where the
        // forces themselves jump (the small-angle lift's `sgn(u_c)` in-plane term, on a blade
        // whose lag or pitch it drives) `Phi` would also need the saltation matrix of the
        // crossing, which is not applied.
        let n_switch = if lead > 0 { p.model.switching_count() } else { 0 };
        let system = Switched::new(system, n_switch, |t: f64, y: &[f64], g: &mut [f64]| {
            p.model.switching(t, &y[..n], &y[n..2 * n], g);
            Ok(())
        });
        let mut x0 = orbit.clone().unwrap_or_default();
        x0.resize(lead + dim * w, 0.0);
        for (c, col) in cols.clone().enumerate() {
            x0[lead + c * dim + col] = 1.0;
        }
        let sol = Dop853::new().rtol(options.rtol).atol(options.atol).max_steps(options.max_steps).solve(&system, &tspan, &x0).map_err(|f| FloquetError::Integration { column: cols.start, message: f.to_string() })?;
        Ok((0..w).map(|c| sol.iter().map(|(_, x)| x[lead + c * dim..lead + (c + 1) * dim].to_vec()).collect()).collect())
    };
    // Phi(t_s) for every sample, column by column.
    let columns: Vec<Vec<Vec<f64>>> = column_groups.par_iter().map(integrate).collect::<Result<Vec<_>, FloquetError>>()?.into_iter().flatten().collect();
    let phi_at = |s: usize| DMatrix::from_fn(dim, dim, |i, j| columns[j][s][i]);
    let monodromy = phi_at(samples);
    let lambdas = super::rotor_modes::eigenvalues(&monodromy).ok_or(FloquetError::Eigen)?;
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
    let phis: Vec<DMatrix<f64>> = (0..samples).map(phi_at).collect();
    let mc: DMatrix<Complex<f64>> = monodromy.map(|x| Complex::new(x, 0.0));
    let scale = monodromy.amax().max(1.0);
    let mut pairs = Vec::new();
    let multipliers: Vec<Complex<f64>> = lambdas;
    let vectors = super::rotor_modes::eigenvectors(&mc, &multipliers, dim, 1e-8 * scale);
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
    Ok(Floquet { monodromy, multipliers, modes, period })
}
