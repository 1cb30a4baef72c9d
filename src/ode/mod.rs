//! Explicit Runge–Kutta integrators for first-order systems `x' = f(t, x)`.
//!
//! Two adaptive solvers share one interface:
//!
//! * [`Ode45`] — Dormand–Prince 5(4) with the step-size control, initial
//!   step and output conventions of MATLAB's `ode45` (Shampine & Reichelt,
//!   *The MATLAB ODE Suite*, SIAM J. Sci. Comput. 18, 1997) and its default
//!   tolerances (`rtol = 1e-3`, `atol = 1e-6`). Use it to reproduce MATLAB
//!   results.
//! * [`Dop853`] — Hairer's DOP853, Dormand–Prince 8(5,3) with seventh-order
//!   dense output (Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed.).
//!   Use it with tight tolerances for reference solutions.
//!
//! Conventions shared by both:
//!
//! * Time `t` and the state `x` are in whatever units the [`OdeSystem`]
//!   uses; step sizes and `max_step`/`initial_step` are in the units of `t`.
//! * [`Output`] says where the solution is reported: at every accepted step
//!   (plus `refine - 1` interpolated points inside each step), or exactly at
//!   given times (two or more, strictly monotonic; integration runs backwards
//!   when they decrease), from the solver's continuous extension. Either way
//!   the start time and `x0` are the first output. The builders' `solve(tspan)`
//!   follows MATLAB: two entries mean steps, more mean those times
//!   ([`Output::from_tspan`]).
//! * [`Options`] holds every setting with its default (MATLAB's), and
//!   [`Integrator`] the method with its minimum relative tolerance; [`integrate`]
//!   runs either.
//! * Tolerances: `rtol` is relative (dimensionless), `atol` absolute (units
//!   of the state components), scalar or per component.
//! * A failed integration returns a [`Failure`] holding the error (with time
//!   and state) and everything computed up to the last accepted step.
//!
//! ```
//! use blade::ode::{FnSystem, Ode45, RhsError};
//!
//! // y' = -y, y(0) = 1.
//! let decay = FnSystem::new(1, |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
//!     dy[0] = -y[0];
//!     Ok(())
//! });
//! let sol = Ode45::new().rtol(1e-6).atol(1e-9).solve(&decay, &[0.0, 1.0], &[1.0]).unwrap();
//! let y1 = sol.last_state().unwrap()[0];
//! assert!((y1 - (-1.0f64).exp()).abs() < 1e-6);
//! ```

mod common;
mod dop853;
mod ode45;
mod options;
mod solver;
pub mod tableau;

use std::fmt;
use std::sync::atomic::AtomicBool;

use blade_core::Num;

pub use dop853::{Dop853, Dop853Method};
pub use ode45::{Ode45, Ode45Method};
pub use common::{Problem, Rhs, Sink};
pub use solver::{Solver, Stepper};
pub use options::{Integrator, Options, Output, Tolerance};

/// Integrates `system` from `x0` with `method` and `options`, reporting the
/// solution as `output` says; once `cancel` is set (checked before every step
/// attempt) the integration ends with [`IntegrationError::Cancelled`].
///
/// On failure the [`Failure`] holds the typed reason and everything computed
/// up to the last accepted step.
#[allow(clippy::result_large_err)]
pub fn integrate<S: OdeSystem + ?Sized>(method: Integrator, options: &Options, system: &S, output: Output<'_>, x0: &[f64], cancel: Option<&AtomicBool>) -> Result<Solution, Failure> {
    match method {
        Integrator::Ode45 => Ode45::with_options(options.clone()).solve_output(system, output, x0, cancel),
        Integrator::Dop853 => Dop853::with_options(options.clone()).solve_output(system, output, x0, cancel),
    }
}

/// A first-order system x' = f(t, x).
///
/// The state has [`dim`](OdeSystem::dim) components; `t` and `x` are in the
/// system's own units.
pub trait OdeSystem {
    /// Number of state components (length of `x` and `dx`).
    fn dim(&self) -> usize;
    /// Writes f(t, x) into dx. An Err stops the integration (e.g. a singular mass matrix).
    ///
    /// `x` and `dx` both have length [`dim`](OdeSystem::dim); every entry
    /// of `dx` must be written.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RhsError>;

    /// Number of switching functions ([`OdeSystem::switching`]); 0 (the default) for a smooth
    /// right side.
    fn switching_count(&self) -> usize {
        0
    }

    /// Writes the switching functions `g_k(t, x)` into `g` ([`switching_count`](OdeSystem::switching_count)
    /// values). Where one changes sign `f` has a kink or a jump; [`Dop853`] ends a step at
    /// each such crossing (a step just past it) instead of stepping across, where the error
    /// estimate would force it through many rejected attempts and the order of the method is
    /// lost. The crossings are found by the sign of `g` at the ends of each step attempt
    /// (`g > 0` against `g <= 0`): two crossings of one function inside one step go unseen.
    /// [`Ode45`], which reproduces MATLAB's steps, ignores them.
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        let _ = (t, x, g);
        Ok(())
    }

    /// Called by [`Dop853`] once it has crossed the sign change of switching function `k` at
    /// `(t, x)`, with the right sides just before (`before`) and just after (`after`) it: a
    /// system may update its state there (variational equations apply the crossing's saltation
    /// matrix to their columns). Returns whether `x` changed. The default does nothing.
    fn cross(&self, t: f64, x: &mut [f64], k: usize, before: &[f64], after: &[f64]) -> Result<bool, RhsError> {
        let _ = (t, x, k, before, after);
        Ok(false)
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for &S {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RhsError> {
        (**self).rhs(t, x, dx)
    }
    fn switching_count(&self) -> usize {
        (**self).switching_count()
    }
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        (**self).switching(t, x, g)
    }
    fn cross(&self, t: f64, x: &mut [f64], k: usize, before: &[f64], after: &[f64]) -> Result<bool, RhsError> {
        (**self).cross(t, x, k, before, after)
    }
}

/// A system with switching functions: the right side of `system` and `count` switching
/// functions `g(t, x, out)` ([`OdeSystem::switching`]).
#[derive(Clone)]
pub struct Switched<S, G> {
    system: S,
    count: usize,
    g: G,
}

impl<S: OdeSystem, G> Switched<S, G>
where
    G: Fn(f64, &[f64], &mut [f64]) -> Result<(), RhsError>,
{
    /// `system` with the `count` switching functions written by `g`.
    pub fn new(system: S, count: usize, g: G) -> Self {
        Self { system, count, g }
    }
}

impl<S: OdeSystem, G> OdeSystem for Switched<S, G>
where
    G: Fn(f64, &[f64], &mut [f64]) -> Result<(), RhsError>,
{
    fn dim(&self) -> usize {
        self.system.dim()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RhsError> {
        self.system.rhs(t, x, dx)
    }
    fn switching_count(&self) -> usize {
        self.count
    }
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        (self.g)(t, x, g)
    }
}

impl<S: fmt::Debug, G> fmt::Debug for Switched<S, G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Switched").field("system", &self.system).field("count", &self.count).finish_non_exhaustive()
    }
}

/// An [`OdeSystem`] made of a dimension and a closure
/// `f(t, x, dx) -> Result<(), RhsError>`.
#[derive(Clone)]
pub struct FnSystem<F> {
    dim: usize,
    f: F,
}

impl<F> FnSystem<F>
where
    F: Fn(f64, &[f64], &mut [f64]) -> Result<(), RhsError>,
{
    /// Wraps the closure `f` as a system with `dim` state components.
    pub fn new(dim: usize, f: F) -> Self {
        Self { dim, f }
    }
}

impl<F> OdeSystem for FnSystem<F>
where
    F: Fn(f64, &[f64], &mut [f64]) -> Result<(), RhsError>,
{
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RhsError> {
        (self.f)(t, x, dx)
    }
}

impl<F> fmt::Debug for FnSystem<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FnSystem")
            .field("dim", &self.dim)
            .finish_non_exhaustive()
    }
}

/// Error reported by [`OdeSystem::rhs`]; the message says what went wrong
/// (the model layer converts its own errors into it).
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct RhsError(pub String);

impl RhsError {
    /// Creates an error with the given message.
    pub fn new(msg: impl Into<String>) -> Self {
        Self(msg.into())
    }
}

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts (error estimate too large, or a non-finite
    /// trial state).
    pub rejected: usize,
    /// Calls of [`OdeSystem::rhs`], including the one at `t0`, step-size
    /// selection and dense-output stages.
    pub rhs_evals: usize,
    /// Sign changes of a switching function crossed ([`OdeSystem::switching`]). Each costs the
    /// attempt that stepped across it (counted in `rejected`) and the attempt that found it at its
    /// start and gave way to the Euler step across (not counted in `rejected`; its evaluations
    /// are in `rhs_evals`).
    #[serde(default)]
    pub switches: usize,
}

impl fmt::Display for Stats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} accepted steps, {} rejected, {} rhs evaluations",
            self.steps, self.rejected, self.rhs_evals
        )?;
        if self.switches > 0 {
            write!(f, ", {} switching crossings", self.switches)?;
        }
        Ok(())
    }
}

/// Output of an integration: the state at each output time.
///
/// `states` is flat and row-major: row `i` (the state at `times[i]`) is
/// `states[i * dim .. (i + 1) * dim]`. Times are in the system's units and
/// ordered in the direction of integration.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Solution {
    /// Number of state components per row.
    pub dim: usize,
    /// Output times; `times[0] = tspan[0]`.
    pub times: Vec<f64>,
    /// States, flat, row `i` = state at `times[i]`, stride `dim`.
    pub states: Vec<f64>,
    /// Work counters.
    pub stats: Stats,
}

impl Solution {
    /// Number of output points.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there is no output point (only for a [`Failure`] caused by
    /// invalid input).
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The state at `times[i]`.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn state(&self, i: usize) -> &[f64] {
        assert!(
            i < self.len(),
            "Solution::state({i}) out of range (len {})",
            self.len()
        );
        &self.states[i * self.dim..(i + 1) * self.dim]
    }

    /// Component `j` of the state at every output time, in order.
    ///
    /// # Panics
    /// If `j >= self.dim`.
    pub fn component(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        assert!(
            j < self.dim,
            "Solution::component({j}) out of range (dim {})",
            self.dim
        );
        self.states.iter().skip(j).step_by(self.dim).copied()
    }

    /// The state at the last output time, if any.
    pub fn last_state(&self) -> Option<&[f64]> {
        self.len().checked_sub(1).map(|i| self.state(i))
    }

    /// The last output time, if any.
    pub fn last_time(&self) -> Option<f64> {
        self.times.last().copied()
    }

    /// `(time, state)` pairs in output order.
    pub fn iter(&self) -> impl Iterator<Item = (f64, &[f64])> + '_ {
        (0..self.len()).map(move |i| (self.times[i], self.state(i)))
    }
}

/// Why an integration stopped early. Times are in the system's units, step
/// sizes signed in the direction of integration.
#[derive(Debug, Clone, thiserror::Error)]
pub enum IntegrationError {
    /// The step size fell below the smallest step the solver can take at
    /// `t` (`16 eps(t)` for [`Ode45`], `10 eps |t|` for [`Dop853`]) while the
    /// error test kept failing: the solution is probably singular near `t`,
    /// or the problem is too stiff for an explicit method.
    #[error(
        "step size underflow at t = {}: step h = {h:e} failed the error test at the smallest step allowed",
        Num(*t)
    )]
    StepSizeUnderflow {
        /// Time of the last accepted point.
        t: f64,
        /// The (signed) step size at which the solver gave up.
        h: f64,
    },
    /// A NaN or infinity appeared in the solution or its derivative and
    /// could not be avoided by reducing the step.
    #[error(
        "non-finite state or derivative at t = {}: state = {}",
        Num(*t),
        display_state(state)
    )]
    NonFiniteState {
        /// Time of the offending state.
        t: f64,
        /// The offending state (some entries may be NaN or infinite; if all
        /// are finite, its derivative was not).
        state: Vec<f64>,
    },
    /// The solution grows without bound: over the last `steps` accepted steps its largest
    /// component grew from `from` to `norm` while the steps shrank so much that the rest of the
    /// span would need more step attempts than the limit leaves (about `needed`).
    #[error(
        "the solution diverges at t = {}: its largest component grew from {from:.3e} to {norm:.3e} over the last {steps} steps while the step size fell to {:.3e}; the rest of the span would need about {needed:.1e} more steps. The model is probably unstable at these parameters (a negative damper or spring, a mass or inertia of the wrong sign?)",
        Num(*t),
        h.abs()
    )]
    Diverging {
        /// Time of the last accepted point.
        t: f64,
        /// The last step size (signed).
        h: f64,
        /// The state's largest component at `t`.
        norm: f64,
        /// Its value at the start of the window.
        from: f64,
        /// Accepted steps in the window.
        steps: usize,
        /// Steps the rest of the span would need at the window's mean step.
        needed: f64,
    },
    /// The limit on step attempts (accepted + rejected) was reached.
    #[error("maximum number of steps ({steps}) reached at t = {}", Num(*.t))]
    MaxStepsReached {
        /// Time of the last accepted point.
        t: f64,
        /// Number of step attempts made.
        steps: usize,
    },
    /// The right-hand side returned an error.
    #[error(
        "right-hand side failed at t = {}, state = {}: {error}",
        Num(*t),
        display_state(state)
    )]
    Rhs {
        /// Time at which the failing evaluation was requested (a stage time,
        /// possibly inside a step that was never accepted).
        t: f64,
        /// State passed to the failing evaluation.
        state: Vec<f64>,
        /// The system's error (in the message, so not also its `source`).
        error: RhsError,
    },
    /// The cancel flag was set (Ctrl-C, SIGTERM); the output up to `t` is kept.
    #[error("cancelled at t = {}", Num(*.t))]
    Cancelled {
        /// Time of the last accepted point.
        t: f64,
    },
    /// An argument of `solve` or a builder setting is invalid; the message
    /// names it.
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

/// Formats at most the first 8 components of a state for error messages.
fn display_state(state: &[f64]) -> String {
    const SHOWN: usize = 8;
    let head: Vec<String> = state.iter().take(SHOWN).map(|v| format!("{v:e}")).collect();
    if state.len() > SHOWN {
        format!("[{}, … ({} components)]", head.join(", "), state.len())
    } else {
        format!("[{}]", head.join(", "))
    }
}

/// A failed integration: the error and the solution computed up to the last
/// accepted step (only `t0`, `x0` if no step was accepted; empty for
/// [`IntegrationError::InvalidInput`]).
#[derive(Debug, Clone)]
pub struct Failure {
    /// What went wrong.
    pub error: IntegrationError,
    /// Output up to the last accepted step, with the work counters so far.
    pub partial: Solution,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.error, f)
    }
}

impl std::error::Error for Failure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(&self.error)
    }
}

impl From<Failure> for IntegrationError {
    fn from(f: Failure) -> Self {
        f.error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solution_accessors() {
        let sol = Solution {
            dim: 2,
            times: vec![0.0, 1.0, 2.0],
            states: vec![1.0, 10.0, 2.0, 20.0, 3.0, 30.0],
            stats: Stats::default(),
        };
        assert_eq!(sol.len(), 3);
        assert!(!sol.is_empty());
        assert_eq!(sol.state(1), &[2.0, 20.0]);
        assert_eq!(sol.component(1).collect::<Vec<_>>(), vec![10.0, 20.0, 30.0]);
        assert_eq!(sol.last_state(), Some(&[3.0, 30.0][..]));
        assert_eq!(sol.last_time(), Some(2.0));
        assert_eq!(sol.iter().count(), 3);
        assert_eq!(Solution::default().last_state(), None);
    }

    #[test]
    fn error_messages_carry_context() {
        let e = IntegrationError::Rhs {
            t: 0.75,
            state: vec![1.5; 10],
            error: RhsError::new("singular mass matrix"),
        };
        let msg = e.to_string();
        assert!(msg.contains("t = 0.75"), "{msg}");
        assert!(msg.contains("1.5e0"), "{msg}");
        assert!(msg.contains("10 components"), "{msg}");
        assert!(msg.contains("singular mass matrix"), "{msg}");
        let f = Failure {
            error: e,
            partial: Solution::default(),
        };
        assert_eq!(f.to_string(), msg);
        assert!(std::error::Error::source(&f).is_none(), "the message already holds the cause");
        let s = Stats {
            steps: 3,
            rejected: 1,
            rhs_evals: 25,
            switches: 0,
        };
        assert_eq!(
            s.to_string(),
            "3 accepted steps, 1 rejected, 25 rhs evaluations"
        );
    }
}
