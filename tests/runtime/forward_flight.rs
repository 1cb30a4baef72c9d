//! The flapping blade in forward flight (`flap_blade_aero`): the periodic response found by
//! shooting and its Floquet stability, against an independent computation of the linear flap
//! equation written here from the textbook derivation (`docs/validation.md`, "Forward flight").
//!
//! With `psi = Omega t`, lengths over `R`, the hinge at `x_e`, the blade uniform from the hinge to
//! the tip (`L = 1 - x_e`, `nu^2 = 1 + 3 x_e/(2 L)`), sections from the hinge distance `rho_0` to
//! `L`, and the small-angle strip theory with the sign of `u_T` kept (reverse flow):
//!
//! ```text
//! beta'' + nu^2 beta = (gamma/2) int rho |u_T| (theta u_T - lambda - rho beta' - mu beta cos psi) drho
//! u_T = x_e + rho + mu sin psi,  theta = theta_0 + theta_tw (x_e + rho) + theta_1c cos psi + theta_1s sin psi
//! ```
//!
//! (linear in `beta`: the generated model is the full rigid body, so the test keeps `beta` near
//! 1e-4 rad, where its nonlinear terms are 1e-8 of the response). The span integral uses the
//! 8-point Gauss-Legendre rule with the textbook nodes written below (the model's rule; the
//! quadrature's own accuracy is a separate question, answered in the docs). The periodic solution
//! and the monodromy matrix of this 2-state system are computed by a fixed-step classical
//! Runge-Kutta (4096 steps per revolution): nothing is shared with the runtime but the model.

use blade::stability::orbit::{harmonics, periodic_orbit, refine_orbit, Monodromy, OrbitError, ShootingOptions};
use blade::stability::{analyse, StabilityMethod, Periodic, StabilityOptions, Steady};
use nalgebra::{DMatrix, Matrix2, Vector2};

/// 8-point Gauss-Legendre nodes and weights on [-1, 1] (Abramowitz and Stegun, table 25.4, as printed).
#[allow(clippy::excessive_precision)]
pub(crate) const GAUSS8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_3),
];

#[derive(Clone, Copy)]
struct Blade {
    gamma: f64,
    xe: f64,
    cutout: f64,
    mu: f64,
    lambda: f64,
    theta0: f64,
    twist: f64,
    theta1c: f64,
    theta1s: f64,
    /// Integrate the span exactly (8 points on each side of the reverse-flow kink) rather than
    /// with the model's 8-point rule over the whole span.
    exact: bool,
}

impl Blade {
    fn new(gamma: f64, xe: f64, cutout: f64, mu: f64) -> Blade {
        Blade { gamma, xe, cutout, mu, lambda: 0.0, theta0: 0.0, twist: 0.0, theta1c: 0.0, theta1s: 0.0, exact: false }
    }

    fn nu2(&self) -> f64 {
        1.0 + 1.5 * self.xe / (1.0 - self.xe)
    }

    /// `(P, D, K)` at `psi`: `beta'' + nu^2 beta = (gamma/2)(P - D beta' - K beta)`.
    fn coefficients(&self, psi: f64) -> (f64, f64, f64) {
        let (rho0, l) = (self.cutout - self.xe, 1.0 - self.xe);
        let (s, c) = psi.sin_cos();
        let theta_psi = self.theta0 + self.theta1c * c + self.theta1s * s;
        // The span pieces: whole, or split where u_T = 0 (the integrand is polynomial on each side).
        let kink = -self.xe - self.mu * s;
        let pieces: Vec<(f64, f64)> = if self.exact && kink > rho0 && kink < l { vec![(rho0, kink), (kink, l)] } else { vec![(rho0, l)] };
        let (mut p, mut d, mut k) = (0.0, 0.0, 0.0);
        for (from, to) in pieces {
            let (mid, half) = (0.5 * (from + to), 0.5 * (to - from));
            for &(x, w) in &GAUSS8 {
                for rho in [mid - half * x, mid + half * x] {
                    let ut = self.xe + rho + self.mu * s;
                    let theta = theta_psi + self.twist * (self.xe + rho);
                    let wt = w * half * rho * ut.abs();
                    p += wt * (theta * ut - self.lambda);
                    d += wt * rho;
                    k += wt * self.mu * c;
                }
            }
        }
        let g = 0.5 * self.gamma;
        (g * p, g * d, g * k)
    }

    /// `x' = A(psi) x + b(psi)`, `x = [beta, beta']`.
    fn rate(&self, psi: f64, x: Vector2<f64>, forced: bool) -> Vector2<f64> {
        let (p, d, k) = self.coefficients(psi);
        let p = if forced { p } else { 0.0 };
        Vector2::new(x[1], p - d * x[1] - (self.nu2() + k) * x[0])
    }

    /// Classical Runge-Kutta over one revolution from `x0`, the states at every step.
    fn revolution(&self, x0: Vector2<f64>, forced: bool) -> Vec<Vector2<f64>> {
        const STEPS: usize = 4096;
        let h = 2.0 * std::f64::consts::PI / STEPS as f64;
        let mut out = vec![x0];
        let mut x = x0;
        for i in 0..STEPS {
            let psi = i as f64 * h;
            let k1 = self.rate(psi, x, forced);
            let k2 = self.rate(psi + h / 2.0, x + k1 * (h / 2.0), forced);
            let k3 = self.rate(psi + h / 2.0, x + k2 * (h / 2.0), forced);
            let k4 = self.rate(psi + h, x + k3 * h, forced);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            out.push(x);
        }
        out
    }

    fn monodromy(&self) -> Matrix2<f64> {
        let a = self.revolution(Vector2::new(1.0, 0.0), false).pop().unwrap();
        let b = self.revolution(Vector2::new(0.0, 1.0), false).pop().unwrap();
        Matrix2::from_columns(&[a, b])
    }

    /// The periodic solution's `[beta_0, beta_1c, beta_1s, beta_2c, beta_2s]`.
    fn periodic_harmonics(&self) -> [f64; 5] {
        let particular = self.revolution(Vector2::zeros(), true).pop().unwrap();
        let x0 = (Matrix2::identity() - self.monodromy()).try_inverse().unwrap() * particular;
        let path = self.revolution(x0, true);
        let n = path.len() - 1;
        let mut h = [0.0; 5];
        for (i, x) in path[..n].iter().enumerate() {
            let psi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            h[0] += x[0] / n as f64;
            for k in 1..=2 {
                h[2 * k - 1] += 2.0 * x[0] * (k as f64 * psi).cos() / n as f64;
                h[2 * k] += 2.0 * x[0] * (k as f64 * psi).sin() / n as f64;
            }
        }
        h
    }

    /// The characteristic exponents' real parts, per revolution (`ln|rho|/(2 pi)`), ascending.
    fn exponents(&self) -> [f64; 2] {
        let m = self.monodromy();
        let e = m.complex_eigenvalues();
        let mut r = [e[0].norm().ln() / (2.0 * std::f64::consts::PI), e[1].norm().ln() / (2.0 * std::f64::consts::PI)];
        r.sort_by(f64::total_cmp);
        r
    }

    fn model(&self) -> Box<dyn blade_core::Model> {
        let mut m = blade_models::find("flap_blade_aero").unwrap();
        let r = m.param("R").unwrap();
        for (name, v) in [
            ("gamma_lock", self.gamma),
            ("e_h", self.xe * r),
            ("cutout", self.cutout),
            ("mu", self.mu),
            ("lambda_i", self.lambda),
            ("theta_0", self.theta0),
            ("theta_tw", self.twist),
            ("theta_1c", self.theta1c),
            ("theta_1s", self.theta1s),
            ("cd0", 0.0),
        ] {
            m.set_param(name, v).unwrap();
        }
        m
    }
}

#[test]
fn periodic_flapping_in_forward_flight_equals_the_linear_flap_equation() {
    // Hinge offset, root cutout, twist, cyclic, inflow; below mu = cutout (no reverse flow) and
    // beyond it (reverse flow on the retreating side).
    let cases = [
        Blade { lambda: 0.4e-4, theta0: 1e-4, ..Blade::new(8.0, 0.0, 0.2, 0.15) },
        Blade { lambda: 0.5e-4, theta0: 1.2e-4, twist: -0.8e-4, theta1s: -0.5e-4, ..Blade::new(6.0, 0.05, 0.2, 0.3) },
        Blade { lambda: 0.2e-4, theta0: 0.8e-4, theta1c: 0.3e-4, theta1s: -0.6e-4, ..Blade::new(10.0, 0.04, 0.15, 0.45) },
    ];
    for b in cases {
        let want = b.periodic_harmonics();
        let model = b.model();
        let omega = model.param("Omega").unwrap();
        let orbit = periodic_orbit(model.as_ref(), omega, &ShootingOptions::default()).unwrap();
        let got = harmonics(model.as_ref(), &orbit, 2, 128, &ShootingOptions::default()).unwrap();
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (k, (g, w)) in got[0].iter().zip(&want).enumerate() {
            assert!((g - w).abs() <= 2e-7 * scale, "gamma {}, mu {}: harmonic {k}: shooting {g:.10e} vs the flap equation {w:.10e}", b.gamma, b.mu);
        }
        eprintln!("gamma {:>4}, e {:.2}, mu {:.2}: beta_0 {:.6e}, beta_1c {:.6e}, beta_1s {:.6e}, beta_2c {:.3e}, beta_2s {:.3e}; {} shooting iterations", b.gamma, b.xe, b.mu, got[0][0], got[0][1], got[0][2], got[0][3], got[0][4], orbit.iterations);
    }
}

/// The trim's cheaper orbits are the same orbit: shooting that keeps the last monodromy it
/// integrated (`Monodromy::Nearby`) and chord steps from the orbit at other controls
/// (`refine_orbit`) converge to the orbit the full shooting finds, to its tolerance; a chord step
/// that does not contract is refused, not iterated.
#[test]
fn chord_refined_orbits_equal_the_shooting_solution() {
    let b = Blade { lambda: 0.5e-4, theta0: 1.2e-4, twist: -0.8e-4, theta1s: -0.5e-4, ..Blade::new(6.0, 0.05, 0.2, 0.3) };
    let model = b.model();
    let omega = model.param("Omega").unwrap();
    let exact = periodic_orbit(model.as_ref(), omega, &ShootingOptions::default()).unwrap();
    let scale = exact.x0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let close = |x: &[f64], what: &str| {
        for (a, e) in x.iter().zip(&exact.x0) {
            assert!((a - e).abs() <= 1e-8 * scale, "{what}: {a:.12e} vs the shooting's {e:.12e}");
        }
    };
    let nearby = periodic_orbit(model.as_ref(), omega, &ShootingOptions { monodromy: Monodromy::Nearby, ..ShootingOptions::default() }).unwrap();
    close(&nearby.x0, "Monodromy::Nearby");
    // The orbit at 20 % more collective, refined to this one's parameters.
    let other = Blade { theta0: 1.44e-4, ..b };
    let start = periodic_orbit(other.model().as_ref(), omega, &ShootingOptions::default()).unwrap();
    assert!(start.x0.iter().zip(&exact.x0).any(|(a, e)| (a - e).abs() > 1e-3 * scale), "the start must differ");
    let refined = refine_orbit(model.as_ref(), &start, &ShootingOptions::default()).unwrap();
    close(&refined.x0, "refine_orbit");
    assert!(refined.iterations >= 1 && refined.residual <= 1e-10 * (1.0 + scale));
    // A monodromy that makes the chord step grow the residual (Phi = 2 I: x0 -= r).
    let wrong = blade::stability::orbit::Orbit { monodromy: DMatrix::identity(2, 2) * 2.0, ..start };
    assert!(matches!(refine_orbit(model.as_ref(), &wrong, &ShootingOptions::default()), Err(OrbitError::NotConverged { .. })));
}

/// First-harmonic harmonic balance by hand (`docs/validation.md`): for `x_e = 0`, no cutout, no
/// twist or cyclic and without reverse flow, `beta_0 = gamma (theta (1 + mu^2)/8 - lambda/6)`,
/// `beta_1c = -(8 mu theta/3 - 2 mu lambda)/(1 - mu^2/2)`, `beta_1s = -(4 mu beta_0/3)/(1 + mu^2/2)`.
/// The periodic response differs by what the truncation drops (the second harmonic's feedback, of
/// order `mu^2` of the first harmonics) and the reverse-flow circle (`x < mu`, of order `mu^4`):
/// at `mu = 0.1` the formulas hold to 0.5 % of the coning.
#[test]
fn first_harmonic_flapping_by_harmonic_balance() {
    for mu in [0.05, 0.1] {
        let b = Blade { lambda: 0.5e-4, theta0: 1e-4, ..Blade::new(8.0, 0.0, 0.0, mu) };
        let model = b.model();
        let omega = model.param("Omega").unwrap();
        let orbit = periodic_orbit(model.as_ref(), omega, &ShootingOptions::default()).unwrap();
        let got = &harmonics(model.as_ref(), &orbit, 2, 128, &ShootingOptions::default()).unwrap()[0];
        let (g, th, la) = (b.gamma, b.theta0, b.lambda);
        let beta0 = g * (th * (1.0 + mu * mu) / 8.0 - la / 6.0);
        let beta1c = -(8.0 * mu * th / 3.0 - 2.0 * mu * la) / (1.0 - mu * mu / 2.0);
        let beta1s = -(4.0 * mu * beta0 / 3.0) / (1.0 + mu * mu / 2.0);
        for (name, g, w) in [("beta_0", got[0], beta0), ("beta_1c", got[1], beta1c), ("beta_1s", got[2], beta1s)] {
            assert!((g - w).abs() <= 5e-3 * beta0, "mu {mu}: {name} {g:.6e} vs first-harmonic balance {w:.6e}");
            eprintln!("mu {mu}: {name} {g:.6e}, harmonic balance {w:.6e} ({:+.3} % of beta_0)", 100.0 * (g - w) / beta0);
        }
    }
}

#[test]
fn floquet_flap_stability_against_mu_equals_the_linear_flap_equation() {
    // Zero pitch and inflow: the orbit is beta = 0 and the Floquet analysis linearises about it.
    // Into the reverse-flow regime where the flapping blade loses stability.
    for (gamma, xe, cutout, mu) in [(8.0, 0.0, 0.2, 0.4), (8.0, 0.0, 0.0, 1.0), (8.0, 0.0, 0.0, 1.5), (8.0, 0.0, 0.0, 2.0), (4.0, 0.0, 0.0, 2.5), (12.0, 0.05, 0.1, 1.2)] {
        let b = Blade::new(gamma, xe, cutout, mu);
        let want = b.exponents();
        let model = b.model();
        let omega = model.param("Omega").unwrap();
        let point = analyse(model.as_ref(), omega, &StabilityOptions { method: StabilityMethod::Floquet, ..StabilityOptions::default() }).unwrap();
        let mut got: Vec<f64> = point.modes.iter().map(|m| m.real_part / omega).collect();
        // A complex pair is one mode; two real multipliers are two.
        if got.len() == 1 {
            got.push(got[0]);
        }
        got.sort_by(f64::total_cmp);
        // Where a quadrature point enters reverse flow the coefficients have a kink in psi, which
        // lowers the order of both integrators there: 1e-7 rather than rounding.
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-7 * w.abs().max(0.1), "gamma {gamma}, mu {mu}: exponent {g:.10} vs {w:.10} per revolution");
        }
        eprintln!("gamma {gamma:>4}, e {xe:.2}, cutout {cutout:.2}, mu {mu:.2}: exponents {:.6} {:.6} per rev ({})", got[0], got[1], if got[1] > 0.0 { "unstable" } else { "stable" });
    }
}

#[test]
fn hover_keeps_the_constant_equilibrium_and_forward_flight_the_orbit() {
    let b = Blade { lambda: 0.05, theta0: 0.1, ..Blade::new(8.0, 0.0, 0.2, 0.0) };
    let hover = b.model();
    let omega = hover.param("Omega").unwrap();
    let p = Periodic::new(hover.as_ref(), omega, &Default::default()).unwrap();
    assert!(matches!(p.steady, Steady::Equilibrium(_)), "hover is steady");
    let forward = Blade { mu: 0.3, ..b }.model();
    let p = Periodic::new(forward.as_ref(), omega, &Default::default()).unwrap();
    let Steady::Orbit(orbit) = &p.steady else { panic!("forward flight is periodic") };
    // The orbit closes and its monodromy matrix is the Floquet one (A(t) about the orbit).
    assert!(orbit.residual <= 1e-10 * (1.0 + orbit.x0.iter().fold(0.0f64, |m, x| m.max(x.abs()))));
    let f = blade::stability::floquet(&p, &Default::default()).unwrap();
    let d: DMatrix<f64> = &f.monodromy - &orbit.monodromy;
    assert!(d.amax() <= 1e-8 * orbit.monodromy.amax(), "monodromy of the Floquet analysis vs the shooting's: {:.2e}", d.amax());
    // Modes at a frozen instant are refused with the reason.
    let e = blade::modal::linearise(forward.as_ref(), &Default::default()).unwrap_err();
    assert!(e.to_string().contains("blade periodic"), "{e}");
}

/// `--inflow momentum` in hover: the rigid blade on a central hinge with no cutout and no drag has
/// exactly `C_T = (sigma a/2) cos^3(beta_0)(theta/3 - lambda/2)` and `tan(beta_0) = gamma (theta/8 - lambda/6)`
/// (`codegen/tests/aero.rs`, derived in `docs/validation.md`), and momentum theory `lambda^2 = C_T/2`;
/// the trimmed inflow solves the three, found here by bisection on `lambda`. In forward flight the
/// trimmed inflow balances Glauert's `2 rho A v sqrt(V^2 + v^2)` against the mean thrust, and it falls
/// with the advance ratio.
#[test]
fn momentum_inflow_in_hover_equals_the_closed_form() {
    use blade::stability::inflow::{momentum_inflow, InflowError, MomentumOptions};
    for (gamma, theta) in [(8.0, 0.1), (4.0, 0.14), (12.0, 0.06)] {
        let b = Blade { lambda: 0.02, theta0: theta, ..Blade::new(gamma, 0.0, 0.0, 0.0) };
        let mut model = b.model();
        let p = |m: &dyn blade_core::Model, n: &str| m.param(n).unwrap();
        let trim = momentum_inflow(model.as_mut(), &MomentumOptions::default(), &Default::default(), &Default::default()).unwrap();
        let (a, c, r, nb) = (p(model.as_ref(), "a"), p(model.as_ref(), "chord"), p(model.as_ref(), "R"), p(model.as_ref(), "N_b"));
        let sigma = nb * c / (std::f64::consts::PI * r);
        let residual = |lambda: f64| {
            let beta0 = (gamma * (theta / 8.0 - lambda / 6.0)).atan();
            lambda * lambda - sigma * a / 4.0 * beta0.cos().powi(3) * (theta / 3.0 - lambda / 2.0)
        };
        let (mut lo, mut hi) = (0.0, 0.2);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if residual(mid) < 0.0 { lo = mid } else { hi = mid }
        }
        let closed = 0.5 * (lo + hi);
        assert!((trim.value / closed - 1.0).abs() < 1e-9, "gamma {gamma}, theta {theta}: momentum inflow {} vs closed form {closed}", trim.value);
        assert_eq!(model.param("lambda_i").unwrap(), trim.value, "the model keeps the trimmed inflow");
        eprintln!("gamma {gamma:>4}, theta {theta}: lambda = {:.10} (closed form {closed:.10}), thrust {:.1} N, {} secant steps", trim.value, trim.thrust, trim.iterations);
    }
    // Forward flight: the inflow falls with mu (Glauert).
    let mut last = f64::INFINITY;
    for mu in [0.0, 0.1, 0.2, 0.3] {
        let mut model = Blade { lambda: 0.03, theta0: 0.1, ..Blade::new(8.0, 0.0, 0.2, mu) }.model();
        let trim = momentum_inflow(model.as_mut(), &MomentumOptions::default(), &Default::default(), &Default::default()).unwrap();
        assert!(trim.value < last && trim.value > 0.0, "mu {mu}: lambda {}", trim.value);
        assert!(trim.residual.abs() <= 1e-10 * trim.thrust.abs());
        last = trim.value;
    }
    // The named errors: no momentum description, and an iteration that does not converge (with its residual).
    let mut plain = blade_models::find("articulated_blade").unwrap();
    let e = momentum_inflow(plain.as_mut(), &MomentumOptions::default(), &Default::default(), &Default::default()).unwrap_err();
    assert!(matches!(e, InflowError::NoMomentum(_)), "{e}");
    let mut model = Blade { lambda: 0.03, theta0: 0.1, ..Blade::new(8.0, 0.0, 0.2, 0.0) }.model();
    let e = momentum_inflow(model.as_mut(), &MomentumOptions { max_iterations: 1, ..Default::default() }, &Default::default(), &Default::default()).unwrap_err();
    let InflowError::NotConverged { residual, .. } = &e else { panic!("{e}") };
    assert!(residual.abs() > 0.0 && e.to_string().contains("thrust residual"), "{e}");
    assert_eq!(model.param("lambda_i").unwrap(), 0.03, "a failed trim leaves the inflow as it was");
}

/// The flap stability boundary (the advance ratio where the larger exponent crosses zero) of the
/// linear flap equation, by bisection: with the model's 8-point rule over the span, and with the
/// span integrals exact (split at the reverse-flow kink `u_T = 0`). The 8-point rule meets the kink
/// of `|u_T|`; the boundary moves by less than 0.01 in `mu` (`docs/validation.md`, "Forward flight").
#[test]
fn the_quadrature_at_the_reverse_flow_kink_moves_the_flap_boundary_little() {
    for gamma in [4.0, 8.0] {
        let boundary = |exact: bool| {
            let unstable = |mu: f64| Blade { exact, ..Blade::new(gamma, 0.0, 0.0, mu) }.exponents()[1] > 0.0;
            let (mut lo, mut hi) = (1.8, 2.8);
            assert!(!unstable(lo) && unstable(hi));
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if unstable(mid) { hi = mid } else { lo = mid }
            }
            0.5 * (lo + hi)
        };
        let (gauss, exact) = (boundary(false), boundary(true));
        assert!((gauss - exact).abs() < 0.01, "gamma {gamma}: boundary {gauss} (8 points) vs {exact} (exact span integrals)");
        eprintln!("gamma {gamma}: flap instability from mu = {gauss:.4} (8-point rule), {exact:.4} (exact span integrals)");
    }
}

/// First-harmonic harmonic balance with a hinge offset, by hand (`docs/validation.md`, "Forward
/// flight"): sections from the hinge (`x_e`) to the tip, `nu^2 = 1 + 3 x_e/(2 L)`, with the span
/// moments `A1 = int rho (x_e + rho)^2`, `A2 = int rho (x_e + rho)`, `A3 = int rho`,
/// `B1 = int rho^2 (x_e + rho)` over `[0, L]` and `g = gamma/2`:
///
/// ```text
/// nu^2 b_0 + g mu x_e A3 b_1c/2                 = g (theta (A1 + mu^2 A3/2) - lambda A2)
/// g mu A2 b_0 + (nu^2 - 1) b_1c + g (B1 + mu^2 A3/4) b_1s = 0
///             - g (B1 - mu^2 A3/4) b_1c + (nu^2 - 1) b_1s = g mu (2 A2 theta - lambda A3)
/// ```
///
/// against the periodic response of the generated model; the truncation (the second harmonic's
/// feedback) is of order `mu^2` of the first harmonics: within 0.5 % of the coning at `mu = 0.1`,
/// 2 % at `mu = 0.2`.
#[test]
fn first_harmonic_flapping_with_hinge_offset_by_harmonic_balance() {
    for (xe, mu, bound) in [(0.05, 0.1, 5e-3), (0.1, 0.1, 5e-3), (0.05, 0.2, 2e-2), (0.1, 0.2, 2e-2)] {
        let b = Blade { lambda: 0.5e-4, theta0: 1e-4, ..Blade::new(8.0, xe, xe, mu) };
        let l = 1.0 - xe;
        let a1 = xe * xe * l * l / 2.0 + 2.0 * xe * l.powi(3) / 3.0 + l.powi(4) / 4.0;
        let a2 = xe * l * l / 2.0 + l.powi(3) / 3.0;
        let a3 = l * l / 2.0;
        let b1 = xe * l.powi(3) / 3.0 + l.powi(4) / 4.0;
        let (g, nu2, th, la) = (b.gamma / 2.0, b.nu2(), b.theta0, b.lambda);
        let m = nalgebra::Matrix3::new(nu2, g * mu * xe * a3 / 2.0, 0.0, g * mu * a2, nu2 - 1.0, g * (b1 + mu * mu * a3 / 4.0), 0.0, -g * (b1 - mu * mu * a3 / 4.0), nu2 - 1.0);
        let rhs = nalgebra::Vector3::new(g * (th * (a1 + mu * mu * a3 / 2.0) - la * a2), 0.0, g * mu * (2.0 * a2 * th - la * a3));
        let hb = m.lu().solve(&rhs).unwrap();
        let model = b.model();
        let omega = model.param("Omega").unwrap();
        let orbit = periodic_orbit(model.as_ref(), omega, &ShootingOptions::default()).unwrap();
        let got = &harmonics(model.as_ref(), &orbit, 2, 128, &ShootingOptions::default()).unwrap()[0];
        for (k, name) in ["beta_0", "beta_1c", "beta_1s"].iter().enumerate() {
            let d = (got[k] - hb[k]) / hb[0];
            assert!(d.abs() <= bound, "e {xe}, mu {mu}: {name} {:.6e} vs harmonic balance {:.6e} ({:+.3} % of beta_0)", got[k], hb[k], 100.0 * d);
            eprintln!("e {xe}, mu {mu}: {name} {:.6e}, harmonic balance {:.6e} ({:+.3} % of beta_0)", got[k], hb[k], 100.0 * d);
        }
    }
}

/// The articulated blade (flap, lag and pitch; `articulated_blade_aero`) in reverse flow: the
/// small-angle lift's in-plane term `sgn(u_c) u_n (theta u_c + u_n)` jumps where a section point's
/// `u_c` changes sign, and drives the lag and pitch coordinates. The fundamental matrix of the
/// variational equations over one revolution (what the shooting and the Floquet analysis
/// integrate) against central differences of the flow (which integrates only the state, through
/// each crossing). Measured on the periodic orbits: without the crossings' saltation matrices the
/// monodromy differs by 2.4e-4 (`mu = 0.4`) and 3.5e-2 (`mu = 0.8`) of its size, with them by
/// 2e-8 (the differences' own error). The test starts from the blade at rest (no orbit needed:
/// the saltation belongs to every trajectory): 1.3e-7 of 6.5 with it, 1.8e-2 without.
#[test]
fn the_variational_equations_cross_the_jumps_of_reverse_flow_with_their_saltation_matrices() {
    let options = ShootingOptions::default();
    let mut m = blade_models::find("articulated_blade_aero").unwrap();
    m.set_param("mu", 0.6).unwrap();
    assert!(m.switching_count() > 0);
    let omega = m.param(m.info().rotor_speed().unwrap().name).unwrap();
    let dim = 2 * m.info().dof();
    let x0 = vec![0.0; dim];
    let period = 2.0 * std::f64::consts::PI / omega;
    let end = blade::stability::orbit::integrate_with_variations(m.as_ref(), &x0, &[0.0, period], &options).unwrap().pop().unwrap();
    let phi = DMatrix::from_column_slice(dim, dim, &end[dim..]);
    let mut differences = DMatrix::<f64>::zeros(dim, dim);
    for j in 0..dim {
        let h = 1e-5;
        let shifted = |s: f64| {
            let mut x = x0.clone();
            x[j] += s;
            blade::stability::orbit::flow(m.as_ref(), &x, omega, &options).unwrap()
        };
        let (up, down) = (shifted(h), shifted(-h));
        for i in 0..dim {
            differences[(i, j)] = (up[i] - down[i]) / (2.0 * h);
        }
    }
    let (d, scale) = ((&phi - &differences).amax(), differences.amax());
    eprintln!("articulated_blade_aero, mu 0.6, from rest: Phi(T) against the differences of the flow: {d:.3e} of {scale:.3e}");
    assert!(d <= 1e-6 * scale, "Phi(T) differs from the flow's differences by {d:.3e} (of {scale:.3e})");
}
