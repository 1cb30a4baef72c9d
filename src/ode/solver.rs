//! The driver every method shares: [`Solver`] holds the [`Options`] and a method's own small
//! configuration ([`Stepper`]), offers the builder setters once, validates the problem, and
//! runs the method's step loop into the output collector.

use std::sync::atomic::AtomicBool;

use super::common::{check_count, check_positive, empty_failure, fixed_step_count, validate, Problem, Rhs, Sink};
use super::{Failure, Integrator, IntegrationError, OdeSystem, Options, Output, Solution, Stats, Tolerance};

/// An explicit Runge–Kutta method with its step-size control: what differs between the
/// methods. [`Solver`] does the rest. Implemented by [`super::Ode45Method`] and
/// [`super::Dop853Method`] (sealed: the loop's arguments are opaque outside the integrators).
pub trait Stepper: Clone + Default + PartialEq + std::fmt::Debug + sealed::Sealed {
    /// Which method this is (its minimum `rtol`, its default options).
    const INTEGRATOR: Integrator;

    /// Checks the method's own settings.
    ///
    /// # Errors
    /// [`IntegrationError::InvalidInput`] naming the setting.
    fn check(&self) -> Result<(), IntegrationError> {
        Ok(())
    }

    /// The step loop from `(p.t0, x0)` to `p.tf`: every accepted step goes to `sink`, the work
    /// counters to `stats` (the evaluations are counted by `rhs`).
    ///
    /// # Errors
    /// Why the integration stopped ([`IntegrationError`]).
    fn integrate<S: OdeSystem + ?Sized>(&self, opts: &Options, p: &Problem, rhs: &mut Rhs<'_, S>, x0: &[f64], sink: &mut Sink<'_>, stats: &mut Stats) -> Result<(), IntegrationError>;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::super::Ode45Method {}
    impl Sealed for super::super::Dop853Method {}
}

/// An integrator: the shared [`Options`] and the method's configuration `M`.
///
/// Build it with [`Solver::new`] (the method's defaults, [`Integrator::default_options`]) or
/// [`Solver::with_options`], adjust it with the setters, and call [`Solver::solve`] (MATLAB's
/// `tspan` convention) or [`Solver::solve_output`].
#[derive(Debug, Clone, PartialEq)]
pub struct Solver<M> {
    pub(crate) opts: Options,
    pub(crate) method: M,
}

impl<M: Stepper> Default for Solver<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: Stepper> Solver<M> {
    /// The solver with the method's default options and configuration.
    pub fn new() -> Self {
        Self::with_options(M::INTEGRATOR.default_options())
    }

    /// The solver with these options and the method's default configuration.
    pub fn with_options(opts: Options) -> Self {
        Solver { opts, method: M::default() }
    }

    /// The options.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Relative tolerance (dimensionless), at least [`Integrator::min_rtol`].
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.opts.rtol = rtol;
        self
    }

    /// Absolute tolerance for every component (state units), `>= 0`.
    pub fn atol(mut self, atol: f64) -> Self {
        self.opts.atol = Tolerance::Scalar(atol);
        self
    }

    /// Absolute tolerance per component (state units), each `>= 0`; the length must equal the
    /// system dimension.
    pub fn atol_vec(mut self, atol: Vec<f64>) -> Self {
        self.opts.atol = Tolerance::PerComponent(atol);
        self
    }

    /// Largest step size (time units, `> 0`, may be `+∞`), capped at `|tf - t0|`.
    pub fn max_step(mut self, h: f64) -> Self {
        self.opts.max_step = Some(h);
        self
    }

    /// Size of the first step tried (time units, finite and `> 0`), capped at the maximal step.
    pub fn initial_step(mut self, h: f64) -> Self {
        self.opts.initial_step = Some(h);
        self
    }

    /// Number of output points per step when `tspan` has two entries (`>= 1`; 1 = step ends
    /// only).
    pub fn refine(mut self, refine: usize) -> Self {
        self.opts.refine = refine;
        self
    }

    /// Limit on step attempts, accepted plus rejected (`>= 1`).
    pub fn max_steps(mut self, n: usize) -> Self {
        self.opts.max_steps = n;
        self
    }

    /// Integrates with `n = ceil(|tf - t0| / h)` equal steps of size `(tf - t0) / n` and no
    /// error control (tolerances are then ignored, except that they must be valid). Meant for
    /// convergence-order studies; output follows the same rules as adaptive mode.
    pub fn fixed_step(mut self, h: f64) -> Self {
        self.opts.fixed_step = Some(h);
        self
    }

    /// Integrates `system` from `tspan[0]` to `tspan[last]` starting at `x0`: with two entries
    /// the solution at every step, with more at exactly those times ([`Output::from_tspan`]).
    /// On failure the [`Failure`] holds the error and the output up to the last accepted step.
    // `Failure` carries the partial solution by value, as the API specifies.
    #[allow(clippy::result_large_err)]
    pub fn solve<S: OdeSystem + ?Sized>(&self, system: &S, tspan: &[f64], x0: &[f64]) -> Result<Solution, Failure> {
        self.solve_output(system, Output::from_tspan(tspan), x0, None)
    }

    /// Integrates `system` from `x0`, reporting the solution as `output` says. Once `cancel` is
    /// set (checked before every step attempt) the integration ends with
    /// [`IntegrationError::Cancelled`] and the output so far.
    #[allow(clippy::result_large_err)]
    pub fn solve_output<S: OdeSystem + ?Sized>(&self, system: &S, output: Output<'_>, x0: &[f64], cancel: Option<&AtomicBool>) -> Result<Solution, Failure> {
        let dim = system.dim();
        let problem = self.check(dim, &output, x0).map_err(|e| empty_failure(e, dim))?;
        let span = (problem.tf - problem.t0).abs();
        let hint = match self.opts.fixed_step {
            Some(h) => fixed_step_count(span, h).min(1 << 20),
            None => 16,
        };
        let mut sink = Sink::new(&output, x0, self.opts.refine, problem.dir, hint);
        if self.opts.fixed_step.is_none() {
            sink.watch_divergence(problem.tf, self.opts.max_steps);
        }
        let mut rhs = Rhs::new(system, cancel);
        let mut stats = Stats::default();
        let result = self.method.integrate(&self.opts, &problem, &mut rhs, x0, &mut sink, &mut stats);
        stats.rhs_evals = rhs.evals;
        let solution = sink.finish(stats);
        match result {
            Ok(()) => Ok(solution),
            Err(error) => Err(Failure { error, partial: solution }),
        }
    }

    fn check(&self, dim: usize, output: &Output<'_>, x0: &[f64]) -> Result<Problem, IntegrationError> {
        let p = validate(dim, output, x0, self.opts.rtol, M::INTEGRATOR.min_rtol(), &self.opts.atol)?;
        check_positive("max_step", self.opts.max_step, true)?;
        check_positive("initial_step", self.opts.initial_step, false)?;
        check_positive("fixed_step", self.opts.fixed_step, false)?;
        check_count("refine", self.opts.refine)?;
        check_count("max_steps", self.opts.max_steps)?;
        self.method.check()?;
        Ok(p)
    }
}
