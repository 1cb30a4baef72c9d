//! The rigid-body tree models against closed forms and rotating-beam theory,
//! and the conservation of the Jacobi integral by the 60-coordinate blade.
//! See `docs/validation.md`, "Rigid bodies on trees".
//!
//! 1. `articulated_blade` (one uniform flat blade from `e` to `R` on coincident
//!    flap, lag and pitch hinges): linearised at the straight blade, its modes
//!    decouple and are the textbook rigid-blade frequencies, with
//!    `S = m (R - e)/2`, `I_b = m (R - e)^2/3`, `I_f = m c^2/12`:
//!    `omega_b^2 = (k_b + Omega^2 (I_b + e S))/I_b` (`nu^2 = 1 + 3e/(2(1 - e))` for
//!    `R = 1` without spring), `omega_z^2 = (k_z + Omega^2 e S)/(I_b + I_f)`
//!    (`-> 3e/(2(1 - e))` per rev as the chord vanishes), and
//!    `omega_t^2 = k_t/I_f + Omega^2`, the propeller moment of the flat blade.
//! 2. `uniform_lag_flap_16` (the unit blade with equal flap and lag stiffness):
//!    its flap and lag families decouple at the straight blade; the flap
//!    frequencies agree with Wright et al. (1982) within 1 %, and the lag
//!    frequencies obey `omega_lag^2 = omega_flap^2 - Omega^2`, the exact relation
//!    of the uniform Euler-Bernoulli beam (and of the point-mass chain).
//! 3. `uniform_lfp_20` (lag, flap and pitch hinges at every joint): its torsion
//!    family against the uniform rotating shaft, `omega_k^2 = (GJ/i_p)((2k - 1)
//!    pi/(2L))^2 + Omega^2` (the propeller moment of the flat section's
//!    inertia), within the Hencky chain's second-order error, and its flap
//!    family against Wright et al. (1982) as above.
//! 4. `uniform_lfp_20`, undamped and unforced, keeps its Jacobi integral to 1e-8
//!    over 1 s with dop853 (at `rtol = 1e-8`, `atol = 1e-10`: the chain's highest
//!    mode, 6.3 kHz, bounds the explicit step, not the tolerance).

use blade::beam::{family_frequencies, lag_reference, torsion_reference, WRIGHT_1982};
use blade::excitation::Excitation;
use blade::modal::{linearise, modal_analysis, NewtonOptions};
use blade::ode::Dop853;
use blade::system::ModelSystem;

fn model(name: &str, set: &[(&str, f64)]) -> Box<dyn blade_core::Model> {
    let mut m = blade_models::find(name).unwrap();
    for (p, v) in set {
        m.set_param(p, *v).unwrap();
    }
    m
}

#[test]
fn articulated_blade_frequencies_are_the_rigid_blade_closed_forms() {
    let cases: [[(&str, f64); 9]; 4] = [
        // The default UH-60-like blade, no hinge springs.
        [("R", 8.18), ("e_h", 0.38), ("chord", 0.53), ("m_b", 100.0), ("Omega", 27.0), ("k_beta", 0.0), ("k_zeta", 0.0), ("k_theta", 25600.0), ("c_zeta", 4000.0)],
        // The unit form, R = 1, e = 0.05.
        [("R", 1.0), ("e_h", 0.05), ("chord", 0.08), ("m_b", 1.0), ("Omega", 10.0), ("k_beta", 0.0), ("k_zeta", 0.0), ("k_theta", 0.3), ("c_zeta", 0.0)],
        // Hinge springs, a large offset, a slow rotor.
        [("R", 6.0), ("e_h", 0.9), ("chord", 0.4), ("m_b", 70.0), ("Omega", 3.0), ("k_beta", 5.0e4), ("k_zeta", 2.0e5), ("k_theta", 1.0e4), ("c_zeta", 100.0)],
        // Not rotating: the springs alone.
        [("R", 2.0), ("e_h", 0.1), ("chord", 0.2), ("m_b", 5.0), ("Omega", 0.0), ("k_beta", 40.0), ("k_zeta", 90.0), ("k_theta", 3.0), ("c_zeta", 0.0)],
    ];
    for set in &cases {
        let p = |name: &str| set.iter().find(|(n, _)| *n == name).unwrap().1;
        let m = model("articulated_blade", set);
        let lin = linearise(m.as_ref(), &NewtonOptions::default()).unwrap();
        assert!(lin.equilibrium.q.iter().all(|q| q.abs() < 1e-12), "the straight blade is the equilibrium: {:?}", lin.equilibrium.q);
        let (r, e, c, mb, om) = (p("R"), p("e_h"), p("chord"), p("m_b"), p("Omega"));
        let l = r - e;
        let (s, ib, if_) = (mb * l / 2.0, mb * l * l / 3.0, mb * c * c / 12.0);
        let expected_mass = [ib, ib + if_, if_];
        let expected_stiffness = [p("k_beta") + om * om * (ib + e * s), p("k_zeta") + om * om * e * s, p("k_theta") + om * om * if_];
        let scale_m = lin.mass.amax();
        let scale_k = lin.stiffness.amax();
        for i in 0..3 {
            let (mi, ki) = (lin.mass[(i, i)], lin.stiffness[(i, i)]);
            assert!((mi - expected_mass[i]).abs() <= 1e-12 * expected_mass[i], "M[{i}][{i}] = {mi}, expected {}", expected_mass[i]);
            assert!((ki - expected_stiffness[i]).abs() <= 1e-10 * expected_stiffness[i].abs().max(scale_k), "K[{i}][{i}] = {ki}, expected {}", expected_stiffness[i]);
            for j in 0..3 {
                if i != j {
                    assert!(lin.mass[(i, j)].abs() <= 1e-14 * scale_m && lin.stiffness[(i, j)].abs() <= 1e-12 * scale_k, "flap, lag and pitch decouple at the straight blade: M {}, K {}", lin.mass, lin.stiffness);
                }
            }
        }
        // The modal analysis finds the three closed-form frequencies.
        let analysis = modal_analysis(m.as_ref(), &NewtonOptions::default()).unwrap();
        let mut got: Vec<f64> = analysis.modes.iter().map(|md| 2.0 * std::f64::consts::PI * md.undamped_hz).collect();
        got.sort_by(f64::total_cmp);
        let mut want: Vec<f64> = (0..3).map(|i| (expected_stiffness[i] / expected_mass[i]).sqrt()).collect();
        want.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-9 * w, "frequency {g} rad/s, closed form {w} rad/s ({set:?})");
        }
        if om > 0.0 {
            let nu_b = (expected_stiffness[0] / expected_mass[0]).sqrt() / om;
            let nu_z = (expected_stiffness[1] / expected_mass[1]).sqrt() / om;
            let omega_t = (expected_stiffness[2] / expected_mass[2]).sqrt();
            eprintln!("R = {r}, e = {e}, c = {c}, Omega = {om}: nu_beta = {nu_b:.6}/rev, nu_zeta = {nu_z:.6}/rev, omega_theta = {omega_t:.4} rad/s = {:.4}/rev", omega_t / om);
        }
    }
    // The unit form: nu_beta^2 = 1 + 3e/(2(1 - e)) exactly, and nu_zeta^2 -> 3e/(2(1 - e)) as the chord vanishes
    // (relative difference I_f/I_b = c^2/(4 (1 - e)^2)).
    for (e, chord) in [(0.05, 0.08), (0.05, 1e-3), (0.1, 1e-3)] {
        let m = model("articulated_blade", &[("R", 1.0), ("e_h", e), ("chord", chord), ("m_b", 1.0), ("Omega", 1.0), ("k_beta", 0.0), ("k_zeta", 0.0), ("k_theta", 1e-4)]);
        let lin = linearise(m.as_ref(), &NewtonOptions::default()).unwrap();
        let nu_b2 = lin.stiffness[(0, 0)] / lin.mass[(0, 0)];
        let nu_z2 = lin.stiffness[(1, 1)] / lin.mass[(1, 1)];
        let closed = 3.0 * e / (2.0 * (1.0 - e));
        assert!((nu_b2 - (1.0 + closed)).abs() < 1e-12, "flap: {nu_b2} vs {}", 1.0 + closed);
        let chord_effect = chord * chord / (4.0 * (1.0 - e) * (1.0 - e));
        let lag_error = (nu_z2 - closed) / closed;
        assert!((lag_error + chord_effect / (1.0 + chord_effect)).abs() < 1e-12, "lag: {nu_z2} vs {closed} (relative {lag_error:e}, chord effect {chord_effect:e})");
        eprintln!("e = {e}, chord = {chord}: nu_beta^2 = {nu_b2:.12} (closed form {:.12}), nu_zeta^2 = {nu_z2:.12} (rod limit {closed:.12}, {lag_error:+.2e})", 1.0 + closed);
    }
}

/// Flap and lag frequencies of `uniform_lag_flap_16` at `lambda`, three of each family.
fn lag_flap_frequencies(lambda: f64) -> ([f64; 3], [f64; 3]) {
    let f = family_frequencies(&blade_models::REGISTRY, "uniform_lag_flap_16", lambda, 3).unwrap();
    assert!(f.coupling < 1e-13, "lag-flap coupling {:e} at lambda = {lambda}", f.coupling);
    ([f.flap[0], f.flap[1], f.flap[2]], [f.lag[0], f.lag[1], f.lag[2]])
}

#[test]
fn coupled_lag_flap_chain_against_rotating_beam_theory() {
    let mut worst_flap = 0.0f64;
    let mut worst_lag_beam = 0.0f64;
    let mut worst_relation = 0.0f64;
    for row in &WRIGHT_1982 {
        let lambda = row[0];
        let (flap, lag) = lag_flap_frequencies(lambda);
        for k in 0..3 {
            let reference = row[k + 1];
            let e_flap = flap[k] / reference - 1.0;
            assert!(e_flap < 0.0 && e_flap.abs() < 0.011, "flap mode {} at lambda = {lambda}: {:.4} vs Wright {reference} ({:+.3} %)", k + 1, flap[k], 100.0 * e_flap);
            // The exact relation of the uniform beam, which the rigid-segment chain keeps exactly (the
            // segments' rotary inertia J adds Omega^2 J to the flap stiffness and J to both masses).
            let own = (flap[k] * flap[k] - lambda * lambda).sqrt();
            let relation = lag[k] / own - 1.0;
            assert!(relation.abs() < 1e-9, "lag mode {} at lambda = {lambda}: {} vs sqrt(omega_flap^2 - Omega^2) = {own}", k + 1, lag[k]);
            // Against the beam's lag frequency sqrt(Wright^2 - lambda^2): the chain's flap error, amplified by
            // omega_flap^2/omega_lag^2 (exactly, by the relation above).
            let beam = lag_reference(reference, lambda);
            let e_lag = lag[k] / beam - 1.0;
            let predicted = ((1.0 + e_flap).powi(2) * reference * reference - lambda * lambda).sqrt() / beam - 1.0;
            assert!((e_lag - predicted).abs() < 1e-9, "lag mode {} at lambda = {lambda}", k + 1);
            eprintln!(
                "lambda {lambda:>4}: mode {} flap {:>8.4} ({:+.3} %), lag {:>8.4} vs beam {:>8.4} ({:+.3} %)",
                k + 1,
                flap[k],
                100.0 * e_flap,
                lag[k],
                beam,
                100.0 * e_lag
            );
            worst_flap = worst_flap.max(e_flap.abs());
            worst_relation = worst_relation.max(relation.abs());
            // Within 1.1 % wherever the amplification of the flap error allows it (every mode at lambda <= 8,
            // modes 2 and 3 everywhere); mode 1 above reaches -1.9 % at lambda = 12 with 16 segments.
            if k > 0 || lambda <= 8.0 {
                assert!(e_lag.abs() < 0.011, "lag mode {} at lambda = {lambda}: {:+.3} %", k + 1, 100.0 * e_lag);
            }
            assert!(e_lag.abs() < 0.02, "lag mode {} at lambda = {lambda}: {:+.3} %", k + 1, 100.0 * e_lag);
            worst_lag_beam = worst_lag_beam.max(e_lag.abs());
        }
    }
    eprintln!("worst |flap error| {:.3} %, worst |lag error against the beam| {:.3} %, worst relation residual {worst_relation:e}", 100.0 * worst_flap, 100.0 * worst_lag_beam);
}

#[test]
fn pitch_hinges_give_the_torsion_of_the_rotating_shaft() {
    let m = model("uniform_lfp_20", &[]);
    let (gj, ip, l) = (m.param("GJ").unwrap(), m.param("i_p").unwrap(), m.param("L").unwrap());
    for lambda in [0.0, 6.0, 12.0] {
        let f = family_frequencies(&blade_models::REGISTRY, "uniform_lfp_20", lambda, 3).unwrap();
        assert!(f.coupling < 1e-13, "flap, lag and torsion decouple at the straight blade: {:e}", f.coupling);
        for k in 0..3 {
            // Unit blade: omega sqrt(m L^4/EI) is omega in rad/s and lambda is Omega.
            let shaft = torsion_reference(k + 1, gj, ip, l, lambda);
            let e = f.torsion[k] / shaft - 1.0;
            // The cell-centred chain of 20 links: -(x^2)/24-like, x = (2k - 1) pi/40 (mode 3: about 0.6 %).
            let x = (2.0 * (k + 1) as f64 - 1.0) * std::f64::consts::PI / 40.0;
            eprintln!("lambda {lambda:>4}: torsion mode {} {:.4} vs shaft {shaft:.4} ({:+.4} %, x^2/24 = {:.4} %)", k + 1, f.torsion[k], 100.0 * e, 100.0 * x * x / 24.0);
            assert!(e.abs() < x * x / 12.0, "torsion mode {} at lambda = {lambda}: {} vs {shaft} ({:+.3} %)", k + 1, f.torsion[k], 100.0 * e);
            // Flap as the point-mass chain's (the flat section has no inertia about the flap axis). Lag is not
            // compared: the section's chordwise inertia `I_z = I_p` adds rotary inertia to in-plane bending.
            let wright = WRIGHT_1982.iter().find(|row| row[0] == lambda).unwrap()[k + 1];
            assert!((f.flap[k] / wright - 1.0).abs() < 0.01, "flap mode {} at lambda = {lambda}: {} vs {wright}", k + 1, f.flap[k]);
        }
        // Rotation stiffens torsion by exactly Omega^2 (the propeller moment): the chain's own relation.
        if lambda > 0.0 {
            let still = family_frequencies(&blade_models::REGISTRY, "uniform_lfp_20", 0.0, 3).unwrap();
            for k in 0..3 {
                let relation = f.torsion[k] / (still.torsion[k] * still.torsion[k] + lambda * lambda).sqrt() - 1.0;
                assert!(relation.abs() < 1e-9, "torsion mode {} at lambda = {lambda}: propeller moment relation {relation:e}", k + 1);
            }
        }
    }
}

#[test]
fn sixty_coordinate_blade_keeps_its_jacobi_integral() {
    // lambda = 6: the rotating frame's Jacobi integral, centrifugal and Coriolis terms included.
    {
        let omega = 6.0;
        let m = model("uniform_lfp_20", &[("Omega", omega), ("c_joint", 0.0), ("g", 0.0)]);
        let n = m.info().dof();
        // A smooth initial bend and twist (the first bending and torsion shapes, spread over the joints):
        // the explicit integrator then follows the low modes and only its stability bounds the step.
        let x0: Vec<f64> = (0..2 * n)
            .map(|i| {
                let (joint, hinge) = ((i % n) / 3, (i % n) % 3);
                let shape = 0.02 / 20.0 * (1.0 - joint as f64 / 20.0);
                match (i < n, hinge) {
                    (true, 0) => shape,
                    (true, 1) => 2.0 * shape,
                    (true, _) => 0.5 * shape,
                    (false, 1) => 0.1 * shape,
                    (false, _) => 0.0,
                }
            })
            .collect();
        let e = Excitation::none();
        let sys = ModelSystem::new(m.as_ref(), &e).unwrap();
        let tspan: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let sol = Dop853::new().rtol(1e-8).atol(1e-10).max_steps(1_000_000).solve(&sys, &tspan, &x0).map_err(|f| f.to_string()).unwrap();
        let h0 = m.energies(0.0, &x0[..n], &x0[n..]);
        // The oscillation's own energy: h0 minus the Jacobi integral of the straight blade at rest.
        let rest = m.energies(0.0, &vec![0.0; n], &vec![0.0; n]);
        let oscillation = (h0.jacobi - rest.jacobi).abs();
        let worst = sol.iter().map(|(t, x)| (m.energies(t, &x[..n], &x[n..]).jacobi - h0.jacobi).abs()).fold(0.0, f64::max);
        eprintln!(
            "uniform_lfp_20 at Omega = {omega}: h0 = {:.6e} J, oscillation energy {oscillation:.3e} J, max |h - h0| = {worst:.2e} J ({:.1e} of h0, {:.1e} of the oscillation), {}",
            h0.jacobi,
            worst / h0.jacobi.abs(),
            worst / oscillation,
            sol.stats
        );
        assert!(worst <= 1e-8 * h0.jacobi.abs(), "Omega = {omega}: drift {worst:e} of h0 = {}", h0.jacobi);
        assert!(worst <= 1e-7 * oscillation, "Omega = {omega}: drift {worst:e} of the oscillation energy {oscillation:e}");
    }
}

#[test]
fn undamped_modes_pair_with_their_own_undamped_frequencies() {
    // Regression: at Omega = 6 the first torsion mode (4.066 Hz) lies between lag and flap modes of nearly
    // the same frequency; pairing the damped modes with the undamped ones by shape magnitudes alone gave it
    // the 100.6 Hz torsion mode (same magnitudes, other signs). Undamped, every pair must agree.
    let m = model("uniform_lfp_20", &[("Omega", 6.0), ("c_joint", 0.0)]);
    let analysis = blade::modal::modal_analysis(m.as_ref(), &NewtonOptions::default()).unwrap();
    assert_eq!(analysis.modes.len(), 60);
    for (k, md) in analysis.modes.iter().enumerate() {
        assert!((md.undamped_hz / md.natural_hz - 1.0).abs() < 1e-6, "mode {}: undamped {} Hz paired with {} Hz ({})", k + 1, md.undamped_hz, md.natural_hz, md.dominant_name);
    }
}

#[test]
fn campbell_follows_modes_through_a_crossing() {
    // articulated_blade: the flap mode (about 1.03/rev) crosses the pitch mode
    // (sqrt(k_theta/I_f + Omega^2)) near 427 rad/s; flap, lag and pitch decouple at the straight blade,
    // so the curves cross and each keeps its coordinate, which frequency order would swap.
    let m = model("articulated_blade", &[]);
    // From 20 rad/s: without hinge springs the flap and lag frequencies both vanish at rest.
    let omegas: Vec<f64> = (1..=30).map(|i| f64::from(i) * 20.0).collect();
    let c = blade::modal::campbell(m.as_ref(), &omegas, 1, &NewtonOptions::default()).unwrap();
    let first = c.points[0].modes.as_ref().unwrap();
    let names: Vec<&str> = first.iter().map(|md| md.dominant_name).collect();
    let mut swapped = false;
    for p in &c.points {
        let modes = p.modes.as_ref().unwrap();
        for (k, md) in modes.iter().enumerate() {
            assert_eq!(md.dominant_name, names[k], "mode {k} changed coordinate at Omega = {}", p.omega);
        }
        let by_frequency: Vec<&str> = {
            let mut v: Vec<&blade::modal::Mode> = modes.iter().collect();
            v.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
            v.iter().map(|md| md.dominant_name).collect()
        };
        swapped |= by_frequency != names;
    }
    assert!(swapped, "the case must contain a crossing (frequency order changes)");
}
