//! What every integration is given: the [`Integrator`], its [`Options`] and where
//! the solution is reported ([`Output`]). Each default is defined here, once.

use serde::{Deserialize, Serialize};

/// An integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// MATLAB-compatible Dormand–Prince 5(4) ([`super::Ode45`]).
    Ode45,
    /// Hairer's DOP853, Dormand–Prince 8(5,3) ([`super::Dop853`]).
    Dop853,
}

impl Integrator {
    /// Every method, in the order the documentation lists them.
    pub const ALL: [Integrator; 2] = [Integrator::Ode45, Integrator::Dop853];

    /// Name as written in case files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Ode45 => "ode45",
            Integrator::Dop853 => "dop853",
        }
    }

    /// Parses `ode45` / `dop853`.
    pub fn parse(s: &str) -> Option<Self> {
        Integrator::ALL.into_iter().find(|m| m.name() == s)
    }


    /// Smallest relative tolerance the method accepts: `100 eps` for ode45
    /// (MATLAB raises smaller ones to it), `10 eps` for DOP853 (Hairer requires
    /// `rtol > 10 uround`).
    pub fn min_rtol(self) -> f64 {
        match self {
            Integrator::Ode45 => 100.0 * f64::EPSILON,
            Integrator::Dop853 => 10.0 * f64::EPSILON,
        }
    }

    /// The options a run of this method starts from: MATLAB's for ode45
    /// ([`Options::default`]); for DOP853 the same with the tight tolerances of a
    /// reference solution, `rtol = 1e-10`, `atol = 1e-12`, and one output point
    /// per step.
    pub fn default_options(self) -> Options {
        match self {
            Integrator::Ode45 => Options::default(),
            Integrator::Dop853 => Options { rtol: 1e-10, atol: Tolerance::Scalar(1e-12), refine: 1, ..Options::default() },
        }
    }

    /// Checks a relative (`key = "rtol"`) or absolute tolerance for this
    /// method; `Err` says why it is refused.
    pub fn check_tolerance(self, key: &str, x: f64) -> Result<(), String> {
        if !(x.is_finite() && x > 0.0) {
            return Err(format!("must be a positive finite number, got {}", blade_core::Num(x)));
        }
        if key == "rtol" && x < self.min_rtol() {
            return Err(format!("must be at least {:e} for {}, got {x:e}", self.min_rtol(), self.name()));
        }
        Ok(())
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Integrator {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Integrator::parse(s.trim()).ok_or_else(|| format!("`{s}` is not a method; use `ode45` or `dop853`"))
    }
}

/// Absolute tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Tolerance {
    /// The same tolerance for every component (state units).
    Scalar(f64),
    /// One tolerance per component (state units).
    PerComponent(Vec<f64>),
}

/// Settings of an integration. [`Options::default`] gives MATLAB `ode45`'s:
///
/// | field | default | meaning |
/// | --- | --- | --- |
/// | `rtol` | `1e-3` | relative tolerance, at least [`Integrator::min_rtol`] |
/// | `atol` | `1e-6` | absolute tolerance (state units), scalar or per component |
/// | `max_step` | `None`: `0.1 \|tf - t0\|` for ode45, `\|tf - t0\|` for DOP853 | largest step (time units), capped at `\|tf - t0\|` |
/// | `initial_step` | `None`: automatic | first step tried (time units) |
/// | `refine` | `4` | output points per step with [`Output::Steps`] |
/// | `max_steps` | `10_000_000` | limit on step attempts (accepted + rejected) |
/// | `fixed_step` | `None` | constant steps without error control (order studies) |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// Relative tolerance (dimensionless).
    pub rtol: f64,
    /// Absolute tolerance (state units).
    pub atol: Tolerance,
    /// Largest step (time units, `> 0`, may be `+inf`).
    pub max_step: Option<f64>,
    /// First step tried (time units, finite and `> 0`).
    pub initial_step: Option<f64>,
    /// Output points per step with [`Output::Steps`] (`>= 1`; 1 = step ends only).
    pub refine: usize,
    /// Limit on step attempts, accepted plus rejected (`>= 1`).
    pub max_steps: usize,
    /// Constant step size without error control, if set.
    pub fixed_step: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options { rtol: 1e-3, atol: Tolerance::Scalar(1e-6), max_step: None, initial_step: None, refine: 4, max_steps: 10_000_000, fixed_step: None }
    }
}

impl Options {
    /// The scalar absolute tolerance, if it is one.
    pub fn atol_scalar(&self) -> Option<f64> {
        match self.atol {
            Tolerance::Scalar(a) => Some(a),
            Tolerance::PerComponent(_) => None,
        }
    }
}

/// Where the solution is reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Output<'a> {
    /// At `t0` and every accepted step (with `refine - 1` interpolated points
    /// inside each step), from `t0` to `tf`.
    Steps {
        /// Start time.
        t0: f64,
        /// End time.
        tf: f64,
    },
    /// Exactly at these times (at least two, strictly monotonic; the first is
    /// the start time), from the solver's continuous extension.
    Times(&'a [f64]),
}

impl<'a> Output<'a> {
    /// MATLAB's convention for `tspan`: two entries mean [`Output::Steps`] from
    /// the first to the second, more mean [`Output::Times`].
    pub fn from_tspan(tspan: &'a [f64]) -> Self {
        match tspan {
            [t0, tf] => Output::Steps { t0: *t0, tf: *tf },
            times => Output::Times(times),
        }
    }
}
