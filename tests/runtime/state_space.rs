//! The state-space model of `blade linearise` (`blade::modal::state_space`) against a closed form
//! and against the nonlinear model itself:
//!
//! 1. `hinged_flap_arm`: `m l^2 beta'' = -m l Omega^2 sin(beta) (a + l cos(beta)) - k beta - m g l cos(beta)`
//!    linearised by hand about the equilibrium found by bisection on that equation (not Newton).
//! 2. `lag_flap` (the paper's blade, two forcible coordinates): `B u` against the generated
//!    `acceleration` with the force `u` at the equilibrium (exact: `F(q*, 0) = 0`), `A` against
//!    central differences of the generated `acceleration` (no Jacobian), `C = I`, `D = 0`, signal
//!    names and units.

use blade::modal::{linearise, state_space, NewtonOptions};
use nalgebra::DMatrix;

fn model(name: &str, set: &[(&str, f64)]) -> Box<dyn blade_core::Model> {
    let mut m = blade_models::find(name).unwrap();
    for (p, v) in set {
        m.set_param(p, *v).unwrap();
    }
    m
}

#[test]
fn hinged_flap_arm_matches_the_hand_linearisation() {
    for (omega, g, k) in [(10.0, 9.81, 100.0), (30.0, 9.81, 0.0), (0.0, 0.0, 50.0)] {
        let m = model("hinged_flap_arm", &[("Omega", omega), ("g", g), ("k", k)]);
        let p = |n: &str| m.param(n).unwrap();
        let (a, l, mass) = (p("a"), p("l"), p("m"));
        let f = |b: f64| -mass * l * omega * omega * b.sin() * (a + l * b.cos()) - k * b - mass * g * l * b.cos();
        // Bisection on [-pi/2, pi/2]: f(-pi/2) > 0 > f(pi/2) for these parameters.
        let (mut lo, mut hi) = (-std::f64::consts::FRAC_PI_2 + 1e-9, std::f64::consts::FRAC_PI_2 - 1e-9);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let b = 0.5 * (lo + hi);
        let df = -mass * l * omega * omega * (b.cos() * (a + l * b.cos()) - l * b.sin() * b.sin()) - k + mass * g * l * b.sin();
        let lin = linearise(m.as_ref(), &NewtonOptions::default()).unwrap();
        let ss = state_space(&lin, m.info()).unwrap();
        assert!((ss.equilibrium[0] - b).abs() < 1e-12, "equilibrium {} vs bisection {b}", ss.equilibrium[0]);
        let hand = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, df / (mass * l * l), 0.0]);
        let err = (&ss.a - &hand).abs().max() / hand.abs().max();
        assert!(err < 1e-12, "Omega {omega}: A = {} vs hand {hand} ({err:e})", ss.a);
        assert_eq!(ss.b.ncols(), 0, "the arm's coordinate is not forcible");
        assert_eq!(ss.states.iter().map(|s| (s.name.as_str(), s.unit.as_str())).collect::<Vec<_>>(), [("beta", "rad"), ("beta_dot", "rad/s")]);
    }
}

#[test]
fn lag_flap_state_space_matches_the_nonlinear_model() {
    for gamma in [0.0, 20f64.to_radians(), -45f64.to_radians()] {
        let m = model("lag_flap", &[("gamma", gamma)]);
        let n = m.info().dof();
        let lin = linearise(m.as_ref(), &NewtonOptions::default()).unwrap();
        let ss = state_space(&lin, m.info()).unwrap();
        let q0 = ss.equilibrium.clone();
        assert_eq!((ss.a.shape(), ss.b.shape(), ss.c.shape(), ss.d.shape()), ((2 * n, 2 * n), (2 * n, 2), (2 * n, 2 * n), (2 * n, 2)));
        assert_eq!(ss.c, DMatrix::identity(2 * n, 2 * n));
        assert!(ss.d.iter().all(|&x| x == 0.0));
        assert_eq!(ss.inputs.iter().map(|s| (s.name.as_str(), s.unit.as_str())).collect::<Vec<_>>(), [("Q_zeta", "N m"), ("Q_beta", "N m")]);
        let accel = |q: &[f64], qd: &[f64], u: &[f64]| {
            let mut a = vec![0.0; n];
            m.acceleration(0.0, q, qd, u, &mut a).unwrap();
            a
        };
        // B: the acceleration of a unit force on each coordinate, at rest at the equilibrium.
        for j in 0..2 {
            let mut u = vec![0.0; n];
            u[j] = 1.0;
            let a = accel(&q0, &vec![0.0; n], &u);
            let a0 = accel(&q0, &vec![0.0; n], &vec![0.0; n]);
            for i in 0..n {
                assert!(ss.b[(i, j)] == 0.0);
                let want = a[i] - a0[i];
                assert!((ss.b[(n + i, j)] - want).abs() <= 1e-12 * want.abs().max(1e-300), "B[{}][{j}] = {} vs {want}", n + i, ss.b[(n + i, j)]);
            }
        }
        // A: central differences of the acceleration (relative step 1e-6).
        let mut worst = 0.0f64;
        let scale = ss.a.abs().max();
        for j in 0..2 * n {
            let h = 1e-6;
            let (mut qp, mut qm, mut vp, mut vm) = (q0.clone(), q0.clone(), vec![0.0; n], vec![0.0; n]);
            if j < n {
                qp[j] += h;
                qm[j] -= h;
            } else {
                vp[j - n] += h;
                vm[j - n] -= h;
            }
            let (ap, am) = (accel(&qp, &vp, &vec![0.0; n]), accel(&qm, &vm, &vec![0.0; n]));
            for i in 0..n {
                let fd = (ap[i] - am[i]) / (2.0 * h);
                worst = worst.max((ss.a[(n + i, j)] - fd).abs() / scale);
            }
            for i in 0..n {
                assert_eq!(ss.a[(i, j)], if j == n + i { 1.0 } else { 0.0 });
            }
        }
        assert!(worst < 1e-6, "gamma {gamma}: A against central differences: {worst:e}");
        eprintln!("lag_flap gamma = {gamma:.4}: A vs central differences {worst:.1e} (relative to max |A|)");
    }
}
