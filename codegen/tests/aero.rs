//! Blade-element aerodynamics of the recursive derivation against the rigid blade's closed forms.
//!
//! `fixtures/aero_flap_blade.toml`: a rigid blade on a central flap hinge in hover with uniform
//! inflow, on a mast that may heave. Its flap equation, derived by hand in the fixture's header and
//! in `docs/validation.md` ("Aerodynamics"), gives exactly (the quadrature is exact for the span
//! integrals of `r^2` and `r^3`): the coning `tan beta_0 = gamma (theta/8 - lambda/6)`, the flap
//! frequency `Omega` (1/rev), the damping ratio `(gamma/16) cos beta_0`, and the thrust (the heave
//! force) `C_T = (sigma a/2) cos^3 beta_0 (theta/3 - lambda/2)`; momentum theory's inflow follows. The equations are evaluated on the IR
//! ([`codegen::eval`]); the equilibrium is found here by bisection on `F(beta, 0)`.

use std::path::Path;

use codegen::eval::evaluate;
use codegen::Derivation;

fn fixture(name: &str) -> blade_schema::Description {
    blade_schema::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)).unwrap()
}

#[test]
fn rigid_blade_in_hover_has_the_lock_number_damping_coning_and_thrust() {
    let m = codegen::derive_by(fixture("aero_flap_blade.toml"), Derivation::Recursive).unwrap();
    let index = |n: &str| m.header.parameters.iter().position(|p| p.name == n).unwrap();
    // Coordinates: z_h (0), beta (1); matrices column-major.
    let (z, b) = (0usize, 1usize);
    for (gamma, theta, lambda) in [(8.0, 0.0, 0.0), (8.0, 0.1, 0.05), (4.0, 0.15, 0.07), (12.0, 0.05, 0.0), (8.0, 0.0, 0.04)] {
        let mut p: Vec<f64> = m.header.parameters.iter().map(|p| p.default).collect();
        p[index("gamma_lock")] = gamma;
        p[index("theta")] = theta;
        p[index("lambda_i")] = lambda;
        let (omega, radius, chord, a) = (p[index("Omega")], p[index("R")], p[index("chord")], p[index("a")]);
        let f = |beta: f64| evaluate(&m, &p, 0.3, &[0.0, beta], &[0.0, 0.0]).forces;
        let (mut lo, mut hi) = (-1.2, 1.2);
        assert!(f(lo)[b] > 0.0 && f(hi)[b] < 0.0);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if f(mid)[b] > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let beta0 = 0.5 * (lo + hi);
        let closed = (gamma * (theta / 8.0 - lambda / 6.0)).atan();
        assert!((beta0 - closed).abs() < 1e-12, "gamma {gamma}, theta {theta}, lambda {lambda}: coning {beta0} vs atan(gamma (theta/8 - lambda/6)) = {closed}");
        let v = evaluate(&m, &p, 0.3, &[0.0, beta0], &[0.0, 0.0]);
        let n = 2;
        let (mass, k, c) = (v.mass_matrix[b + n * b], -v.jacobian_q[b + n * b], -v.jacobian_qd[b + n * b]);
        let natural = (k / mass).sqrt();
        let zeta = c / (2.0 * (k * mass).sqrt());
        assert!((natural / omega - 1.0).abs() < 1e-12, "flap frequency {natural} vs Omega {omega}");
        let want = gamma / 16.0 * beta0.cos();
        assert!((zeta / want - 1.0).abs() < 1e-12, "gamma {gamma}: damping ratio {zeta} vs (gamma/16) cos(beta_0) = {want}");
        // The thrust: the heave coordinate's generalised force at rest.
        let rho = gamma * p[index("m_b")] * radius * radius / (3.0 * a * chord * radius.powi(4));
        let ct = v.forces[z] / (rho * std::f64::consts::PI * radius.powi(2) * (omega * radius).powi(2));
        let sigma = chord / (std::f64::consts::PI * radius);
        let ct_closed = sigma * a / 2.0 * beta0.cos().powi(3) * (theta / 3.0 - lambda / 2.0);
        assert!((ct - ct_closed).abs() <= 1e-12 * ct_closed.abs().max(1e-6), "C_T {ct} vs (sigma a/2) cos^3(beta_0) (theta/3 - lambda/2) = {ct_closed}");
        eprintln!("gamma {gamma:>4}, theta {theta:.2}, lambda {lambda:.2}: beta_0 {beta0:.6} rad, nu {:.12}, zeta {zeta:.9} (gamma/16 cos beta_0 = {want:.9}), C_T {ct:.6e}", natural / omega);
    }
}

/// Momentum theory in hover: the inflow `lambda = sqrt(C_T/2)` that the blade's own thrust gives, by
/// fixed-point iteration on the generated forces, against the closed form of the small-angle rotor
/// (`lambda^2 = (sigma a/4)(theta/3 - lambda/2)` at small coning, solved as a quadratic).
#[test]
fn momentum_inflow_from_the_blades_thrust() {
    let m = codegen::derive_by(fixture("aero_flap_blade.toml"), Derivation::Recursive).unwrap();
    let index = |n: &str| m.header.parameters.iter().position(|p| p.name == n).unwrap();
    let mut p: Vec<f64> = m.header.parameters.iter().map(|p| p.default).collect();
    // A light blade (small coning), so that cos(beta_0)^3 is 1 to 1e-6, and a solidity of 4 blades
    // carried by one: the thrust of one blade times 4.
    p[index("gamma_lock")] = 0.01;
    p[index("theta")] = 0.14;
    let (omega, radius, chord, a) = (p[index("Omega")], p[index("R")], p[index("chord")], p[index("a")]);
    let blades = 4.0;
    let rho = p[index("gamma_lock")] * p[index("m_b")] * radius * radius / (3.0 * a * chord * radius.powi(4));
    let mut lambda: f64 = 0.05;
    for _ in 0..25 {
        p[index("lambda_i")] = lambda;
        let f = |beta: f64| evaluate(&m, &p, 0.0, &[0.0, beta], &[0.0, 0.0]).forces;
        let (mut lo, mut hi) = (-1.0, 1.0);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if f(mid)[1] > 0.0 { lo = mid } else { hi = mid }
        }
        let thrust = blades * f(0.5 * (lo + hi))[0];
        let ct = thrust / (rho * std::f64::consts::PI * radius.powi(2) * (omega * radius).powi(2));
        lambda = (ct / 2.0).sqrt();
    }
    let (sigma, theta) = (blades * chord / (std::f64::consts::PI * radius), p[index("theta")]);
    // lambda^2 + (sigma a/8) lambda - (sigma a/12) theta = 0.
    let k = sigma * a / 8.0;
    let closed = (-k + (k * k + 4.0 * sigma * a / 12.0 * theta).sqrt()) / 2.0;
    assert!((lambda / closed - 1.0).abs() < 1e-5, "momentum inflow {lambda} vs {closed}");
    eprintln!("momentum inflow: lambda {lambda:.8} (closed form {closed:.8}), C_T {:.6e}", 2.0 * lambda * lambda);
}

/// The full-angle form (`form = "full-angle"`): lift perpendicular and drag along the exact
/// air-relative velocity with `c_l = (a/2) sin(2 alpha)`, `alpha = theta + atan2(u_n, u_c)`. At
/// large pitch and inflow (where the small-angle form is far off) the blade's thrust and flap moment
/// at rest equal the span integrals of those loads written here from `atan2` and `sin` directly
/// (composite Simpson, 20,000 intervals); 64 Gauss points make the model's quadrature error
/// negligible.
#[test]
fn full_angle_loads_follow_the_exact_flow_angle() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/aero_flap_blade.toml")).unwrap();
    let text = text.replacen("points = 8", "points = 64\nform = \"full-angle\"", 1).replacen("pitch = \"theta\"", "pitch = \"theta\"\ndrag = \"0.02\"", 1);
    let small = blade_schema::parse_str(Path::new("aero_flap_blade.toml"), &text.replacen("form = \"full-angle\"", "form = \"small-angle\"", 1)).unwrap();
    let full = blade_schema::parse_str(Path::new("aero_flap_blade.toml"), &text).unwrap();
    let small = codegen::derive_by(small, Derivation::Recursive).unwrap();
    let m = codegen::derive_by(full, Derivation::Recursive).unwrap();
    let index = |n: &str| m.header.parameters.iter().position(|p| p.name == n).unwrap();
    for (theta, lambda) in [(0.05, 0.02), (0.4, 0.3), (0.8, 0.6)] {
        let mut p: Vec<f64> = m.header.parameters.iter().map(|p| p.default).collect();
        p[index("theta")] = theta;
        p[index("lambda_i")] = lambda;
        let (omega, radius, chord, a) = (p[index("Omega")], p[index("R")], p[index("chord")], p[index("a")]);
        let rho = p[index("gamma_lock")] * p[index("m_b")] * radius * radius / (3.0 * a * chord * radius.powi(4));
        let v = lambda * omega * radius;
        // Per unit span at r: u_c = Omega r, u_n = -v; normal load f_n = 1/2 rho c U (c_l u_c + c_d u_n).
        let fnorm = |r: f64| {
            let (uc, un) = (omega * r, -v);
            let alpha = theta + un.atan2(uc);
            let u = (uc * uc + un * un).sqrt();
            0.5 * rho * chord * u * (0.5 * a * (2.0 * alpha).sin() * uc + 0.02 * un)
        };
        let n = 20_000;
        let h = radius / n as f64;
        let simpson = |f: &dyn Fn(f64) -> f64| (0..=n).map(|i| f(i as f64 * h) * if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 }).sum::<f64>() * h / 3.0;
        let (thrust, moment) = (simpson(&fnorm), simpson(&|r| r * fnorm(r)));
        let got = evaluate(&m, &p, 0.0, &[0.0, 0.0], &[0.0, 0.0]).forces;
        let approx = evaluate(&small, &p, 0.0, &[0.0, 0.0], &[0.0, 0.0]).forces;
        assert!((got[0] / thrust - 1.0).abs() < 1e-9, "theta {theta}, lambda {lambda}: thrust {} vs {thrust}", got[0]);
        assert!((got[1] / moment - 1.0).abs() < 1e-9, "theta {theta}, lambda {lambda}: flap moment {} vs {moment}", got[1]);
        eprintln!("theta {theta}, lambda {lambda}: full-angle thrust {:.6e} N (integral {thrust:.6e}); small-angle {:.6e} N ({:+.2} %)", got[0], approx[0], 100.0 * (approx[0] / got[0] - 1.0));
    }
}
