//! Every generated model against its own description evaluated numerically by the
//! interpreter (`blade-interp`): two implementations of the same equations, the derived code
//! (computer algebra, recursive or closed form) and plain floating-point recursions written from
//! the textbook (`blade-interp/src/tree.rs`, `points.rs`). `M`, `F`, both Jacobians, the
//! energies and the accelerations agree to `1e-10` (max-norm relative) at random states and
//! times, for every model the interpreter evaluates (all but the aerodynamic ones and the chain
//! in absolute angles, which it refuses by name).

use std::path::Path;

use blade_interp::{InterpError, Interpreted};
use blade_models::{Model, REGISTRY};

const TOL: f64 = 1e-10;

struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        lo + (hi - lo) * ((x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn close(what: &str, model: &str, a: &[f64], b: &[f64]) {
    // Entries that vanish in both (a Jacobian of a model without dampers) differ by rounding only: a floor of 1e-5.
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs())).max(1e-5);
    let err = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale;
    assert!(err < TOL, "{model}: {what} differs by {err:e} (relative to {scale:e})");
}

#[test]
fn every_model_equals_its_interpreted_description() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut checked = Vec::new();
    let mut refused = Vec::new();
    for entry in REGISTRY.entries() {
        let name = entry.info.name;
        let path = dir.join(format!("{name}.toml"));
        let interp = match Interpreted::load(&path) {
            Ok(m) => m,
            Err(InterpError::Unsupported { what, .. }) => {
                refused.push((name, what));
                continue;
            }
            Err(e) => panic!("{name}: {e}"),
        };
        let generated = (entry.new)();
        let info = generated.info();
        assert_eq!(interp.info().dof(), info.dof(), "{name}");
        assert_eq!(interp.params(), generated.params(), "{name}: parameters");
        let n = info.dof();
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ name.len() as u64);
        for trial in 0..4 {
            let t = rng.uniform(0.0, 2.0);
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-0.3, 0.3)).collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let what = |s: &str| format!("{s} (trial {trial})");
            let mut a = vec![0.0; n * n];
            let mut b = vec![0.0; n * n];
            generated.mass_matrix(t, &q, &mut a);
            interp.mass_matrix(t, &q, &mut b);
            close(&what("M"), name, &a, &b);
            generated.forces_jacobian_q(t, &q, &qd, &mut a);
            interp.forces_jacobian_q(t, &q, &qd, &mut b);
            close(&what("dF/dq"), name, &a, &b);
            generated.forces_jacobian_qdot(t, &q, &qd, &mut a);
            interp.forces_jacobian_qdot(t, &q, &qd, &mut b);
            close(&what("dF/dq'"), name, &a, &b);
            let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
            generated.forces(t, &q, &qd, &mut f);
            interp.forces(t, &q, &qd, &mut g);
            close(&what("F"), name, &f, &g);
            let qext: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            generated.acceleration(t, &q, &qd, &qext, &mut f).unwrap();
            interp.acceleration(t, &q, &qd, &qext, &mut g).unwrap();
            close(&what("q''"), name, &f, &g);
            let (e1, e2) = (generated.energies(t, &q, &qd), interp.energies(t, &q, &qd));
            close(&what("energies"), name, &[e1.kinetic, e1.potential, e1.jacobi], &[e2.kinetic, e2.potential, e2.jacobi]);
        }
        checked.push(name);
    }
    // The refusals are the documented ones.
    for (name, what) in &refused {
        assert!(what.contains("[aerodynamics]") || what.contains("absolute flap angles"), "{name}: {what}");
    }
    assert!(checked.len() >= 15, "checked only {checked:?}");
}

#[test]
fn parameters_change_the_interpreted_model_as_the_generated_one() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    for name in ["lag_flap", "articulated_blade", "ground_resonance_hammond", "uniform_lfp_20"] {
        let mut interp = Interpreted::load(&dir.join(format!("{name}.toml"))).unwrap();
        let mut generated = blade_models::find(name).unwrap();
        let info = generated.info();
        for (i, p) in info.parameters.iter().enumerate() {
            let v = if p.default == 0.0 { 0.1 } else { p.default * 1.1 };
            generated.set_param_by_index(i, v);
            interp.set_param_by_index(i, v);
        }
        let n = info.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.05 * (i as f64 + 1.0).sin()).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.3 * (i as f64 + 2.0).cos()).collect();
        let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
        generated.forces(0.4, &q, &qd, &mut f);
        interp.forces(0.4, &q, &qd, &mut g);
        close("F with changed parameters", name, &f, &g);
    }
}
