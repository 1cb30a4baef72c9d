//! Rotor descriptions: the shipped ground-resonance rotor expands into the tree
//! it stands for, and each `[rotor]` mistake is refused with its place.

use std::path::Path;

use blade_schema::{Body, Motion};

fn hammond() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../blade-models/models/ground_resonance_hammond.toml")).unwrap()
}

#[test]
fn the_rotor_expands_into_blades_on_the_hub() {
    let d = blade_schema::parse_str(Path::new("ground_resonance_hammond.toml"), &hammond()).unwrap();
    let names: Vec<&str> = d.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["x_h", "y_h", "zeta_1", "zeta_2", "zeta_3", "zeta_4"]);
    let rotor = d.rotor.as_ref().unwrap();
    assert_eq!(rotor.blades, 4);
    assert_eq!(rotor.fixed, [0, 1]);
    assert_eq!(rotor.blade_coordinates, [[2], [3], [4], [5]]);
    assert_eq!(rotor.blade_coordinate_names, ["zeta"]);
    for (k, p) in rotor.phases.iter().enumerate() {
        assert!((p - std::f64::consts::FRAC_PI_2 * k as f64).abs() < 1e-15);
    }
    let params: Vec<&str> = d.parameters.iter().map(|p| p.name.as_str()).collect();
    for k in 1..=4 {
        assert!(params.contains(&format!("c_zeta_factor_{k}").as_str()), "{params:?}");
    }
    assert_eq!(d.rotor_speed, d.parameters.iter().position(|p| p.name == "Omega"));
    let Body::Tree(t) = &d.body else { panic!("a rotor is a tree") };
    // 2 hub joints, then per blade the spin and the lag hinge.
    assert_eq!(t.joints.len(), 10);
    let spins: Vec<&str> = t.joints.iter().filter(|j| matches!(j.motion, Motion::Prescribed(_))).map(|j| j.name.as_str()).collect();
    assert_eq!(spins, ["spin_1", "spin_2", "spin_3", "spin_4"]);
    let hub = t.bodies.iter().position(|b| b.name == "hub").unwrap();
    for j in t.joints.iter().filter(|j| j.name.starts_with("spin_")) {
        assert_eq!(j.parent, Some(hub));
    }
    // Blade 3's damper is scaled by its own factor.
    let lag3 = t.joints.iter().find(|j| j.name == "lag_hinge_3").unwrap();
    assert_eq!(format!("{}", lag3.damper.as_ref().unwrap()), "(c_zeta*c_zeta_factor_3)");
}

#[test]
fn rotor_errors_name_the_place() {
    let base = hammond();
    let cases: &[(&str, &str, &str, &str)] = &[
        ("blades = 4", "blades = 0", "rotor.blades", "1 to 12 blades"),
        ("blades = 4", "blades = 13", "rotor.blades", "1 to 12 blades"),
        ("speed = \"Omega\"", "speed = \"Omgea\"", "rotor.speed", "`Omgea` is not a parameter (did you mean `Omega`?)"),
        ("speed = \"Omega\"", "speed = \"e_h\"", "rotor.speed", "must have the unit `rad/s`"),
        ("hub = \"hub\"", "hub = \"hubb\"", "rotor.hub", "`hubb` is not a body of [[bodies]] (did you mean `hub`?)"),
        ("per_blade = [\"c_zeta\"]", "per_blade = [\"c_zta\"]", "rotor.per_blade[0]", "`c_zta` is not a parameter (did you mean `c_zeta`?)"),
        ("per_blade = [\"c_zeta\"]", "per_blade = [\"Omega\"]", "rotor.per_blade[0]", "common to all blades"),
        ("parent = \"azimuth\"", "parent = \"azimut\"", "rotor.blade.joints[0].parent (blade 1)", "azimut"),
        ("mass = \"m_b\"", "mass = \"m_bb\"", "rotor.blade.bodies[0].mass (blade 1)", "m_bb"),
    ];
    for (from, to, field, fragment) in cases {
        assert!(base.contains(from), "the model lacks `{from}`");
        let text = base.replacen(from, to, 1);
        let err = blade_schema::parse_str(Path::new("rotor.toml"), &text).unwrap_err();
        assert_eq!(err.field.as_deref(), Some(*field), "{err}");
        assert!(err.message.contains(fragment), "`{fragment}` not in: {err}");
        assert!(err.line().is_some(), "no line in: {err}");
    }
    // An unknown field in the template.
    let err = blade_schema::parse_str(Path::new("rotor.toml"), &base.replacen("coordinate = \"zeta\"", "coordinat = \"zeta\"", 1)).unwrap_err();
    assert!(err.message.contains("coordinat"), "{err}");
}

fn chain_rotor() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../codegen/tests/fixtures/paper_rotor_lag_flap_chain.toml")).unwrap()
}

#[test]
fn a_chain_template_expands_into_links_on_each_azimuth() {
    let d = blade_schema::parse_str(Path::new("rotor.toml"), &chain_rotor()).unwrap();
    let rotor = d.rotor.as_ref().unwrap();
    assert_eq!(rotor.blade_coordinate_names, ["zeta", "beta"]);
    assert_eq!(rotor.blade_coordinates, [[2, 3], [4, 5], [6, 7]]);
    let Body::Tree(t) = &d.body else { panic!("a rotor is a tree") };
    let hinge = t.joints.iter().find(|j| j.name == "hinge_2_3").unwrap();
    assert_eq!(hinge.axis_text, "flap");
    assert_eq!(t.bodies[hinge.parent.unwrap()].name, "link_1_3");
    let first = t.joints.iter().find(|j| j.name == "hinge_1_2").unwrap();
    assert_eq!(t.bodies[first.parent.unwrap()].name, "azimuth_2");
    assert!(t.bodies.iter().any(|b| b.name == "hub_mass_1"));
}

#[test]
fn chain_template_errors_name_the_chains_fields() {
    let base = chain_rotor();
    let cases: &[(&str, &str, &str, &str)] = &[
        ("hinge = \"flap\"", "hinge = \"flop\"", "rotor.blade.chain.links[1].hinge", "unknown hinge type `flop`"),
        ("hinge_to_next = \"B\"\n", "", "rotor.blade.chain.links[0].hinge_to_next", "missing `hinge_to_next`"),
        ("mass = \"M_seg2\"", "mass = \"M_sg2\"", "rotor.blade.chain.links[1].mass (blade 1)", "M_sg2"),
        ("hinge_to_mass = \"c\"", "hinge_to_mass = \"cc\"", "rotor.blade.chain.links[1].hinge_to_mass (blade 1)", "cc"),
        ("hinge_to_next = \"B\"", "hinge_to_next = \"BB\"", "rotor.blade.chain.links[0].hinge_to_next (blade 1)", "BB"),
        ("hub_radius = \"a\"", "hub_radius = \"aa\"", "rotor.blade.chain.hub_radius (blade 1)", "aa"),
        ("sweep = \"gamma\"", "sweep = \"gama\"", "rotor.blade.chain.links[1].sweep (blade 1)", "gama"),
        ("damper = \"cz\"", "damper = \"t\"", "rotor.blade.chain.links[0].damper (blade 1)", "t"),
    ];
    for (from, to, field, fragment) in cases {
        assert!(base.contains(from), "the fixture lacks `{from}`");
        let text = base.replacen(from, to, 1);
        let err = blade_schema::parse_str(Path::new("rotor.toml"), &text).unwrap_err();
        assert_eq!(err.field.as_deref(), Some(*field), "{err}");
        assert!(err.message.contains(fragment), "`{fragment}` not in: {err}");
        assert!(err.line().is_some(), "no line in: {err}");
    }
    // A chain and explicit template entries together.
    let both = base.replacen("[rotor.blade.chain]", "[[rotor.blade.coordinates]]\nname = \"extra\"\n\n[rotor.blade.chain]", 1);
    let err = blade_schema::parse_str(Path::new("rotor.toml"), &both).unwrap_err();
    assert_eq!(err.field.as_deref(), Some("rotor.blade.chain"), "{err}");
    // No links.
    let cut = base.find("[[rotor.blade.chain.links]]").unwrap();
    let err = blade_schema::parse_str(Path::new("rotor.toml"), &base[..cut]).unwrap_err();
    assert_eq!(err.field.as_deref(), Some("rotor.blade.chain.links"), "{err}");
}
