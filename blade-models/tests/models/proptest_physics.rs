//! Property tests of every registered model in its physical range.
//!
//! (A model with Pitt–Peters inflow states turns in air: its rotor speed and its non-dimensional
//! parameters are default × [0.5, 2].)
//!
//! For random parameters (by unit: lengths, masses, masses per length and bending
//! stiffnesses the default × [0.5, 2]; zero defaults of lengths [0, 0.5] m, of rotor
//! speeds and dampers [0, 20];
//! rotor speeds [0, 2 × default], stiffnesses and damper coefficients
//! default × [0, 2], angles [-π/4, π/4], accelerations [0, 20] m/s²) and random
//! states (q ∈ [-0.6, 0.6] rad, q' ∈ [-10, 10] rad/s, t ∈ [0, 100] s,
//! Q ∈ [-100, 100] N m):
//!
//! * `M` is finite, symmetric, with a positive diagonal;
//! * `F`, `dF/dq`, `dF/dq'` and the energies are finite;
//! * `acceleration` succeeds with a finite `q''` and `M q'' = F + Q` to a
//!   relative residual of 1e-9 (`|M q'' - (F + Q)|∞ / (|M|∞ |q''|∞ + |F + Q|∞)`).
//!
//! `set_param` with random names and values never panics, refuses unknown names
//! and non-finite values, and leaves the parameters unchanged when it refuses.
//!
//! Each model runs its own deterministic (fixed-seed) proptest runner so that a
//! failure names the model and prints its minimal failing input.

use blade_models::{ModelError, ModelInfo};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};

const CASES: u32 = 512;

/// The cases of one model: [`CASES`] up to 64 coordinates, fewer above, in proportion to the
/// cost of one case (the `N x N` Jacobians by `N` dual-number passes, `N^2`), and never fewer
/// than 24: the 242-coordinate rotor's 512 cases took nine minutes of the unoptimised test build.
fn cases(info: &ModelInfo) -> u32 {
    let n = info.dof().max(64) as u64;
    ((u64::from(CASES) * 64 * 64 / (n * n)) as u32).max(24)
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x000b_1ade_5eed),
        ..Config::default()
    }
}

/// The physical range of a parameter, from its unit and default.
fn range(info: &ModelInfo, index: usize) -> (f64, f64) {
    let (a, b) = scaled(info, index);
    // A negative default (a coupling term of a twisted blade's stiffness, a product of inertia)
    // scales the same way: the range in increasing order.
    (a.min(b), a.max(b))
}

fn scaled(info: &ModelInfo, index: usize) -> (f64, f64) {
    let p = &info.parameters[index];
    let d = p.default;
    // A per-blade factor of a mass or inertia (`m_b_factor_1`) scales it like the mass itself: a
    // blade cannot lose its mass (a factor of a damper may be 0, a failed damper).
    if let Some((base, _)) = p.name.split_once("_factor_")
        && let Some(b) = info.parameters.iter().find(|q| q.name == base)
        && matches!(b.unit, "kg" | "kg m" | "kg m^2" | "kg/m")
    {
        return (0.5 * d, 2.0 * d);
    }
    // Pitt–Peters inflow is normalised by the tip speed and carried by the air: a model with inflow
    // states turns (rotor speed default x [0.5, 2]) in air of some density (its non-dimensional
    // parameters, the Lock number among them, default x [0.5, 2]).
    if info.roles.inflow_states.is_some() && (p.unit == "rad/s" || (p.unit == "1" && d > 0.0)) {
        return (0.5 * d, 2.0 * d);
    }
    // A structural frequency (a flexure's nonrotating frequency, which sets its spring: the hingeless
    // rotors) is not the rotor speed: a flexure does not lose its stiffness.
    if p.unit == "rad/s" && info.roles.rotor_speed != Some(index) && d > 0.0 {
        return (0.5 * d, 2.0 * d);
    }
    match p.unit {
        // Zero defaults (a hub radius, a rotor speed or damping switched off in the
        // non-dimensional unit blade) get a small physical range of their own.
        "m" if d == 0.0 => (0.0, 0.5),
        "rad/s" | "N m s/rad" if d == 0.0 => (0.0, 20.0),
        "m" | "kg" | "kg/m" | "kg m" | "kg m^2" | "N m^2" => (0.5 * d, 2.0 * d),
        "rad/s" => (0.0, 2.0 * d),
        "N m/rad" | "N m s/rad" => (0.0, 2.0 * d),
        "rad" => (-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4),
        "m/s^2" => (0.0, 20.0),
        // Hub springs and dampers (rotors), per-blade factors (1: as the other blades; 0: a failed part).
        "N/m" | "N s/m" | "1" => (0.0, 2.0 * d),
        // Aerodynamic sections: a lift-curve slope, an air density.
        "1/rad" | "kg/m^3" => (0.5 * d, 2.0 * d),
        // A discretised blade's twist rates and section values.
        "rad/m" => (0.5 * d, 2.0 * d),
        other => panic!("model `{}`: parameter `{}` has unit `{other}`, which this test has no physical range for", info.name, p.name),
    }
}

#[derive(Debug, Clone)]
struct Case {
    params: Vec<f64>,
    t: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    qext: Vec<f64>,
}

fn case(info: &'static ModelInfo) -> impl Strategy<Value = Case> {
    let n = info.dof();
    let params: Vec<BoxedStrategy<f64>> = (0..info.parameters.len())
        .map(|i| {
            let (lo, hi) = range(info, i);
            prop_oneof![1 => Just(lo), 1 => Just(hi), 8 => lo..=hi].boxed()
        })
        .collect();
    (
        params,
        0.0f64..=100.0,
        prop::collection::vec(-0.6f64..=0.6, n),
        prop::collection::vec(-10.0f64..=10.0, n),
        prop::collection::vec(-100.0f64..=100.0, n),
    )
        .prop_map(|(params, t, q, qd, qext)| Case { params, t, q, qd, qext })
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn check(info: &'static ModelInfo, c: &Case) -> Result<(), TestCaseError> {
    let n = info.dof();
    let mut model = blade_models::find(info.name).expect("registered model");
    for (p, &v) in info.parameters.iter().zip(&c.params) {
        model.set_param(p.name, v).map_err(|e| TestCaseError::fail(e.to_string()))?;
    }
    prop_assert_eq!(model.params(), c.params.clone());
    let (t, q, qd) = (c.t, c.q.as_slice(), c.qd.as_slice());

    let mut m = vec![f64::NAN; n * n];
    model.mass_matrix(t, q, &mut m);
    prop_assert!(m.iter().all(|x| x.is_finite()), "non-finite M = {m:?}");
    let scale = inf_norm(&m);
    for i in 0..n {
        prop_assert!(m[i + n * i] > 0.0, "M[{i}][{i}] = {} is not positive; M = {m:?}", m[i + n * i]);
        for j in 0..i {
            let (a, b) = (m[i + n * j], m[j + n * i]);
            prop_assert!((a - b).abs() <= 1e-12 * scale, "M not symmetric: M[{i}][{j}] = {a}, M[{j}][{i}] = {b}");
        }
    }

    let mut f = vec![f64::NAN; n];
    model.forces(t, q, qd, &mut f);
    prop_assert!(f.iter().all(|x| x.is_finite()), "non-finite F = {f:?}");
    let mut jq = vec![f64::NAN; n * n];
    model.forces_jacobian_q(t, q, qd, &mut jq);
    prop_assert!(jq.iter().all(|x| x.is_finite()), "non-finite dF/dq = {jq:?}");
    let mut jqd = vec![f64::NAN; n * n];
    model.forces_jacobian_qdot(t, q, qd, &mut jqd);
    prop_assert!(jqd.iter().all(|x| x.is_finite()), "non-finite dF/dq' = {jqd:?}");
    let e = model.energies(t, q, qd);
    prop_assert!(e.kinetic.is_finite() && e.potential.is_finite() && e.jacobi.is_finite(), "non-finite energies {e:?}");
    prop_assert!(e.kinetic >= 0.0, "negative kinetic energy {e:?}");

    let mut qdd = vec![f64::NAN; n];
    let r = model.acceleration(t, q, qd, &c.qext, &mut qdd);
    prop_assert!(r.is_ok(), "acceleration failed: {r:?}");
    prop_assert!(qdd.iter().all(|x| x.is_finite()), "non-finite q'' = {qdd:?}");
    let rhs: Vec<f64> = f.iter().zip(&c.qext).map(|(a, b)| a + b).collect();
    let residual: Vec<f64> = (0..n).map(|i| (0..n).map(|j| m[i + n * j] * qdd[j]).sum::<f64>() - rhs[i]).collect();
    let m_norm = (0..n).map(|i| (0..n).map(|j| m[i + n * j].abs()).sum::<f64>()).fold(0.0, f64::max);
    let denom = m_norm * inf_norm(&qdd) + inf_norm(&rhs);
    let rel = if denom > 0.0 { inf_norm(&residual) / denom } else { inf_norm(&residual) };
    prop_assert!(rel <= 1e-9, "relative residual {rel:e} of M q'' = F + Q (q'' = {qdd:?}, F + Q = {rhs:?}, M = {m:?})");
    Ok(())
}

#[test]
fn every_model_is_finite_and_consistent_in_the_physical_range() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for info in blade_models::models() {
        let mut runner = TestRunner::new(config(cases(info)));
        if let Err(e) = runner.run(&case(info), |c| check(info, &c)) {
            failures.push(format!("model `{}`: {e}", info.name));
        }
        checked += 1;
    }
    assert!(checked >= 4, "expected the four registered models, found {checked}");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

fn name_strategy(info: &'static ModelInfo) -> impl Strategy<Value = String> {
    let real: Vec<String> = info.parameters.iter().map(|p| p.name.to_owned()).collect();
    let real2 = real.clone();
    prop_oneof![
        2 => prop::sample::select(real.clone()),
        // Near misses of real names: case changes, an extra or missing character.
        2 => (prop::sample::select(real2), any::<u8>(), "[A-Za-z0-9_ ]").prop_map(|(n, k, c)| match k % 4 {
            0 => n.to_uppercase(),
            1 => format!("{n}{c}"),
            2 => n[..n.len() - 1].to_owned(),
            _ => format!("{c}{n}"),
        }),
        1 => "[A-Za-z_][A-Za-z0-9_]{0,8}",
        1 => any::<String>(),
        1 => Just(String::new()),
    ]
}

fn value_strategy() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1e6f64..1e6,
        1 => any::<f64>(),
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 0.0, f64::MAX, f64::MIN_POSITIVE]),
    ]
}

#[test]
fn set_param_refuses_unknown_names_and_non_finite_values() {
    let mut failures = Vec::new();
    for info in blade_models::models() {
        let mut runner = TestRunner::new(config(cases(info)));
        let strategy = prop::collection::vec((name_strategy(info), value_strategy()), 1..8);
        let result = runner.run(&strategy, |calls| {
            let mut model = blade_models::find(info.name).expect("registered model");
            for (name, value) in &calls {
                let before = model.params();
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| model.set_param(name, *value)));
                prop_assert!(result.is_ok(), "set_param({name:?}, {value}) panicked");
                let result = result.unwrap();
                match info.parameter_index(name) {
                    None => {
                        prop_assert!(
                            matches!(&result, Err(ModelError::UnknownParameter { name: n, .. }) if n == name),
                            "set_param({name:?}, {value}) of an unknown name gave {result:?}"
                        );
                        if let Err(ModelError::UnknownParameter { suggestion: Some(s), .. }) = &result {
                            prop_assert!(info.parameter_index(s).is_some(), "suggestion `{s}` is not a parameter");
                        }
                        prop_assert!(model.param(name).is_err());
                        prop_assert_eq!(model.params(), before);
                    }
                    Some(i) if !value.is_finite() => {
                        prop_assert!(
                            matches!(&result, Err(ModelError::NonFiniteParameter { .. })),
                            "set_param({name:?}, {value}) gave {result:?}"
                        );
                        prop_assert!(model.params().iter().zip(&before).all(|(a, b)| a.to_bits() == b.to_bits()));
                        prop_assert_eq!(model.params()[i].to_bits(), before[i].to_bits());
                    }
                    Some(i) => {
                        prop_assert!(result.is_ok(), "set_param({name:?}, {value}) gave {result:?}");
                        prop_assert_eq!(model.params()[i].to_bits(), value.to_bits());
                        prop_assert_eq!(model.param(name).map(f64::to_bits), Ok(value.to_bits()));
                    }
                }
                // Every error message is printable.
                if let Err(e) = &result {
                    prop_assert!(!e.to_string().is_empty());
                }
            }
            Ok(())
        });
        if let Err(e) = result {
            failures.push(format!("model `{}`: {e}", info.name));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
