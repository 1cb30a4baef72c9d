//! Unit tests of the discretiser: the values of a segment and a joint against their closed forms,
//! the written expressions against the numbers, and the file's errors.

use std::path::Path;

use nalgebra::Matrix3;

use crate::*;

fn inputs(text: &str) -> BladeInputs {
    parse_blade_file(text, "b.toml", Path::new(".")).unwrap().inputs
}

fn props(text: &str) -> BladeProperties {
    inputs(text).resolve(Some("test_blade")).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

const UNIFORM: &str = "length = 2.0\nhub_radius = 0.25\nmass_per_length = 3.0\nflap_stiffness = 5.0\nlag_stiffness = 7.0\ntorsional_stiffness = 2.0\npitch_inertia = 0.01\nrotor_speed = 10.0\nsegments = 8\nhinges = \"lag-flap-pitch\"\n";

#[test]
fn uniform_segments_and_joints_have_their_closed_forms() {
    let p = props(UNIFORM);
    let d = discretise(&p).unwrap();
    let dl = 2.0 / 8.0;
    assert_eq!(d.segments.len(), 8);
    assert!(close(d.total_mass(), 6.0, 1e-13));
    for (j, (g, s)) in d.groups.iter().zip(&d.segments).enumerate() {
        assert!(close(s.mass, 3.0 * dl, 1e-13));
        assert!(close(s.com.y, -dl / 2.0, 1e-13) && s.com.x.abs() < 1e-15 && s.com.z.abs() < 1e-15);
        // The rod m D^3/12 about x and z, the polar inertia i_p D about y (and z: a thin section).
        let rod = 3.0 * dl * dl * dl / 12.0;
        assert!(close(s.inertia[(0, 0)], rod, 1e-12), "{}", s.inertia[(0, 0)]);
        assert!(close(s.inertia[(1, 1)], 0.01 * dl, 1e-12));
        assert!(close(s.inertia[(2, 2)], rod + 0.01 * dl, 1e-12));
        let factor = if j == 0 { 2.0 } else { 1.0 };
        let k: Vec<f64> = (0..3).map(|a| g.stiffness[a][a]).collect();
        assert!(close(k[0], factor * 7.0 / dl, 1e-12) && close(k[1], factor * 5.0 / dl, 1e-12) && close(k[2], factor * 2.0 / dl, 1e-12), "{k:?}");
        assert!(g.stiffness[0][1].abs() < 1e-9 && g.stiffness[1][2].abs() < 1e-9);
        assert!(g.rotation_vector);
        let y = if j == 0 { -0.25 } else { -dl };
        assert!(close(g.offset.y, y, 1e-13), "{}", g.offset);
    }
}

#[test]
fn written_expressions_equal_the_numbers() {
    let p = props(UNIFORM);
    let d = discretise(&p).unwrap();
    let raw = description(&p, &d);
    let text = toml::to_string(&raw).unwrap();
    let desc = blade_schema::parse_str(Path::new("t.toml"), &text).unwrap();
    let values: std::collections::HashMap<&str, f64> = desc.parameters.iter().map(|p| (p.name.as_str(), p.default)).collect();
    let tree = desc.body.tree().unwrap();
    let eval = |a: &blade_schema::Ast| a.eval(&|n| values.get(n).copied()).unwrap();
    for s in &d.segments {
        let b = tree.bodies.iter().find(|b| b.name == s.name).unwrap();
        assert!(close(eval(&b.mass), s.mass, 1e-13));
        assert!(close(eval(&b.com[1]), s.com.y, 1e-13));
        assert!(close(eval(&b.inertia.zz), s.inertia[(2, 2)], 1e-12));
    }
    assert!(text.contains("m*L/8") && text.contains("16*EI_flap/L"), "{text}");
}

#[test]
fn a_twisted_joint_couples_flap_and_lag_by_its_rotated_compliance() {
    // Linear twist: the section frames turn about the span; the joint at x carries
    // int Q diag(1/EI_f, 1/GJ, 1/EI_l) Q^T over its span.
    let p = props(&format!("{UNIFORM}[[span]]\nr = 0.0\ntwist = 0.0\n[[span]]\nr = 2.0\ntwist = \"40 deg\"\n"));
    let d = discretise(&p).unwrap();
    let g = &d.groups[3];
    let at = g.at;
    let (lo, hi) = g.span;
    // Compliance in the group frame (turned by the twist at `at`) by a fine midpoint rule.
    let mut c = Matrix3::zeros();
    let n = 20000;
    for i in 0..n {
        let s = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
        let th = 40f64.to_radians() * (s - at) / 2.0;
        let q = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), -th);
        c += q.matrix() * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0 / 5.0, 1.0 / 2.0, 1.0 / 7.0)) * q.matrix().transpose() * ((hi - lo) / n as f64);
    }
    // Hinge coordinates: lag = z, flap = -x, pitch = -y.
    let p_rows = Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
    let k = (p_rows * c * p_rows.transpose()).try_inverse().unwrap();
    for a in 0..3 {
        for b in 0..3 {
            assert!((g.stiffness[a][b] - k[(a, b)]).abs() < 1e-6 * k[(a, a)].abs(), "{a}{b}: {} vs {}", g.stiffness[a][b], k[(a, b)]);
        }
    }
    // An interior joint's span is symmetric about it: the linear twist leaves its stiffness
    // diagonal (the coupling is in the turned frames of the joints); the root joint's is not.
    assert!(g.stiffness[0][1].abs() < 1e-9 * g.stiffness[0][0]);
    let root = &d.groups[0];
    assert!(root.stiffness[0][1].abs() > 1e-3 * root.stiffness[0][0], "{:?}", root.stiffness);
}

#[test]
fn a_kink_is_a_joint_and_keeps_its_compliance_on_each_side() {
    let p = props(&format!("{UNIFORM}[[kink]]\nat = 1.3\nsweep = \"30 deg\"\n"));
    let x = stations(&p).unwrap();
    assert!(x.iter().any(|&s| (s - 1.3).abs() < 1e-15), "{x:?}");
    let d = discretise(&p).unwrap();
    let kinked = d.groups.iter().find(|g| g.at == 1.3).unwrap();
    assert_eq!(kinked.span.0, 1.3);
    assert!(close(kinked.turns[0], -30f64.to_radians(), 1e-12), "{:?}", kinked.turns);
    // Refinement splits every segment: the coarse stations are among the fine ones.
    let mut fine = inputs(&format!("refine = 2\n{UNIFORM}[[kink]]\nat = 1.3\nsweep = \"30 deg\"\n"));
    fine.name = Some("fine".into());
    let xf = stations(&fine.resolve(None).unwrap()).unwrap();
    assert_eq!(xf.len(), 2 * (x.len() - 1) + 1);
    for s in &x {
        assert!(xf.iter().any(|f| (f - s).abs() < 1e-14));
    }
}

#[test]
fn offsets_place_the_mass_off_the_elastic_axis() {
    let p = props(&format!("{UNIFORM}cg_offset = 0.05\nelastic_axis = 0.02\n"));
    let d = discretise(&p).unwrap();
    for s in &d.segments {
        assert!(close(s.com.x, 0.03, 1e-13), "{}", s.com);
    }
    // The joints sit on the elastic axis: the root joint 0.02 ahead of the pitch axis.
    assert!(close(d.groups[0].offset.x, 0.02, 1e-13));
}

#[test]
fn hinges_and_point_masses_of_the_papers_blade() {
    let text = "length = 9.0\nhub_radius = 0.381\nmass_per_length = 0.0\nrotor_speed = 109.22\ngravity = 9.81\nsegments = 0\n\
                [[hinge]]\ntype = \"lag\"\nat = 0.0\nspring = 30659.0\ndamper = 500.0\n\
                [[hinge]]\ntype = \"flap\"\nat = 7.362\nspring = 6691.0\ndamper = 500.0\n\
                [[kink]]\nat = 7.362\nsweep = \"10 deg\"\nsweep_parameter = \"gamma\"\n\
                [[mass]]\nat = 0.0\nmass = 36.26\n[[mass]]\nat = 7.162\nmass = 31.88\n[[mass]]\nat = 8.729\nmass = 6.08\n";
    let p = props(text);
    let d = discretise(&p).unwrap();
    assert_eq!(d.groups.len(), 2);
    assert!(close(d.hub.as_ref().unwrap().mass, 36.26, 1e-15));
    assert!(close(d.segments[0].mass, 31.88, 1e-15) && close(d.segments[0].com.y, -7.162, 1e-13));
    assert!(close(d.segments[1].mass, 6.08, 1e-15) && close(d.segments[1].com.y, -1.367, 1e-12), "{}", d.segments[1].com);
    assert_eq!(d.groups[1].sweep_parameter, Some(("gamma".to_owned(), 10f64.to_radians())));
    assert!(matches!(d.groups[1].dofs[0].holding, Holding::Hinge(k) if k == 6691.0));
}

#[test]
fn a_rigid_blade_with_a_kink_away_from_its_hinges_is_refused_naming_segments() {
    let p = props(&format!("{}[[hinge]]\ntype = \"flap\"\nat = 0.0\n[[kink]]\nat = 1.3\nsweep = \"30 deg\"\n", UNIFORM.replace("segments = 8", "segments = 0")));
    let e = discretise(&p).unwrap_err();
    assert_eq!(e.field, "segments");
    assert!(e.message.contains("kink at 1.3 m") && e.message.contains("give at least 2 segments"), "{e}");
}

#[test]
fn errors_name_their_fields() {
    let e = parse_blade_file("length = 1\n[[span]]\nr = 0\nmas_per_length = 1\n", "b.toml", Path::new(".")).unwrap_err();
    assert_eq!(e.position, Some((4, 1)));
    assert!(e.message.contains("mass_per_length"), "{e}");
    let bad = |extra: &str| inputs(&format!("{UNIFORM}{extra}")).resolve(Some("x")).unwrap_err();
    assert_eq!(bad("twist = 1.8\n").field, "twist");
    assert!(bad("twist = 1.8\n").message.contains("deg"));
    assert_eq!(bad("cg_offset = 1.0\n").field, "cg_offset");
    assert_eq!(bad("[[kink]]\nat = 3.0\n").field, "kink[0].at");
    let e = bad("[[hinge]]\ntype = \"flap\"\nat = 0.5\n[[hinge]]\ntype = \"lag\"\nat = 0.2\n");
    assert_eq!(e.field, "hinge[1].at");
}

#[test]
fn aerodynamic_sections_carry_the_tables_values_per_segment() {
    // Chord 0.5 -> 0.3 m, twist 0 -> -0.4 rad, the aerodynamic centre 0.02 m ahead of the pitch
    // axis and the elastic axis 0.01 m behind it: each segment's section has the values at its
    // middle, its own twist rate, and the centre's offset from the elastic axis (0.03 m).
    let text = format!(
        "{UNIFORM}air_density = 1.2\nlift_slope = 5.7\ndrag = 0.01\nmoment = -0.02\nac_offset = 0.02\nelastic_axis = -0.01\n[[span]]\nr = 0.0\nchord = 0.5\ntwist = 0.0\n[[span]]\nr = 2.0\nchord = 0.3\ntwist = -0.4\n"
    );
    let p = props(&text);
    let d = discretise(&p).unwrap();
    let raw = description(&p, &d);
    let aero = raw.aerodynamics.as_ref().expect("sections with air_density");
    assert_eq!(aero.sections.len(), 8);
    let value = |s: &blade_schema::raw::Scalar| -> f64 {
        match s {
            blade_schema::raw::Scalar::Number(x) => *x,
            blade_schema::raw::Scalar::Text(t) => raw.parameters.iter().find(|q| q.name.get_ref() == t).map_or_else(|| t.parse().unwrap_or(f64::NAN), |q| *q.default.get_ref()),
        }
    };
    for (k, s) in aero.sections.iter().enumerate() {
        let mid = 0.25 * (k as f64 + 0.5);
        assert!(close(value(s.chord.get_ref()), 0.5 - 0.1 * mid, 1e-12), "segment {k}: chord");
        assert!(close(value(s.to.get_ref()), 0.25, 1e-12));
        assert!(close(value(s.twist.as_ref().unwrap().get_ref()), -0.2, 1e-12), "twist rate");
        assert!(close(value(s.ac_offset.as_ref().unwrap().get_ref()), 0.03, 1e-12), "ac offset from the elastic axis");
        assert!(close(value(s.lift_slope.get_ref()), 5.7, 1e-12));
        assert!(s.pitch.is_none(), "the body frame has the twist at its root");
    }
    // The description reads back through the schema (the sections' bodies exist, axes are right).
    let written = render(&p, &d, &Origin { inputs: "the test".into(), regenerate: String::new() });
    blade_schema::parse_str(Path::new("test_blade.toml"), &written).unwrap_or_else(|e| panic!("{e}"));
}
