//! Dormand–Prince 5(4) with MATLAB `ode45` conventions.
//!
//! Re-implemented from the published description (Dormand & Prince 1980;
//! Shampine 1986 for the interpolant; Shampine & Reichelt 1997 for the
//! step-size control of `ode45`), not from MathWorks code.

use super::common::{Problem, Rhs, Sink, all_finite, eps_at, fixed_step_count, scaled};
use super::solver::{Solver, Stepper};
use super::tableau::{DP5_A, DP5_C, DP5_E, DP5_STAGES, dp5_dense_weights};
use super::{IntegrationError, Integrator, OdeSystem, Options, Stats};

/// Dormand–Prince 5(4), behaving like MATLAB's `ode45` with the same options.
///
/// Defaults (MATLAB's, [`Options::default`]):
///
/// | setting | default | meaning |
/// | --- | --- | --- |
/// | [`rtol`](Solver::rtol) | `1e-3` | relative tolerance, at least `100 ε ≈ 2.2e-14` |
/// | [`atol`](Solver::atol) | `1e-6` | absolute tolerance (state units); or [`atol_vec`](Solver::atol_vec) per component |
/// | [`max_step`](Solver::max_step) | `0.1 \|tf - t0\|` | largest step (time units), capped at `\|tf - t0\|` |
/// | [`initial_step`](Solver::initial_step) | automatic | first step size tried (time units) |
/// | [`refine`](Solver::refine) | `4` | output points per step when `tspan = [t0, tf]` |
/// | [`max_steps`](Solver::max_steps) | `10_000_000` | limit on step attempts (accepted + rejected) |
/// | [`fixed_step`](Solver::fixed_step) | off | constant steps without error control (for order studies) |
///
/// Algorithm, with `threshold = atol / rtol` (per component) and
/// `hmin = 16 eps(t)`:
///
/// * initial step: `h = min(hmax, |tf - t0|)`,
///   `rh = ‖f0 / max(|y0|, threshold)‖∞ / (0.8 rtol^(1/5))`, `h = 1/rh` if
///   `h rh > 1`, then `h = max(h, hmin)`;
/// * error: `err = h ‖(Σ E_i k_i) / max(|y|, |y_new|, threshold)‖∞`, the step
///   is accepted if `err <= rtol`;
/// * a rejected step is retried with `h = max(hmin, h max(0.1, 0.8 (rtol/err)^(1/5)))`
///   on its first failure and `h = max(hmin, h/2)` on later ones; a failure
///   at `h <= hmin` ends with [`IntegrationError::StepSizeUnderflow`]. A
///   trial step with a non-finite value counts as a failure with
///   `err = ∞`; if it persists down to `hmin` it ends with
///   [`IntegrationError::NonFiniteState`];
/// * after a step accepted without failure, `h = h / max(0.2, 1.25 (err/rtol)^(1/5))`
///   (growth at most 5×); after a step that failed, `h` is kept;
/// * if `1.1 h >= |tf - t|`, the step is stretched to end exactly at `tf`;
/// * FSAL: 6 evaluations per step attempt, plus 1 at `t0`.
///
/// Output: with `tspan = [t0, tf]`, `t0` and, for every accepted step,
/// `refine - 1` points at equal fractions of the step from Shampine's
/// fourth-order interpolant, then the step end; so `len = 1 + refine * steps`.
/// With more entries, exactly the times of `tspan` (interpolated).
pub type Ode45 = Solver<Ode45Method>;

/// The step loop and controller of [`Ode45`]: MATLAB's, with no settings of its own.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ode45Method;

impl Stepper for Ode45Method {
    const INTEGRATOR: Integrator = Integrator::Ode45;

    fn integrate<S: OdeSystem + ?Sized>(&self, opts: &Options, p: &Problem, rhs: &mut Rhs<'_, S>, x0: &[f64], sink: &mut Sink<'_>, stats: &mut Stats) -> Result<(), IntegrationError> {
        match opts.fixed_step {
            Some(h) => run_fixed(opts, p, h, rhs, x0, sink, stats),
            None => run(opts, p, rhs, x0, sink, stats),
        }
    }
}

/// The adaptive integration loop; output goes to `sink`.
fn run<S: OdeSystem + ?Sized>(
    opts: &Options,
    p: &Problem,
    rhs: &mut Rhs<'_, S>,
    x0: &[f64],
    sink: &mut Sink<'_>,
    stats: &mut Stats,
) -> Result<(), IntegrationError> {
    let n = x0.len();
    let rtol = opts.rtol;
    let (tf, dir) = (p.tf, p.dir);
    let span = (p.tf - p.t0).abs();
    let hmax = opts.max_step.map_or(0.1 * span, |m| m.min(span));
    let threshold: Vec<f64> = p.atol.iter().map(|a| a / rtol).collect();
    let mut w = Work::new(n);
    w.y.copy_from_slice(x0);

    let mut t = p.t0;
    rhs.eval(t, &w.y, &mut w.k[..n])?;
    if !all_finite(&w.k[..n]) {
        return Err(IntegrationError::NonFiniteState {
            t,
            state: w.y.clone(),
        });
    }

    let mut hmin = 16.0 * eps_at(t);
    let mut absh = match opts.initial_step {
        Some(h0) => h0.min(hmax),
        None => {
            let mut absh = hmax.min(span);
            let rh = (0..n)
                .map(|i| scaled(w.k[i].abs(), w.y[i].abs().max(threshold[i])))
                .fold(0.0, f64::max)
                / (0.8 * rtol.powf(0.2));
            if absh * rh > 1.0 {
                absh = 1.0 / rh;
            }
            absh
        }
    }
    .max(hmin);

    let mut attempts = 0usize;
    loop {
        hmin = 16.0 * eps_at(t);
        absh = absh.max(hmin).min(hmax);
        let mut h = dir * absh;
        let mut done = false;
        if 1.1 * absh >= (tf - t).abs() {
            h = tf - t;
            absh = h.abs();
            done = true;
        }

        let mut nofailed = true;
        let (t_new, err) = loop {
            rhs.check_cancel(t)?;
            if attempts >= opts.max_steps {
                return Err(IntegrationError::MaxStepsReached { t, steps: attempts });
            }
            attempts += 1;
            let t_new = if done { tf } else { t + h };
            h = t_new - t;
            w.step(rhs, t, h)?;

            let mut err = absh * w.error_norm(&threshold);
            let finite = err.is_finite() && all_finite(&w.y_new);
            if !finite {
                err = f64::INFINITY;
            }
            if err <= rtol {
                break (t_new, err);
            }
            stats.rejected += 1;
            if absh <= hmin {
                return Err(if finite {
                    IntegrationError::StepSizeUnderflow { t, h }
                } else {
                    IntegrationError::NonFiniteState {
                        t: t_new,
                        state: w.y_new.clone(),
                    }
                });
            }
            absh = if nofailed {
                nofailed = false;
                hmin.max(absh * 0.1f64.max(0.8 * (rtol / err).powf(0.2)))
            } else {
                hmin.max(0.5 * absh)
            };
            h = dir * absh;
            done = false;
        };
        stats.steps += 1;

        let (y, k) = (&w.y, &w.k);
        sink.record_step(t, h, t_new, &w.y_new, attempts, |s, out| {
            dp5_interpolate(s, h, y, k, out)
        })?;
        if done {
            return Ok(());
        }
        if nofailed {
            let temp = 1.25 * (err / rtol).powf(0.2);
            absh = if temp > 0.2 { absh / temp } else { 5.0 * absh };
        }
        t = t_new;
        w.advance();
    }
}

/// Constant steps without error control (see [`Solver::fixed_step`]).
fn run_fixed<S: OdeSystem + ?Sized>(
    opts: &Options,
    p: &Problem,
    h_req: f64,
    rhs: &mut Rhs<'_, S>,
    x0: &[f64],
    sink: &mut Sink<'_>,
    stats: &mut Stats,
) -> Result<(), IntegrationError> {
    let n = x0.len();
    let steps = fixed_step_count((p.tf - p.t0).abs(), h_req);
    let h_nominal = (p.tf - p.t0) / steps as f64;
    let mut w = Work::new(n);
    w.y.copy_from_slice(x0);
    let mut t = p.t0;
    rhs.eval(t, &w.y, &mut w.k[..n])?;
    for i in 1..=steps {
        rhs.check_cancel(t)?;
        if i > opts.max_steps {
            return Err(IntegrationError::MaxStepsReached { t, steps: i - 1 });
        }
        let t_new = if i == steps {
            p.tf
        } else {
            p.t0 + i as f64 * h_nominal
        };
        let h = t_new - t;
        w.step(rhs, t, h)?;
        if !all_finite(&w.y_new) || !all_finite(&w.k[(DP5_STAGES - 1) * n..]) {
            return Err(IntegrationError::NonFiniteState {
                t: t_new,
                state: w.y_new.clone(),
            });
        }
        stats.steps += 1;
        let (y, k) = (&w.y, &w.k);
        sink.record_step(t, h, t_new, &w.y_new, i, |s, out| {
            dp5_interpolate(s, h, y, k, out)
        })?;
        t = t_new;
        w.advance();
    }
    Ok(())
}

/// Stage buffers of one integration, allocated once.
struct Work {
    n: usize,
    /// State at the start of the step.
    y: Vec<f64>,
    /// Trial state at the step end.
    y_new: Vec<f64>,
    /// Stage input.
    y_stage: Vec<f64>,
    /// Stage derivatives, flat: stage `i` is `k[i n .. (i+1) n]`.
    k: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Self {
        Self {
            n,
            y: vec![0.0; n],
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            k: vec![0.0; DP5_STAGES * n],
        }
    }

    /// Computes stages 1..=6 of a step of size `h` from `(t, y)` (stage 0,
    /// `f(t, y)`, must be in place) and the trial state `y_new`; stage 6 is
    /// `f(t + h, y_new)`.
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, S>,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrationError> {
        let n = self.n;
        for s in 1..DP5_STAGES {
            let (done, rest) = self.k.split_at_mut(s * n);
            let target = if s == DP5_STAGES - 1 {
                &mut self.y_new
            } else {
                &mut self.y_stage
            };
            for i in 0..n {
                let mut acc = 0.0;
                for (j, &a) in DP5_A[s][..s].iter().enumerate() {
                    if a != 0.0 {
                        acc += a * done[j * n + i];
                    }
                }
                target[i] = self.y[i] + h * acc;
            }
            let ts = if s == DP5_STAGES - 1 {
                t + h
            } else {
                t + DP5_C[s] * h
            };
            rhs.eval(ts, target, &mut rest[..n])?;
        }
        Ok(())
    }

    /// `‖(Σ E_i k_i) / max(|y|, |y_new|, threshold)‖∞` (without the factor h).
    fn error_norm(&self, threshold: &[f64]) -> f64 {
        let n = self.n;
        let mut norm = 0.0f64;
        for (i, &thr) in threshold.iter().enumerate().take(n) {
            let mut e = 0.0;
            for (j, &ej) in DP5_E.iter().enumerate() {
                if ej != 0.0 {
                    e += ej * self.k[j * n + i];
                }
            }
            let scale = self.y[i].abs().max(self.y_new[i].abs()).max(thr);
            let r = scaled(e.abs(), scale);
            if r.is_nan() {
                return f64::NAN;
            }
            norm = norm.max(r);
        }
        norm
    }

    /// Moves to the accepted step end: `y = y_new`, stage 0 = stage 6.
    fn advance(&mut self) {
        std::mem::swap(&mut self.y, &mut self.y_new);
        let n = self.n;
        self.k.copy_within((DP5_STAGES - 1) * n..DP5_STAGES * n, 0);
    }
}

/// Shampine's interpolant at `t + s h`: `out = y + h Σ_i b_i(s) k_i`.
fn dp5_interpolate(s: f64, h: f64, y: &[f64], k: &[f64], out: &mut [f64]) {
    let n = y.len();
    let b = dp5_dense_weights(s);
    for i in 0..n {
        let mut acc = 0.0;
        for (j, &bj) in b.iter().enumerate() {
            if bj != 0.0 {
                acc += bj * k[j * n + i];
            }
        }
        out[i] = y[i] + h * acc;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::{FnSystem, RhsError};

    fn decay() -> impl OdeSystem {
        FnSystem::new(1, |_t, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = -y[0];
            Ok(())
        })
    }

    #[test]
    fn initial_step_follows_rh_estimate() {
        // y' = -100 y: rh = 100 / (0.8 rtol^(1/5)); with hmax = 0.1 the first
        // step is 1/rh (and is accepted or reduced, never larger).
        let sys = FnSystem::new(1, |_t, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = -100.0 * y[0];
            Ok(())
        });
        let sol = Ode45::new()
            .refine(1)
            .solve(&sys, &[0.0, 1.0], &[1.0])
            .unwrap();
        let h0 = 1.0 / (100.0 / (0.8 * 1e-3f64.powf(0.2)));
        assert!(
            sol.times[1] <= h0 * (1.0 + 1e-12),
            "first step {}",
            sol.times[1]
        );
        assert!(sol.times[1] >= 0.1 * h0);
    }

    #[test]
    fn step_growth_is_bounded_by_five() {
        let sys = FnSystem::new(
            1,
            |_t, _y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
                dy[0] = 1.0;
                Ok(())
            },
        );
        let sol = Ode45::new()
            .refine(1)
            .initial_step(1e-6)
            .max_step(f64::INFINITY)
            .solve(&sys, &[0.0, 1.0], &[0.0])
            .unwrap();
        for w in sol.times.windows(3) {
            let (h1, h2) = (w[1] - w[0], w[2] - w[1]);
            // The last step may be stretched by up to 1.1x on top.
            assert!(h2 <= 5.0 * 1.1 * h1 * (1.0 + 1e-12), "{h1} -> {h2}");
        }
        // y = t is integrated exactly.
        for (t, y) in sol.iter() {
            assert!((y[0] - t).abs() < 1e-14);
        }
    }

    #[test]
    fn fixed_step_counts_evaluations() {
        let sol = Ode45::new()
            .fixed_step(0.125)
            .solve(&decay(), &[0.0, 1.0], &[1.0])
            .unwrap();
        assert_eq!(sol.stats.steps, 8);
        assert_eq!(sol.stats.rhs_evals, 1 + 6 * 8);
        assert_eq!(sol.len(), 1 + 4 * 8);
    }

    #[test]
    fn zero_dimensional_system() {
        let sys = FnSystem::new(
            0,
            |_t, _y: &[f64], _dy: &mut [f64]| -> Result<(), RhsError> { Ok(()) },
        );
        let sol = Ode45::new().solve(&sys, &[0.0, 1.0], &[]).unwrap();
        assert_eq!(*sol.times.last().unwrap(), 1.0);
        assert!(sol.states.is_empty());
    }

    #[test]
    fn invalid_settings_are_named() {
        let cases: Vec<(Ode45, &str)> = vec![
            (Ode45::new().rtol(0.0), "rtol"),
            (Ode45::new().rtol(1e-16), "rtol"),
            (Ode45::new().rtol(f64::NAN), "rtol"),
            (Ode45::new().atol(-1.0), "atol"),
            (Ode45::new().atol(f64::INFINITY), "atol"),
            (Ode45::new().atol_vec(vec![1e-6, 1e-6]), "atol_vec"),
            (Ode45::new().atol_vec(vec![f64::NAN]), "atol_vec"),
            (Ode45::new().max_step(0.0), "max_step"),
            (Ode45::new().max_step(f64::NAN), "max_step"),
            (Ode45::new().initial_step(-1.0), "initial_step"),
            (Ode45::new().initial_step(f64::INFINITY), "initial_step"),
            (Ode45::new().fixed_step(0.0), "fixed_step"),
            (Ode45::new().refine(0), "refine"),
            (Ode45::new().max_steps(0), "max_steps"),
        ];
        for (solver, name) in cases {
            let err = solver.solve(&decay(), &[0.0, 1.0], &[1.0]).unwrap_err();
            match &err.error {
                IntegrationError::InvalidInput(msg) => assert!(msg.contains(name), "{name}: {msg}"),
                other => panic!("{name}: unexpected {other:?}"),
            }
            assert!(err.partial.is_empty());
        }
    }
}
