//! Pieces shared by the solvers: input validation, counted right-hand-side
//! evaluation and the output collector.

use std::sync::atomic::{AtomicBool, Ordering};

use blade_core::Num;

use super::{IntegrationError, OdeSystem, Output, Solution, Stats, Tolerance};

fn invalid(msg: impl Into<String>) -> IntegrationError {
    IntegrationError::InvalidInput(msg.into())
}

/// Problem data checked by the driver (opaque outside the integrators).
#[derive(Debug)]
pub struct Problem {
    /// `tspan[0]`.
    pub(crate) t0: f64,
    /// `tspan[last]`.
    pub(crate) tf: f64,
    /// `+1.0` forwards, `-1.0` backwards.
    pub(crate) dir: f64,
    /// Absolute tolerance per component.
    pub(crate) atol: Vec<f64>,
}

/// Checks the output times, `x0`, `rtol` and `atol`; `rtol_min` is the
/// smallest relative tolerance the solver accepts.
pub(crate) fn validate(
    dim: usize,
    output: &Output<'_>,
    x0: &[f64],
    rtol: f64,
    rtol_min: f64,
    atol: &Tolerance,
) -> Result<Problem, IntegrationError> {
    let ends;
    let tspan: &[f64] = match output {
        Output::Steps { t0, tf } => {
            ends = [*t0, *tf];
            &ends
        }
        Output::Times(times) => times,
    };
    if tspan.len() < 2 {
        return Err(invalid(format!(
            "tspan must have at least 2 entries, got {}",
            tspan.len()
        )));
    }
    if let Some((i, v)) = tspan.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(invalid(format!("tspan[{i}] = {v} is not finite")));
    }
    let (t0, tf) = (tspan[0], tspan[tspan.len() - 1]);
    let dir = if tf > t0 { 1.0 } else { -1.0 };
    for (i, w) in tspan.windows(2).enumerate() {
        // Entries are finite here, so `<=` also excludes equal neighbours.
        if (w[1] - w[0]) * dir <= 0.0 {
            return Err(invalid(format!(
                "tspan must be strictly monotonic: tspan[{i}] = {} and tspan[{}] = {}",
                w[0],
                i + 1,
                w[1]
            )));
        }
    }
    if x0.len() != dim {
        return Err(invalid(format!(
            "x0 has length {} but the system dimension is {dim}",
            x0.len()
        )));
    }
    if let Some((i, v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(invalid(format!("x0[{i}] = {v} is not finite")));
    }
    if !(rtol.is_finite() && rtol >= rtol_min) {
        return Err(invalid(format!(
            "rtol = {rtol} must be finite and at least {rtol_min:e}"
        )));
    }
    let atol = match atol {
        Tolerance::Scalar(a) => {
            if !(a.is_finite() && *a >= 0.0) {
                return Err(invalid(format!("atol = {} must be finite and >= 0", Num(*a))));
            }
            vec![*a; dim]
        }
        Tolerance::PerComponent(v) => {
            if v.len() != dim {
                return Err(invalid(format!(
                    "atol_vec has length {} but the system dimension is {dim}",
                    v.len()
                )));
            }
            if let Some((i, a)) = v
                .iter()
                .enumerate()
                .find(|(_, a)| !(a.is_finite() && **a >= 0.0))
            {
                return Err(invalid(format!(
                    "atol_vec[{i}] = {a} must be finite and >= 0"
                )));
            }
            v.clone()
        }
    };
    Ok(Problem { t0, tf, dir, atol })
}

/// Checks an optional positive step-like setting; `allow_inf` admits `+∞`.
pub(crate) fn check_positive(
    name: &str,
    v: Option<f64>,
    allow_inf: bool,
) -> Result<(), IntegrationError> {
    match v {
        Some(x) if !(x > 0.0 && (allow_inf || x.is_finite())) => Err(invalid(format!(
            "{name} = {} must be {}",
            Num(x),
            if allow_inf { "> 0" } else { "finite and > 0" }
        ))),
        _ => Ok(()),
    }
}

/// Checks a count setting that must be at least 1.
pub(crate) fn check_count(name: &str, v: usize) -> Result<(), IntegrationError> {
    if v == 0 {
        Err(invalid(format!("{name} must be at least 1")))
    } else {
        Ok(())
    }
}

/// Number of equal steps used by the fixed-step mode: `ceil(span / h)`,
/// tolerant of rounding (a span that is an integer multiple of `h` up to a
/// relative 1e-12 gives that integer), and at least 1.
pub(crate) fn fixed_step_count(span: f64, h: f64) -> usize {
    let q = span / h;
    let n = (q * (1.0 - 1e-12)).ceil();
    // Saturating float→int conversion: a huge count ends as MaxStepsReached.
    (n as usize).max(1)
}

/// Spacing of `f64` at `x`, like MATLAB's `eps(x)`: `2^(e-52)` for
/// `2^e <= |x| < 2^(e+1)`, the smallest subnormal at 0.
pub(crate) fn eps_at(x: f64) -> f64 {
    let a = x.abs();
    a.next_up() - a
}

/// `num / den` for error norms, with `0/0 = 0` and `x/0 = ∞` (a zero scale
/// arises when `atol = 0` and the component is exactly 0).
#[inline]
pub(crate) fn scaled(num: f64, den: f64) -> f64 {
    if den > 0.0 {
        num / den
    } else if num == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

pub(crate) fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// A system wrapper that counts evaluations, attaches context to errors and
/// carries the cancel flag the solvers check before every step attempt
/// (opaque outside the integrators).
pub struct Rhs<'a, S: ?Sized> {
    sys: &'a S,
    cancel: Option<&'a AtomicBool>,
    /// Evaluations so far.
    pub(crate) evals: usize,
}

impl<'a, S: OdeSystem + ?Sized> Rhs<'a, S> {
    pub(crate) fn new(sys: &'a S, cancel: Option<&'a AtomicBool>) -> Self {
        Self { sys, cancel, evals: 0 }
    }

    /// `Err(Cancelled { t })` once the cancel flag is set (one relaxed load).
    #[inline]
    pub(crate) fn check_cancel(&self, t: f64) -> Result<(), IntegrationError> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) { Err(IntegrationError::Cancelled { t }) } else { Ok(()) }
    }

    /// The system's number of switching functions.
    pub(crate) fn switching_count(&self) -> usize {
        self.sys.switching_count()
    }

    /// Evaluates the switching functions `g(t, x)`.
    pub(crate) fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) -> Result<(), IntegrationError> {
        self.sys.switching(t, x, g).map_err(|error| IntegrationError::Rhs { t, state: x.to_vec(), error })
    }

    /// The system's update at the crossing of switching function `k` ([`OdeSystem::cross`]).
    pub(crate) fn cross(&self, t: f64, x: &mut [f64], k: usize, before: &[f64], after: &[f64]) -> Result<bool, IntegrationError> {
        self.sys.cross(t, x, k, before, after).map_err(|error| IntegrationError::Rhs { t, state: x.to_vec(), error })
    }

    /// Evaluates `dx = f(t, x)`.
    #[inline]
    pub(crate) fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), IntegrationError> {
        self.evals += 1;
        self.sys
            .rhs(t, x, dx)
            .map_err(|error| IntegrationError::Rhs {
                t,
                state: x.to_vec(),
                error,
            })
    }
}

/// Where output goes.
enum Grid<'a> {
    /// Every accepted step, with `refine - 1` interpolated points inside.
    Steps { refine: usize },
    /// Exactly at `times[next..]` (entry 0 is `t0`, already written).
    Times { times: &'a [f64], next: usize },
}

/// Collects output rows without allocating in the integration loop (beyond
/// amortised growth in step mode), and watches for a diverging solution
/// (opaque outside the integrators).
pub struct Sink<'a> {
    grid: Grid<'a>,
    dir: f64,
    dim: usize,
    times: Vec<f64>,
    states: Vec<f64>,
    scratch: Vec<f64>,
    watch: Option<Divergence>,
    accepted: usize,
}

/// Accepted steps before the first look for divergence; the windows then double.
const FIRST_WINDOW: usize = 1 << 14;

/// How much the state must grow over a window to count as diverging.
const GROWTH: f64 = 2.0;

/// The watch for a diverging solution (an unstable system): over windows of accepted steps
/// that double in length, the state's largest component and the mean step size. A window in
/// which the state grew by more than [`GROWTH`] while the mean step became so small that the
/// rest of the span would need more step attempts than are left ([`super::Options::max_steps`])
/// ends the integration at once with [`IntegrationError::Diverging`], instead of grinding
/// through the step limit: the growing solution only makes the steps smaller still.
struct Divergence {
    tf: f64,
    max_steps: usize,
    /// The window's start: accepted steps, time, largest component.
    start: (usize, f64, f64),
}

impl<'a> Sink<'a> {
    /// Output as `output` says (validated), starting with `(t0, x0)`;
    /// `step_hint` estimates the number of steps for step-mode reservation.
    pub(crate) fn new(output: &Output<'a>, x0: &[f64], refine: usize, dir: f64, step_hint: usize) -> Self {
        let dim = x0.len();
        let (grid, rows, t0) = match *output {
            Output::Times(times) => (Grid::Times { times, next: 1 }, times.len(), times[0]),
            Output::Steps { t0, .. } => (Grid::Steps { refine }, 1 + refine.saturating_mul(step_hint), t0),
        };
        let mut times = Vec::with_capacity(rows);
        let mut states = Vec::with_capacity(rows.saturating_mul(dim));
        times.push(t0);
        states.extend_from_slice(x0);
        Self {
            grid,
            dir,
            dim,
            times,
            states,
            scratch: vec![0.0; dim],
            watch: None,
            accepted: 0,
        }
    }

    /// Stops the integration towards `tf` once the solution diverges (see [`Divergence`]);
    /// adaptive methods only.
    pub(crate) fn watch_divergence(&mut self, tf: f64, max_steps: usize) {
        let t0 = self.times[0];
        let norm = self.states.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        self.watch = Some(Divergence { tf, max_steps, start: (0, t0, norm) });
    }

    /// Checks the watch after an accepted step ending at `t_new` with `y_new` (step size `h`,
    /// `attempts` step attempts so far).
    fn watch(&mut self, t_new: f64, h: f64, y_new: &[f64], attempts: usize) -> Result<(), IntegrationError> {
        self.accepted += 1;
        let Some(w) = &mut self.watch else { return Ok(()) };
        let (steps0, t0, norm0) = w.start;
        if self.accepted < steps0.max(FIRST_WINDOW / 2) * 2 {
            return Ok(());
        }
        let norm = y_new.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let window = self.accepted - steps0;
        let mean = (t_new - t0).abs() / window as f64;
        let needed = (w.tf - t_new).abs() / mean;
        let left = w.max_steps.saturating_sub(attempts);
        if norm.is_finite() && norm > GROWTH * norm0 && needed > left as f64 {
            return Err(IntegrationError::Diverging { t: t_new, h, norm, from: norm0, steps: window, needed });
        }
        w.start = (self.accepted, t_new, norm);
        Ok(())
    }

    /// Whether the step ending at `t_new` needs interpolated output.
    pub(crate) fn wants_interior(&self, t_new: f64) -> bool {
        match &self.grid {
            Grid::Steps { refine } => *refine > 1,
            Grid::Times { times, next } => times
                .get(*next)
                .is_some_and(|&t| (t - t_new) * self.dir < 0.0),
        }
    }

    /// Records the accepted step from `t` to `t_new = t + h` ending in
    /// `y_new`, after `attempts` step attempts; `interp(s, out)` writes the
    /// interpolated state at `t + s h`.
    ///
    /// # Errors
    /// [`IntegrationError::Diverging`] when the watch sees the solution diverge
    /// (the step is recorded first).
    pub(crate) fn record_step<F>(&mut self, t: f64, h: f64, t_new: f64, y_new: &[f64], attempts: usize, mut interp: F) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &mut [f64]),
    {
        match &mut self.grid {
            Grid::Steps { refine } => {
                let r = *refine;
                for j in 1..r {
                    let s = j as f64 / r as f64;
                    interp(s, &mut self.scratch);
                    self.times.push(t + s * h);
                    self.states.extend_from_slice(&self.scratch);
                }
                self.times.push(t_new);
                self.states.extend_from_slice(y_new);
            }
            Grid::Times { times, next } => {
                while let Some(&tout) = times.get(*next) {
                    if (tout - t_new) * self.dir > 0.0 {
                        break;
                    }
                    if tout == t_new {
                        self.states.extend_from_slice(y_new);
                    } else {
                        interp((tout - t) / h, &mut self.scratch);
                        self.states.extend_from_slice(&self.scratch);
                    }
                    self.times.push(tout);
                    *next += 1;
                }
            }
        }
        self.watch(t_new, h, y_new, attempts)
    }

    /// The collected solution.
    pub(crate) fn finish(self, stats: Stats) -> Solution {
        Solution {
            dim: self.dim,
            times: self.times,
            states: self.states,
            stats,
        }
    }
}

/// The solution returned with an `InvalidInput` failure.
pub(crate) fn empty_failure(error: IntegrationError, dim: usize) -> super::Failure {
    super::Failure {
        error,
        partial: Solution {
            dim,
            ..Solution::default()
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eps_matches_matlab_definition() {
        assert_eq!(eps_at(1.0), f64::EPSILON);
        assert_eq!(eps_at(-1.0), f64::EPSILON);
        assert_eq!(eps_at(1.5), f64::EPSILON);
        assert_eq!(eps_at(2.0), 2.0 * f64::EPSILON);
        assert_eq!(eps_at(0.0), f64::from_bits(1));
    }

    #[test]
    fn fixed_step_counts() {
        assert_eq!(fixed_step_count(1.0, 0.1), 10);
        assert_eq!(fixed_step_count(1.0, 0.3), 4);
        assert_eq!(fixed_step_count(1.0, 2.0), 1);
        assert_eq!(fixed_step_count(1.0, 1.0 / 64.0), 64);
    }

    #[test]
    fn scaled_handles_zero_scale() {
        assert_eq!(scaled(0.0, 0.0), 0.0);
        assert_eq!(scaled(1.0, 0.0), f64::INFINITY);
        assert_eq!(scaled(1.0, 2.0), 0.5);
    }
}
