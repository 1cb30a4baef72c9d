//! The Floquet analysis with the rotor's `Nb`-fold symmetry (one pitch `T/Nb` of the period and
//! the blade permutation, `Phi(T) = (P^T Phi(T/Nb))^Nb`) against the same analysis integrating the
//! whole period: the monodromy to `1e-8` of its size, the modes' exponents to `1e-8`, on rotors of
//! two, three and four blades, about an equilibrium and about a forward-flight orbit in reverse flow
//! with Pitt–Peters inflow states; and a dissimilar blade, where the symmetry is refused and the
//! whole period integrated.

use blade::hold::Held;
use blade::stability::floquet::Symmetry;
use blade::stability::{floquet, FloquetOptions, Periodic, Steady};
use blade_core::Model;

fn with(name: &str, set: &[(&str, f64)]) -> Box<dyn Model> {
    let mut m = blade_models::find(name).unwrap();
    for (p, v) in set {
        m.set_param(p, *v).unwrap();
    }
    m
}

/// Both analyses of `model` at its own rotor speed; returns whether the steady state was an orbit.
fn compare(label: &str, model: &dyn Model, symmetric: bool) -> bool {
    let info = model.info();
    let speed = info.rotor_speed().expect("a rotor names its speed");
    let omega = model.param(speed.name).unwrap();
    let p = Periodic::new(model, omega, &Default::default()).unwrap();
    let auto = floquet(&p, &FloquetOptions::default()).unwrap();
    let whole = floquet(&p, &FloquetOptions { symmetry: Symmetry::Off, ..FloquetOptions::default() }).unwrap();
    assert!(!whole.blade_symmetry);
    assert_eq!(auto.blade_symmetry, symmetric, "{label}: symmetry used");
    let d = (&auto.monodromy - &whole.monodromy).amax();
    let scale = whole.monodromy.amax();
    assert!(d <= 1e-8 * scale, "{label}: monodromy differs by {d:.3e} (of {scale:.3e})");
    assert_eq!(auto.modes.len(), whole.modes.len(), "{label}");
    let size = whole.modes.iter().map(|m| m.lambda().norm()).fold(omega, f64::max);
    for (a, b) in auto.modes.iter().zip(&whole.modes) {
        assert!((a.real_part - b.real_part).abs() <= 1e-8 * size && (a.imag_part - b.imag_part).abs() <= 1e-8 * size, "{label}: {} {} {} against {} {} {}", a.name, a.real_part, a.imag_part, b.name, b.real_part, b.imag_part);
    }
    eprintln!("{label}: {} modes, monodromy difference {:.2e} of {:.2e}, symmetric {}", auto.modes.len(), d, scale, auto.blade_symmetry);
    matches!(p.steady, Steady::Orbit(_))
}

#[test]
fn the_symmetric_monodromy_equals_the_whole_period() {
    // Four blades on a hub with anisotropic dampers, about the equilibrium, at two speeds.
    for omega in [15.0, 26.5] {
        compare(&format!("ground_resonance_hammond at {omega} rad/s"), with("ground_resonance_hammond", &[("Omega", omega)]).as_ref(), true);
    }
    compare("ground_resonance_three_blades", with("ground_resonance_three_blades", &[]).as_ref(), true);
    // Two blades: periodic in multiblade coordinates too, symmetric after half a period.
    compare("ground_resonance_two_blades", with("ground_resonance_two_blades", &[]).as_ref(), true);
    // The soft-inplane rotor on its rolling and pitching body, blade-element loads, Pitt–Peters.
    compare("air_resonance_hingeless", with("air_resonance_hingeless", &[]).as_ref(), true);
}

#[test]
fn the_symmetric_monodromy_holds_about_a_forward_flight_orbit_in_reverse_flow() {
    let full = with("articulated_rotor_inflow", &[("mu", 0.3), ("theta_0", 0.12), ("theta_1s", -0.05)]);
    let held = Held::new(full, &["x_h", "y_h", "z_h", "phi_h", "theta_h", "psi_h"].map(String::from)).unwrap();
    assert!(compare("articulated_rotor_inflow at mu 0.3", &held, true), "forward flight is an orbit");
}

#[test]
fn a_dissimilar_blade_is_analysed_over_the_whole_period() {
    // One damper removed (Hammond's dissimilar case): the per-blade factors differ.
    compare("ground_resonance_hammond, no damper on blade 1", with("ground_resonance_hammond", &[("c_zeta_factor_1", 0.0), ("Omega", 26.5)]).as_ref(), false);
}
