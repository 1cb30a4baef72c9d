//! Hairer's DOP853: Dormand–Prince 8(5,3) with step-size control and
//! seventh-order dense output.
//!
//! Follows the description in Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed. (Springer 1993), §II.4 and §II.10,
//! and the public Fortran code DOP853 by E. Hairer and G. Wanner.

use super::common::{Problem, Rhs, Sink, all_finite, fixed_step_count, scaled};
use super::solver::{Solver, Stepper};
use super::tableau::{
    DOP853_A, DOP853_C, DOP853_D, DOP853_E3, DOP853_E5, DOP853_STAGES, DOP853_STAGES_DENSE,
    dop853_dense_eval,
};
use super::{IntegrationError, Integrator, OdeSystem, Options, Stats};

/// Index of the FSAL stage (derivative at the accepted step end).
const FSAL: usize = DOP853_STAGES;

/// How far short of a switching function's crossing a cut step ends, and the longest Euler step
/// across one, as fractions of the attempt's step: small enough that the Euler step's error
/// `(gap h)^2 |x''|/2` is below rounding, large enough that no stage of the cut step, whose
/// states are only approximations, lands on the far side.
const CROSSING_GAP: f64 = 1e-9;

/// Hairer's DOP853 (Dormand–Prince 8(5,3)) with its controller.
///
/// Defaults ([`Integrator::default_options`] and Hairer's controller constants):
///
/// | setting | default | meaning |
/// | --- | --- | --- |
/// | [`rtol`](Solver::rtol) | `1e-10` | relative tolerance, at least `10 ε ≈ 2.2e-15` ([`Integrator::min_rtol`]) |
/// | [`atol`](Solver::atol) | `1e-12` | absolute tolerance (state units); or [`atol_vec`](Solver::atol_vec) per component |
/// | [`max_step`](Solver::max_step) | `\|tf - t0\|` | largest step (time units) |
/// | [`initial_step`](Solver::initial_step) | Hairer's `hinit` guess | first step tried (time units) |
/// | [`refine`](Solver::refine) | `1` | output points per step when `tspan = [t0, tf]` |
/// | [`max_steps`](Solver::max_steps) | `10_000_000` | limit on step attempts (accepted + rejected) |
/// | [`safety`](Solver::safety) | `0.9` | safety factor of the step-size controller |
/// | [`fac1`](Solver::fac1), [`fac2`](Solver::fac2) | `0.333`, `6.0` | bounds `fac1 <= h_new / h <= fac2` |
/// | [`beta`](Solver::beta) | `0.0` | Lund stabilisation exponent (0 = plain controller) |
/// | [`fixed_step`](Solver::fixed_step) | off | constant steps without error control (for order studies) |
///
/// Reference solutions usually want tight tolerances, e.g.
/// `Dop853::new().rtol(1e-12).atol(1e-14)`.
///
/// Error estimate (with `sk_i = atol_i + rtol max(|y_i|, |y_new,i|)` and
/// the 5th and 3rd order estimates `e5 = Σ E5_j k_j`, `e3 = Σ E3_j k_j`):
/// `err = |h| Σ(e5/sk)² / sqrt(n (Σ(e5/sk)² + 0.01 Σ(e3/sk)²))`; a step is
/// accepted if `err <= 1`. The new step is `h / fac` with
/// `fac = clamp(err^(1/8 - 0.2 β) / err_old^β / safety, 1/fac2, 1/fac1)`;
/// after a rejection `h` is not increased. A step smaller than
/// `10 ε |t|` ends with [`IntegrationError::StepSizeUnderflow`]. A trial
/// step with a non-finite value counts as rejected with `err = ∞`.
///
/// Cost: 11 evaluations per attempt, +1 per accepted step (the derivative at
/// its end, reused by the next step), +3 for an accepted step that needs
/// interpolated output, and 2 at the start (one for `hinit`).
///
/// Output: as [`Ode45`](super::Ode45) — with `tspan = [t0, tf]`, `t0` and
/// every accepted step (with `refine - 1` interpolated points inside each);
/// with more entries, exactly the times of `tspan`, from the dense output.
/// Hairer's stiffness detection is not implemented.
pub type Dop853 = Solver<Dop853Method>;

/// Hairer's controller constants of [`Dop853`] (its configuration beyond the [`Options`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Dop853Method {
    safety: f64,
    fac1: f64,
    fac2: f64,
    beta: f64,
}

impl Default for Dop853Method {
    /// Hairer's constants: safety 0.9, `fac1` 0.333, `fac2` 6, `beta` 0.
    fn default() -> Self {
        Dop853Method { safety: 0.9, fac1: 0.333, fac2: 6.0, beta: 0.0 }
    }
}

impl Solver<Dop853Method> {
    /// Safety factor of the step-size controller, in `(1e-4, 1)`. Default 0.9.
    pub fn safety(mut self, safety: f64) -> Self {
        self.method.safety = safety;
        self
    }

    /// Lower bound of `h_new / h`, in `(0, 1]`. Default 0.333.
    pub fn fac1(mut self, fac1: f64) -> Self {
        self.method.fac1 = fac1;
        self
    }

    /// Upper bound of `h_new / h`, `>= 1`. Default 6.0.
    pub fn fac2(mut self, fac2: f64) -> Self {
        self.method.fac2 = fac2;
        self
    }

    /// Lund stabilisation exponent `β` in `[0, 0.2]` (Hairer suggests 0.04
    /// for a smoother step sequence). Default 0.
    pub fn beta(mut self, beta: f64) -> Self {
        self.method.beta = beta;
        self
    }
}

impl Stepper for Dop853Method {
    const INTEGRATOR: Integrator = Integrator::Dop853;

    fn check(&self) -> Result<(), IntegrationError> {
        let bad = |name: &str, v: f64, range: &str| {
            Err(IntegrationError::InvalidInput(format!(
                "{name} = {} must be in {range}",
                blade_core::Num(v)
            )))
        };
        if !(self.safety > 1e-4 && self.safety < 1.0) {
            return bad("safety", self.safety, "(1e-4, 1)");
        }
        if !(self.fac1 > 0.0 && self.fac1 <= 1.0) {
            return bad("fac1", self.fac1, "(0, 1]");
        }
        if !(self.fac2 >= 1.0 && self.fac2.is_finite()) {
            return bad("fac2", self.fac2, "[1, ∞)");
        }
        if !(0.0..=0.2).contains(&self.beta) {
            return bad("beta", self.beta, "[0, 0.2]");
        }
        Ok(())
    }

    /// The integration loop (adaptive, or fixed steps); output goes to `sink`.
    fn integrate<S: OdeSystem + ?Sized>(
        &self,
        opts: &Options,
        p: &Problem,
        rhs: &mut Rhs<'_, S>,
        x0: &[f64],
        sink: &mut Sink<'_>,
        stats: &mut Stats,
    ) -> Result<(), IntegrationError> {
        let n = x0.len();
        let (tf, posneg) = (p.tf, p.dir);
        let span = (p.tf - p.t0).abs();
        let hmax = opts.max_step.map_or(span, |m| m.min(span));
        let mut w = Work::new(n);
        w.y.copy_from_slice(x0);

        let mut t = p.t0;
        rhs.eval(t, &w.y, &mut w.k[..n])?;
        if !all_finite(w.stage(0)) {
            return Err(IntegrationError::NonFiniteState {
                t,
                state: w.y.clone(),
            });
        }

        let fixed = opts.fixed_step.map(|h| {
            let steps = fixed_step_count(span, h);
            (steps, (p.tf - p.t0) / steps as f64)
        });
        let mut h = match (fixed, opts.initial_step) {
            (Some((_, h)), _) => h,
            (None, Some(h0)) => posneg * h0.min(hmax),
            (None, None) => posneg * w.hinit(rhs, t, posneg, hmax, opts.rtol, &p.atol)?,
        };

        // Switching functions (adaptive steps only): their values at `t`, and the step the
        // controller chose before a step was cut at a crossing, to resume with after it.
        let mut sw = Crossings::new(if fixed.is_some() { 0 } else { rhs.switching_count() }, n);
        if sw.count > 0 {
            rhs.switching(t, &w.y, &mut sw.start)?;
        }
        let mut resume: Option<f64> = None;
        let mut cut = false;

        let expo1 = 1.0 / 8.0 - self.beta * 0.2;
        let (facc1, facc2) = (1.0 / self.fac1, 1.0 / self.fac2);
        let mut facold = 1e-4f64;
        let mut reject = false;
        let mut nonfinite_at: Option<f64> = None;
        let mut attempts = 0usize;
        loop {
            rhs.check_cancel(t)?;
            if attempts >= opts.max_steps {
                return Err(IntegrationError::MaxStepsReached { t, steps: attempts });
            }
            if fixed.is_none() && (0.1 * h.abs() <= t.abs() * f64::EPSILON || h == 0.0) {
                return Err(match nonfinite_at {
                    None => IntegrationError::StepSizeUnderflow { t, h },
                    Some(t_bad) => IntegrationError::NonFiniteState {
                        t: t_bad,
                        state: w.y_new.clone(),
                    },
                });
            }
            let mut last = false;
            let t_new;
            match fixed {
                Some((steps, h_nominal)) => {
                    let i = stats.steps + 1;
                    last = i == steps;
                    t_new = if last {
                        tf
                    } else {
                        p.t0 + i as f64 * h_nominal
                    };
                    h = t_new - t;
                }
                None => {
                    // A step cut at a crossing ends there unless that is (to rounding) `tf`.
                    let reach = if cut { 1.0 } else { 1.01 };
                    if (t + reach * h - tf) * posneg >= 0.0 {
                        h = tf - t;
                        last = true;
                    }
                    t_new = if last { tf } else { t + h };
                }
            }
            let this_cut = std::mem::take(&mut cut);
            attempts += 1;

            w.step(rhs, t, h)?;
            let mut err = if fixed.is_some() {
                0.0
            } else {
                w.error(h, opts.rtol, &p.atol)
            };
            let finite = err.is_finite() && all_finite(&w.y_new);
            nonfinite_at = (!finite).then_some(t_new);
            if !finite {
                if fixed.is_some() {
                    return Err(IntegrationError::NonFiniteState {
                        t: t_new,
                        state: w.y_new.clone(),
                    });
                }
                err = f64::INFINITY;
            }

            // A switching function that changes sign inside the attempt: the step is cut to end
            // just short of the first crossing, found on the attempt's dense output, so that no
            // stage sees the far side; the next attempt, which starts within `gap` of the
            // crossing, crosses it by an explicit Euler step of that length (exact to
            // `O(gap^2)`), tells the system ([`OdeSystem::cross`]), and goes on from the far
            // side's derivative.
            let mut fsal_done = false;
            let mut dense_done = false;
            if sw.count > 0 && finite {
                rhs.switching(t_new, &w.y_new, &mut sw.end)?;
                if sw.crosses() {
                    rhs.eval(t_new, &w.y_new, &mut w.k[FSAL * n..(FSAL + 1) * n])?;
                    fsal_done = true;
                    if all_finite(w.stage(FSAL)) {
                        w.prepare_dense(rhs, t, h)?;
                        dense_done = true;
                        let tol = 64.0 * f64::EPSILON * (t.abs() + h.abs());
                        let gap = CROSSING_GAP * h.abs() + 2.0 * tol;
                        let (near, far) = sw.locate(rhs, t, h, tol, &w.cont, &mut w.y_stage)?;
                        if near * h.abs() <= gap {
                            let dt = far * h + posneg * tol;
                            if ((t + dt) - tf) * posneg < 0.0 {
                                for i in 0..n {
                                    w.y[i] += dt * w.k[i];
                                }
                                t += dt;
                                // The derivative on the near side, then on the far side.
                                sw.before.copy_from_slice(&w.k[..n]);
                                rhs.eval(t, &w.y, &mut w.k[..n])?;
                                rhs.switching(t, &w.y, &mut sw.end)?;
                                let mut changed = false;
                                for k in 0..sw.count {
                                    if side(sw.start[k]) != side(sw.end[k]) {
                                        changed |= rhs.cross(t, &mut w.y, k, &sw.before, &w.k[..n])?;
                                    }
                                }
                                if changed {
                                    rhs.eval(t, &w.y, &mut w.k[..n])?;
                                }
                                std::mem::swap(&mut sw.start, &mut sw.end);
                                stats.switches += 1;
                                continue;
                            }
                        } else {
                            stats.rejected += 1;
                            resume.get_or_insert(h);
                            h = near * h - posneg * 0.5 * CROSSING_GAP * h.abs();
                            cut = true;
                            continue;
                        }
                    }
                }
            }

            let fac11 = err.powf(expo1);
            let fac = (fac11 / facold.powf(self.beta) / self.safety)
                .min(facc1)
                .max(facc2);
            let mut h_new = h / fac;

            if err <= 1.0 {
                facold = err.max(1e-4);
                if !fsal_done {
                    rhs.eval(t_new, &w.y_new, &mut w.k[FSAL * n..(FSAL + 1) * n])?;
                }
                if !all_finite(w.stage(FSAL)) {
                    return Err(IntegrationError::NonFiniteState {
                        t: t_new,
                        state: w.y_new.clone(),
                    });
                }
                stats.steps += 1;
                if sw.count > 0 {
                    std::mem::swap(&mut sw.start, &mut sw.end);
                }
                if !dense_done && sink.wants_interior(t_new) {
                    w.prepare_dense(rhs, t, h)?;
                }
                let cont = &w.cont;
                sink.record_step(t, h, t_new, &w.y_new, attempts, |s, out| {
                    dop853_interpolate(s, cont, out)
                })?;
                if last {
                    return Ok(());
                }
                // Past a crossing, at least the step the controller chose before the cut.
                if let (true, Some(before)) = (this_cut, resume.take()) {
                    h_new = posneg * h_new.abs().max(before.abs());
                }
                if h_new.abs() > hmax {
                    h_new = posneg * hmax;
                }
                if reject {
                    h_new = posneg * h_new.abs().min(h.abs());
                }
                reject = false;
                t = t_new;
                w.advance();
            } else {
                h_new = h / facc1.min(fac11 / self.safety);
                reject = true;
                stats.rejected += 1;
            }
            h = h_new;
        }
    }
}


/// The switching functions of one integration ([`OdeSystem::switching`]): their values at the
/// step's start and at the attempt's end, and the bracket of the root search.
struct Crossings {
    count: usize,
    /// At the start of the step.
    start: Vec<f64>,
    /// At the end of the attempt.
    end: Vec<f64>,
    /// The bracket's near end (no crossing since the start) and far end, and a trial point.
    near: Vec<f64>,
    far: Vec<f64>,
    trial: Vec<f64>,
    /// The right side just before a crossing.
    before: Vec<f64>,
}

/// The side of a switching function: `g > 0` against `g <= 0`.
fn side(g: f64) -> bool {
    g > 0.0
}

impl Crossings {
    fn new(count: usize, dim: usize) -> Self {
        let v = || vec![0.0; count];
        Self { count, start: v(), end: v(), near: v(), far: v(), trial: v(), before: vec![0.0; if count > 0 { dim } else { 0 }] }
    }

    /// Whether a function changes side between the start and the attempt's end.
    fn crosses(&self) -> bool {
        self.start.iter().zip(&self.end).any(|(&a, &b)| side(a) != side(b))
    }

    /// Where in the attempt `t -> t + h` (as fractions of `h`) its first crossing is: by the
    /// Illinois variant of regula falsi on the dense output (`cont`), the earliest of the
    /// crossing functions' secant estimates each iteration, until the bracket is narrower than
    /// `tol` (time units): the bracket `(near, far)`, no function changed side at `near`, one
    /// has at `far`.
    fn locate<S: OdeSystem + ?Sized>(&mut self, rhs: &mut Rhs<'_, S>, t: f64, h: f64, tol: f64, cont: &[f64], scratch: &mut [f64]) -> Result<(f64, f64), IntegrationError> {
        let (mut a, mut b) = (0.0f64, 1.0f64);
        self.near.copy_from_slice(&self.start);
        self.far.copy_from_slice(&self.end);
        // Illinois: the weight of the end kept twice in a row is halved in the secant.
        let (mut w_near, mut w_far) = (1.0f64, 1.0f64);
        let mut kept_near = 0u32;
        let mut kept_far = 0u32;
        for _ in 0..200 {
            if (b - a) * h.abs() <= tol {
                break;
            }
            let mut s = b;
            for (&ga, &gb) in self.near.iter().zip(&self.far) {
                if side(ga) != side(gb) {
                    let (ga, gb) = (w_near * ga, w_far * gb);
                    let est = a + (b - a) * ga / (ga - gb);
                    if est.is_finite() {
                        s = s.min(est);
                    }
                }
            }
            // Inside the bracket, and not within rounding of either end.
            let margin = 0.25 * tol / h.abs();
            if !(s > a + margin && s < b - margin) {
                s = 0.5 * (a + b);
            }
            dop853_interpolate(s, cont, scratch);
            rhs.switching(t + s * h, scratch, &mut self.trial)?;
            let crossed = self.near.iter().zip(&self.trial).any(|(&ga, &gs)| side(ga) != side(gs));
            if crossed {
                b = s;
                std::mem::swap(&mut self.far, &mut self.trial);
                kept_near += 1;
                kept_far = 0;
                w_far = 1.0;
                if kept_near >= 2 {
                    w_near *= 0.5;
                }
            } else {
                a = s;
                std::mem::swap(&mut self.near, &mut self.trial);
                kept_far += 1;
                kept_near = 0;
                w_near = 1.0;
                if kept_far >= 2 {
                    w_far *= 0.5;
                }
            }
        }
        Ok((a, b))
    }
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
    /// Stage derivatives, flat: stage `i` is `k[i n .. (i+1) n]`, 16 stages.
    k: Vec<f64>,
    /// Dense-output coefficients `r1..r8`, interleaved: component `i` is
    /// `cont[8 i .. 8 i + 8]`.
    cont: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Self {
        Self {
            n,
            y: vec![0.0; n],
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            k: vec![0.0; DOP853_STAGES_DENSE * n],
            cont: vec![0.0; 8 * n],
        }
    }

    fn stage(&self, s: usize) -> &[f64] {
        &self.k[s * self.n..(s + 1) * self.n]
    }

    /// Writes `y + h Σ_{j<s} a_sj k_j` into `y_stage` (or into `y_new` for
    /// the FSAL row `s = 12`) and evaluates stage `s` there, unless `s` is
    /// the FSAL stage, which is evaluated only once the step is accepted.
    fn stage_eval<S: OdeSystem + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, S>,
        t: f64,
        h: f64,
        s: usize,
    ) -> Result<(), IntegrationError> {
        let n = self.n;
        let (done, rest) = self.k.split_at_mut(s * n);
        let target = if s == FSAL {
            &mut self.y_new
        } else {
            &mut self.y_stage
        };
        let row = &DOP853_A[s][..s];
        for i in 0..n {
            let mut acc = 0.0;
            for (j, &a) in row.iter().enumerate() {
                if a != 0.0 {
                    acc += a * done[j * n + i];
                }
            }
            target[i] = self.y[i] + h * acc;
        }
        if s == FSAL {
            return Ok(());
        }
        rhs.eval(t + DOP853_C[s] * h, target, &mut rest[..n])
    }

    /// Stages 1..=11 of a step of size `h` from `(t, y)` and the trial state
    /// `y_new`; stage 0 must hold `f(t, y)`.
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, S>,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrationError> {
        for s in 1..=FSAL {
            self.stage_eval(rhs, t, h, s)?;
        }
        Ok(())
    }

    /// Hairer's combined error measure (accept if `<= 1`).
    fn error(&self, h: f64, rtol: f64, atol: &[f64]) -> f64 {
        let n = self.n;
        let (mut err5, mut err3) = (0.0f64, 0.0f64);
        for (i, &atol_i) in atol.iter().enumerate().take(n) {
            let (mut e5, mut e3) = (0.0, 0.0);
            for j in 0..DOP853_STAGES {
                let kj = self.k[j * n + i];
                e5 += DOP853_E5[j] * kj;
                e3 += DOP853_E3[j] * kj;
            }
            let sk = atol_i + rtol * self.y[i].abs().max(self.y_new[i].abs());
            err5 += scaled(e5, sk).powi(2);
            err3 += scaled(e3, sk).powi(2);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * err5 * (1.0 / (n.max(1) as f64 * deno)).sqrt()
    }

    /// Hairer's initial step guess (`hinit`, order 8); one evaluation.
    /// Returns `|h|`.
    fn hinit<S: OdeSystem + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, S>,
        t: f64,
        posneg: f64,
        hmax: f64,
        rtol: f64,
        atol: &[f64],
    ) -> Result<f64, IntegrationError> {
        let n = self.n;
        let (mut dnf, mut dny) = (0.0f64, 0.0f64);
        for ((&a, &y), &f0) in atol.iter().zip(&self.y).zip(&self.k[..n]) {
            let sk = a + rtol * y.abs();
            dnf += scaled(f0, sk).powi(2);
            dny += scaled(y, sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(hmax);
        let hs = posneg * h;
        for i in 0..n {
            self.y_stage[i] = self.y[i] + hs * self.k[i];
        }
        let (k0, rest) = self.k.split_at_mut(n);
        let f1 = &mut rest[..n];
        rhs.eval(t + hs, &self.y_stage, f1)?;
        let mut der2 = 0.0f64;
        for (((&a, &y), &f1i), &f0i) in atol.iter().zip(&self.y).zip(f1.iter()).zip(k0.iter()) {
            let sk = a + rtol * y.abs();
            der2 += scaled(f1i - f0i, sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        if !der2.is_finite() {
            return Ok((h * 1e-3).min(hmax));
        }
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            1e-6f64.max(h * 1e-3)
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        Ok((100.0 * h).min(h1).min(hmax))
    }

    /// Dense-output coefficients of the accepted step `t -> t + h` (needs
    /// the FSAL stage); evaluates the three extra stages 13–15.
    fn prepare_dense<S: OdeSystem + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, S>,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrationError> {
        for s in FSAL + 1..DOP853_STAGES_DENSE {
            self.stage_eval(rhs, t, h, s)?;
        }
        let n = self.n;
        for i in 0..n {
            let ydiff = self.y_new[i] - self.y[i];
            let bspl = h * self.k[i] - ydiff;
            let c = &mut self.cont[8 * i..8 * i + 8];
            c[0] = self.y[i];
            c[1] = ydiff;
            c[2] = bspl;
            c[3] = ydiff - h * self.k[FSAL * n + i] - bspl;
            for (m, d) in DOP853_D.iter().enumerate() {
                let mut acc = 0.0;
                for (j, &dj) in d.iter().enumerate() {
                    if dj != 0.0 {
                        acc += dj * self.k[j * n + i];
                    }
                }
                c[4 + m] = h * acc;
            }
        }
        Ok(())
    }

    /// Moves to the accepted step end: `y = y_new`, stage 0 = FSAL stage.
    fn advance(&mut self) {
        std::mem::swap(&mut self.y, &mut self.y_new);
        let n = self.n;
        self.k.copy_within(FSAL * n..(FSAL + 1) * n, 0);
    }
}

/// Seventh-order dense output at the fraction `s` of the step.
fn dop853_interpolate(s: f64, cont: &[f64], out: &mut [f64]) {
    for (o, c) in out.iter_mut().zip(cont.chunks_exact(8)) {
        let r = [c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]];
        *o = dop853_dense_eval(s, r);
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
    fn evaluation_count_matches_cost_model() {
        // Step mode with refine 1: no dense stages, so
        // rhs_evals = 2 + 12 accepted + 11 rejected.
        let sol = Dop853::new()
            .rtol(1e-10)
            .atol(1e-12)
            .solve(&decay(), &[0.0, 3.0], &[1.0])
            .unwrap();
        let s = sol.stats;
        assert_eq!(s.rhs_evals, 2 + 12 * s.steps + 11 * s.rejected);
        assert_eq!(sol.len(), 1 + s.steps);
        // With refine 2 every step needs the 3 dense stages.
        let sol = Dop853::new()
            .rtol(1e-10)
            .atol(1e-12)
            .refine(2)
            .solve(&decay(), &[0.0, 3.0], &[1.0])
            .unwrap();
        let s2 = sol.stats;
        assert_eq!(
            s2,
            Stats {
                rhs_evals: s.rhs_evals + 3 * s.steps,
                ..s
            }
        );
        assert_eq!(sol.len(), 1 + 2 * s.steps);
    }

    /// `x'' = -sgn(x)` from `x = 1` at rest: parabolas joined where `x` changes sign (a jump of
    /// the acceleration), period `4 sqrt 2`, `x = 0` at `sqrt 2` and `3 sqrt 2` with `|x'| = sqrt 2`.
    fn bang_bang(switching: bool) -> impl OdeSystem {
        let f = FnSystem::new(2, |_t, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = y[1];
            dy[1] = -y[0].signum() * f64::from(u8::from(y[0] != 0.0));
            Ok(())
        });
        crate::ode::Switched::new(f, usize::from(switching), |_t, y: &[f64], g: &mut [f64]| {
            g[0] = y[0];
            Ok(())
        })
    }

    #[test]
    fn steps_end_at_the_crossings_of_the_switching_functions() {
        let period = 4.0 * std::f64::consts::SQRT_2;
        let tspan: Vec<f64> = (0..=8).map(|k| period * k as f64 / 8.0).collect();
        let solve = |switching: bool| Dop853::new().rtol(1e-12).atol(1e-14).solve(&bang_bang(switching), &tspan, &[1.0, 0.0]).unwrap();
        // The exact solution at the output times: eighths of the period.
        let exact = |t: f64| -> [f64; 2] {
            let r = std::f64::consts::SQRT_2;
            let tau = t.rem_euclid(period);
            if tau <= r {
                [1.0 - tau * tau / 2.0, -tau]
            } else if tau <= 3.0 * r {
                let s = tau - 2.0 * r;
                [-1.0 + s * s / 2.0, s]
            } else {
                let s = tau - 4.0 * r;
                [1.0 - s * s / 2.0, -s]
            }
        };
        let worst = |sol: &crate::ode::Solution| sol.iter().map(|(t, y)| {
            let e = exact(t);
            (y[0] - e[0]).abs().max((y[1] - e[1]).abs())
        }).fold(0.0f64, f64::max);
        let with = solve(true);
        let without = solve(false);
        println!("with switching: {} (error {:e}); without: {} (error {:e})", with.stats, worst(&with), without.stats, worst(&without));
        // Both crossings found, each costing the attempt that stepped across.
        assert_eq!(with.stats.switches, 2, "{}", with.stats);
        assert!(worst(&with) < 1e-12, "error {:e} with switching", worst(&with));
        // Without, the error control forces its way through each jump by many rejected attempts
        // and ends less accurate.
        assert!(without.stats.rejected > 5 * with.stats.rejected.max(1), "{} against {}", without.stats, with.stats);
        assert!(worst(&without) > 10.0 * worst(&with), "{:e} against {:e}", worst(&without), worst(&with));
        // Backwards from the end of the period, the same crossings and the start again.
        let back = Dop853::new().rtol(1e-12).atol(1e-14).solve(&bang_bang(true), &[period, 0.0], &[1.0, 0.0]).unwrap();
        assert_eq!(back.stats.switches, 2);
        let y0 = back.last_state().unwrap();
        assert!((y0[0] - 1.0).abs() < 1e-12 && y0[1].abs() < 1e-12, "{y0:?}");
    }

    #[test]
    fn a_kink_in_time_is_stepped_to() {
        // y' = |cos t|: kinks at pi/2 and 3 pi/2, y(2 pi) = 4.
        let f = FnSystem::new(1, |t: f64, _y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = t.cos().abs();
            Ok(())
        });
        let sys = crate::ode::Switched::new(f, 1, |t: f64, _y: &[f64], g: &mut [f64]| {
            g[0] = t.cos();
            Ok(())
        });
        let tau = 2.0 * std::f64::consts::PI;
        let sol = Dop853::new().rtol(1e-13).atol(1e-14).solve(&sys, &[0.0, tau], &[0.0]).unwrap();
        assert_eq!(sol.stats.switches, 2);
        assert!((sol.last_state().unwrap()[0] - 4.0).abs() < 1e-13, "{}", sol.last_state().unwrap()[0]);
        let plain = Dop853::new().rtol(1e-13).atol(1e-14).solve(&f_abs_cos(), &[0.0, tau], &[0.0]).unwrap();
        assert!(plain.stats.rejected > sol.stats.rejected, "{} against {}", plain.stats, sol.stats);
    }

    fn f_abs_cos() -> impl OdeSystem {
        FnSystem::new(1, |t: f64, _y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = t.cos().abs();
            Ok(())
        })
    }

    #[test]
    fn fixed_step_counts_evaluations() {
        let sol = Dop853::new()
            .fixed_step(0.25)
            .solve(&decay(), &[0.0, 1.0], &[1.0])
            .unwrap();
        assert_eq!(sol.stats.steps, 4);
        assert_eq!(sol.stats.rejected, 0);
        assert_eq!(sol.stats.rhs_evals, 1 + 12 * 4);
        assert_eq!(sol.times, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn zero_dimensional_system() {
        let sys = FnSystem::new(
            0,
            |_t, _y: &[f64], _dy: &mut [f64]| -> Result<(), RhsError> { Ok(()) },
        );
        let sol = Dop853::new().solve(&sys, &[0.0, 1.0, 2.0], &[]).unwrap();
        assert_eq!(sol.times, vec![0.0, 1.0, 2.0]);
    }

    #[test]
    fn invalid_controller_settings_are_named() {
        let cases: Vec<(Dop853, &str)> = vec![
            (Dop853::new().rtol(1e-17), "rtol"),
            (Dop853::new().atol(-1e-3), "atol"),
            (Dop853::new().safety(1.5), "safety"),
            (Dop853::new().fac1(0.0), "fac1"),
            (Dop853::new().fac2(0.5), "fac2"),
            (Dop853::new().beta(0.3), "beta"),
            (Dop853::new().beta(f64::NAN), "beta"),
            (Dop853::new().refine(0), "refine"),
            (Dop853::new().initial_step(0.0), "initial_step"),
        ];
        for (solver, name) in cases {
            let err = solver.solve(&decay(), &[0.0, 1.0], &[1.0]).unwrap_err();
            match &err.error {
                IntegrationError::InvalidInput(msg) => assert!(msg.contains(name), "{name}: {msg}"),
                other => panic!("{name}: unexpected {other:?}"),
            }
        }
    }
}
