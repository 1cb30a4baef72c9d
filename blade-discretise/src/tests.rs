//! Unit tests of the discretiser.

use crate::*;
use crate::piecewise::log_mean;
use crate::render::position_text;

fn uniform(n: usize) -> BladeProperties {
    BladeProperties {
        name: "test_blade".into(),
        summary: None,
        length: 2.0,
        hub_radius: 0.25,
        mass_per_length: Distribution::Uniform(3.0),
        flap_stiffness: Some(Distribution::Uniform(5.0)),
        lag_stiffness: None,
        torsional_stiffness: None,
        pitch_inertia: None,
        rotor_speed: 10.0,
        gravity: 9.81,
        joint_damping: 0.5,
        root_spring: 0.0,
        segments: n,
        hinges: HingePattern::Flap,
        root: Root::Clamped,
    }
}

fn origin() -> Origin {
    Origin { inputs: "a test".into(), regenerate: "blade chain ...".into() }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-13 * b.abs().max(1.0)
}

/// A linear table: m(r) = 1 + r, EI(r) = 4 - r on [0, 2].
fn linear(n: usize) -> BladeProperties {
    BladeProperties {
        mass_per_length: Distribution::Table(vec![(0.0, 1.0), (0.5, 1.5), (2.0, 3.0)]),
        flap_stiffness: Some(Distribution::Table(vec![(0.0, 4.0), (0.5, 3.5), (2.0, 2.0)])),
        ..uniform(n)
    }
}

#[test]
fn uniform_chain_values_and_expressions() {
    let p = uniform(16);
    let c = discretise(&p).unwrap();
    assert!(c.symbolic);
    assert_eq!(c.links.len(), 16);
    assert!(close(c.total_mass(), 3.0 * 2.0));
    let d = 2.0 / 16.0;
    for (j, l) in c.links.iter().enumerate() {
        assert_eq!(l.coordinate, format!("beta_{}", j + 1));
        assert!(close(l.mass.value, 3.0 * d));
        assert!(close(l.hinge_to_mass.value, d / 2.0), "{}", l.hinge_to_mass.value);
        let k = if j == 0 { 2.0 * 5.0 / d } else { 5.0 / d };
        assert!(close(l.spring.value, k), "{j}: {} vs {k}", l.spring.value);
        assert_eq!(l.damper.text, "c_joint");
    }
    let (first, last) = (&c.links[0], &c.links[15]);
    assert_eq!(first.hinge_to_mass.text, "L/32");
    assert_eq!(first.hinge_to_next.as_ref().unwrap().text, "L/16");
    assert_eq!(first.mass.text, "m*L/16");
    assert_eq!(first.spring.text, "32*EI_flap/L");
    assert_eq!(c.links[1].spring.text, "16*EI_flap/L");
    assert!(last.hinge_to_next.is_none());
    let names: Vec<_> = c.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["L", "a", "m", "EI_flap", "Omega", "g", "c_joint"]);
}

#[test]
fn one_segment() {
    let c = discretise(&uniform(1)).unwrap();
    assert_eq!(c.links.len(), 1);
    assert_eq!(c.links[0].mass.text, "m*L");
    assert_eq!(c.links[0].hinge_to_mass.text, "L/2");
    assert_eq!(c.links[0].spring.text, "2*EI_flap/L");
    assert!(close(c.links[0].spring.value, 5.0));
}

#[test]
fn linear_table_total_mass_centres_and_springs_are_exact() {
    for n in [1, 3, 4, 7] {
        let p = linear(n);
        let c = discretise(&p).unwrap();
        assert!(!c.symbolic);
        // ∫_0^2 (1 + r) dr = 4.
        assert!(close(c.total_mass(), 4.0), "{n}: {}", c.total_mass());
        let d = 2.0 / n as f64;
        for (j, l) in c.links.iter().enumerate() {
            let (x0, x1) = (j as f64 * d, (j + 1) as f64 * d);
            let m = (x1 - x0) + (x1 * x1 - x0 * x0) / 2.0;
            // ∫ (1 + r)(r - x0) dr over the segment.
            let f = |r: f64| r * r / 2.0 + r * r * r / 3.0 - x0 * (r + r * r / 2.0);
            let h = (f(x1) - f(x0)) / m;
            assert!(close(l.mass.value, m), "{n}/{j}");
            assert!(close(l.hinge_to_mass.value, h), "{n}/{j}: {} vs {h}", l.hinge_to_mass.value);
            assert!(l.hinge_to_mass.value > d / 2.0, "the centre of mass lies outboard of the mid-point");
            // Each tabulated value is a parameter of its own, defaulting to the value.
            assert_eq!(l.mass.text, format!("m_{}", l.coordinate));
            let mass_param = c.parameters.iter().find(|q| q.name == l.mass.text).expect("mass parameter");
            assert_eq!(mass_param.default, l.mass.value);
            // 1/∫ dr/(4 - r) = 1/ln((4 - a)/(4 - b)).
            let (a, b) = if j == 0 { (0.0, d / 2.0) } else { (x0 - d / 2.0, x0 + d / 2.0) };
            let k = 1.0 / ((4.0 - a) / (4.0 - b)).ln();
            assert!((l.spring.value - k).abs() < 1e-12 * k, "{n}/{j}: {} vs {k}", l.spring.value);
        }
    }
    let chain = discretise(&linear(2)).unwrap();
    let names: Vec<_> = chain.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["L", "a", "Omega", "m_beta_1", "r_beta_1", "k_beta_1", "m_beta_2", "r_beta_2", "k_beta_2", "g", "c_joint"]);
    assert_eq!(chain.links[0].hinge_to_next.as_ref().unwrap().text, "L/2");
}

#[test]
fn root_clamped_vs_hinged() {
    let clamped = discretise(&uniform(4)).unwrap();
    assert!(close(clamped.links[0].spring.value, 2.0 * 5.0 / 0.5));
    let hinged = discretise(&BladeProperties { root: Root::Hinged, root_spring: 7.0, ..uniform(4) }).unwrap();
    assert_eq!(hinged.links[0].spring.text, "k_root");
    assert_eq!(hinged.links[0].spring.value, 7.0);
    assert_eq!(hinged.links[1].spring, clamped.links[1].spring);
    assert_eq!(hinged.parameters.last().unwrap().name, "k_root");
    assert!(!clamped.parameters.iter().any(|p| p.name == "k_root"));
}

#[test]
fn lag_flap_has_massless_zero_length_lag_links() {
    let p = BladeProperties { hinges: HingePattern::LagFlap, lag_stiffness: Some(Distribution::Uniform(50.0)), ..uniform(3) };
    let c = discretise(&p).unwrap();
    let coords: Vec<_> = c.links.iter().map(|l| l.coordinate.as_str()).collect();
    assert_eq!(coords, ["zeta_1", "beta_1", "zeta_2", "beta_2", "zeta_3", "beta_3"]);
    for pair in c.links.chunks(2) {
        let (lag, flap) = (&pair[0], &pair[1]);
        assert_eq!((lag.hinge, flap.hinge), (Hinge::Lag, Hinge::Flap));
        assert_eq!((lag.mass.text.as_str(), lag.hinge_to_mass.text.as_str()), ("0", "0"));
        assert_eq!(lag.hinge_to_next.as_ref().unwrap().text, "0");
        assert!(lag.spring.text.contains("EI_lag") && flap.spring.text.contains("EI_flap"));
    }
    assert_eq!(c.links[0].spring.text, "6*EI_lag/L");
    assert!(c.links[5].hinge_to_next.is_none() && c.links[5].mass.value > 0.0);
    let names: Vec<_> = c.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["L", "a", "m", "EI_flap", "EI_lag", "Omega", "g", "c_joint"]);
    // Lag only: no flap stiffness needed, lag coordinates.
    let lag = BladeProperties { hinges: HingePattern::Lag, flap_stiffness: None, lag_stiffness: Some(Distribution::Uniform(50.0)), ..uniform(2) };
    let c = discretise(&lag).unwrap();
    assert_eq!(c.links.iter().map(|l| l.coordinate.as_str()).collect::<Vec<_>>(), ["zeta_1", "zeta_2"]);
    assert!(close(c.links[0].mass.value, 3.0));
}

#[test]
fn invalid_properties_are_refused_by_field() {
    let field = |p: BladeProperties| discretise(&p).unwrap_err().field;
    assert_eq!(field(uniform(0)), "segments");
    assert_eq!(field(uniform(MAX_SEGMENTS + 1)), "segments");
    assert_eq!(field(BladeProperties { length: 0.0, ..uniform(4) }), "length");
    assert_eq!(field(BladeProperties { length: -1.0, ..uniform(4) }), "length");
    assert_eq!(field(BladeProperties { length: f64::NAN, ..uniform(4) }), "length");
    assert_eq!(field(BladeProperties { hub_radius: -0.1, ..uniform(4) }), "hub_radius");
    assert_eq!(field(BladeProperties { mass_per_length: Distribution::Uniform(0.0), ..uniform(4) }), "mass_per_length");
    assert_eq!(field(BladeProperties { flap_stiffness: Some(Distribution::Uniform(-2.0)), ..uniform(4) }), "flap_stiffness");
    assert_eq!(field(BladeProperties { flap_stiffness: None, ..uniform(4) }), "flap_stiffness");
    assert_eq!(field(BladeProperties { hinges: HingePattern::LagFlap, ..uniform(3) }), "lag_stiffness");
    // Long lag-flap chains derive recursively: no limit below MAX_SEGMENTS.
    let p = BladeProperties { hinges: HingePattern::LagFlap, lag_stiffness: Some(Distribution::Uniform(1.0)), ..uniform(64) };
    assert_eq!(discretise(&p).unwrap().links.len(), 128);
    let lfp = BladeProperties { hinges: HingePattern::LagFlapPitch, lag_stiffness: Some(Distribution::Uniform(1.0)), ..uniform(4) };
    assert_eq!(field(lfp.clone()), "torsional_stiffness");
    let lfp = BladeProperties { torsional_stiffness: Some(Distribution::Uniform(2.0)), ..lfp };
    assert_eq!(field(lfp.clone()), "pitch_inertia");
    assert_eq!(field(BladeProperties { pitch_inertia: Some(Distribution::Uniform(-1.0)), ..lfp }), "pitch_inertia");
    assert_eq!(field(BladeProperties { joint_damping: -1.0, ..uniform(4) }), "joint_damping");
    assert_eq!(field(BladeProperties { name: "Bad-Name".into(), ..uniform(4) }), "name");
    let table = |rows: Vec<(f64, f64)>| BladeProperties { mass_per_length: Distribution::Table(rows), ..uniform(4) };
    assert_eq!(field(table(vec![(0.0, 1.0), (1.5, 1.0), (1.0, 1.0), (2.0, 1.0)])), "span[2].r");
    assert_eq!(field(table(vec![(0.0, 1.0), (1.0, 1.0), (1.0, 1.0), (2.0, 1.0)])), "span[2].r");
    assert_eq!(field(table(vec![(0.1, 1.0), (2.0, 1.0)])), "span[0].r");
    assert_eq!(field(table(vec![(0.0, 1.0), (1.9, 1.0)])), "span[1].r");
    assert_eq!(field(table(vec![(0.0, 1.0), (2.5, 1.0)])), "span[1].r");
    assert_eq!(field(table(vec![(0.0, 1.0), (1.0, 0.0), (2.0, 1.0)])), "span[1].mass_per_length");
    assert_eq!(field(table(vec![(0.0, 1.0)])), "span");
    let e = discretise(&table(vec![(0.0, 1.0), (1.9, 1.0)])).unwrap_err();
    assert!(e.message.contains("end at the tip"), "{e}");
    assert!(HingePattern::parse("twist").unwrap_err().contains("unknown hinge pattern `twist`"));
    assert!(Root::parse("free").is_err());
    assert_eq!(HingePattern::parse("lag-flap"), Ok(HingePattern::LagFlap));
}

#[test]
fn resolve_defaults_and_missing_fields() {
    let base = BladeInputs {
        length: Some(1.0),
        mass_per_length: Some(1.0),
        flap_stiffness: Some(1.0),
        rotor_speed: Some(0.0),
        segments: Some(4),
        ..BladeInputs::default()
    };
    let p = base.resolve(Some("unit_4")).unwrap();
    assert_eq!((p.hub_radius, p.gravity, p.joint_damping, p.hinges, p.root), (0.0, 0.0, 0.0, HingePattern::Flap, Root::Clamped));
    assert_eq!(p.name, "unit_4");
    for (inputs, field) in [
        (BladeInputs { segments: None, ..base.clone() }, "segments"),
        (BladeInputs { segments: Some(0), ..base.clone() }, "segments"),
        (BladeInputs { segments: Some(-3), ..base.clone() }, "segments"),
        (BladeInputs { length: None, ..base.clone() }, "length"),
        (BladeInputs { rotor_speed: None, ..base.clone() }, "rotor_speed"),
        (BladeInputs { mass_per_length: None, ..base.clone() }, "mass_per_length"),
        (BladeInputs { hinges: Some(HingePattern::Lag), ..base.clone() }, "lag_stiffness"),
    ] {
        assert_eq!(inputs.resolve(Some("x")).unwrap_err().field, field);
    }
    assert_eq!(base.resolve(None).unwrap_err().field, "name");
    // A table column gives the property; its last row the length; a flag overrides the column.
    let rows = vec![
        Station { r: 0.0, mass_per_length: Some(2.0), ..Station::default() },
        Station { r: 3.0, mass_per_length: Some(1.0), ..Station::default() },
    ];
    let mut tab = BladeInputs { length: None, mass_per_length: None, span: Some(rows), ..base.clone() };
    let p = tab.resolve(Some("x")).unwrap();
    assert_eq!(p.length, 3.0);
    assert!(matches!(p.mass_per_length, Distribution::Table(_)));
    assert!(close(discretise(&p).unwrap().total_mass(), 4.5));
    tab.overlay(&BladeInputs { mass_per_length: Some(5.0), ..BladeInputs::default() });
    assert_eq!(tab.resolve(Some("x")).unwrap().mass_per_length, Distribution::Uniform(5.0));
    let mut partial = tab.clone();
    partial.span.as_mut().unwrap()[1].flap_stiffness = Some(1.0);
    partial.flap_stiffness = None;
    assert_eq!(partial.resolve(Some("x")).unwrap_err().field, "span[0].flap_stiffness");
}

#[test]
fn blade_files_parse_with_units_and_report_places() {
    let text = "name = \"b\"\nlength = \"2 m\"\nrotor_speed = \"60 rpm\"\nsegments = 2\nhinges = \"lag-flap\"\nroot = \"hinged\"\n\n[[span]]\nr = 0\nmass_per_length = 1.0\nflap_stiffness = 2.0\nlag_stiffness = 3\n\n[[span]]\nr = 2.0\nmass_per_length = 1.0\nflap_stiffness = 2.0\nlag_stiffness = 3\n";
    let f = parse_blade_file(text, "b.toml").unwrap();
    assert!((f.inputs.rotor_speed.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-12);
    assert_eq!(f.inputs.hinges, Some(HingePattern::LagFlap));
    assert_eq!(f.position("span[1].r"), Some((15, 5)));
    assert_eq!(f.position("length"), Some((2, 10)));
    let p = f.inputs.resolve(None).unwrap();
    assert_eq!(p.root, Root::Hinged);
    assert!(!discretise(&p).unwrap().symbolic);

    let bad = |t: &str| parse_blade_file(t, "b.toml").unwrap_err().to_string();
    assert_eq!(bad("length = 1\nhinges = \"twist\"\n"), "b.toml:2:10: field `hinges`: unknown hinge pattern `twist` (expected `flap`, `lag`, `lag-flap` or `lag-flap-pitch`)");
    assert!(bad("lenght = 1\n").starts_with("b.toml:1:1: unknown field `lenght`"), "{}", bad("lenght = 1\n"));
    assert!(bad("length = \"3 kg\"\n").starts_with("b.toml:1:10: field `length`: unit `kg`"));
    assert!(bad("length = [1]\n").contains("field `length`: expected a number"));
    assert!(bad("segments = 2.5\n").starts_with("b.toml:1:12:"), "{}", bad("segments = 2.5\n"));
    assert!(bad("length = \n").starts_with("b.toml:1:"));
    assert!(bad("name = \"Bad Name\"\n").contains("field `name`"));
    let both = "mass_per_length = 1\n[[span]]\nr = 0\nmass_per_length = 1\n";
    assert!(bad(both).starts_with("b.toml:1:19: field `mass_per_length`: `mass_per_length` is given both"), "{}", bad(both));
}

#[test]
fn rendered_description_parses_as_toml_with_the_schema_fields() {
    for p in [uniform(4), linear(3), BladeProperties { hinges: HingePattern::LagFlap, root: Root::Hinged, lag_stiffness: Some(Distribution::Uniform(1.0)), summary: Some("quote \" and \\ back".into()), ..uniform(2) }] {
        let c = discretise(&p).unwrap();
        let text = render(&p, &c, &origin());
        let v: toml::Value = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(v["model"]["name"].as_str(), Some("test_blade"));
        assert_eq!(v["chain"]["hub_radius"].as_str(), Some("a"));
        assert_eq!(v["chain"]["rotor_speed"].as_str(), Some("Omega"));
        assert_eq!(v["chain"]["flap_angles"].as_str(), Some("relative"));
        assert!(v["chain"].get("hub_mass").is_none());
        assert_eq!(v["gravity"]["acceleration"].as_str(), Some("g"));
        let links = v["chain"]["links"].as_array().unwrap();
        assert_eq!(links.len(), c.links.len());
        for (raw, link) in links.iter().zip(&c.links) {
            assert_eq!(raw["coordinate"].as_str(), Some(link.coordinate.as_str()));
            assert_eq!(raw["mass"].as_str(), Some(link.mass.text.as_str()));
            assert_eq!(raw["spring"].as_str(), Some(link.spring.text.as_str()));
            if !c.symbolic && link.mass.value != 0.0 {
                // The link names its parameter, whose default round-trips the value.
                let prm = v["parameters"].as_array().unwrap().iter().find(|q| q["name"].as_str() == raw["mass"].as_str()).unwrap();
                assert_eq!(prm["default"].as_float(), Some(link.mass.value), "round trip");
            }
        }
        let params = v["parameters"].as_array().unwrap();
        assert_eq!(params.len(), c.parameters.len());
        for (raw, prm) in params.iter().zip(&c.parameters) {
            assert_eq!(raw["default"].as_float(), Some(prm.default));
        }
        assert!(text.starts_with("# Written by `blade chain` from a test."));
        assert_eq!(render(&p, &c, &origin()), text, "deterministic");
    }
}

#[test]
fn positions_are_reduced_fractions() {
    assert_eq!(position_text(0, 4), "0");
    assert_eq!(position_text(2, 4), "L/2");
    assert_eq!(position_text(3, 4), "3*L/4");
    assert_eq!(position_text(4, 4), "L");
    assert_eq!(log_mean(2.0, 2.0), 2.0);
    assert!((log_mean(1.0, std::f64::consts::E) - (std::f64::consts::E - 1.0)).abs() < 1e-15);
}

