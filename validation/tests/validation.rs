//! Discretised blades against the independent rod (`blade-reference`) and rotating-beam theory.
//!
//! Each case is a blade file; its 16- and 32-segment chains (`refine = 2`, the exact refinement)
//! are evaluated by the interpreter and analysed by the runtime's modal analysis, and their
//! Richardson extrapolation `(4 f_32 - f_16)/3` is compared with the rod's frequencies, mode by
//! mode (ascending). The chains converge at second order: the measured order
//! `log2(e_16/e_32)` is reported and checked where the error is large enough to measure.

use blade_validation::*;

/// The first six modes' extrapolated frequencies within this of the rod (the 0.5 %).
const TOLERANCE: f64 = 5e-3;

/// A test blade: unit length and mass, flap stiffness 1, lag stiffness 4, torsion 0.5, a thin
/// section of polar inertia 0.002 (radius of gyration 0.045), lag-flap-pitch joints, clamped.
const BASE: &str = "length = 1.0\nmass_per_length = 1.0\nflap_stiffness = 1.0\nlag_stiffness = 4.0\ntorsional_stiffness = 0.5\npitch_inertia = 0.002\nsegments = 16\nhinges = \"lag-flap-pitch\"\n";

struct Case {
    name: &'static str,
    extra: String,
}

fn case(name: &'static str, extra: impl Into<String>) -> Case {
    Case { name, extra: extra.into() }
}

struct Outcome {
    coarse: Vec<f64>,
    fine: Vec<f64>,
    extrapolated: Vec<f64>,
    reference: Vec<f64>,
}

fn run(c: &Case, lambda: f64) -> Outcome {
    let text = format!("{BASE}rotor_speed = {lambda}\n{}", c.extra);
    let p = blade(&text, "validation_blade");
    let coarse = chain_frequencies(&with_mesh(&p, 16, 1));
    let fine = chain_frequencies(&with_mesh(&p, 16, 2));
    let extrapolated = richardson(&coarse, &fine);
    let reference = reference_frequencies(&p, 24);
    let o = Outcome { coarse, fine, extrapolated, reference };
    for k in 0..6 {
        eprintln!(
            "{} lambda {lambda}: mode {} reference {:.6}  N=16 {:+.4} %  N=32 {:+.4} %  extrapolated {:+.5} %  order {:.2}",
            c.name,
            k + 1,
            o.reference[k],
            100.0 * rel(o.coarse[k], o.reference[k]),
            100.0 * rel(o.fine[k], o.reference[k]),
            100.0 * rel(o.extrapolated[k], o.reference[k]),
            (rel(o.coarse[k], o.reference[k]) / rel(o.fine[k], o.reference[k])).abs().log2()
        );
    }
    o
}

fn check(c: &Case, lambda: f64) {
    let o = run(c, lambda);
    for k in 0..6 {
        let e = rel(o.extrapolated[k], o.reference[k]);
        assert!(e.abs() < TOLERANCE, "{} at lambda {lambda}, mode {}: extrapolated {} vs rod {} ({:+.3} %)", c.name, k + 1, o.extrapolated[k], o.reference[k], 100.0 * e);
        // Second order where the 32-segment error stands clear of the extrapolation's residual.
        let (e16, e32) = (rel(o.coarse[k], o.reference[k]), rel(o.fine[k], o.reference[k]));
        if e32.abs() > 20.0 * e.abs() && e32.abs() > 1e-4 {
            let order = (e16 / e32).abs().log2();
            assert!((1.6..=2.4).contains(&order), "{} at lambda {lambda}, mode {}: order {order} (errors {e16:e}, {e32:e})", c.name, k + 1);
        }
    }
}

#[test]
fn pretwisted_cantilevers_with_unequal_stiffnesses() {
    for twist in [30.0, 60.0, 90.0] {
        let c = case("pretwist", format!("[[span]]\nr = 0.0\ntwist = 0.0\n[[span]]\nr = 1.0\ntwist = \"{twist} deg\"\n"));
        for lambda in [0.0, 6.0] {
            check(&c, lambda);
        }
    }
}

#[test]
fn a_centre_of_mass_offset_couples_flap_and_torsion() {
    let c = case("cg offset", "cg_offset = 0.05\n");
    for lambda in [0.0, 3.0, 8.0] {
        check(&c, lambda);
    }
}

#[test]
fn swept_tips() {
    for sweep in [20.0, 45.0] {
        let c = case("swept tip", format!("[[kink]]\nat = 0.75\nsweep = \"{sweep} deg\"\n"));
        for lambda in [0.0, 6.0] {
            check(&c, lambda);
        }
    }
}

#[test]
fn drooped_tips() {
    for droop in [20.0, 45.0] {
        let c = case("drooped tip", format!("[[kink]]\nat = 0.75\ndroop = \"{droop} deg\"\n"));
        for lambda in [0.0, 6.0] {
            check(&c, lambda);
        }
    }
}

/// The target on the uniform blade (`blade-models/blades/unit_blade.toml`, lag and flap
/// hinges, a stiff light section for the rod's torsion): at every lambda 0..12 of Wright et al.'s table the first six flap and the first six lag
/// frequencies that `blade modes --blade FILE --segments 16 --richardson` reports (through the
/// request the command line builds, modes paired by name) are within 0.05 % of the rod (itself
/// within 2e-5 of Wright et al. and of the Frobenius series, `blade-reference`), and the reported
/// error estimate bounds the 32-segment chain's own error to within a factor 1.5.
#[test]
fn the_uniform_blade_meets_the_richardson_target_through_the_request() {
    use blade::request::{BladeSpec, ModelSpec, ModesRequest, Request};
    let dir = std::env::temp_dir().join(format!("blade-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let unit = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../blade-models/blades/unit_blade.toml")).unwrap();
    let mut worst = 0.0f64;
    for lambda in 0..=12 {
        // The rod twists where the chain (lag and flap hinges) cannot: a stiff, light section
        // (first torsion frequency 1,570 rad/s) keeps its torsion modes out of the way.
        let text = format!("{unit}\nsegments = 16\nhinges = \"lag-flap\"\ntorsional_stiffness = 100.0\npitch_inertia = 0.0001\n").replace("rotor_speed = 0.0", &format!("rotor_speed = {lambda}.0"));
        let file = dir.join(format!("unit_{lambda}.toml"));
        std::fs::write(&file, &text).unwrap();
        let request = ModesRequest { richardson: true, ..ModesRequest::of(ModelSpec::of_blade(BladeSpec { file: file.clone(), segments: None }, vec![])) };
        let out = request.validate(&blade_core::Registry::new(&[])).unwrap_or_else(|e| panic!("{e}")).run(None).unwrap_or_else(|e| panic!("{e}"));
        let ex = &out.richardson[0];
        let reference = reference_frequencies(&blade(&text, "unit"), 24);
        let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
        for family in ['F', 'L'] {
            let modes: Vec<_> = ex.modes.iter().filter(|m| m.name.ends_with(family)).take(6).collect();
            assert_eq!(modes.len(), 6, "lambda {lambda}: six {family} modes");
            for (k, m) in modes.iter().enumerate() {
                assert_eq!(m.name, format!("{}{family}", k + 1));
                // The rod's nearest frequency (flap and lag interleave in its ascending list).
                let r = reference.iter().copied().map(hz).min_by(|a, b| (a - m.extrapolated_hz).abs().total_cmp(&(b - m.extrapolated_hz).abs())).unwrap();
                let e = rel(m.extrapolated_hz, r);
                worst = worst.max(e.abs());
                assert!(e.abs() < 5e-4, "lambda {lambda}: {} extrapolated {} Hz vs rod {r} Hz ({:+.4} %)", m.name, m.extrapolated_hz, 100.0 * e);
                let fine_error = (m.fine_hz - r).abs();
                assert!(fine_error <= 1.5 * m.error_hz + 1e-9 * r, "lambda {lambda}: {}: the estimate {} Hz does not bound the 32-segment error {fine_error} Hz", m.name, m.error_hz);
            }
        }
    }
    eprintln!("uniform blade, lambda 0..12, six flap and six lag modes: worst extrapolated error {:.4} %", 100.0 * worst);
    std::fs::remove_dir_all(&dir).ok();
}
