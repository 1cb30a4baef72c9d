//! A blade model as a first-order system for the integrators.
//!
//! State `x = [q, q']` (rad, rad/s; length `2N`), derivative
//! `x' = [q', q'']` with `q''` from `M(t, q) q'' = F(t, q, q') + Q(t)`
//! ([`blade_core::Model::acceleration`]) — the paper's equations 69-78.

use blade_core::Model;

use crate::excitation::Excitation;
use crate::ode::{OdeSystem, RhsError};

/// Largest number of coordinates supported by [`ModelSystem`]: the
/// right-hand side works in stack buffers of this size (no heap allocation
/// per evaluation, 8 kB). No description has more: a tree has at most
/// [`blade_schema::limits::MAX_SEGMENTS`] joints and a chain as many links.
pub const MAX_DOF: usize = blade_schema::limits::MAX_SEGMENTS;

/// Why a [`ModelSystem`] cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SystemError {
    /// Too many coordinates for the stack buffers.
    #[error("model `{model}` has {dof} coordinates; at most {MAX_DOF} are supported")]
    TooManyCoordinates {
        /// Model name.
        model: &'static str,
        /// Its number of coordinates.
        dof: usize,
    },
    /// The excitation does not fit the model.
    #[error(transparent)]
    Excitation(#[from] crate::excitation::ExcitationError),
}

/// A model with an external force, as an [`OdeSystem`] of dimension `2N`.
#[derive(Debug, Clone, Copy)]
pub struct ModelSystem<'a> {
    model: &'a dyn Model,
    excitation: &'a Excitation,
    dof: usize,
}

impl<'a> ModelSystem<'a> {
    /// Wraps `model` forced by `excitation` (validated against the model).
    pub fn new(model: &'a dyn Model, excitation: &'a Excitation) -> Result<Self, SystemError> {
        let info = model.info();
        let dof = info.dof();
        if dof > MAX_DOF {
            return Err(SystemError::TooManyCoordinates { model: info.name, dof });
        }
        excitation.validate(info)?;
        Ok(ModelSystem { model, excitation, dof })
    }

    /// The model.
    pub fn model(&self) -> &'a dyn Model {
        self.model
    }

    /// The external force.
    pub fn excitation(&self) -> &'a Excitation {
        self.excitation
    }

    /// Number of coordinates `N` (the state has `2N` components).
    pub fn dof(&self) -> usize {
        self.dof
    }
}

impl OdeSystem for ModelSystem<'_> {
    fn dim(&self) -> usize {
        2 * self.dof
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RhsError> {
        let n = self.dof;
        let (q, qd) = x.split_at(n);
        let mut qext = [0.0; MAX_DOF];
        let qext = &mut qext[..n];
        self.excitation.force(t, qext);
        let (dq, dqd) = dx.split_at_mut(n);
        dq.copy_from_slice(qd);
        self.model
            .acceleration(t, q, qd, qext, dqd)
            .map_err(|e| RhsError::new(format!("model `{}`: {e}", self.model.info().name)))
    }

    fn switching_count(&self) -> usize {
        self.model.switching_count()
    }

    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        let (q, qd) = x.split_at(self.dof);
        self.model.switching(t, q, qd, g);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::{Dop853, Ode45};

    fn conservative(name: &str) -> Box<dyn Model> {
        let mut m = crate::test_models::find(name);
        m.set_param("cz", 0.0).unwrap();
        m.set_param("cb", 0.0).unwrap();
        m
    }

    /// Without damping and force the Jacobi integral is a constant of motion.
    #[test]
    fn jacobi_integral_conserved_without_damping() {
        for name in ["lag_flap", "flap_flap"] {
            for gamma in [0.0, -std::f64::consts::FRAC_PI_4] {
                let mut m = conservative(name);
                m.set_param("gamma", gamma).unwrap();
                let e = Excitation::none();
                let sys = ModelSystem::new(m.as_ref(), &e).unwrap();
                let x0 = [std::f64::consts::PI / 20.0, -std::f64::consts::PI / 20.0, 1.0, -1.0];
                let tspan: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
                let sol = Dop853::new().rtol(1e-10).atol(1e-12).max_steps(200_000).solve(&sys, &tspan, &x0).map_err(|f| format!("{name} gamma {gamma}: {f}")).unwrap();
                let h0 = m.energies(0.0, &x0[..2], &x0[2..]).jacobi;
                let ke0 = m.energies(0.0, &x0[..2], &x0[2..]).kinetic.abs();
                let mut worst: f64 = 0.0;
                for (t, x) in sol.iter() {
                    let h = m.energies(t, &x[..2], &x[2..]).jacobi;
                    worst = worst.max((h - h0).abs());
                }
                // Scale: rtol 1e-10 on states of O(1) with energies of O(ke0).
                let bound = 1e-6 * (h0.abs() + ke0).max(1.0);
                assert!(worst < bound, "{name} gamma {gamma}: |dh| = {worst:e} > {bound:e} (h0 = {h0})");
            }
        }
    }

    #[test]
    fn ode45_agrees_with_dop853() {
        let m = crate::test_models::find("lag_flap");
        let e = Excitation::paper(0);
        let sys = ModelSystem::new(m.as_ref(), &e).unwrap();
        let x0 = [std::f64::consts::PI / 20.0, -std::f64::consts::PI / 20.0, 1.0, -1.0];
        let tspan: Vec<f64> = (0..=100).map(|i| i as f64 * 0.02).collect();
        let a = Ode45::new().rtol(1e-6).atol(1e-9).max_steps(200_000).solve(&sys, &tspan, &x0).map_err(|f| f.to_string()).unwrap();
        let b = Dop853::new().rtol(1e-11).atol(1e-13).max_steps(200_000).solve(&sys, &tspan, &x0).map_err(|f| f.to_string()).unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..a.len() {
            for (u, v) in a.state(i)[..2].iter().zip(&b.state(i)[..2]) {
                worst = worst.max((u - v).abs());
            }
        }
        assert!(worst < 1e-4, "max angle difference {worst:e}");
    }

    #[test]
    fn rejects_bad_excitation() {
        let m = crate::test_models::find("lag_flap");
        let e = Excitation::paper(5);
        assert!(ModelSystem::new(m.as_ref(), &e).is_err());
    }
}
