//! A rotor on a fixed hub (`--hold hub`): its blades decouple, so its modes are `Nb` copies of
//! each blade's, found and named blade by blade. Against the closed form of Hammond's rigid lag
//! blade (each blade's own damper, one blade dissimilar) and against the single blade's model of
//! the same blade file (the representative articulated blade, elastic, 21 coordinates per blade).

use blade::request::{BladeSpec, ModelSpec, ModesRequest, ParamValue, Request, Setting};
use blade_models::REGISTRY;

fn held_hub(mut spec: ModelSpec) -> ModelSpec {
    spec.hold = vec!["hub".to_owned()];
    spec
}

fn modes_of(spec: ModelSpec) -> Vec<blade::modal::Mode> {
    let out = ModesRequest::of(spec).validate(&REGISTRY).unwrap_or_else(|e| panic!("{e}")).run(None).unwrap_or_else(|e| panic!("{e}"));
    out.table.rows[0].modes.clone()
}

#[test]
fn hammonds_blades_on_a_fixed_hub_lag_at_the_closed_form_each_with_its_own_damper() {
    // I zeta'' + c_k zeta' + (k_zeta + e S Omega^2) zeta = 0 for each blade k, the hub held: a
    // lag spring and blade 2's damper at 0.4 of the others' make the blades' roots differ.
    let (omega, s_b, i_b, e_h, k_zeta, c_zeta) = (20.0, 289.1, 1084.7, 0.3048, 2.0e4, 4067.5);
    let set = |name: &str, v: f64| Setting { name: name.to_owned(), value: ParamValue::Number(v) };
    let mut spec = ModelSpec::named("ground_resonance_hammond");
    spec.set = vec![set("k_zeta", k_zeta), set("c_zeta_factor_2", 0.4)];
    let modes = modes_of(held_hub(spec));
    assert_eq!(modes.len(), 4);
    let mut blades: Vec<usize> = modes.iter().map(|m| m.blade.expect("a blade's mode")).collect();
    blades.sort_unstable();
    assert_eq!(blades, [1, 2, 3, 4]);
    for m in &modes {
        let k = m.blade.unwrap();
        let c = if k == 2 { 0.4 * c_zeta } else { c_zeta };
        let stiffness = k_zeta + e_h * s_b * omega * omega;
        let wn = (stiffness / i_b).sqrt();
        let zeta = c / (2.0 * (stiffness * i_b).sqrt());
        let hz = wn / (2.0 * std::f64::consts::PI);
        assert!((m.natural_hz / hz - 1.0).abs() < 1e-10, "blade {k}: {} Hz against {hz}", m.natural_hz);
        assert!((m.damping_ratio / zeta - 1.0).abs() < 1e-10, "blade {k}: damping ratio {} against {zeta}", m.damping_ratio);
        assert!((m.undamped_hz / hz - 1.0).abs() < 1e-10, "blade {k}: undamped {} Hz against {hz}", m.undamped_hz);
        // The shape is blade k's lag and nothing else.
        assert_eq!(m.dominant_name, format!("zeta_{k}"));
        assert_eq!(m.shape.iter().filter(|x| **x != 0.0).count(), 1);
    }
}

#[test]
fn the_representative_rotor_on_a_fixed_hub_has_four_copies_of_the_single_blades_modes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("blade-models/blades");
    let blade = |file: &str| ModelSpec::of_blade(BladeSpec { file: dir.join(file), segments: Some(4) }, vec![]);
    let single = modes_of(blade("representative_articulated.toml"));
    let rotor = modes_of(held_hub(blade("representative_rotor.toml")));
    assert_eq!(single.len(), 12, "4 lag-flap-pitch joints (the root hinges the first)");
    assert_eq!(rotor.len(), 4 * single.len());
    for k in 1..=4 {
        let of_blade: Vec<&blade::modal::Mode> = rotor.iter().filter(|m| m.blade == Some(k)).collect();
        assert_eq!(of_blade.len(), single.len());
        for (r, s) in of_blade.iter().zip(&single) {
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-8 * b.abs().max(1e-300);
            assert!(close(r.natural_hz, s.natural_hz), "blade {k} {}: {} Hz against the blade's {} Hz", s.name(), r.natural_hz, s.natural_hz);
            assert!(close(r.undamped_hz, s.undamped_hz), "blade {k} {}: undamped {} against {}", s.name(), r.undamped_hz, s.undamped_hz);
            assert!((r.damping_ratio - s.damping_ratio).abs() <= 1e-8 * s.damping_ratio.abs().max(1e-6), "blade {k} {}: damping ratio {} against {}", s.name(), r.damping_ratio, s.damping_ratio);
            assert_eq!(r.name(), format!("{} blade {k}", s.name()));
        }
    }
    // Each set of four is one frequency (degenerate), listed blade by blade.
    for set in rotor.chunks(4) {
        assert_eq!(set.iter().map(|m| m.blade.unwrap()).collect::<Vec<_>>(), [1, 2, 3, 4]);
    }
}

#[test]
fn a_rotor_whose_hub_moves_is_refused_with_the_way_to_hold_it() {
    let e = ModesRequest::of(ModelSpec::named("ground_resonance_hammond")).validate(&REGISTRY).unwrap_err().to_string();
    assert!(e.contains("--hold hub") && e.contains("blade stability"), "{e}");
    // Pitt–Peters inflow states cannot be held: the rotor stays periodic.
    let e = ModesRequest::of(held_hub(ModelSpec::named("articulated_rotor_inflow"))).validate(&REGISTRY).unwrap_err().to_string();
    assert!(e.contains("periodic") && e.contains("inflow states") && !e.contains("--hold hub"), "{e}");
}

#[test]
fn a_blade_file_rotor_has_a_damper_factor_per_blade_and_the_dissimilar_blade_is_the_single_blade_with_that_damper() {
    // `blade chain` of a rotor gives every hinge damper one factor per blade (`rotor.per_blade`):
    // blade 3's lag damper at a quarter of the others' makes blade 3's modes those of the single
    // blade with `c_zeta_1` a quarter of its default, and leaves the other blades' as they were.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("blade-models/blades");
    let set = |name: &str, v: f64| Setting { name: name.to_owned(), value: ParamValue::Number(v) };
    let blade = |file: &str, set: Vec<Setting>| ModelSpec::of_blade(BladeSpec { file: dir.join(file), segments: Some(3) }, set);
    let (damper, factor) = (6000.0, 0.25);
    let single = modes_of(blade("representative_articulated.toml", vec![]));
    let weak = modes_of(blade("representative_articulated.toml", vec![set("c_zeta_1", factor * damper)]));
    assert!((weak[0].damping_ratio / single[0].damping_ratio - factor).abs() < 0.05, "the lag damper is c_zeta_1 = {damper}");
    let rotor = modes_of(held_hub(blade("representative_rotor.toml", vec![set("c_zeta_1_factor_3", factor)])));
    for k in 1..=4 {
        let expected = if k == 3 { &weak } else { &single };
        let of_blade: Vec<&blade::modal::Mode> = rotor.iter().filter(|m| m.blade == Some(k)).collect();
        assert_eq!(of_blade.len(), expected.len());
        for (r, s) in of_blade.iter().zip(expected) {
            assert!((r.natural_hz - s.natural_hz).abs() <= 1e-8 * s.natural_hz, "blade {k} {}: {} Hz against {}", s.name(), r.natural_hz, s.natural_hz);
            assert!((r.damping_ratio - s.damping_ratio).abs() <= 1e-8 * s.damping_ratio.abs().max(1e-6), "blade {k} {}: damping ratio {} against {}", s.name(), r.damping_ratio, s.damping_ratio);
        }
    }
}
