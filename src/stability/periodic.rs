//! The linearised equations of a model whose coefficients depend on time (a rotor
//! in the inertial frame): `M(t) x'' + C(t) x' + K(t) x = 0` about a constant
//! equilibrium `q*`.
//!
//! A rotor of identical blades on a hub has, in hover and without a periodic
//! forcing, a *constant* equilibrium: every blade at the same coning and lag
//! offset, the hub at rest. `q*` is found at `t = 0` by Newton's method and
//! checked at [`EQUILIBRIUM_SAMPLES`] instants of one period; a steady state
//! that changes with time (forward flight, gravity on a blade with a flap-lag
//! coupling that is not axisymmetric) is refused with the residual
//! ([`PeriodicError::NotSteady`]): its stability needs a periodic orbit.

use blade_core::Model;
use nalgebra::DMatrix;

use crate::modal::{equilibrium, Equilibrium, EquilibriumError, NewtonOptions};

/// Instants of one period at which the equilibrium is checked.
pub const EQUILIBRIUM_SAMPLES: usize = 16;

/// Why the periodic linearisation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeriodicError {
    /// No equilibrium at `t = 0`.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// The equilibrium at `t = 0` is not one at later times.
    #[error("the equilibrium q* found at t = 0 is not steady: |F(t, q*, 0)| = {residual:.3e} at t = {t:.6} s, {relative:.1e} of the force scale; a rotor whose steady state varies with azimuth needs a periodic orbit, which this analysis does not compute")]
    NotSteady {
        /// Largest residual (N m or N).
        residual: f64,
        /// Where.
        t: f64,
        /// Relative to the force scale.
        relative: f64,
    },
    /// The mass matrix is singular at some instant.
    #[error("the mass matrix is not positive definite at t = {t:.6} s")]
    SingularMass {
        /// Where.
        t: f64,
    },
    /// The rotor speed is not positive, so there is no period.
    #[error("the rotor speed must be positive for a periodic analysis, got {omega} rad/s")]
    NoPeriod {
        /// The rotor speed (rad/s).
        omega: f64,
    },
}

/// `M(t)`, `C(t) = -dF/dq'`, `K(t) = -dF/dq` at `(t, q*, 0)`.
#[derive(Debug, Clone)]
pub struct Coefficients {
    /// Mass matrix.
    pub mass: DMatrix<f64>,
    /// Damping and gyroscopic matrix.
    pub damping: DMatrix<f64>,
    /// Stiffness matrix.
    pub stiffness: DMatrix<f64>,
}

/// A model linearised about its steady equilibrium, with time-dependent coefficients.
pub struct Periodic<'a> {
    /// The model (parameters as set).
    pub model: &'a dyn Model,
    /// The equilibrium.
    pub equilibrium: Equilibrium,
    /// The rotor speed (rad/s); the period is `2 pi/omega`.
    pub omega: f64,
}

fn matrix(n: usize, fill: impl FnOnce(&mut [f64])) -> DMatrix<f64> {
    let mut v = vec![0.0; n * n];
    fill(&mut v);
    DMatrix::from_column_slice(n, n, &v)
}

impl<'a> Periodic<'a> {
    /// Finds and checks the steady equilibrium of `model` turning at `omega` (its rotor-speed
    /// parameter must already hold `omega`).
    ///
    /// # Errors
    /// [`PeriodicError`]: no equilibrium, one that is not steady, or `omega <= 0`.
    pub fn new(model: &'a dyn Model, omega: f64, options: &NewtonOptions) -> Result<Self, PeriodicError> {
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(PeriodicError::NoPeriod { omega });
        }
        let eq = equilibrium(model, &NewtonOptions { t: 0.0, ..options.clone() })?;
        let n = model.info().dof();
        let zero = vec![0.0; n];
        let period = 2.0 * std::f64::consts::PI / omega;
        let k_scale = matrix(n, |j| model.forces_jacobian_q(0.0, &zero, &zero, j)).amax();
        let scale = (k_scale * 1e-3).max(f64::MIN_POSITIVE);
        let (mut worst, mut at) = (0.0f64, 0.0);
        for s in 0..EQUILIBRIUM_SAMPLES {
            let t = period * s as f64 / EQUILIBRIUM_SAMPLES as f64;
            let mut f = vec![0.0; n];
            model.forces(t, &eq.q, &zero, &mut f);
            let r = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if r > worst || r.is_nan() {
                worst = r;
                at = t;
            }
        }
        if worst > 1e-9 * scale || worst.is_nan() {
            return Err(PeriodicError::NotSteady { residual: worst, t: at, relative: worst / scale });
        }
        Ok(Periodic { model, equilibrium: eq, omega })
    }

    /// The period `2 pi/Omega` (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }

    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.model.info().dof()
    }

    /// The coefficient matrices at `t`.
    pub fn at(&self, t: f64) -> Coefficients {
        let n = self.dof();
        let (q, zero) = (&self.equilibrium.q, vec![0.0; n]);
        Coefficients {
            mass: matrix(n, |m| self.model.mass_matrix(t, q, m)),
            damping: -matrix(n, |j| self.model.forces_jacobian_qdot(t, q, &zero, j)),
            stiffness: -matrix(n, |j| self.model.forces_jacobian_q(t, q, &zero, j)),
        }
    }

    /// The first-order matrix `A(t) = [[0, I], [-M^-1 K, -M^-1 C]]` of `x = [dq, dq']`.
    ///
    /// # Errors
    /// [`PeriodicError::SingularMass`].
    pub fn state_matrix(&self, t: f64) -> Result<DMatrix<f64>, PeriodicError> {
        let c = self.at(t);
        state_matrix(&c.mass, &c.damping, &c.stiffness).ok_or(PeriodicError::SingularMass { t })
    }
}

/// `[[0, I], [-M^-1 K, -M^-1 C]]`, `None` when `M` is not positive definite.
pub fn state_matrix(mass: &DMatrix<f64>, damping: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = mass.nrows();
    let lu = mass.clone().lu();
    let mk = lu.solve(stiffness)?;
    let mc = lu.solve(damping)?;
    if !mk.iter().chain(mc.iter()).all(|x| x.is_finite()) {
        return None;
    }
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-mk));
    a.view_mut((n, n), (n, n)).copy_from(&(-mc));
    Some(a)
}
