//! The paper's Lag-Flap blade written as a blade file (`blade-models/blades/paper_lag_flap.toml`)
//! and discretised by `blade chain`'s discretiser has the equations of the hand-written `lag_flap`
//! description (`blade-models/models/lag_flap.toml`, the paper's eqs 1-45): the mass matrix and
//! the forces agree at random states for sweep angles from -45 to 45 degrees, and with the
//! springs, dampers and gravity as the paper sets them. Two routes to one blade: the paper's
//! points in the inertial frame, differentiated by computer algebra, against the discretiser's
//! hinges and kink in the rotating frame, evaluated by the interpreter.

use std::path::Path;

use blade_interp::Interpreted;
use blade_models::{Model, REGISTRY};

#[test]
fn the_papers_blade_file_has_the_equations_of_lag_flap() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("blades");
    let path = dir.join("paper_lag_flap.toml");
    let text = std::fs::read_to_string(&path).expect("the blade file");
    let file = blade_discretise::parse_blade_file(&text, "paper_lag_flap.toml", &dir).unwrap_or_else(|e| panic!("{e}"));
    let props = file.inputs.resolve(Some("paper_lag_flap")).unwrap_or_else(|e| panic!("{e}"));
    let chain = blade_discretise::discretise(&props).unwrap_or_else(|e| panic!("{e}"));
    let origin = blade_discretise::Origin { inputs: "the test".into(), regenerate: String::new() };
    let description = blade_discretise::render(&props, &chain, &origin);
    let mut file_model = Interpreted::parse(Path::new("paper_lag_flap.toml"), &description).unwrap_or_else(|e| panic!("{e}\n{description}"));
    let mut paper = REGISTRY.model("lag_flap").expect("lag_flap");
    assert_eq!(file_model.info().dof(), 2);
    let gamma_file = file_model.info().parameters.iter().position(|p| p.name == "gamma").expect("the sweep is the parameter gamma");
    let gamma_paper = paper.info().parameters.iter().position(|p| p.name == "gamma").expect("gamma");
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    for gamma_deg in [-45.0f64, -20.0, 0.0, 15.0, 45.0] {
        let gamma = gamma_deg.to_radians();
        file_model.set_param_by_index(gamma_file, gamma);
        paper.set_param_by_index(gamma_paper, gamma);
        for _ in 0..5 {
            let t = uniform(0.0, 0.1);
            let q = [uniform(-0.3, 0.3), uniform(-0.3, 0.3)];
            let qd = [uniform(-2.0, 2.0), uniform(-2.0, 2.0)];
            let (mut m1, mut m2, mut f1, mut f2) = ([0.0; 4], [0.0; 4], [0.0; 2], [0.0; 2]);
            file_model.mass_matrix(t, &q, &mut m1);
            paper.mass_matrix(t, &q, &mut m2);
            file_model.forces(t, &q, &qd, &mut f1);
            paper.forces(t, &q, &qd, &mut f2);
            let rel = |a: &[f64], b: &[f64]| {
                let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
            };
            assert!(rel(&m1, &m2) < 1e-10, "gamma {gamma_deg} deg: M {m1:?} vs the paper's {m2:?}");
            assert!(rel(&f1, &f2) < 1e-10, "gamma {gamma_deg} deg, q {q:?}, q' {qd:?}: F {f1:?} vs the paper's {f2:?}");
        }
    }
}
