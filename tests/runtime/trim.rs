//! Trim (`blade::stability::trim`) against the textbook's closed forms, and the four-bladed rotor
//! on its held hub against the single blade (`docs/validation.md`, "Trim and hub loads").
//!
//! The references are written here from the derivations in the docs: the hover relations of the
//! rigid central-hinge blade (exact for the model: the coning's cosines kept), and the first-harmonic
//! relations of the wind-tunnel trim (small angles, uniform inflow, no reverse flow; Johnson,
//! *Rotorcraft Aeromechanics*, ch. 5), derived by harmonic balance of the flap equation.

use blade::hold::Held;
use blade::stability::inflow::Inflow;
use blade::stability::trim::{trim, Target, TrimOptions};
use blade_core::Model;

fn blade_model(sets: &[(&str, f64)]) -> Held {
    let mut m = blade_models::find("flap_blade_aero").unwrap();
    for (n, v) in sets {
        m.set_param(n, *v).unwrap();
    }
    Held::new(m, &[]).unwrap()
}

fn index(m: &dyn Model, names: &[&str]) -> Vec<usize> {
    names.iter().map(|n| m.info().parameter_index(n).unwrap()).collect()
}

/// The central-hinge blade with no cutout or drag: `sigma a` and the Lock number.
const CENTRAL: [(&str, f64); 3] = [("e_h", 0.0), ("cutout", 0.0), ("cd0", 0.0)];

fn solidity(m: &dyn Model) -> f64 {
    let p = |n: &str| m.param(n).unwrap();
    p("N_b") * p("chord") / (std::f64::consts::PI * p("R"))
}

/// Hover: `lambda = sqrt(C_T/2)` and the exact relations of the rigid central-hinge blade,
/// `C_T = (sigma a/2) cos^3 b_0 (theta/3 - lambda/2)`, `tan b_0 = gamma (theta/8 - lambda/6)`,
/// solved for `theta` by fixed-point iteration; against the small-angle `6 C_T/(sigma a) + 3 lambda/2`.
#[test]
fn hover_collective_meets_the_blade_element_momentum_relations() {
    for (gamma, ct) in [(8.0, 0.004), (8.0, 0.008), (5.0, 0.006), (12.0, 0.005)] {
        let mut m = blade_model(&[CENTRAL[0], CENTRAL[1], CENTRAL[2], ("gamma_lock", gamma), ("mu", 0.0)]);
        let sa = solidity(&m) * m.param("a").unwrap();
        let controls = index(&m, &["theta_0"]);
        let t = trim(&mut m, &controls, &[Target::ThrustCoefficient(ct)], Inflow::Momentum, &TrimOptions::default()).unwrap();
        let theta = t.unknowns[0].1;
        let lambda = (ct / 2.0).sqrt();
        assert!((t.unknowns[1].1 - lambda).abs() < 1e-9 * lambda, "lambda {} vs {lambda}", t.unknowns[1].1);
        let mut exact = 6.0 * ct / sa + 1.5 * lambda;
        for _ in 0..200 {
            let b0 = (gamma * (exact / 8.0 - lambda / 6.0)).atan();
            exact = 3.0 * (2.0 * ct / (sa * b0.cos().powi(3)) + lambda / 2.0);
        }
        let small = 6.0 * ct / sa + 1.5 * lambda;
        println!("gamma {gamma} C_T {ct}: theta_0 {theta:.10} exact {exact:.10} ({:.2e}) small-angle {small:.6} ({:+.3} %), {} iterations", (theta - exact).abs() / exact, 100.0 * (small - theta) / theta, t.iterations);
        assert!((theta - exact).abs() < 1e-8 * exact, "theta {theta} vs {exact}");
        assert!(!t.periodic);
        assert!(t.targets.iter().all(|a| a.residual.abs() <= 1e-9));
    }
}

/// The textbook wind-tunnel trim (tip-path plane perpendicular to the shaft, `beta_1c = beta_1s = 0`)
/// of the rigid central-hinge blade with uniform inflow: from the harmonic balance of
/// `docs/validation.md`, "Forward flight", with the cyclic pitch kept,
/// `theta_1s = -(8 mu theta_0/3 - 2 mu lambda)/(1 + 3 mu^2/2)`, `theta_1c = (4 mu b_0/3)/(1 + mu^2/2)`,
/// `2 C_T/(sigma a) = theta_0 (1/3 + mu^2/2) + mu theta_1s/2 - lambda/2`,
/// `b_0 = (gamma/2)(theta_0 (1 + mu^2)/4 + mu theta_1s/3 - lambda/3)`.
fn textbook(mu: f64, lambda: f64, gamma: f64, ct_over_sa: f64, reverse: bool) -> [f64; 3] {
    // theta_1s = p theta_0 + q; 2 C_T/(sigma a) = theta_0 (1/3 + mu^2/2 + mu p/2) + mu q/2 - lambda/2
    // (- lambda mu^2/4 with the reverse-flow circle: the mean of int |u_T| dx is 1/2 + mu^2/4).
    let d = 1.0 + 1.5 * mu * mu;
    let (p, q) = (-(8.0 / 3.0) * mu / d, 2.0 * mu * lambda / d);
    let inflow = lambda / 2.0 + if reverse { lambda * mu * mu / 4.0 } else { 0.0 };
    let theta0 = (2.0 * ct_over_sa - mu * q / 2.0 + inflow) / (1.0 / 3.0 + mu * mu / 2.0 + mu * p / 2.0);
    let theta1s = p * theta0 + q;
    let b0 = gamma / 2.0 * (theta0 * (1.0 + mu * mu) / 4.0 + mu * theta1s / 3.0 - lambda / 3.0);
    let theta1c = (4.0 / 3.0) * mu * b0 / (1.0 + mu * mu / 2.0);
    [theta0, theta1c, theta1s]
}

fn sci(v: &[f64]) -> Vec<String> {
    v.iter().map(|x| format!("{x:.2e}")).collect()
}

fn wind_tunnel(m: &mut Held, ct: f64, flapping: &str, inflow: Inflow) -> blade::stability::trim::Trim {
    let controls = index(m, &["theta_0", "theta_1c", "theta_1s"]);
    let targets = [Target::ThrustCoefficient(ct), Target::Flapping { coordinate: flapping.to_owned(), cos: 0.0, sin: 0.0 }];
    trim(m, &controls, &targets, inflow, &TrimOptions::default()).unwrap()
}

#[test]
fn wind_tunnel_trim_meets_the_first_harmonic_relations() {
    let (gamma, lambda, ct) = (8.0, 0.04, 0.0008);
    let mut worst_small_mu: f64 = 0.0;
    for mu in [0.05, 0.1, 0.2, 0.3, 0.4, 0.5] {
        let mut m = blade_model(&[CENTRAL[0], CENTRAL[1], CENTRAL[2], ("gamma_lock", gamma), ("mu", mu), ("lambda_i", lambda)]);
        let sa = solidity(&m) * m.param("a").unwrap();
        let t = wind_tunnel(&mut m, ct, "beta", Inflow::AsSet);
        let reference = textbook(mu, lambda, gamma, ct / sa, false);
        let reverse = textbook(mu, lambda, gamma, ct / sa, true);
        let got: Vec<f64> = t.unknowns.iter().map(|u| u.1).collect();
        // Differences relative to the collective (the cyclics vanish with mu).
        let diff: Vec<f64> = got.iter().zip(reference).map(|(g, r)| (g - r).abs() / reference[0]).collect();
        let diff_reverse: Vec<f64> = got.iter().zip(reverse).map(|(g, r)| (g - r).abs() / reference[0]).collect();
        println!("mu {mu}: trim {got:.6?} textbook {reference:.6?} differences/theta_0 {:?} with reverse flow {reverse:.6?} {:?} ({} iterations)", sci(&diff), sci(&diff_reverse), t.iterations);
        assert!(t.periodic);
        let (plain, corrected) = (diff.iter().copied().fold(0.0, f64::max), diff_reverse.iter().copied().fold(0.0, f64::max));
        // The model keeps the reverse-flow circle (x < -mu sin psi), whose inflow term is the
        // leading (mu^2) difference, then its mu^3 terms, the second harmonics and the coning's
        // cosines (b_0 ~ 0.017 rad: 3e-4) that the first-harmonic relations drop.
        let bound = if mu <= 0.1 { (5e-3, 5e-4) } else if mu <= 0.2 { (3e-2, 1e-2) } else if mu <= 0.3 { (8e-2, 4e-2) } else { (0.5, 0.5) };
        assert!(plain < bound.0 && corrected < bound.1, "mu {mu}: {diff:?} {diff_reverse:?}");
        assert!(corrected < plain, "mu {mu}");
        if mu <= 0.1 {
            worst_small_mu = worst_small_mu.max(corrected);
        }
    }
    assert!(worst_small_mu < 5e-4, "{worst_small_mu}");
}

/// Trimmed with momentum inflow, the inflow found is Glauert's at the trimmed thrust, and trimming
/// again with that inflow as set gives the same controls.
#[test]
fn momentum_and_uniform_inflow_trim_to_the_same_controls() {
    let mut m = blade_model(&[CENTRAL[0], CENTRAL[1], CENTRAL[2], ("mu", 0.15)]);
    let t = wind_tunnel(&mut m, 0.006, "beta", Inflow::Momentum);
    let lambda = t.unknowns[3].1;
    let mut again = blade_model(&[CENTRAL[0], CENTRAL[1], CENTRAL[2], ("mu", 0.15), ("lambda_i", lambda)]);
    let u = wind_tunnel(&mut again, 0.006, "beta", Inflow::AsSet);
    for k in 0..3 {
        assert!((t.unknowns[k].1 - u.unknowns[k].1).abs() < 1e-8, "{:?} vs {:?}", t.unknowns, u.unknowns);
    }
    // Glauert in the hub plane: lambda = C_T/(2 sqrt(mu^2 + lambda^2)).
    assert!((lambda - 0.006 / (2.0 * (0.15f64.powi(2) + lambda * lambda).sqrt())).abs() < 1e-9);
}

#[test]
fn a_trim_out_of_reach_reports_its_best_point() {
    // A tolerance no iteration reaches: the error names the best point and its residuals, and the
    // model keeps the best point.
    let mut m = blade_model(&[("mu", 0.0)]);
    let controls = index(&m, &["theta_0"]);
    let options = TrimOptions { max_iterations: 3, tolerance: 1e-300, ..TrimOptions::default() };
    let e = trim(&mut m, &controls, &[Target::ThrustCoefficient(0.005)], Inflow::Momentum, &options).unwrap_err().to_string();
    assert!(e.contains("did not converge in 3 iterations") && e.contains("theta_0 = ") && e.contains("C_T = ") && e.contains("momentum thrust = "), "{e}");
    assert!((m.param("theta_0").unwrap() - 0.1).abs() > 1e-3);
    let e = trim(&mut m, &controls, &[Target::Flapping { coordinate: "beta".into(), cos: 0.0, sin: 0.0 }], Inflow::AsSet, &options).unwrap_err().to_string();
    assert!(e.contains("1 unknowns (theta_0) for 2 equations"), "{e}");
    let e = trim(&mut m, &controls, &[Target::Flapping { coordinate: "betta".into(), cos: 0.0, sin: 0.0 }], Inflow::AsSet, &options).unwrap_err().to_string();
    assert!(e.contains("no coordinate `betta`") && e.contains("beta"), "{e}");
}

use super::forward_flight::GAUSS8;

/// The linear flap equation of the central-hinge blade with the sign of `u_T` kept (reverse flow),
/// `b'' + b = (gamma/2) int_0^1 x |u_T| (theta u_T - lambda - x b' - mu b cos psi) dx`,
/// `u_T = x + mu sin psi`, the span by the model's 8-point rule; its periodic solution by RK4
/// (4096 steps per revolution, `x0 = (I - Phi)^-1 x_p(2 pi)`), and the thrust
/// `2 C_T/(sigma a) = mean int_0^1 |u_T| (theta u_T - lambda - x b' - mu b cos psi) dx` along it.
/// Returns `[2 C_T/(sigma a), b_1c, b_1s]` at the controls `[theta_0, theta_1c, theta_1s]`.
fn linear_blade(mu: f64, lambda: f64, gamma: f64, u: [f64; 3]) -> [f64; 3] {
    let loads = |psi: f64, b: f64, db: f64| -> (f64, f64) {
        let (s, c) = psi.sin_cos();
        let theta = u[0] + u[1] * c + u[2] * s;
        let (mut moment, mut thrust) = (0.0, 0.0);
        for &(x, w) in &GAUSS8 {
            for node in [0.5 - 0.5 * x, 0.5 + 0.5 * x] {
                let ut = node + mu * s;
                let f = 0.5 * w * ut.abs() * (theta * ut - lambda - node * db - mu * b * c);
                moment += node * f;
                thrust += f;
            }
        }
        (moment, thrust)
    };
    let rate = |psi: f64, x: [f64; 2], forced: bool| -> [f64; 2] {
        let (m, _) = if forced { loads(psi, x[0], x[1]) } else {
            // The homogeneous part: the loads at zero pitch and inflow, linear in b.
            let (s, c) = psi.sin_cos();
            let mut m = 0.0;
            for &(xg, w) in &GAUSS8 {
                for node in [0.5 - 0.5 * xg, 0.5 + 0.5 * xg] {
                    m += node * 0.5 * w * (node + mu * s).abs() * (-node * x[1] - mu * x[0] * c);
                }
            }
            (m, 0.0)
        };
        [x[1], 0.5 * gamma * m - x[0]]
    };
    const STEPS: usize = 4096;
    let h = 2.0 * std::f64::consts::PI / STEPS as f64;
    let run = |x0: [f64; 2], forced: bool, mut visit: Box<dyn FnMut(f64, [f64; 2]) + '_>| -> [f64; 2] {
        let mut x = x0;
        for i in 0..STEPS {
            let psi = i as f64 * h;
            visit(psi, x);
            let add = |a: [f64; 2], k: [f64; 2], f: f64| [a[0] + f * k[0], a[1] + f * k[1]];
            let k1 = rate(psi, x, forced);
            let k2 = rate(psi + h / 2.0, add(x, k1, h / 2.0), forced);
            let k3 = rate(psi + h / 2.0, add(x, k2, h / 2.0), forced);
            let k4 = rate(psi + h, add(x, k3, h), forced);
            x = [x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])];
        }
        x
    };
    let (a, b) = (run([1.0, 0.0], false, Box::new(|_, _| {})), run([0.0, 1.0], false, Box::new(|_, _| {})));
    let p = run([0.0, 0.0], true, Box::new(|_, _| {}));
    // x0 = (I - Phi)^-1 p with Phi = [a b] (columns).
    let (m00, m01, m10, m11) = (1.0 - a[0], -b[0], -a[1], 1.0 - b[1]);
    let det = m00 * m11 - m01 * m10;
    let x0 = [(m11 * p[0] - m01 * p[1]) / det, (-m10 * p[0] + m00 * p[1]) / det];
    let mut sums = [0.0; 3];
    run(x0, true, Box::new(|psi, x| {
        let (_, t) = loads(psi, x[0], x[1]);
        sums[0] += t / STEPS as f64;
        sums[1] += 2.0 * x[0] * psi.cos() / STEPS as f64;
        sums[2] += 2.0 * x[0] * psi.sin() / STEPS as f64;
    }));
    sums
}

/// The wind-tunnel trim of the linear flap equation with reverse flow (linear in the controls:
/// solved from four evaluations), against the model's trim at every advance ratio: only the
/// model's nonlinearity (the coning's cosines, `b_0 ~ 0.017` rad) separates them, where the
/// textbook relations leave out the reverse-flow circle and the higher harmonics.
#[test]
fn wind_tunnel_trim_equals_the_linear_flap_equation_with_reverse_flow() {
    let (gamma, lambda, ct) = (8.0, 0.04, 0.0008);
    for mu in [0.1, 0.3, 0.5] {
        let mut m = blade_model(&[CENTRAL[0], CENTRAL[1], CENTRAL[2], ("gamma_lock", gamma), ("mu", mu), ("lambda_i", lambda)]);
        let sa = solidity(&m) * m.param("a").unwrap();
        let t = wind_tunnel(&mut m, ct, "beta", Inflow::AsSet);
        let base = linear_blade(mu, lambda, gamma, [0.0; 3]);
        let mut a = nalgebra::Matrix3::zeros();
        for c in 0..3 {
            let mut e = [0.0; 3];
            e[c] = 1.0;
            let col = linear_blade(mu, lambda, gamma, e);
            for r in 0..3 {
                a[(r, c)] = col[r] - base[r];
            }
        }
        let want = nalgebra::Vector3::new(2.0 * ct / sa - base[0], -base[1], -base[2]);
        let u = a.lu().solve(&want).unwrap();
        let got = [t.unknowns[0].1, t.unknowns[1].1, t.unknowns[2].1];
        let diff: Vec<f64> = (0..3).map(|k| (got[k] - u[k]).abs() / u[0]).collect();
        println!("mu {mu}: trim {got:.6?} linear flap equation {:.6?} differences/theta_0 {:?}", [u[0], u[1], u[2]], sci(&diff));
        assert!(diff.iter().all(|d| *d < 1e-3), "mu {mu}: {diff:?}");
    }
}
