//! Modes in the engineer's words (`src/modal/naming.rs`) against what the physics says a mode is:
//! the lag relation of a uniform blade pairs each `kL` with its `kF`; the nodes of the cantilever's
//! second and third flap modes sit where the Euler-Bernoulli beam has them; the first torsion mode
//! has the closed-form frequency; a quarter turn of pretwist turns the weak bending axis into the
//! plane of rotation, so the lowest mode becomes a lag mode; the rotor's modes carry the blade
//! mode's name; a Campbell diagram's tracks and crossings carry theirs.

use std::f64::consts::PI;

use blade::modal::{campbell, modal_analysis, Mode, NewtonOptions};
use blade::request::{BladeSpec, ModelSpec, ModesRequest, Request};
use blade_models::{Model, REGISTRY};

fn model(name: &str, set: &[(&str, f64)]) -> Box<dyn Model> {
    let mut m = REGISTRY.model(name).unwrap();
    for (p, v) in set {
        m.set_param(p, *v).unwrap();
    }
    m
}

fn modes(m: &dyn Model) -> Vec<Mode> {
    modal_analysis(m, &NewtonOptions::default()).unwrap().modes
}

fn names(modes: &[Mode]) -> Vec<&str> {
    modes.iter().map(|m| m.name()).collect()
}

/// Where a span shape changes sign (linear interpolation between the bodies' origins), in m from
/// the rotation axis (the unit blade: `x/L`).
fn nodes_at(m: &Mode) -> Vec<f64> {
    let s = m.span.as_ref().expect("a span shape");
    let big = s.flap.iter().fold(0.0f64, |b, x| b.max(x.abs()));
    let mut out = Vec::new();
    let mut last: Option<(f64, f64)> = None;
    for (&r, &w) in s.station.iter().zip(&s.flap) {
        if w.abs() <= 1e-6 * big {
            continue;
        }
        if let Some((r0, w0)) = last
            && w0.signum() != w.signum()
        {
            out.push(r0 + (r - r0) * w0 / (w0 - w));
        }
        last = Some((r, w));
    }
    out
}

#[test]
fn the_uniform_blades_lag_modes_pair_with_their_flap_modes() {
    // lambda = 6: every lag frequency is below its flap partner, omega_L^2 = omega_F^2 - Omega^2.
    let m = model("uniform_lag_flap_16", &[("Omega", 6.0)]);
    let ms = modes(m.as_ref());
    assert_eq!(&names(&ms)[..8], ["1L", "1F", "2L", "2F", "3L", "3F", "4L", "4F"]);
    for k in 1..=6 {
        let f = |n: String| ms.iter().find(|m| m.name() == n).unwrap().natural_hz * 2.0 * PI;
        let (lag, flap) = (f(format!("{k}L")), f(format!("{k}F")));
        let relation = (flap * flap - 36.0).sqrt();
        assert!((lag / relation - 1.0).abs() < 5e-3, "{k}L {lag} rad/s vs sqrt({k}F^2 - Omega^2) = {relation}");
        let n = ms.iter().find(|m| m.name() == format!("{k}L")).unwrap().naming.clone().unwrap();
        // Nodes are counted at the joints: the sixth mode's last node lies beyond the last joint.
        assert!(n.shares.lag > 0.95 && (k == 6 || n.nodes == k - 1), "{k}L: {n:?}");
    }
}

#[test]
fn the_cantilevers_flap_nodes_sit_where_the_beam_has_them() {
    // Euler-Bernoulli cantilever: the second mode's node at x/L = 0.7834, the third's at 0.5036 and
    // 0.8677 (roots of cos b cosh b = -1 and the mode functions).
    let ms = modes(model("uniform_flap_16", &[]).as_ref());
    assert_eq!(&names(&ms)[..3], ["1F", "2F", "3F"]);
    let one = ms[0].span.as_ref().unwrap();
    assert!(one.flap.windows(2).all(|w| w[1] >= w[0] - 1e-12), "1F grows to the tip: {:?}", one.flap);
    assert!((one.flap.last().unwrap() - 1.0).abs() < 1e-12, "scaled to +1 at its largest");
    let two = nodes_at(&ms[1]);
    assert_eq!(two.len(), 1, "{two:?}");
    assert!((two[0] - 0.7834).abs() < 0.02, "2F node at {two:?}");
    let three = nodes_at(&ms[2]);
    assert_eq!(three.len(), 2, "{three:?}");
    assert!((three[0] - 0.5036).abs() < 0.03 && (three[1] - 0.8677).abs() < 0.02, "3F nodes at {three:?}");
}

#[test]
fn the_first_torsion_mode_has_its_closed_form_frequency() {
    // GJ = 0.25, i_p = 0.001, L = 1: omega_1T = (pi/2) sqrt(GJ/(i_p L^2)) without rotation.
    let ms = modes(model("uniform_lfp_20", &[]).as_ref());
    let t = ms.iter().find(|m| m.name() == "1T").expect("a 1T mode");
    let closed = 0.5 * PI * (0.25f64 / 0.001).sqrt() / (2.0 * PI);
    assert!((t.natural_hz / closed - 1.0).abs() < 5e-3, "1T {} Hz vs {closed} Hz", t.natural_hz);
    assert!(t.naming.as_ref().unwrap().shares.torsion > 0.95);
}

fn blade_file_modes(name: &str, text: &str) -> Vec<Mode> {
    let dir = std::env::temp_dir().join(format!("blade-naming-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let request = ModesRequest::of(ModelSpec::of_blade(BladeSpec { file, segments: None }, vec![]));
    let out = request.validate(&REGISTRY).unwrap_or_else(|e| panic!("{e}")).run(None).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    out.table.rows[0].modes.clone()
}

#[test]
fn a_quarter_turn_of_pretwist_makes_the_weak_axis_a_lag_axis() {
    // EI about the section's flapwise axis 1, lagwise 4: untwisted, the soft mode is flap; turned
    // 90 degrees the same bending is in the plane of rotation, and the names follow the motion.
    let base = "length = 1.0\nmass_per_length = 1.0\nflap_stiffness = 1.0\nlag_stiffness = 4.0\nrotor_speed = 0.0\nsegments = 12\nhinges = \"lag-flap\"\n";
    let plain = blade_file_modes("plain", base);
    let turned = blade_file_modes("turned", &format!("{base}twist = \"90 deg\"\n"));
    assert_eq!(&names(&plain)[..2], ["1F", "1L"]);
    assert_eq!(&names(&turned)[..2], ["1L", "1F"]);
    for k in 0..2 {
        assert!((plain[k].natural_hz / turned[k].natural_hz - 1.0).abs() < 1e-9, "a constant twist changes no frequency");
    }
    // A half turn of twist along the span couples them: the label shows both families.
    let coupled = blade_file_modes("coupled", &format!("{base}[[span]]\nr = 0.0\ntwist = 0.0\n[[span]]\nr = 1.0\ntwist = \"90 deg\"\n"));
    assert!(coupled.iter().take(4).any(|m| m.label().contains('/') && m.label().ends_with('%')), "{:?}", coupled.iter().map(|m| m.label()).collect::<Vec<_>>());
}

#[test]
fn a_campbell_diagram_names_its_tracks_and_crossings() {
    let m = model("uniform_lag_flap_16", &[]);
    let omegas: Vec<f64> = (1..=12).map(f64::from).collect();
    let c = campbell(m.as_ref(), &omegas, 3, &NewtonOptions::default()).unwrap();
    assert_eq!(&c.names[..4], ["1L", "1F", "2L", "2F"]);
    // Each track keeps its mode: at every speed its name is the track's (no crossing among these).
    for p in &c.points {
        let ms = p.modes.as_ref().unwrap();
        for (k, name) in c.names.iter().enumerate().take(6) {
            assert_eq!(ms[k].name(), name, "Omega = {}", p.omega);
        }
    }
    // The first flap mode crosses 1/rev? It stays above it (omega_1F > Omega); 1L crosses 1/rev.
    assert!(c.crossings.iter().any(|x| x.name == "1L" && x.per_rev == 1), "{:?}", c.crossings);
    assert!(c.crossings.iter().all(|x| !x.name.is_empty()));
}

/// A model with aerodynamic sections moves its bodies as the same model in vacuo: its modes are
/// named from the description's kinematics too (the sections left out of the interpreter), by the
/// hinge each mode swings, whatever the air does to the frequencies and the damping.
#[test]
fn a_blade_with_aerodynamic_sections_has_named_modes() {
    let m = model("articulated_blade_aero", &[]);
    let modes = modes(m.as_ref());
    let info = m.info();
    for md in &modes {
        let expected = match info.coordinates[md.dominant].name {
            "zeta" => "1L",
            "beta" => "1F",
            "theta" => "1T",
            other => panic!("unexpected coordinate {other}"),
        };
        assert!(md.naming.is_some(), "{md:?}");
        assert_eq!(md.name(), expected, "{md:?}");
    }
    assert_eq!(modes.len(), 3);
}
