//! Independent verification of the generated blade models.
//!
//! # Method
//!
//! Nothing here uses the computer-algebra system, the emitter or the TOML parser.
//! The only inputs are the paper ("Free vibration analysis for non-straight
//! helicopter blades", eqs 1-24 for Lag-Flap, 55-66 for Flap-Flap, 37-45 for the
//! energies and the dissipation function) and plain floating-point arithmetic:
//!
//! 1. The point-mass positions are written out by hand below ([`positions`]),
//!    term for term as in the paper / the TOML descriptions, as functions generic
//!    over a `num_dual::DualNum` scalar. Hub `r1 = (a sin Ωt, -a cos Ωt, 0)`,
//!    `seg1 = r1 + r2`, `seg2 = r1 + r2h + r3`; masses `M_hub`, `M_seg1`,
//!    `M_seg2` at those points.
//! 2. Velocities come from forward-mode automatic differentiation along the
//!    trajectory `t -> (t + τ, q + q' τ)`: every input is seeded as a dual number
//!    `Dual(t, 1)`, `Dual(q_i, q'_i)` and the dual part of the position is
//!    `∂r/∂t + Σ ∂r/∂q_i q'_i`, the inertial velocity ([`velocities`]).
//! 3. `T = Σ ½ m |v|²`, `V = Σ m g z + ½ kz ζ² + ½ kb β²` (gravity along -z),
//!    `L = T - V`, `D = ½ cz ζ'² + ½ cb β'²`.
//! 4. Lagrange's equations are evaluated numerically from the exact gradient and
//!    Hessian of `L(t, q, q')` with respect to all five arguments
//!    `x = (t, ζ, β, ζ', β')`, obtained with second-order dual numbers
//!    (`num_dual::hessian`, `Dual2Vec`):
//!    `M_ij = ∂²L/∂q'_i∂q'_j` (`= ∂²T/∂q'_i∂q'_j`, `V` does not depend on `q'`),
//!    `F_i = ∂L/∂q_i - Σ_j ∂²L/(∂q'_i∂q_j) q'_j - ∂²L/(∂q'_i∂t) - ∂D/∂q'_i`,
//!    so that `M q'' = F + Q` is `d/dt ∂L/∂q' - ∂L/∂q + ∂D/∂q' = Q`.
//! 5. The Jacobians `∂F/∂q`, `∂F/∂q'` are obtained by a further, outer level of
//!    forward-mode AD (`num_dual::jacobian`, `DualVec`) through the whole of step
//!    4, i.e. third derivatives of `L`, again exact up to rounding.
//! 6. Energies: `T`, `V` directly, Jacobi integral `h = Σ q'_i ∂L/∂q'_i - L`
//!    from the AD gradient.
//!
//! Because the reference shares no code, no expression tree and no
//! simplification with the generated files (only the physical description), an
//! agreement to rounding level is strong evidence that the derivation *and* the
//! emission are right, while a disagreement points at one of them (or at the
//! description). All derivatives are exact (no step sizes), so tolerances only
//! have to cover floating-point rounding.
//!
//! # Error measure
//!
//! For a matrix or vector `A` (generated) against `R` (reference) the error is
//! the max-norm relative error `max_k |A_k - R_k| / max_k |R_k|`, i.e. relative
//! to the largest-magnitude entry of the reference (absolute if `R = 0`). The
//! energies are compared as the 3-vector `(T, V, h)` in the same norm (a single
//! energy scale; `V` alone may cancel to ~0). Each test prints the largest error
//! it observed (`cargo test ... -- --nocapture`).
//!
//! The reference evaluates the paper's positions literally, e.g.
//! `sin(Ωt + ζ0 + ζ - γ)` with `Ωt` up to 1.5e4 rad, so it carries its own
//! rounding of up to ~1e-11 relative (see `steady_rotation_...`); the 1e-10
//! tolerance covers that with margin and nothing else.
//!
//! # Randomness
//!
//! A fixed-seed xorshift64* generator; every test is deterministic. Parameters:
//! lengths, masses, `g`, stiffnesses and damper coefficients are the defaults
//! times a factor in `[0.5, 2]`; `Omega ∈ [0, 150]`, `gamma ∈ [-π/4, π/4]`,
//! `zeta_0, beta_0 ∈ [-0.3, 0.3]`; states `q ∈ [-0.5, 0.5]`, `q' ∈ [-5, 5]`,
//! `t ∈ [0, 100]`.

#![allow(non_snake_case)]

use blade_models::{flap_flap, lag_flap};
use blade_models::{Energies, Model, ModelError, find};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use num_dual::{Dual, DualNum, DualVec, gradient, hessian, jacobian};

/// Random cases per comparison.
const CASES: usize = 300;
/// Tolerance of the generated-vs-AD comparisons (max-norm relative error).
const TOL: f64 = 1e-10;

// ---------------------------------------------------------------------------
// Parameters and random numbers
// ---------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PaperModel {
    LagFlap,
    FlapFlap,
}

impl PaperModel {
    const ALL: [PaperModel; 2] = [PaperModel::LagFlap, PaperModel::FlapFlap];

    fn name(self) -> &'static str {
        match self {
            PaperModel::LagFlap => "lag_flap",
            PaperModel::FlapFlap => "flap_flap",
        }
    }
}

/// Parameter set shared by both models (same names as the generated `Params`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct P {
    a: f64,
    b: f64,
    B: f64,
    c: f64,
    g: f64,
    M_hub: f64,
    M_seg1: f64,
    M_seg2: f64,
    Omega: f64,
    kz: f64,
    kb: f64,
    cz: f64,
    cb: f64,
    gamma: f64,
    zeta_0: f64,
    beta_0: f64,
}

/// The paper's Appendix A values (as in both TOML descriptions), typed by hand.
const PAPER_DEFAULTS: P = P {
    a: 0.381,
    b: 7.162,
    B: 7.362,
    c: 1.367,
    g: 9.81,
    M_hub: 36.26,
    M_seg1: 31.88,
    M_seg2: 6.08,
    Omega: 109.22,
    kz: 30659.0,
    kb: 6691.0,
    cz: 500.0,
    cb: 500.0,
    gamma: 0.0,
    zeta_0: 0.0,
    beta_0: 0.0,
};

macro_rules! convert_params {
    ($ty:path, $p:expr) => {{
        let p = $p;
        $ty {
            a: p.a,
            b: p.b,
            B: p.B,
            c: p.c,
            g: p.g,
            M_hub: p.M_hub,
            M_seg1: p.M_seg1,
            M_seg2: p.M_seg2,
            Omega: p.Omega,
            kz: p.kz,
            kb: p.kb,
            cz: p.cz,
            cb: p.cb,
            gamma: p.gamma,
            zeta_0: p.zeta_0,
            beta_0: p.beta_0,
        }
    }};
}

impl P {
    fn lf(&self) -> lag_flap::Params {
        convert_params!(lag_flap::Params, self)
    }

    fn ff(&self) -> flap_flap::Params {
        convert_params!(flap_flap::Params, self)
    }

    /// `(name, value)` pairs, for setting the parameters through the `Model` trait.
    fn named(&self) -> [(&'static str, f64); 16] {
        [
            ("a", self.a),
            ("b", self.b),
            ("B", self.B),
            ("c", self.c),
            ("g", self.g),
            ("M_hub", self.M_hub),
            ("M_seg1", self.M_seg1),
            ("M_seg2", self.M_seg2),
            ("Omega", self.Omega),
            ("kz", self.kz),
            ("kb", self.kb),
            ("cz", self.cz),
            ("cb", self.cb),
            ("gamma", self.gamma),
            ("zeta_0", self.zeta_0),
            ("beta_0", self.beta_0),
        ]
    }
}

/// xorshift64* with a fixed seed.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    fn scale(&mut self, x: f64) -> f64 {
        x * self.uniform(0.5, 2.0)
    }

    fn params(&mut self) -> P {
        let d = PAPER_DEFAULTS;
        P {
            a: self.scale(d.a),
            b: self.scale(d.b),
            B: self.scale(d.B),
            c: self.scale(d.c),
            g: self.scale(d.g),
            M_hub: self.scale(d.M_hub),
            M_seg1: self.scale(d.M_seg1),
            M_seg2: self.scale(d.M_seg2),
            Omega: self.uniform(0.0, 150.0),
            kz: self.scale(d.kz),
            kb: self.scale(d.kb),
            cz: self.scale(d.cz),
            cb: self.scale(d.cb),
            gamma: self.uniform(-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4),
            zeta_0: self.uniform(-0.3, 0.3),
            beta_0: self.uniform(-0.3, 0.3),
        }
    }

    /// `(t, q, q')`.
    fn state(&mut self) -> (f64, Vector2<f64>, Vector2<f64>) {
        let t = self.uniform(0.0, 100.0);
        let q = Vector2::new(self.uniform(-0.5, 0.5), self.uniform(-0.5, 0.5));
        let qd = Vector2::new(self.uniform(-5.0, 5.0), self.uniform(-5.0, 5.0));
        (t, q, qd)
    }
}

// ---------------------------------------------------------------------------
// The paper's kinematics, by hand, over a generic dual-number scalar
// ---------------------------------------------------------------------------

fn add3<S: DualNum<f64> + Copy>(u: [S; 3], v: [S; 3]) -> [S; 3] {
    [u[0] + v[0], u[1] + v[1], u[2] + v[2]]
}

/// Absolute positions `[hub, seg1, seg2]` of the three point masses.
fn positions<S: DualNum<f64> + Copy>(kind: PaperModel, p: &P, t: S, q: [S; 2]) -> [[S; 3]; 3] {
    let zero = S::zero();
    let (zeta, beta) = (q[0], q[1]);
    let wt = t * p.Omega;
    // eqs 1-3 / 55-57
    let r1 = [wt.sin() * p.a, -(wt.cos() * p.a), zero];
    let (r2, r2h, r3) = match kind {
        PaperModel::LagFlap => {
            // eqs 4-12: angle Omega*t + zeta_0 + zeta, swept segment at ... - gamma
            let phi = wt + p.zeta_0 + zeta;
            let psi = wt + p.zeta_0 + zeta - p.gamma;
            let th = beta + p.beta_0;
            let r2 = [phi.sin() * p.b, -(phi.cos() * p.b), zero];
            let r2h = [phi.sin() * p.B, -(phi.cos() * p.B), zero];
            let r3 = [
                th.cos() * psi.sin() * p.c,
                -(th.cos() * psi.cos() * p.c),
                th.sin() * p.c,
            ];
            (r2, r2h, r3)
        }
        PaperModel::FlapFlap => {
            // eqs 58-66: first flap angle zeta_0 + zeta, second beta_0 + beta
            let ze = zeta + p.zeta_0;
            let th = beta + p.beta_0;
            let psi = wt - p.gamma;
            let r2 = [
                ze.cos() * wt.sin() * p.b,
                -(ze.cos() * wt.cos() * p.b),
                ze.sin() * p.b,
            ];
            let r2h = [
                ze.cos() * wt.sin() * p.B,
                -(ze.cos() * wt.cos() * p.B),
                ze.sin() * p.B,
            ];
            let r3 = [
                th.cos() * psi.sin() * p.c,
                -(th.cos() * psi.cos() * p.c),
                th.sin() * p.c,
            ];
            (r2, r2h, r3)
        }
    };
    // eqs 13-24: hub = r1, seg1 = r1 + r2, seg2 = r1 + r2h + r3
    [r1, add3(r1, r2), add3(add3(r1, r2h), r3)]
}

/// Inertial velocities of `[hub, seg1, seg2]`: the dual part of the positions
/// along `(t + τ, q + q' τ)`.
fn velocities<S: DualNum<f64> + Copy>(
    kind: PaperModel,
    p: &P,
    t: S,
    q: [S; 2],
    qd: [S; 2],
) -> [[S; 3]; 3] {
    let td = Dual::<S, f64>::new(t, S::one());
    let qq = [Dual::new(q[0], qd[0]), Dual::new(q[1], qd[1])];
    positions(kind, p, td, qq).map(|r| r.map(|x| x.eps))
}

/// Kinetic and potential energy.
fn kinetic_potential<S: DualNum<f64> + Copy>(
    kind: PaperModel,
    p: &P,
    t: S,
    q: [S; 2],
    qd: [S; 2],
) -> (S, S) {
    let masses = [p.M_hub, p.M_seg1, p.M_seg2];
    let pos = positions(kind, p, t, q);
    let vel = velocities(kind, p, t, q, qd);
    let mut kin = S::zero();
    let mut pot = q[0] * q[0] * (0.5 * p.kz) + q[1] * q[1] * (0.5 * p.kb);
    for k in 0..3 {
        let v = vel[k];
        kin += (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * (0.5 * masses[k]);
        pot += pos[k][2] * (masses[k] * p.g);
    }
    (kin, pot)
}

/// Rayleigh dissipation function.
fn dissipation<S: DualNum<f64> + Copy>(p: &P, qd: [S; 2]) -> S {
    qd[0] * qd[0] * (0.5 * p.cz) + qd[1] * qd[1] * (0.5 * p.cb)
}

/// Everything the Lagrangian gives at one state.
struct Lagrange<S> {
    kinetic: S,
    potential: S,
    jacobi: S,
    m: SMatrix<S, 2, 2>,
    f: SVector<S, 2>,
}

/// Lagrange's equations from the gradient and Hessian of `L(t, q, q')`.
fn lagrange<S: DualNum<f64> + Copy>(kind: PaperModel, p: &P, t: S, q: [S; 2], qd: [S; 2]) -> Lagrange<S> {
    let x = SVector::<S, 5>::from([t, q[0], q[1], qd[0], qd[1]]);
    // index map into x: 0 = t, 1 + j = q_j, 3 + j = q'_j
    let (l, g, h) = hessian(
        |x| {
            let (kin, pot) = kinetic_potential(kind, p, x[0], [x[1], x[2]], [x[3], x[4]]);
            kin - pot
        },
        x,
    );
    let (_, dd) = gradient(|v| dissipation(p, [v[0], v[1]]), SVector::<S, 2>::from(qd));
    let (kinetic, potential) = kinetic_potential(kind, p, t, q, qd);
    let m = SMatrix::<S, 2, 2>::from_fn(|i, j| h[(3 + i, 3 + j)]);
    let f = SVector::<S, 2>::from_fn(|i, _| {
        let mut fi = g[1 + i] - h[(3 + i, 0)] - dd[i];
        for j in 0..2 {
            fi -= h[(3 + i, 1 + j)] * qd[j];
        }
        fi
    });
    let jacobi = qd[0] * g[3] + qd[1] * g[4] - l;
    Lagrange {
        kinetic,
        potential,
        jacobi,
        m,
        f,
    }
}

fn ad_eval(kind: PaperModel, p: &P, t: f64, q: &Vector2<f64>, qd: &Vector2<f64>) -> Lagrange<f64> {
    lagrange(kind, p, t, [q[0], q[1]], [qd[0], qd[1]])
}

/// `(∂F/∂q, ∂F/∂q')` by forward-mode AD through [`lagrange`].
fn ad_jacobians(
    kind: PaperModel,
    p: &P,
    t: f64,
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
) -> (Matrix2<f64>, Matrix2<f64>) {
    let z = SVector::<f64, 4>::from([q[0], q[1], qd[0], qd[1]]);
    let (_, j) = jacobian(
        |z| {
            let t = DualVec::from(t);
            lagrange(kind, p, t, [z[0], z[1]], [z[2], z[3]]).f
        },
        z,
    );
    (
        j.fixed_view::<2, 2>(0, 0).into_owned(),
        j.fixed_view::<2, 2>(0, 2).into_owned(),
    )
}

// ---------------------------------------------------------------------------
// The generated code, by model kind
// ---------------------------------------------------------------------------

fn gen_mass(kind: PaperModel, p: &P, t: f64, q: &Vector2<f64>) -> Matrix2<f64> {
    match kind {
        PaperModel::LagFlap => lag_flap::mass_matrix(&p.lf(), t, q),
        PaperModel::FlapFlap => flap_flap::mass_matrix(&p.ff(), t, q),
    }
}

fn gen_forces(kind: PaperModel, p: &P, t: f64, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
    match kind {
        PaperModel::LagFlap => lag_flap::forces(&p.lf(), t, q, qd),
        PaperModel::FlapFlap => flap_flap::forces(&p.ff(), t, q, qd),
    }
}

fn gen_jacobians(
    kind: PaperModel,
    p: &P,
    t: f64,
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
) -> (Matrix2<f64>, Matrix2<f64>) {
    match kind {
        PaperModel::LagFlap => (
            lag_flap::forces_jacobian_q(&p.lf(), t, q, qd),
            lag_flap::forces_jacobian_qdot(&p.lf(), t, q, qd),
        ),
        PaperModel::FlapFlap => (
            flap_flap::forces_jacobian_q(&p.ff(), t, q, qd),
            flap_flap::forces_jacobian_qdot(&p.ff(), t, q, qd),
        ),
    }
}

fn gen_energies(kind: PaperModel, p: &P, t: f64, q: &Vector2<f64>, qd: &Vector2<f64>) -> Energies {
    match kind {
        PaperModel::LagFlap => lag_flap::energies(&p.lf(), t, q, qd),
        PaperModel::FlapFlap => flap_flap::energies(&p.ff(), t, q, qd),
    }
}

/// A model through the registry, with parameters `p` set through `set_param`.
fn model_with(kind: PaperModel, p: &P) -> Box<dyn Model> {
    let mut m = find(kind.name()).expect("model is registered");
    for (name, value) in p.named() {
        m.set_param(name, value)
            .expect("known parameter, finite value");
    }
    m
}

// ---------------------------------------------------------------------------
// Error bookkeeping
// ---------------------------------------------------------------------------

/// Max-norm relative error of `a` against the reference `r`, relative to the
/// largest-magnitude entry of `r` (absolute when `r` is all zero).
fn rel_err(a: &[f64], r: &[f64]) -> f64 {
    assert_eq!(a.len(), r.len());
    let scale = r.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    let diff = a
        .iter()
        .zip(r)
        .fold(0.0_f64, |s, (x, y)| s.max((x - y).abs()));
    if diff.is_nan() {
        return f64::INFINITY;
    }
    if scale > 0.0 { diff / scale } else { diff }
}

/// Tracks the worst error of one comparison and the first failing case.
struct Worst {
    what: String,
    tol: f64,
    max: f64,
    cases: usize,
    fails: usize,
    worst_case: String,
    first_fail: Option<String>,
}

impl Worst {
    fn new(what: impl Into<String>, tol: f64) -> Self {
        Worst {
            what: what.into(),
            tol,
            max: 0.0,
            cases: 0,
            fails: 0,
            worst_case: String::new(),
            first_fail: None,
        }
    }

    fn record(&mut self, err: f64, describe: impl FnOnce() -> String) {
        self.cases += 1;
        // NaN counts as a failure.
        let fail = err.is_nan() || err > self.tol;
        if err > self.max || (fail && self.first_fail.is_none()) {
            let d = describe();
            if err > self.max {
                self.max = err;
                self.worst_case = d.clone();
            }
            if fail && self.first_fail.is_none() {
                self.first_fail = Some(d);
            }
        }
        if fail {
            self.fails += 1;
        }
    }

    /// Prints the summary line; returns a failure message, if any.
    fn finish(self) -> Option<String> {
        println!(
            "[{}] max rel err = {:.3e} over {} cases (tol {:.0e}), {} failing",
            self.what, self.max, self.cases, self.tol, self.fails
        );
        (self.fails > 0).then(|| {
            format!(
                "[{}] {} of {} cases exceed {:.0e} (max {:.3e}).\nFirst failing case:\n{}\nWorst case:\n{}",
                self.what,
                self.fails,
                self.cases,
                self.tol,
                self.max,
                self.first_fail.unwrap_or_default(),
                self.worst_case
            )
        })
    }
}

fn finish_all(results: Vec<Worst>) {
    let failures: Vec<String> = results.into_iter().filter_map(Worst::finish).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

fn describe_case(
    kind: PaperModel,
    p: &P,
    t: f64,
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
    generated: &[f64],
    ad: &[f64],
) -> String {
    format!(
        "  model {}\n  params {:?}\n  t = {t:?}, q = {:?}, qd = {:?}\n  generated   = {:?}\n  AD (ref)    = {:?}\n  gen - AD    = {:?}",
        kind.name(),
        p,
        q.as_slice(),
        qd.as_slice(),
        generated,
        ad,
        generated
            .iter()
            .zip(ad)
            .map(|(x, y)| x - y)
            .collect::<Vec<_>>()
    )
}

/// Runs `check` over `CASES` random parameter sets and states, per model.
fn for_random_cases(seed: u64, mut check: impl FnMut(PaperModel, &P, f64, &Vector2<f64>, &Vector2<f64>)) {
    for kind in PaperModel::ALL {
        let mut rng = Rng::new(seed ^ (kind as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        for _ in 0..CASES {
            let p = rng.params();
            let (t, q, qd) = rng.state();
            check(kind, &p, t, &q, &qd);
        }
    }
}

// ---------------------------------------------------------------------------
// Generated equations against the AD reference
// ---------------------------------------------------------------------------

#[test]
fn mass_matrix_matches_ad_lagrangian() {
    let mut worst = [
        Worst::new("lag_flap M", TOL),
        Worst::new("flap_flap M", TOL),
    ];
    for_random_cases(0x5EED_0001, |kind, p, t, q, qd| {
        let ad = ad_eval(kind, p, t, q, qd).m;
        let generated = gen_mass(kind, p, t, q);
        let e = rel_err(generated.as_slice(), ad.as_slice());
        worst[kind as usize].record(e, || {
            describe_case(kind, p, t, q, qd, generated.as_slice(), ad.as_slice())
        });
    });
    finish_all(worst.into());
}

#[test]
fn forces_match_ad_lagrangian() {
    let mut worst = [
        Worst::new("lag_flap F", TOL),
        Worst::new("flap_flap F", TOL),
    ];
    for_random_cases(0x5EED_0002, |kind, p, t, q, qd| {
        let ad = ad_eval(kind, p, t, q, qd).f;
        let generated = gen_forces(kind, p, t, q, qd);
        let e = rel_err(generated.as_slice(), ad.as_slice());
        worst[kind as usize].record(e, || {
            describe_case(kind, p, t, q, qd, generated.as_slice(), ad.as_slice())
        });
    });
    finish_all(worst.into());
}

/// The same comparison without dampers (`cz = cb = 0`): isolates the
/// conservative part (inertia, centrifugal, Coriolis, gravity, springs).
#[test]
fn undamped_forces_match_ad_lagrangian() {
    let mut worst = [
        Worst::new("lag_flap F (cz=cb=0)", TOL),
        Worst::new("flap_flap F (cz=cb=0)", TOL),
    ];
    for_random_cases(0x5EED_0003, |kind, p, t, q, qd| {
        let p = &P {
            cz: 0.0,
            cb: 0.0,
            ..*p
        };
        let ad = ad_eval(kind, p, t, q, qd).f;
        let generated = gen_forces(kind, p, t, q, qd);
        let e = rel_err(generated.as_slice(), ad.as_slice());
        worst[kind as usize].record(e, || {
            describe_case(kind, p, t, q, qd, generated.as_slice(), ad.as_slice())
        });
    });
    finish_all(worst.into());
}

/// The damper terms alone: `F(q, q') - F(q, 0)` changes by exactly
/// `-(cz ζ', cb β')` when the dampers are switched on (Rayleigh: `-∂D/∂q'`).
#[test]
fn damper_forces_oppose_the_rates() {
    let mut worst = [
        Worst::new("lag_flap damper F", TOL),
        Worst::new("flap_flap damper F", TOL),
    ];
    for_random_cases(0x5EED_0004, |kind, p, t, q, qd| {
        let undamped = P {
            cz: 0.0,
            cb: 0.0,
            ..*p
        };
        let generated = gen_forces(kind, p, t, q, qd) - gen_forces(kind, &undamped, t, q, qd);
        let ad = ad_eval(kind, p, t, q, qd).f - ad_eval(kind, &undamped, t, q, qd).f;
        let by_hand = Vector2::new(-p.cz * qd[0], -p.cb * qd[1]);
        assert!(
            rel_err(ad.as_slice(), by_hand.as_slice()) < 1e-9,
            "AD damper terms {ad:?} vs {by_hand:?}"
        );
        let e = rel_err(generated.as_slice(), by_hand.as_slice());
        worst[kind as usize].record(e, || {
            describe_case(kind, p, t, q, qd, generated.as_slice(), by_hand.as_slice())
        });
    });
    finish_all(worst.into());
}

#[test]
fn force_jacobians_match_ad() {
    let mut worst = [
        Worst::new("lag_flap dF/dq", TOL),
        Worst::new("flap_flap dF/dq", TOL),
        Worst::new("lag_flap dF/dq'", TOL),
        Worst::new("flap_flap dF/dq'", TOL),
    ];
    for_random_cases(0x5EED_0005, |kind, p, t, q, qd| {
        let (ad_q, ad_qd) = ad_jacobians(kind, p, t, q, qd);
        let (gen_q, gen_qd) = gen_jacobians(kind, p, t, q, qd);
        let k = kind as usize;
        let e = rel_err(gen_q.as_slice(), ad_q.as_slice());
        worst[k].record(e, || {
            describe_case(kind, p, t, q, qd, gen_q.as_slice(), ad_q.as_slice())
        });
        let e = rel_err(gen_qd.as_slice(), ad_qd.as_slice());
        worst[2 + k].record(e, || {
            describe_case(kind, p, t, q, qd, gen_qd.as_slice(), ad_qd.as_slice())
        });
    });
    finish_all(worst.into());
}

/// Sanity check of the AD Jacobians themselves against central differences of
/// the AD forces, with `t ∈ [0, 1]` so that the reference's own rounding stays
/// at `δ ~ 1e-14` relative (see the steady-rotation test for large `Ωt`).
/// Step `h = 1e-5` (rad, rad/s): truncation `O(h² |F'''| / |J|) ~ 1e-10`
/// (`F` is quadratic in `q'` and trigonometric in `q`, so `F'''` is of the
/// size of `F`), rounding `O(δ |F| / (h |J|)) ~ 1e-9`; the bound `1e-6` leaves
/// a wide margin for `|F| / |J|` and still catches any wrong entry (which
/// would be off by O(1)).
#[test]
fn ad_jacobians_agree_with_central_differences() {
    let mut worst = Worst::new("AD Jacobian vs central differences", 1e-6);
    let mut rng = Rng::new(0x5EED_0006);
    for kind in PaperModel::ALL {
        for _ in 0..50 {
            let p = rng.params();
            let (t, q, qd) = rng.state();
            let t = t / 100.0;
            let (jq, jqd) = ad_jacobians(kind, &p, t, &q, &qd);
            let h = 1e-5;
            let mut fd = SMatrix::<f64, 2, 4>::zeros();
            for j in 0..4 {
                let (mut qp, mut qdp, mut qm, mut qdm) = (q, qd, q, qd);
                if j < 2 {
                    qp[j] += h;
                    qm[j] -= h;
                } else {
                    qdp[j - 2] += h;
                    qdm[j - 2] -= h;
                }
                let col = (ad_eval(kind, &p, t, &qp, &qdp).f - ad_eval(kind, &p, t, &qm, &qdm).f)
                    / (2.0 * h);
                fd.set_column(j, &col);
            }
            let mut ad = SMatrix::<f64, 2, 4>::zeros();
            ad.fixed_view_mut::<2, 2>(0, 0).copy_from(&jq);
            ad.fixed_view_mut::<2, 2>(0, 2).copy_from(&jqd);
            let e = rel_err(fd.as_slice(), ad.as_slice());
            worst.record(e, || {
                describe_case(kind, &p, t, &q, &qd, fd.as_slice(), ad.as_slice())
            });
        }
    }
    finish_all(vec![worst]);
}

#[test]
fn energies_match_ad() {
    let mut worst = [
        Worst::new("lag_flap (T, V, h)", TOL),
        Worst::new("flap_flap (T, V, h)", TOL),
    ];
    for_random_cases(0x5EED_0007, |kind, p, t, q, qd| {
        let l = ad_eval(kind, p, t, q, qd);
        let ad = [l.kinetic, l.potential, l.jacobi];
        let e = gen_energies(kind, p, t, q, qd);
        let generated = [e.kinetic, e.potential, e.jacobi];
        let err = rel_err(&generated, &ad);
        worst[kind as usize].record(err, || describe_case(kind, p, t, q, qd, &generated, &ad));
    });
    finish_all(worst.into());
}

// ---------------------------------------------------------------------------
// Structural properties
// ---------------------------------------------------------------------------

fn assert_spd(m: &Matrix2<f64>, what: &str) {
    let scale = m.amax();
    assert!(
        (m[(0, 1)] - m[(1, 0)]).abs() <= 1e-14 * scale,
        "{what}: not symmetric: {m}"
    );
    assert!(m.cholesky().is_some(), "{what}: Cholesky failed: {m}");
    let eig = m.symmetric_eigenvalues();
    assert!(eig.min() > 0.0, "{what}: eigenvalues {eig:?}");
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut min_ratio = f64::INFINITY;
    for_random_cases(0x5EED_0008, |kind, p, t, q, qd| {
        let generated = gen_mass(kind, p, t, q);
        assert_spd(&generated, &format!("generated {} M", kind.name()));
        assert_eq!(
            generated[(0, 1)],
            generated[(1, 0)],
            "generated M must be exactly symmetric"
        );
        assert_spd(
            &ad_eval(kind, p, t, q, qd).m,
            &format!("AD {} M", kind.name()),
        );
        let eig = generated.symmetric_eigenvalues();
        min_ratio = min_ratio.min(eig.min() / eig.max());
    });
    println!("[M spd] smallest eigenvalue ratio lambda_min/lambda_max seen: {min_ratio:.3e}");
}

/// `M` and `F` do not change when only `t` changes (steady rotation, no
/// explicit time dependence in the rotating frame).
///
/// * Generated code, `t, t' ∈ [0, 100]`: tolerance 1e-12.
/// * AD reference, `t, t' ∈ [0, 1]` (`|Ωt| ≤ 150`): tolerance 1e-12.
/// * AD reference, `t, t' ∈ [0, 100]`: tolerance 1e-10. The reference evaluates
///   the paper's positions literally, `sin(Ωt + ζ0 + ζ - γ)` etc., with
///   `Ωt` up to 1.5e4 rad; each rounded angle then carries an absolute error of
///   up to ~ulp(1.5e4) = 1.8e-12 rad, independently per point, which changes the
///   relative angles between the segments and so `M`, `F` at the ~1e-11 relative
///   level. That is rounding in the reference, not time dependence (it vanishes
///   for small `Ωt`, first bullet), so the looser bound is justified here.
#[test]
fn steady_rotation_equations_do_not_depend_on_time() {
    let mut worst = [
        Worst::new("generated M, F: t -> t', t in [0, 100]", 1e-12),
        Worst::new("AD M, F: t -> t', t in [0, 1]", 1e-12),
        Worst::new("AD M, F: t -> t', t in [0, 100] (angle rounding)", 1e-10),
    ];
    let pack =
        |m: Matrix2<f64>, f: Vector2<f64>| [m[(0, 0)], m[(1, 0)], m[(0, 1)], m[(1, 1)], f[0], f[1]];
    // M and F are compared separately, each relative to its own largest entry.
    let err = |x: &[f64; 6], y: &[f64; 6]| rel_err(&x[..4], &y[..4]).max(rel_err(&x[4..], &y[4..]));
    let mut rng = Rng::new(0x5EED_0009);
    for kind in PaperModel::ALL {
        for _ in 0..CASES {
            let p = rng.params();
            let (t1, q, qd) = rng.state();
            let t2 = rng.uniform(0.0, 100.0);
            let g1 = pack(
                gen_mass(kind, &p, t1, &q),
                gen_forces(kind, &p, t1, &q, &qd),
            );
            let g2 = pack(
                gen_mass(kind, &p, t2, &q),
                gen_forces(kind, &p, t2, &q, &qd),
            );
            worst[0].record(err(&g2, &g1), || {
                format!("{} t1={t1} t2={t2}\n{g1:?}\n{g2:?}", kind.name())
            });
            for (k, (s1, s2)) in [(1, (t1 / 100.0, t2 / 100.0)), (2, (t1, t2))] {
                let (l1, l2) = (
                    ad_eval(kind, &p, s1, &q, &qd),
                    ad_eval(kind, &p, s2, &q, &qd),
                );
                let (a1, a2) = (pack(l1.m, l1.f), pack(l2.m, l2.f));
                worst[k].record(err(&a2, &a1), || {
                    format!("{} t1={s1} t2={s2}\n{a1:?}\n{a2:?}", kind.name())
                });
            }
        }
    }
    finish_all(worst.into());
}

// ---------------------------------------------------------------------------
// Through the `Model` trait
// ---------------------------------------------------------------------------

#[test]
fn model_trait_acceleration_solves_the_equations() {
    let mut worst = Worst::new("Model::acceleration residual |M q'' - (F + Q)|", 1e-12);
    let mut rng = Rng::new(0x5EED_000A);
    for kind in PaperModel::ALL {
        for _ in 0..CASES {
            let p = rng.params();
            let (t, q, qd) = rng.state();
            let qext = [rng.uniform(-100.0, 100.0), rng.uniform(-100.0, 100.0)];
            let model = model_with(kind, &p);
            assert_eq!(model.info().dof(), 2);
            let (mut m, mut f, mut qdd) = ([0.0; 4], [0.0; 2], [0.0; 2]);
            model.mass_matrix(t, q.as_slice(), &mut m);
            model.forces(t, q.as_slice(), qd.as_slice(), &mut f);
            model
                .acceleration(t, q.as_slice(), qd.as_slice(), &qext, &mut qdd)
                .expect("M is SPD");
            // The trait forwards to the free functions, column-major.
            assert_eq!(m.as_slice(), gen_mass(kind, &p, t, &q).as_slice());
            assert_eq!(f.as_slice(), gen_forces(kind, &p, t, &q, &qd).as_slice());
            let mm = Matrix2::from_column_slice(&m);
            let rhs = Vector2::from_column_slice(&f) + Vector2::from_column_slice(&qext);
            let lhs = mm * Vector2::from_column_slice(&qdd);
            // residual relative to the size of the terms that are balanced
            let scale = (mm.abs() * Vector2::from_column_slice(&qdd).abs())
                .amax()
                .max(rhs.amax());
            let e = (lhs - rhs).amax() / scale;
            worst.record(e, || {
                format!(
                    "{} p={p:?} t={t} q={q:?} qd={qd:?} qdd={qdd:?}",
                    kind.name()
                )
            });
        }
    }
    finish_all(vec![worst]);
}

#[test]
fn model_trait_jacobians_and_energies_are_column_major_and_match_ad() {
    let mut worst = Worst::new("Model trait dF/dq, dF/dq' (column-major) vs AD", TOL);
    let mut rng = Rng::new(0x5EED_000B);
    for kind in PaperModel::ALL {
        for _ in 0..50 {
            let p = rng.params();
            let (t, q, qd) = rng.state();
            let model = model_with(kind, &p);
            let (mut jq, mut jqd) = ([0.0; 4], [0.0; 4]);
            model.forces_jacobian_q(t, q.as_slice(), qd.as_slice(), &mut jq);
            model.forces_jacobian_qdot(t, q.as_slice(), qd.as_slice(), &mut jqd);
            let (ad_q, ad_qd) = ad_jacobians(kind, &p, t, &q, &qd);
            // entry [i + N j] is dF_i/dq_j
            let ad_q_cm: Vec<f64> = (0..4).map(|k| ad_q[(k % 2, k / 2)]).collect();
            let ad_qd_cm: Vec<f64> = (0..4).map(|k| ad_qd[(k % 2, k / 2)]).collect();
            let e = rel_err(&jq, &ad_q_cm).max(rel_err(&jqd, &ad_qd_cm));
            worst.record(e, || {
                describe_case(
                    kind,
                    &p,
                    t,
                    &q,
                    &qd,
                    &[jq, jqd].concat(),
                    &[ad_q_cm.clone(), ad_qd_cm.clone()].concat(),
                )
            });
            assert_eq!(
                model.energies(t, q.as_slice(), qd.as_slice()),
                gen_energies(kind, &p, t, &q, &qd)
            );
        }
    }
    finish_all(vec![worst]);
}

#[test]
fn set_param_refuses_unknown_names_and_non_finite_values() {
    for kind in PaperModel::ALL {
        let mut model = find(kind.name()).expect("registered");
        let before = model.params();
        match model.set_param("gama", 0.1) {
            Err(ModelError::UnknownParameter {
                model: name,
                name: asked,
                suggestion,
            }) => {
                assert_eq!(name, kind.name());
                assert_eq!(asked, "gama");
                assert_eq!(suggestion, Some("gamma"));
            }
            other => panic!("expected UnknownParameter, got {other:?}"),
        }
        let msg = model.set_param("gama", 0.1).unwrap_err().to_string();
        assert!(msg.contains("did you mean `gamma`"), "message: {msg}");
        match model.set_param("completely_unrelated", 1.0) {
            Err(ModelError::UnknownParameter {
                suggestion: None, ..
            }) => {}
            other => panic!("expected UnknownParameter without suggestion, got {other:?}"),
        }
        assert!(matches!(
            model.param("gama"),
            Err(ModelError::UnknownParameter {
                suggestion: Some("gamma"),
                ..
            })
        ));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            match model.set_param("kb", bad) {
                Err(ModelError::NonFiniteParameter {
                    model: name,
                    name: param,
                    value,
                }) => {
                    assert_eq!(name, kind.name());
                    assert_eq!(param, "kb");
                    assert!(value.is_nan() == bad.is_nan() && (bad.is_nan() || value == bad));
                }
                other => panic!("expected NonFiniteParameter for {bad}, got {other:?}"),
            }
        }
        assert_eq!(
            model.params(),
            before,
            "refused calls must not change anything"
        );
        model.set_param("gamma", 0.25).unwrap();
        assert_eq!(model.param("gamma").unwrap(), 0.25);
    }
}

#[test]
fn defaults_are_the_papers_appendix_a_values() {
    assert_eq!(lag_flap::Params::default(), PAPER_DEFAULTS.lf());
    assert_eq!(flap_flap::Params::default(), PAPER_DEFAULTS.ff());
    for kind in PaperModel::ALL {
        let model = find(kind.name()).unwrap();
        let expected: Vec<f64> = PAPER_DEFAULTS.named().iter().map(|(_, v)| *v).collect();
        assert_eq!(model.params(), expected);
        let names: Vec<&str> = model.info().parameters.iter().map(|p| p.name).collect();
        let expected_names: Vec<&str> = PAPER_DEFAULTS.named().iter().map(|(n, _)| *n).collect();
        assert_eq!(names, expected_names);
    }
}

// ---------------------------------------------------------------------------
// Hand-derived closed forms
// ---------------------------------------------------------------------------

/// Lag-Flap mass matrix in closed form, with `θ = β0 + β`:
/// `M11 = M_seg1 b² + M_seg2 (B² + c² cos²θ + 2 B c cosθ cosγ)`,
/// `M12 = M21 = + M_seg2 B c sinθ sinγ`, `M22 = M_seg2 c²`.
///
/// Sign of `M12`: **plus**. By hand, `∂r_seg2/∂ζ · ∂r_seg2/∂β =
/// -B c sinθ sin(ψ - φ) = +B c sinθ sinγ` with `φ = Ωt + ζ0 + ζ`, `ψ = φ - γ`;
/// the AD reference agrees (asserted below: `M12 > 0` when `θ, γ > 0`). The
/// paper's Appendix C writes `M2 b c sin(β0 + Δβ) sin(ζ0 - γ)`, which for
/// `ζ0 = 0` has the opposite sign (and `b` where the positions give `B`).
#[test]
fn lag_flap_mass_matrix_closed_form() {
    let closed = |p: &P, q: &Vector2<f64>| {
        let th = p.beta_0 + q[1];
        let m11 = p.M_seg1 * p.b * p.b
            + p.M_seg2
                * (p.B * p.B
                    + p.c * p.c * th.cos().powi(2)
                    + 2.0 * p.B * p.c * th.cos() * p.gamma.cos());
        let m12 = p.M_seg2 * p.B * p.c * th.sin() * p.gamma.sin();
        let m22 = p.M_seg2 * p.c * p.c;
        Matrix2::new(m11, m12, m12, m22)
    };
    let mut worst = [
        Worst::new("LF closed-form M vs AD", 1e-12),
        Worst::new("LF closed-form M vs generated", 1e-12),
    ];
    let mut rng = Rng::new(0x5EED_000C);
    for _ in 0..CASES {
        let p = rng.params();
        let (t, q, qd) = rng.state();
        let cf = closed(&p, &q);
        let ad = ad_eval(PaperModel::LagFlap, &p, t, &q, &qd).m;
        let generated = gen_mass(PaperModel::LagFlap, &p, t, &q);
        worst[0].record(rel_err(cf.as_slice(), ad.as_slice()), || {
            format!("{p:?} q={q:?}\n{cf}{ad}")
        });
        worst[1].record(rel_err(generated.as_slice(), cf.as_slice()), || {
            format!("{p:?} q={q:?}\n{generated}{cf}")
        });
    }
    // The sign, decided by the AD reference alone.
    let p = P {
        gamma: 0.5,
        beta_0: 0.0,
        ..PAPER_DEFAULTS
    };
    let q = Vector2::new(0.0, 0.4);
    let ad = ad_eval(PaperModel::LagFlap, &p, 1.0, &q, &Vector2::zeros()).m;
    assert!(ad[(0, 1)] > 0.0 && ad[(1, 0)] > 0.0, "M12 sign: {ad}");
    let expected = p.M_seg2 * p.B * p.c * 0.4_f64.sin() * 0.5_f64.sin();
    assert!((ad[(0, 1)] - expected).abs() <= 1e-12 * expected);
    finish_all(worst.into());
}

/// At rest (`q = q' = 0`) with `β0 = ζ0 = γ = 0` the Lag-Flap blade is a straight
/// radial line in the rotor plane: the centrifugal force is radial (no lag
/// moment, no flap moment since `sinθ = 0`), springs and dampers are idle, and
/// only gravity on `M_seg2` acts on the flap hinge:
/// `F_zeta = 0`, `F_beta = -M_seg2 g c`.
#[test]
fn lag_flap_forces_at_rest_straight_blade() {
    let mut rng = Rng::new(0x5EED_000D);
    let mut worst = Worst::new("LF rest forces vs (0, -M_seg2 g c)", 1e-12);
    for i in 0..CASES {
        let p = P {
            gamma: 0.0,
            zeta_0: 0.0,
            beta_0: 0.0,
            ..rng.params()
        };
        let t = if i == 0 { 0.0 } else { rng.uniform(0.0, 100.0) };
        let (q, qd) = (Vector2::zeros(), Vector2::zeros());
        let expected = Vector2::new(0.0, -p.M_seg2 * p.g * p.c);
        // Natural force scale: the individual centrifugal terms that cancel in
        // F_zeta are of size M (a + b + B + c)² Ω².
        let scale = ((p.M_seg1 + p.M_seg2) * (p.a + p.b + p.B + p.c).powi(2) * p.Omega.powi(2))
            .max(expected.amax());
        for (label, f) in [
            ("generated", gen_forces(PaperModel::LagFlap, &p, t, &q, &qd)),
            ("AD", ad_eval(PaperModel::LagFlap, &p, t, &q, &qd).f),
        ] {
            let e = (f - expected).amax() / scale;
            worst.record(e, || {
                format!("{label}: p={p:?} t={t} F={f:?} expected {expected:?}")
            });
        }
        let generated = gen_forces(PaperModel::LagFlap, &p, t, &q, &qd);
        assert_eq!(generated[0], 0.0, "generated F_zeta at rest: {generated:?}");
        assert!((generated[1] - expected[1]).abs() <= 1e-14 * expected[1].abs());
    }
    finish_all(vec![worst]);
}
