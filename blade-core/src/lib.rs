//! The [`Model`] trait every generated blade model implements, its static
//! description [`ModelInfo`], the [`Registry`] of models by name, and the small
//! numerical kernels generated code calls ([`solve_spd`], [`compound`]).
//!
//! The equations of motion of every model are derived symbolically by
//! `cargo xtask derive` from the descriptions in `blade-models/models/*.toml`
//! and emitted as plain Rust, one crate per model
//! (`blade-models/generated/<name>/`, never edited by hand). The runtime
//! (`blade`) depends on this crate only, never on a concrete model, so that a
//! new or re-derived model recompiles the model, the registry and the binary,
//! not the runtime.
//!
//! # Conventions
//!
//! * A model with `N` generalised coordinates `q` (rad) obeys
//!   `M(t, q) q'' = F(t, q, q') + Q`, where `M` is the symmetric positive-definite
//!   mass matrix (kg m^2), `F` collects every force that is not an external
//!   generalised force (springs, dampers, gravity, centrifugal and Coriolis terms;
//!   N m), and `Q` is the external generalised force (N m).
//! * Slices that hold matrices are **column-major** (`m[i + N * j]` is row `i`,
//!   column `j`), as in nalgebra. Jacobians are `dF_i/dq_j` at `[i + N * j]`.
//! * Parameters are in SI units; angles in radians.

use std::fmt;

pub mod compound;
pub mod dual;
pub mod mass;
mod registry;
mod solve;

pub use blade_schema::{closest, Fixed, Num};
pub use registry::{ModelEntry, Registry, UnknownModel};
pub use dual::Scalar;
pub use solve::{solve_spd, solve_spd_dyn};

/// Re-exported for the generated crates (`impl_model!` uses it).
#[doc(hidden)]
pub use nalgebra;

/// A generalised coordinate of a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coordinate {
    /// Identifier used in descriptions, case files and output headers (`zeta`).
    pub name: &'static str,
    /// Human-readable label (`lead-lag angle Delta-zeta`).
    pub label: &'static str,
    /// Unit of the coordinate (`rad`).
    pub unit: &'static str,
    /// Whether an external generalised force may be applied to it.
    pub forcible: bool,
}

/// A named numerical parameter of a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// Identifier (`kb`).
    pub name: &'static str,
    /// SI unit (`N m/rad`).
    pub unit: &'static str,
    /// One-line meaning.
    pub meaning: &'static str,
    /// Default value from the model description, in `unit`.
    pub default: f64,
}

/// Static description of a model: what a user can list, set and plot.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// Registry name (`lag_flap`).
    pub name: &'static str,
    /// One-line summary from the description.
    pub summary: &'static str,
    /// Generalised coordinates in equation order.
    pub coordinates: &'static [Coordinate],
    /// Parameters in the order of [`Model::params`].
    pub parameters: &'static [Parameter],
    /// The parameters' roles (which one is the rotor speed, ...).
    pub roles: Roles,
    /// A hash of the generated equations (`fnv1a64:<16 hex digits>`): it changes
    /// whenever the model is re-derived into different code, so results computed
    /// with the old equations are not reused (`--resume` fingerprints).
    pub fingerprint: &'static str,
    /// How the equations were formed.
    pub derivation: Derivation,
    /// The bodies of the model's tree, parents first (empty for explicit point descriptions).
    pub bodies: &'static [BodyInfo],
    /// `joints[k]` attaches `bodies[k]` to its parent.
    pub joints: &'static [JointInfo],
    /// The rotor's layout, for a model described as a rotor (`[rotor]`): what multiblade
    /// coordinates and the Floquet analysis need.
    pub rotor: Option<RotorInfo>,
    /// The model description the equations were derived from (its TOML text): the bodies'
    /// kinematics for mode shapes are evaluated from it (`blade-interp`).
    pub description: &'static str,
    /// For a discretised blade (`blade chain`): which blade and mesh, so that the models of one
    /// blade at several segment counts can be paired (Richardson extrapolation).
    pub discretisation: Option<DiscretisationInfo>,
}

/// What a discretised blade's model stands for (`[model.discretisation]` of its description).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DiscretisationInfo {
    /// The blade's name.
    pub blade: &'static str,
    /// A hash of the blade's properties other than the mesh: equal for the models of one blade.
    pub fingerprint: &'static str,
    /// Number of elastic segments.
    pub segments: usize,
    /// Convergence order of the frequencies in the segment length.
    pub order: u32,
}

/// The layout of a rotor of identical blades (`docs/model-description.md`, "Rotors").
///
/// Blade `k` (from 0) is at azimuth `psi_k = Omega t + phases[k]` (`Omega` the rotor-speed
/// parameter), and its copy of the template coordinate `j` is coordinate
/// `blade_coordinates[k][j]`; the hub's (fixed-frame) coordinates are `fixed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorInfo {
    /// Number of blades.
    pub blades: usize,
    /// Azimuth of each blade at `t = 0` (rad).
    pub phases: &'static [f64],
    /// Indices of the fixed-frame coordinates.
    pub fixed: &'static [usize],
    /// `[blade][template coordinate]` -> coordinate index.
    pub blade_coordinates: &'static [&'static [usize]],
    /// Names of the template coordinates (without the blade suffix).
    pub blade_coordinate_names: &'static [&'static str],
    /// Parameters with one factor per blade (`<p>_factor_<k>`, k from 1).
    pub per_blade: &'static [&'static str],
}

/// How a model's equations were formed (`docs/ARCHITECTURE.md`, "Two derivations").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivation {
    /// Lagrange's equations expanded into closed-form expressions.
    Closed,
    /// Recursive kinematics and Newton-Euler over the tree of bodies.
    Recursive,
    /// No derivation: the description evaluated numerically (`blade-interp`).
    Interpreted,
}

impl Derivation {
    /// `closed form` or `recursive`.
    pub fn name(self) -> &'static str {
        match self {
            Derivation::Closed => "closed form",
            Derivation::Recursive => "recursive",
            Derivation::Interpreted => "interpreted",
        }
    }
}

/// A body of a model's tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyInfo {
    /// Name.
    pub name: &'static str,
    /// `point mass`, `rigid body` or `massless frame`.
    pub kind: &'static str,
}

/// A joint of a model's tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JointInfo {
    /// Name.
    pub name: &'static str,
    /// Parent body (`ground` for the root).
    pub parent: &'static str,
    /// Child body.
    pub child: &'static str,
    /// `revolute`, `prismatic` or `fixed`.
    pub kind: &'static str,
    /// The axis as written (`flap`, `z`, `[0.6, 0.8, 0]`); empty for a fixed joint.
    pub axis: &'static str,
    /// The coordinate, `prescribed <expression>`, or empty for a fixed joint.
    pub motion: &'static str,
}

/// What some parameters mean to the analyses, as the description names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Roles {
    /// Index into [`ModelInfo::parameters`] of the rotor speed (rad/s), if any:
    /// the parameter `blade campbell` sweeps and per-rev frequencies refer to.
    pub rotor_speed: Option<usize>,
    /// Index of the parameter that momentum theory sets (`[aerodynamics.momentum]`), if any.
    pub inflow: Option<usize>,
    /// The coordinates of the Pitt–Peters inflow states `nu_0`, `nu_c`, `nu_s`
    /// (`[aerodynamics.pitt_peters]`), if any: the inflow `lambda_i = nu_i + nu_i'/c`,
    /// `c = INFLOW_GAUGE Omega` ([`blade_schema::aero::INFLOW_GAUGE`]).
    pub inflow_states: Option<[usize; 3]>,
}

impl Roles {
    /// Whether coordinate `i` is a Pitt–Peters inflow state.
    pub fn is_inflow_state(&self, i: usize) -> bool {
        self.inflow_states.is_some_and(|s| s.contains(&i))
    }
}

/// The aerodynamic state of a model with sections at one instant ([`Model::aerodynamics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroState {
    /// The sections' total force along the ground's `+z` (N).
    pub thrust: f64,
    /// Air density (kg/m^3).
    pub density: f64,
    /// Disc area of momentum theory (m^2); 0 without `[aerodynamics.momentum]`.
    pub disc_area: f64,
    /// How many times the modelled sections' thrust the disc carries.
    pub blades: f64,
    /// Axial climb velocity (m/s, up).
    pub climb: f64,
    /// Flight speed in the hub plane (m/s).
    pub forward: f64,
    /// The inflow through the disc (m/s, down): with Pitt–Peters states the free stream's part
    /// and the uniform induced inflow `Omega R lambda_0`.
    pub inflow: f64,
    /// The first moments of the disc loading (the sections' force along the shaft) about the hub
    /// along the downstream direction (`-heading`) and the lateral one (`z x downstream`), N m:
    /// Pitt–Peters' `C_c`, `C_s` times `rho A (Omega R)^2 R`, in the hub's axes; zero for a model
    /// without Pitt–Peters inflow.
    pub moments: [f64; 2],
}

impl AeroState {
    /// Glauert's momentum thrust `2 rho A v_i sqrt(V^2 + (V_c + v_i)^2)` of the disc at the inflow
    /// this state reports (N): `v_i = inflow - climb` the induced part, `V` the flight speed.
    pub fn momentum_thrust(&self) -> f64 {
        let induced = self.inflow - self.climb;
        2.0 * self.density * self.disc_area * induced * (self.forward * self.forward + self.inflow * self.inflow).sqrt()
    }
}

impl ModelInfo {
    /// Number of generalised coordinates.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Index of a coordinate by name.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// Index of a parameter by name.
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// The rotor-speed parameter, if the description names one.
    pub fn rotor_speed(&self) -> Option<&'static Parameter> {
        self.roles.rotor_speed.map(|i| &self.parameters[i])
    }
}

/// Energies of a configuration, in J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energies {
    /// Kinetic energy in the inertial frame.
    pub kinetic: f64,
    /// Potential energy (springs and gravity).
    pub potential: f64,
    /// Jacobi integral `h = sum_i q'_i dL/dq'_i - L`. It is conserved when the
    /// Lagrangian has no explicit time dependence and there is no damping and no
    /// external force; for a steadily rotating hub it is the energy in the
    /// rotating frame.
    pub jacobi: f64,
}

/// Errors raised while evaluating a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The mass matrix is not symmetric positive definite (Cholesky failed).
    #[error("mass matrix is not positive definite at t = {} s (q = {q:?})", Num(*.t))]
    MassNotPositiveDefinite {
        /// Time of the evaluation, s.
        t: f64,
        /// Coordinates of the evaluation, rad.
        q: Vec<f64>,
    },
    /// `M` or `F` is not finite (a diverging state or a parameter out of range).
    #[error("non-finite mass matrix or forces at t = {} s (q = {q:?}, q' = {qd:?})", Num(*.t))]
    NonFinite {
        /// Time of the evaluation, s.
        t: f64,
        /// Coordinates, rad.
        q: Vec<f64>,
        /// Rates, rad/s.
        qd: Vec<f64>,
    },
    /// No parameter of that name.
    #[error("model `{model}` has no parameter `{name}`{}", did_you_mean(.suggestion))]
    UnknownParameter {
        /// Model name.
        model: &'static str,
        /// The name asked for.
        name: String,
        /// The closest existing name, if any is close.
        suggestion: Option<&'static str>,
    },
    /// A parameter value that is not a finite number.
    #[error("parameter `{name}` of model `{model}` must be finite, got {}", Num(*.value))]
    NonFiniteParameter {
        /// Model name.
        model: &'static str,
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A slice of the wrong length was passed.
    #[error("{what}: expected {expected} values, got {got}")]
    DimensionMismatch {
        /// What the slice holds.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

fn did_you_mean(s: &Option<&'static str>) -> String {
    blade_schema::did_you_mean(*s)
}

/// A multibody blade model `M(t, q) q'' = F(t, q, q') + Q`.
///
/// Implemented by the generated code; object safe so models can be chosen by name
/// at run time ([`find`]). All slice arguments have length `N = info().dof()`
/// (matrices `N * N`, column-major). The evaluation methods panic on slices of
/// the wrong length: that is a programming error, not bad user input; the
/// runtime validates user-supplied states before calling them.
pub trait Model: Send + Sync + fmt::Debug {
    /// Static description: name, coordinates, parameters.
    fn info(&self) -> &'static ModelInfo;

    /// Current parameter values, in the order of `info().parameters`.
    fn params(&self) -> Vec<f64>;

    /// Sets a parameter by index (no validation; see [`Model::set_param`]).
    fn set_param_by_index(&mut self, index: usize, value: f64);

    /// A boxed copy of this model with its current parameters.
    fn boxed_clone(&self) -> Box<dyn Model>;

    /// Mass matrix `M(t, q)` (kg m^2), column-major into `m` (`N * N`).
    fn mass_matrix(&self, t: f64, q: &[f64], m: &mut [f64]);

    /// Generalised forces `F(t, q, q')` without the external force `Q` (N m).
    fn forces(&self, t: f64, q: &[f64], qd: &[f64], f: &mut [f64]);

    /// Jacobian `dF/dq` (N m/rad), column-major into `j` (`N * N`).
    fn forces_jacobian_q(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]);

    /// Jacobian `dF/dq'` (N m s/rad), column-major into `j` (`N * N`).
    fn forces_jacobian_qdot(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]);

    /// Kinetic, potential energy and Jacobi integral (J).
    fn energies(&self, t: f64, q: &[f64], qd: &[f64]) -> Energies;

    /// Columns `columns` of `dF/dq` (`wrt = Wrt::Q`) or `dF/dq'` (`Wrt::Qd`), column-major into
    /// `j` (`N x columns.len()`): what a model with coordinates held needs
    /// (`blade::hold::Held`). The default takes them from the full Jacobian; a recursive model
    /// computes only these (one dual-number pass per column).
    fn forces_jacobian_columns(&self, t: f64, q: &[f64], qd: &[f64], wrt: dual::Wrt, columns: &[usize], j: &mut [f64]) {
        let n = self.info().dof();
        let mut full = vec![0.0; n * n];
        match wrt {
            dual::Wrt::Q => self.forces_jacobian_q(t, q, qd, &mut full),
            dual::Wrt::Qd => self.forces_jacobian_qdot(t, q, qd, &mut full),
        }
        for (k, &c) in columns.iter().enumerate() {
            j[k * n..(k + 1) * n].copy_from_slice(&full[c * n..(c + 1) * n]);
        }
    }

    /// The model this one restricts and the indices of this one's coordinates in it, for a model
    /// with coordinates held at zero (the runtime's `Held`): what reads the full description (the
    /// bodies' kinematics that name modes) reads that model with the held coordinates at zero.
    /// `None` (the default) for a model of its own.
    fn unheld(&self) -> Option<(&dyn Model, &[usize])> {
        None
    }

    /// The aerodynamic state at `(t, q, q')` of a model with `[aerodynamics]` sections; `None`
    /// for a model without.
    fn aerodynamics(&self, t: f64, q: &[f64], qd: &[f64]) -> Option<AeroState> {
        let _ = (t, q, qd);
        None
    }

    /// The number of switching functions ([`Model::switching`]); 0 (the default) for a model
    /// whose forces are smooth.
    fn switching_count(&self) -> usize {
        0
    }

    /// The switching functions `g_k(t, q, q')` at `(t, q, q')` into `g` (`switching_count()`
    /// values): where one changes sign the forces have a kink or a jump (for a model with
    /// `[aerodynamics]` sections in the small-angle form, the chordwise velocity `u_c` of a
    /// quadrature point through zero, reverse flow), and the integrators end a step there
    /// rather than step across it. Nothing for a model whose forces are smooth.
    fn switching(&self, t: f64, q: &[f64], qd: &[f64], g: &mut [f64]) {
        let _ = (t, q, qd, g);
    }

    /// Accelerations `q''` solving `M q'' = F + Q` by Cholesky factorisation.
    ///
    /// `qext` is the external generalised force `Q` (N m). Returns
    /// [`ModelError::MassNotPositiveDefinite`] when `M` cannot be factorised and
    /// [`ModelError::NonFinite`] when `M` or `F` is not finite.
    fn acceleration(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qext: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), ModelError>;

    /// Value of a parameter by name.
    fn param(&self, name: &str) -> Result<f64, ModelError> {
        let info = self.info();
        match info.parameter_index(name) {
            Some(i) => Ok(self.params()[i]),
            None => Err(unknown_parameter(info, name)),
        }
    }

    /// Sets a parameter by name; refuses unknown names and non-finite values.
    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        let info = self.info();
        let Some(i) = info.parameter_index(name) else {
            return Err(unknown_parameter(info, name));
        };
        if !value.is_finite() {
            return Err(ModelError::NonFiniteParameter {
                model: info.name,
                name: info.parameters[i].name,
                value,
            });
        }
        self.set_param_by_index(i, value);
        Ok(())
    }
}

impl Clone for Box<dyn Model> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

/// The error for an unknown parameter name, with the nearest name suggested.
pub fn unknown_parameter(info: &'static ModelInfo, name: &str) -> ModelError {
    ModelError::UnknownParameter {
        model: info.name,
        name: name.to_owned(),
        suggestion: closest(name, info.parameters.iter().map(|p| p.name)),
    }
}


/// Implements [`Model`] for a generated model type `$ty` from the free functions,
/// `Params`, `INFO` and `N` of the module it is invoked in (every generated
/// module has them). The slice-based trait methods convert to nalgebra static
/// types and call the generated functions; `acceleration` evaluates `M` and `F`
/// together and solves `M q'' = F + Q` by Cholesky, or, with `articulated`,
/// calls the model's articulated-body algorithm `acceleration_with` and falls
/// back to the dense solve only to diagnose a result that is not finite.
#[macro_export]
#[doc(hidden)]
macro_rules! impl_model {
    ($ty:ident, articulated, aerodynamic) => {
        impl $crate::Model for $ty {
            $crate::impl_model!(@common);
            $crate::impl_model!(@articulated);

            fn aerodynamics(&self, t: f64, q: &[f64], qd: &[f64]) -> Option<$crate::AeroState> {
                let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                let [thrust, density, disc_area, blades, climb, forward, inflow, moment_d, moment_s] = aerodynamics_with(&self.constants, t, &q, &qd);
                Some($crate::AeroState { thrust, density, disc_area, blades, climb, forward, inflow, moments: [moment_d, moment_s] })
            }

            fn switching_count(&self) -> usize {
                SWITCHES
            }

            fn switching(&self, t: f64, q: &[f64], qd: &[f64], g: &mut [f64]) {
                let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                g.copy_from_slice(&switching_with(&self.constants, t, &q, &qd));
            }
        }
    };
    ($ty:ident, articulated) => {
        impl $crate::Model for $ty {
            $crate::impl_model!(@common);
            $crate::impl_model!(@articulated);
        }
    };
    (@articulated) => {
            // Every method on slices and arrays of `N`: no `N x N` matrix passes by value, so a
            // model of hundreds of coordinates runs on a thread's 2 MB stack unoptimised too.
            fn mass_matrix(&self, t: f64, q: &[f64], m: &mut [f64]) {
                let q = $crate::nalgebra::SVector::<f64, N>::from_column_slice(q);
                $crate::mass::assemble_into(&MASS_PARENT, &mass_factors_with(&self.constants, t, &q), m);
            }

            fn forces(&self, t: f64, q: &[f64], qd: &[f64], f: &mut [f64]) {
                let (q, qd): ([f64; N], [f64; N]) = (::std::array::from_fn(|i| q[i]), ::std::array::from_fn(|i| qd[i]));
                f.copy_from_slice(&forces_generic(&self.constants, t, &q, &qd));
            }

            fn forces_jacobian_q(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]) {
                let columns: Vec<usize> = (0..N).collect();
                $crate::dual::jacobian_columns::<N>(q, qd, $crate::dual::Wrt::Q, &columns, j, |q, qd| forces_generic(&self.constants, t, q, qd));
            }

            fn forces_jacobian_qdot(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]) {
                let columns: Vec<usize> = (0..N).collect();
                $crate::dual::jacobian_columns::<N>(q, qd, $crate::dual::Wrt::Qd, &columns, j, |q, qd| forces_generic(&self.constants, t, q, qd));
            }

            fn energies(&self, t: f64, q: &[f64], qd: &[f64]) -> $crate::Energies {
                let mut m = vec![0.0; N * N];
                self.mass_matrix(t, q, &mut m);
                let (qv, qdv) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                let [kinetic, potential, kinetic_prescribed] = energy_parts(&self.constants, t, &qv, &qdv);
                let quadratic: f64 = (0..N).map(|c| qd[c] * (0..N).map(|r| m[c * N + r] * qd[r]).sum::<f64>()).sum();
                $crate::Energies { kinetic, potential, jacobi: 0.5 * quadratic - kinetic_prescribed + potential }
            }

            fn forces_jacobian_columns(&self, t: f64, q: &[f64], qd: &[f64], wrt: $crate::dual::Wrt, columns: &[usize], j: &mut [f64]) {
                $crate::dual::jacobian_columns::<N>(q, qd, wrt, columns, j, |q, qd| forces_generic(&self.constants, t, q, qd));
            }

            fn acceleration(&self, t: f64, q: &[f64], qd: &[f64], qext: &[f64], qdd: &mut [f64]) -> Result<(), $crate::ModelError> {
                let (qv, qdv, qe) = (
                    $crate::nalgebra::SVector::<f64, N>::from_column_slice(q),
                    $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd),
                    $crate::nalgebra::SVector::<f64, N>::from_column_slice(qext),
                );
                let x = acceleration_with(&self.constants, t, &qv, &qdv, &qe);
                if x.iter().all(|v| v.is_finite()) {
                    qdd.copy_from_slice(x.as_slice());
                    return Ok(());
                }
                // The dense solve on the heap, to diagnose a result that is not finite.
                let (mut m, mut f) = (vec![0.0; N * N], vec![0.0; N]);
                $crate::Model::mass_matrix(self, t, q, &mut m);
                $crate::Model::forces(self, t, q, qd, &mut f);
                if !(f.iter().all(|x| x.is_finite()) && m.iter().all(|x| x.is_finite())) {
                    return Err($crate::ModelError::NonFinite { t, q: q.to_vec(), qd: qd.to_vec() });
                }
                for (fi, ei) in f.iter_mut().zip(qext) {
                    *fi += ei;
                }
                match $crate::solve_spd_dyn(&m, &f) {
                    Some(x) => {
                        qdd.copy_from_slice(&x);
                        Ok(())
                    }
                    None => Err($crate::ModelError::MassNotPositiveDefinite { t, q: q.to_vec() }),
                }
            }
    };
    ($ty:ident) => {
        impl $crate::Model for $ty {
            $crate::impl_model!(@common);
            $crate::impl_model!(@closed);

            fn acceleration(&self, t: f64, q: &[f64], qd: &[f64], qext: &[f64], qdd: &mut [f64]) -> Result<(), $crate::ModelError> {
                $crate::impl_model!(@dense self, t, q, qd, qext, qdd)
            }
        }
    };
    (@dense $self:ident, $t:ident, $q:ident, $qd:ident, $qext:ident, $qdd:ident) => {{
        let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice($q), $crate::nalgebra::SVector::<f64, N>::from_column_slice($qd));
        let (m, f) = mass_matrix_and_forces_with(&$self.constants, $t, &q, &qd);
        if !(f.iter().all(|x| x.is_finite()) && m.iter().all(|x| x.is_finite())) {
            return Err($crate::ModelError::NonFinite { t: $t, q: q.as_slice().to_vec(), qd: qd.as_slice().to_vec() });
        }
        match $crate::solve_spd(m, f + $crate::nalgebra::SVector::<f64, N>::from_column_slice($qext)) {
            Some(x) => {
                $qdd.copy_from_slice(x.as_slice());
                Ok(())
            }
            None => Err($crate::ModelError::MassNotPositiveDefinite { t: $t, q: q.as_slice().to_vec() }),
        }
    }};
    (@common) => {
            fn info(&self) -> &'static $crate::ModelInfo {
                &INFO
            }

            fn params(&self) -> Vec<f64> {
                self.constants.params.to_vec()
            }

            fn set_param_by_index(&mut self, index: usize, value: f64) {
                let mut params = self.constants.params;
                params.set_by_index(index, value);
                self.constants = Constants::new(&params);
            }

            fn boxed_clone(&self) -> Box<dyn $crate::Model> {
                Box::new(self.clone())
            }

    };
    (@closed) => {
            fn mass_matrix(&self, t: f64, q: &[f64], m: &mut [f64]) {
                let q = $crate::nalgebra::SVector::<f64, N>::from_column_slice(q);
                m.copy_from_slice(mass_matrix(&self.constants.params, t, &q).as_slice());
            }

            fn forces(&self, t: f64, q: &[f64], qd: &[f64], f: &mut [f64]) {
                let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                f.copy_from_slice(forces(&self.constants.params, t, &q, &qd).as_slice());
            }

            fn forces_jacobian_q(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]) {
                let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                j.copy_from_slice(forces_jacobian_q(&self.constants.params, t, &q, &qd).as_slice());
            }

            fn forces_jacobian_qdot(&self, t: f64, q: &[f64], qd: &[f64], j: &mut [f64]) {
                let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                j.copy_from_slice(forces_jacobian_qdot(&self.constants.params, t, &q, &qd).as_slice());
            }

            fn energies(&self, t: f64, q: &[f64], qd: &[f64]) -> $crate::Energies {
                let (q, qd) = ($crate::nalgebra::SVector::<f64, N>::from_column_slice(q), $crate::nalgebra::SVector::<f64, N>::from_column_slice(qd));
                energies(&self.constants.params, t, &q, &qd)
            }
    };
}
