//! The two derivations against each other.
//!
//! The closed form (Lagrange's equations expanded by the computer algebra) and
//! the recursive form (kinematics down the tree, composite inertias and
//! Newton-Euler up it) share no algorithm: the first differentiates energies,
//! the second never forms them for the equations of motion. On every model both
//! can derive they must give the same `M`, `F`, Jacobians and energies at random
//! parameters and states, to 1e-12 relative (max-norm over the entries, relative
//! to the largest; a Jacobian that vanishes identically, such as `dF/dq'` of an
//! undamped flap arm, relative to the forces per unit rate): every shipped chain the closed form accepts, and the
//! shipped point descriptions written as trees (`tests/fixtures/*_tree.toml`).
//!
//! The equations are evaluated by `codegen::eval` on the IR, before any code is
//! emitted; the Jacobians of the recursive form by dual numbers through its
//! forces, as the generated code computes them. Fixed-seed random numbers.

use std::path::{Path, PathBuf};

use blade_schema::Description;
use codegen::eval::{evaluate, Values};
use codegen::ir::DerivedModel;
use codegen::Derivation;

const TOL: f64 = 1e-12;
const CASES: usize = 40;

struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        let u = (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_owned()
}

fn fixture(name: &str) -> Description {
    blade_schema::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)).unwrap()
}

/// Random physical parameters by unit (as the models' own tests draw them).
fn parameters(m: &DerivedModel, rng: &mut Rng) -> Vec<(String, f64)> {
    m.header.parameters
        .iter()
        .map(|p| {
            let v = match p.unit.as_str() {
                "rad" if p.name.starts_with("gamma") => rng.uniform(-0.7, 0.7),
                "rad" => rng.uniform(-0.3, 0.3),
                "rad/s" if p.default == 0.0 => rng.uniform(0.0, 20.0),
                "rad/s" => rng.uniform(0.0, 150.0),
                "m/s^2" if p.default == 0.0 => rng.uniform(0.0, 10.0),
                "m" if p.default == 0.0 => rng.uniform(0.0, 0.5),
                "N m s/rad" if p.default == 0.0 => rng.uniform(0.0, 1.0),
                _ => p.default * rng.uniform(0.5, 2.0),
            };
            (p.name.clone(), v)
        })
        .collect()
}

fn values_of(m: &DerivedModel, named: &[(String, f64)], t: f64, q: &[f64], qd: &[f64]) -> Values {
    let params: Vec<f64> = m.header.parameters.iter().map(|p| named.iter().find(|(n, _)| *n == p.name).expect("shared parameter").1).collect();
    evaluate(m, &params, t, q, qd)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `max |a - r| / max(max |r|, floor)`: relative to the largest entry of the
/// reference, or to `floor` where the reference (nearly) vanishes identically
/// (`dF/dq'` of a model without dampers or Coriolis terms).
fn rel_err(a: &[f64], r: &[f64], floor: f64) -> f64 {
    let scale = max_abs(r).max(floor);
    let diff = a.iter().zip(r).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale > 0.0 { diff / scale } else { diff }
}

/// Compares two derivations of the same model; returns the worst relative
/// differences of `M`, `F`, `dF/dq`, `dF/dq'`, energies.
fn agree(label: &str, a: &DerivedModel, b: &DerivedModel, seed: u64) -> [f64; 5] {
    assert_eq!(a.dof(), b.dof(), "{label}");
    let n = a.dof();
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 5];
    for _ in 0..CASES {
        let named = parameters(a, &mut rng);
        let t = rng.uniform(0.0, 10.0);
        let q: Vec<f64> = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let (x, y) = (values_of(a, &named, t, &q, &qd), values_of(b, &named, t, &q, &qd));
        // Jacobians that vanish identically are measured against the forces'
        // scale per unit of the coordinate or rate.
        let f_scale = max_abs(&y.forces);
        let qd_scale = max_abs(&qd).max(1.0);
        let pairs = [
            (&x.mass_matrix, &y.mass_matrix, 0.0),
            (&x.forces, &y.forces, 0.0),
            (&x.jacobian_q, &y.jacobian_q, f_scale),
            (&x.jacobian_qd, &y.jacobian_qd, f_scale / qd_scale),
        ];
        for (k, (u, v, floor)) in pairs.iter().enumerate() {
            worst[k] = worst[k].max(rel_err(u, v, *floor));
        }
        worst[4] = worst[4].max(rel_err(&x.energies, &y.energies, 0.0));
        for (k, what) in ["M", "F", "dF/dq", "dF/dq'", "energies"].iter().enumerate() {
            assert!(worst[k] < TOL, "{label}: {what} differs by {:e} at t = {t}, q = {q:?}, q' = {qd:?}, parameters {named:?}", worst[k]);
        }
    }
    println!("{label}: worst relative differences M {:.1e}, F {:.1e}, dF/dq {:.1e}, dF/dq' {:.1e}, energies {:.1e}", worst[0], worst[1], worst[2], worst[3], worst[4]);
    worst
}

#[test]
fn both_derivations_agree_on_every_shipped_model_both_can_derive() {
    let dir = root().join("blade-models/models");
    let mut compared = Vec::new();
    for path in codegen::description_files(&dir).unwrap() {
        let d = blade_schema::load(&path).unwrap();
        let paths = codegen::admissible_paths(&d);
        if paths.len() < 2 {
            continue;
        }
        let closed = codegen::derive_by(d.clone(), Derivation::Closed).unwrap();
        let recursive = codegen::derive_by(d.clone(), Derivation::Recursive).unwrap();
        assert!(recursive.is_recursive() && !closed.is_recursive());
        agree(&d.name, &closed, &recursive, 0x9e37_79b9 ^ d.name.len() as u64);
        compared.push(d.name);
    }
    // Every relative-angle chain of point masses the closed form accepts.
    for name in ["flap_chain_3", "lag_flap_chain", "lag_flap_flap"] {
        assert!(compared.iter().any(|c| c == name), "{name} was not compared: {compared:?}");
    }
}

#[test]
fn point_descriptions_written_as_trees_agree_with_their_closed_forms() {
    for (points, tree) in [("hinged_lag_arm.toml", "hinged_lag_arm_tree.toml"), ("hinged_flap_arm.toml", "hinged_flap_arm_tree.toml")] {
        let closed = codegen::derive_by(fixture(points), Derivation::Closed).unwrap();
        let recursive = codegen::derive_by(fixture(tree), Derivation::Recursive).unwrap();
        agree(tree, &closed, &recursive, 0x51f1);
    }
    let lag_flap = blade_schema::load(&root().join("blade-models/models/lag_flap.toml")).unwrap();
    let closed = codegen::derive_by(lag_flap, Derivation::Closed).unwrap();
    let recursive = codegen::derive_by(fixture("lag_flap_tree.toml"), Derivation::Recursive).unwrap();
    agree("lag_flap_tree", &closed, &recursive, 0x1a9f);
}

/// A rotor's blade template written as a chain (`[rotor.blade.chain]`) is the chain's own tree:
/// one blade on the ground gives the equations of the `[chain]` (closed form), and the paper's
/// three-blade rotor those of its hand-written template.
#[test]
fn chain_blade_templates_give_the_chains_equations() {
    let models = root().join("blade-models/models");
    let chain = codegen::derive_by(blade_schema::load(&models.join("lag_flap_chain.toml")).unwrap(), Derivation::Closed).unwrap();
    let one_blade = codegen::derive_by(fixture("one_blade_rotor_lag_flap_chain.toml"), Derivation::Recursive).unwrap();
    agree("one_blade_rotor_lag_flap_chain", &chain, &one_blade, 0xc4a1);
    let written = codegen::derive_by(blade_schema::load(&models.join("paper_rotor_lag_flap.toml")).unwrap(), Derivation::Recursive).unwrap();
    let from_chain = codegen::derive_by(fixture("paper_rotor_lag_flap_chain.toml"), Derivation::Recursive).unwrap();
    agree("paper_rotor_lag_flap_chain", &written, &from_chain, 0xc4a2);
}

#[test]
fn the_rule_keeps_the_cheaper_derivation() {
    let dir = root().join("blade-models/models");
    for name in ["flap_chain_3", "lag_flap_chain", "articulated_blade"] {
        let d = blade_schema::load(&dir.join(format!("{name}.toml"))).unwrap();
        let chosen = codegen::derive(d).unwrap();
        let best = chosen.costs.iter().map(|(_, c)| *c).min().unwrap();
        assert_eq!(chosen.costs.iter().find(|(p, _)| *p == chosen.path).unwrap().1, best, "{name}: {:?}", chosen.costs);
        assert_eq!(codegen::step_cost(&chosen.lowered), best);
    }
}

/// The articulated-body accelerations of every recursive model solve the
/// `M q'' = F` of its composite-inertia `M` and Newton-Euler `F` (normwise
/// backward error), on the IR before any code is emitted.
#[test]
fn articulated_body_accelerations_solve_the_mass_matrix_equations() {
    let dir = root().join("blade-models/models");
    let mut checked = 0;
    for path in codegen::description_files(&dir).unwrap() {
        let d = blade_schema::load(&path).unwrap();
        if !codegen::admissible_paths(&d).contains(&Derivation::Recursive) {
            continue;
        }
        let m = codegen::derive_by(d, Derivation::Recursive).unwrap();
        let n = m.dof();
        let mut rng = Rng(0xab_a000 ^ n as u64);
        let mut worst = 0.0f64;
        for _ in 0..5 {
            let named = parameters(&m, &mut rng);
            let t = rng.uniform(0.0, 10.0);
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();
            let v = values_of(&m, &named, t, &q, &qd);
            let x = v.accelerations.expect("a recursive model has accelerations");
            let norm_m = (0..n).map(|i| (0..n).map(|j| v.mass_matrix[i + n * j].abs()).sum::<f64>()).fold(0.0, f64::max);
            let residual = (0..n).map(|i| ((0..n).map(|j| v.mass_matrix[i + n * j] * x[j]).sum::<f64>() - v.forces[i]).abs()).fold(0.0, f64::max);
            let e = residual / (norm_m * max_abs(&x) + max_abs(&v.forces));
            worst = worst.max(e);
            assert!(e < 1e-13, "{}: backward error {e:e}", m.header.name);
        }
        println!("{}: articulated-body accelerations, worst backward error {worst:.1e}", m.header.name);
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} recursive models checked");
}
