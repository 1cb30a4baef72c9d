//! Rotor stability (`blade::stability`) against hand-derived equations and
//! independent computations. See `docs/validation.md`, "Rotors".
//!
//! 1. Hammond's four-bladed rotor (`ground_resonance_hammond`) against the
//!    fixed-frame equations of the cyclic lag and hub motion derived by hand
//!    (Coleman and Feingold's system, `docs/validation.md`): the 4x4 `M_F`, `C_F`,
//!    `K_F` written in this test, their eigenvalues, and without dampers the
//!    instability boundaries found by bisection on them; the reactionless
//!    collective and differential modes `lambda = -c/(2I) +- i sqrt(K/I - (c/2I)^2)`.
//! 2. Multiblade coordinates make the isotropic rotor time-invariant (residual
//!    at rounding level), and Floquet analysis of the periodic inertial-frame
//!    system gives the same real parts to 1e-8 relative.
//! 3. One damper removed (a dissimilar rotor): Floquet only; its unstable range
//!    against the values of an independent Floquet computation (numpy/scipy
//!    DOP853 on the rotating-frame equations written by hand, research note).
//! 4. MAC tracking keeps mode identity through a crossing and follows the
//!    branches through a veering (synthetic two-degree-of-freedom systems).

use blade::stability::{analyse, mac, rotor_modes::RotorMode, sweep, track, StabilityMethod, Point, StabilityOptions};
use nalgebra::{Complex, DMatrix};

const HAMMOND: &str = "ground_resonance_hammond";

fn model(set: &[(&str, f64)]) -> Box<dyn blade_core::Model> {
    rotor(HAMMOND, set)
}

fn rotor(name: &str, set: &[(&str, f64)]) -> Box<dyn blade_core::Model> {
    let mut m = blade_models::find(name).unwrap();
    for (p, v) in set {
        m.set_param(p, *v).unwrap();
    }
    m
}

/// The hand-derived fixed-frame system `[zeta_1c, zeta_1s, x, y]` of a rotor of `nb` identical blades.
fn fixed_frame(m: &dyn blade_core::Model, omega: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let p = |n: &str| m.param(n).unwrap();
    let nb = m.info().rotor.unwrap().blades as f64;
    let (i, s, e, mb) = (p("I_b"), p("S_b"), p("e_h"), p("m_b"));
    let (c, kz) = (p("c_zeta"), p("k_zeta") + e * s * omega * omega);
    let (mx, my) = (p("m_x") + nb * mb, p("m_y") + nb * mb);
    let mass = DMatrix::from_row_slice(4, 4, &[i, 0.0, 0.0, s, 0.0, i, -s, 0.0, 0.0, -nb * s / 2.0, mx, 0.0, nb * s / 2.0, 0.0, 0.0, my]);
    let damping = DMatrix::from_row_slice(4, 4, &[c, 2.0 * i * omega, 0.0, 0.0, -2.0 * i * omega, c, 0.0, 0.0, 0.0, 0.0, p("c_x"), 0.0, 0.0, 0.0, 0.0, p("c_y")]);
    let stiffness = DMatrix::from_row_slice(4, 4, &[kz - i * omega * omega, c * omega, 0.0, 0.0, -c * omega, kz - i * omega * omega, 0.0, 0.0, 0.0, 0.0, p("k_x"), 0.0, 0.0, 0.0, 0.0, p("k_y")]);
    (mass, damping, stiffness)
}

/// Eigenvalues with non-negative imaginary part of the hand system, sorted by imaginary part.
fn hand_eigenvalues(m: &dyn blade_core::Model, omega: f64) -> Vec<Complex<f64>> {
    let (mm, c, k) = fixed_frame(m, omega);
    let mi = mm.try_inverse().unwrap();
    let mut a = DMatrix::<f64>::zeros(8, 8);
    a.view_mut((0, 4), (4, 4)).copy_from(&DMatrix::identity(4, 4));
    a.view_mut((4, 0), (4, 4)).copy_from(&(-&mi * k));
    a.view_mut((4, 4), (4, 4)).copy_from(&(-&mi * c));
    let mut l: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().filter(|l| l.im >= 0.0).collect();
    l.sort_by(|x, y| x.im.total_cmp(&y.im));
    l
}

/// The hand-derived fixed-frame system `[zeta_1c, zeta_1s, theta, phi]` of `ground_resonance_roll_pitch`
/// (`docs/validation.md`, "Rotors: a tilting hub"): Hammond's system with the hub at `x = h theta`,
/// `y = -h phi` (hub rows times `h` and `-h`), plus the airframe's and the rotor's diametral inertia
/// `Nb J / 2`, the gyroscopic coupling `G = Nb J Omega` (the Lagrangian's `G phi' theta`, roll before
/// pitch) and gravity: the masses at the hub above the pivot, and the in-plane component of `g` on the
/// tilted rotor plane (`g S` on the cyclic lag rows, `Nb g S / 2` on the tilt rows).
fn tilting_frame(m: &dyn blade_core::Model, omega: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let p = |n: &str| m.param(n).unwrap();
    let nb = m.info().rotor.unwrap().blades as f64;
    let (i, s, e, mb, h, g) = (p("I_b"), p("S_b"), p("e_h"), p("m_b"), p("h"), p("g"));
    let (c, kz) = (p("c_zeta"), p("k_zeta") + e * s * omega * omega);
    let j = i + 2.0 * e * s + mb * e * e;
    let top = p("m_h") + nb * mb;
    let (it, ip) = (top * h * h + p("I_yy") + nb * j / 2.0, top * h * h + p("I_xx") + nb * j / 2.0);
    let gyro = nb * j * omega;
    let mass = DMatrix::from_row_slice(4, 4, &[i, 0.0, 0.0, -h * s, 0.0, i, -h * s, 0.0, 0.0, -h * nb * s / 2.0, it, 0.0, -h * nb * s / 2.0, 0.0, 0.0, ip]);
    let damping = DMatrix::from_row_slice(4, 4, &[c, 2.0 * i * omega, 0.0, 0.0, -2.0 * i * omega, c, 0.0, 0.0, 0.0, 0.0, p("c_theta"), -gyro, 0.0, 0.0, gyro, p("c_phi")]);
    let stiffness = DMatrix::from_row_slice(
        4,
        4,
        &[
            kz - i * omega * omega, c * omega, 0.0, g * s,
            -c * omega, kz - i * omega * omega, g * s, 0.0,
            0.0, nb * g * s / 2.0, p("k_theta") - top * g * h, 0.0,
            nb * g * s / 2.0, 0.0, 0.0, p("k_phi") - top * g * h,
        ],
    );
    (mass, damping, stiffness)
}

/// Eigenvalues with non-negative imaginary part of a second-order system, sorted by imaginary part.
fn eigenvalues_of((mm, c, k): (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)) -> Vec<Complex<f64>> {
    let n = mm.nrows();
    let mi = mm.try_inverse().unwrap();
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-&mi * k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&mi * c));
    let mut l: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().filter(|l| l.im >= 0.0).collect();
    l.sort_by(|x, y| x.im.total_cmp(&y.im));
    l
}

fn largest_hand_real_part(m: &dyn blade_core::Model, omega: f64) -> f64 {
    hand_eigenvalues(m, omega).iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

/// Bisection on the hand system's largest real part (above the rounding floor).
fn hand_boundary(m: &dyn blade_core::Model, mut lo: f64, mut hi: f64) -> f64 {
    let unstable = |w: f64| largest_hand_real_part(m, w) > 1e-7;
    let lo_state = unstable(lo);
    assert_ne!(lo_state, unstable(hi));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) == lo_state {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn coupled_modes(p: &Point) -> Vec<&RotorMode> {
    // The hub-coupled modes: not collective or differential.
    let mut v: Vec<&RotorMode> = p.modes.iter().filter(|m| !m.name.ends_with("collective") && !m.name.ends_with("differential")).collect();
    v.sort_by(|a, b| a.imag_part.total_cmp(&b.imag_part));
    v
}

#[test]
fn hammond_rotor_matches_the_hand_derived_fixed_frame_system() {
    let options = StabilityOptions { method: StabilityMethod::Mbc, ..StabilityOptions::default() };
    for (name, reactionless) in [(HAMMOND, &["1L collective", "1L differential"][..]), ("ground_resonance_three_blades", &["1L collective"][..])] {
    let m = rotor(name, &[]);
    let nb = m.info().rotor.unwrap().blades;
    // Above 6.6 rad/s the lag modes are underdamped (omega_zeta > c/(2I)): six oscillatory modes.
    for omega in [8.0, 12.0, 17.0, 25.0, 40.0] {
        let p = analyse(m.as_ref(), omega, &options).unwrap();
        assert!(p.mbc_residual.unwrap() < 1e-12, "isotropic rotor: MBC residual {:e} at {omega}", p.mbc_residual.unwrap());
        assert_eq!(p.modes.len(), nb + 2);
        let hand = hand_eigenvalues(m.as_ref(), omega);
        let got = coupled_modes(&p);
        assert_eq!(got.len(), 4, "{:?}", p.modes.iter().map(|m| &m.name).collect::<Vec<_>>());
        for (g, h) in got.iter().zip(&hand) {
            let err = (g.lambda() - h).norm() / h.norm();
            assert!(err < 1e-10, "Omega = {omega}: {} vs hand {h} ({err:e})", g.lambda());
        }
        // The reactionless collective and differential modes.
        let (i, c) = (m.param("I_b").unwrap(), m.param("c_zeta").unwrap());
        let k = m.param("e_h").unwrap() * m.param("S_b").unwrap() * omega * omega;
        let closed = Complex::new(-c / (2.0 * i), (k / i - (c / (2.0 * i)).powi(2)).sqrt());
        for mode in reactionless {
            let md = p.modes.iter().find(|md| md.name == *mode).unwrap_or_else(|| panic!("{name}: no {mode} mode at {omega}"));
            assert!((md.lambda() - closed).norm() < 1e-10 * closed.norm(), "{name}: {mode} at {omega}: {} vs {closed}", md.lambda());
        }
        eprintln!("{name}, Omega {omega:>5}: {}", p.modes.iter().map(|m| format!("{} {:.4}{:+.4}i", m.name, m.real_part, m.imag_part)).collect::<Vec<_>>().join(", "));
    }
    }
    let m = model(&[]);
    // The research note's independent values at Omega = 17 (numpy on the same hand system).
    let p = analyse(m.as_ref(), 17.0, &options).unwrap();
    let reference = [Complex::new(-3.4291, 11.4957), Complex::new(-1.2983, 12.8327), Complex::new(-2.6500, 16.4261), Complex::new(-3.2238, 24.2373)];
    for (g, r) in coupled_modes(&p).iter().zip(&reference) {
        assert!((g.lambda() - r).norm() < 1e-4, "{} vs {r}", g.lambda());
    }
    // Names: the lowest coupled mode at 17 rad/s is the regressing lag mode's partner family.
    let names: Vec<&str> = p.modes.iter().map(|m| m.name.as_str()).collect();
    for n in ["1L regressing", "1L advancing", "1L collective", "1L differential"] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
}

/// A rotor on an airframe that rolls and pitches: the generated model's multiblade eigenvalues against
/// the hand-derived tilting-hub system, with gravity and without; and with `g = 0` the gyroscopic
/// coupling is what separates it from Hammond's translating hub with the same effective masses.
#[test]
fn tilting_hub_matches_the_hand_derived_system_with_gyroscopic_coupling() {
    let options = StabilityOptions { method: StabilityMethod::Mbc, ..StabilityOptions::default() };
    for g in [9.81, 0.0] {
        let m = rotor("ground_resonance_roll_pitch", &[("g", g)]);
        for omega in [8.0, 12.0, 17.0, 25.0, 40.0] {
            let p = analyse(m.as_ref(), omega, &options).unwrap();
            assert!(p.mbc_residual.unwrap() < 1e-12, "MBC residual {:e} at {omega}", p.mbc_residual.unwrap());
            let hand = eigenvalues_of(tilting_frame(m.as_ref(), omega));
            let got = coupled_modes(&p);
            assert_eq!(got.len(), 4, "{:?}", p.modes.iter().map(|m| &m.name).collect::<Vec<_>>());
            for (g, h) in got.iter().zip(&hand) {
                let err = (g.lambda() - h).norm() / h.norm();
                assert!(err < 1e-10, "Omega = {omega}: {} vs hand {h} ({err:e})", g.lambda());
            }
            eprintln!("roll-pitch g = {g}, Omega {omega:>5}: {}", p.modes.iter().map(|m| format!("{} {:.4}{:+.4}i", m.name, m.real_part, m.imag_part)).collect::<Vec<_>>().join(", "));
        }
    }
    // With g = 0 and the gyroscopic term removed, the hand system is Hammond's (the defaults make the hub's
    // effective masses Hammond's): the generated model differs from Hammond by the gyroscopic coupling alone.
    let m = rotor("ground_resonance_roll_pitch", &[("g", 0.0)]);
    let hammond = model(&[]);
    let omega = 17.0;
    let (mm, mut c, k) = tilting_frame(m.as_ref(), omega);
    c[(2, 3)] = 0.0;
    c[(3, 2)] = 0.0;
    for (a, b) in eigenvalues_of((mm, c, k)).iter().zip(&hand_eigenvalues(hammond.as_ref(), omega)) {
        // The defaults are rounded to 1e-3 kg m^2 (relative 1e-7).
        assert!((a - b).norm() < 1e-7 * b.norm(), "{a} vs Hammond {b}");
    }
    let tilting = coupled_modes(&analyse(m.as_ref(), omega, &options).unwrap()).iter().map(|md| md.lambda()).collect::<Vec<_>>();
    let shift = tilting.iter().zip(&hand_eigenvalues(hammond.as_ref(), omega)).map(|(a, b)| (a - b).norm() / b.norm()).fold(0.0, f64::max);
    assert!(shift > 1e-3, "the gyroscopic coupling should move the modes: {shift:e}");
}

#[test]
fn undamped_coleman_instability_boundaries() {
    let m = model(&[("c_zeta", 0.0), ("c_x", 0.0), ("c_y", 0.0)]);
    let omegas: Vec<f64> = (2..=80).map(|i| f64::from(i) * 0.5).collect();
    let options = StabilityOptions { method: StabilityMethod::Mbc, ..StabilityOptions::default() };
    let s = sweep(m.as_ref(), &omegas, &options);
    assert!(s.points.iter().all(Result::is_ok));
    let hand = [hand_boundary(m.as_ref(), 13.0, 15.0), hand_boundary(m.as_ref(), 18.5, 20.0), hand_boundary(m.as_ref(), 20.5, 21.5), hand_boundary(m.as_ref(), 31.5, 33.0)];
    eprintln!("hand-derived boundaries: {hand:?}; model: {:?}", s.ranges);
    // The research note's values (closed-form frequency polynomial, numpy).
    for (h, r) in hand.iter().zip([14.1256, 19.2454, 21.0098, 32.0394]) {
        assert!((h - r).abs() < 1e-4, "hand boundary {h} vs {r}");
    }
    assert_eq!(s.ranges.len(), 2, "{:?}", s.ranges);
    let got = [s.ranges[0].from.unwrap(), s.ranges[0].to.unwrap(), s.ranges[1].from.unwrap(), s.ranges[1].to.unwrap()];
    for (g, h) in got.iter().zip(&hand) {
        assert!((g - h).abs() < 1e-5 * h, "boundary {g} vs hand-derived {h}");
    }
    for r in &s.ranges {
        assert_eq!(r.mode, "1L regressing", "{r:?}");
    }
}

#[test]
fn floquet_equals_multiblade_coordinates_on_the_isotropic_rotor() {
    for name in [HAMMOND, "ground_resonance_three_blades"] {
    let m = rotor(name, &[]);
    let mbc = StabilityOptions { method: StabilityMethod::Mbc, ..StabilityOptions::default() };
    let flo = StabilityOptions { method: StabilityMethod::Floquet, ..StabilityOptions::default() };
    for omega in [10.0, 20.0, 30.0] {
        let a = analyse(m.as_ref(), omega, &mbc).unwrap();
        let b = analyse(m.as_ref(), omega, &flo).unwrap();
        assert_eq!(a.modes.len(), b.modes.len());
        let scale = a.modes.iter().map(|m| m.lambda().norm()).fold(0.0, f64::max);
        // Both lists are sorted by frequency; the collective and differential modes have the same
        // eigenvalue (so either name may come first), every other mode its own.
        for (ma, mb) in a.modes.iter().zip(&b.modes) {
            assert!((ma.real_part - mb.real_part).abs() <= 1e-8 * ma.real_part.abs(), "{}: real part {} (MBC) vs {} (Floquet) at {omega}", ma.name, ma.real_part, mb.real_part);
            assert!((ma.imag_part - mb.imag_part).abs() <= 1e-8 * scale, "{}: frequency {} (MBC) vs {} (Floquet, resolved by harmonic content) at {omega}", ma.name, ma.imag_part, mb.imag_part);
            let reactionless = |n: &str| n.ends_with("collective") || n.ends_with("differential");
            if reactionless(&ma.name) {
                assert!(reactionless(&mb.name), "{} vs {}", ma.name, mb.name);
            } else {
                assert_eq!(ma.name, mb.name);
                assert!(mac(&ma.shape, &mb.shape) > 1.0 - 1e-8, "{}: shapes differ (MAC {})", ma.name, mac(&ma.shape, &mb.shape));
            }
        }
    }
    }
}

#[test]
fn one_damper_removed_is_unstable_where_the_independent_floquet_says() {
    let m = model(&[("c_zeta_factor_1", 0.0)]);
    let options = StabilityOptions::default();
    let p = analyse(m.as_ref(), 26.5, &options).unwrap();
    assert_eq!(p.method, StabilityMethod::Floquet, "a dissimilar rotor is periodic in multiblade coordinates");
    assert!(p.mbc_residual.unwrap() > 1e-3);
    // Independent Floquet (research note): max Re eta = +0.3254 1/s at 26.5 rad/s.
    assert!((p.largest_real_part() - 0.3254).abs() < 2e-4, "{}", p.largest_real_part());
    let omegas: Vec<f64> = (15..=40).map(f64::from).collect();
    let s = sweep(m.as_ref(), &omegas, &options);
    assert_eq!(s.ranges.len(), 1, "{:?}", s.ranges);
    let r = &s.ranges[0];
    eprintln!("one damper removed: unstable {:?} .. {:?}, {} (largest {} at {})", r.from, r.to, r.mode, r.largest_real_part, r.at);
    assert!((r.from.unwrap() - 22.030).abs() < 2e-3 && (r.to.unwrap() - 32.157).abs() < 2e-3, "{r:?}");
    for (w, re) in [(15.0, -0.2524), (20.0, -0.1302), (25.0, 0.2792), (30.0, 0.1773), (33.0, -0.0671), (40.0, -0.4314)] {
        let i = omegas.iter().position(|x| *x == w).unwrap();
        let got = s.points[i].as_ref().unwrap().largest_real_part();
        assert!((got - re).abs() < 2e-4, "Omega = {w}: {got} vs {re}");
    }
}

fn synthetic(modes: &[(f64, [f64; 2])]) -> Point {
    Point {
        omega: 1.0,
        method: StabilityMethod::Mbc,
        mbc_residual: None,
        modes: modes
            .iter()
            .enumerate()
            .map(|(i, (w, v))| RotorMode {
                real_part: 0.0,
                imag_part: *w,
                frequency_hz: *w,
                damping_ratio: 0.0,
                name: format!("mode {i}"),
                dominant: 0,
                shape: v.iter().map(|x| Complex::new(*x, 0.0)).collect(),
            })
            .collect(),
    }
}

/// Modes of `[[a(s), c], [c, b(s)]]` (unit masses), ascending, with their shapes.
fn two_dof(a: f64, b: f64, c: f64) -> Point {
    let k = DMatrix::from_row_slice(2, 2, &[a, c, c, b]);
    let e = k.symmetric_eigen();
    let mut pairs: Vec<(f64, [f64; 2])> = (0..2).map(|i| (e.eigenvalues[i].sqrt(), [e.eigenvectors[(0, i)], e.eigenvectors[(1, i)]])).collect();
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    synthetic(&pairs)
}

#[test]
fn mac_tracking_keeps_names_through_crossing_and_veering() {
    // Crossing: no coupling, a(s) rises through b = 4; the mode of coordinate 0 stays one track.
    let points: Vec<Result<Point, blade::stability::StabilityError>> = (0..21).map(|s| Ok(two_dof(1.1 + 0.5 * f64::from(s), 4.0, 0.0))).collect();
    let tracks = track(&points);
    assert_eq!(tracks.len(), 2);
    for t in &tracks {
        let coordinate_of = |s: usize| {
            let m = &points[s].as_ref().unwrap().modes[t.modes[s].unwrap()];
            if m.shape[0].norm() > m.shape[1].norm() { 0 } else { 1 }
        };
        let first = coordinate_of(0);
        assert!((0..21).all(|s| coordinate_of(s) == first), "a track changed coordinate through the crossing");
    }
    // The coordinate-0 track starts as the lower mode and ends as the upper one (its frequency order changed).
    let t0 = tracks.iter().find(|t| points[0].as_ref().unwrap().modes[t.modes[0].unwrap()].shape[0].norm() > 0.5).unwrap();
    assert_eq!(t0.modes[0], Some(0));
    assert_eq!(t0.modes[20], Some(1));
    // Veering: a small coupling; sampled finely, the shapes rotate smoothly and each track stays on its
    // branch (the lower branch stays the lower mode).
    let points: Vec<Result<Point, blade::stability::StabilityError>> = (0..201).map(|s| Ok(two_dof(1.0 + 0.05 * f64::from(s), 6.0, 0.3))).collect();
    let tracks = track(&points);
    assert_eq!(tracks.len(), 2);
    for t in &tracks {
        let first = t.modes[0].unwrap();
        assert!(t.modes.iter().all(|m| *m == Some(first)), "a track jumped branch in the veering");
    }
}

/// The envelope growth rate of the hub's x motion in a run of the nonlinear model: a straight line
/// fitted to `ln max |x_h|` over one-second windows from `from` to `to`.
fn simulated_growth(name: &str, set: &[(&str, f64)], x0: f64, from: f64, to: f64) -> f64 {
    use blade::excitation::Excitation;
    use blade::ode::Dop853;
    use blade::system::ModelSystem;
    let m = rotor(name, set);
    let n = m.info().dof();
    let e = Excitation::none();
    let sys = ModelSystem::new(m.as_ref(), &e).unwrap();
    let mut x = vec![0.0; 2 * n];
    x[0] = x0;
    let tspan: Vec<f64> = (0..=(to * 200.0) as usize).map(|i| i as f64 / 200.0).collect();
    // The absolute tolerance sits well above the rounding of the forces (centrifugal terms of 1e5 N that
    // cancel to the small-motion forces), which would otherwise stall the step size.
    let sol = Dop853::new().rtol(1e-10).atol(1e-6 * x0).max_steps(2_000_000).solve(&sys, &tspan, &x).unwrap();
    let mut points = Vec::new();
    let mut w = from;
    while w + 1.0 <= to + 1e-9 {
        let peak = sol.iter().filter(|(t, _)| *t >= w && *t < w + 1.0).map(|(_, x)| x[0].abs()).fold(0.0, f64::max);
        points.push((w + 0.5, peak.ln()));
        w += 1.0;
    }
    let k = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / k, sy / k);
    let num: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    num / den
}

#[test]
fn nonlinear_runs_grow_and_decay_at_the_floquet_rates() {
    // One damper removed: unstable at 26.5 rad/s, stable at 15 rad/s (Floquet on the same model).
    let options = StabilityOptions::default();
    // Small enough to stay linear over the run (the growing case ends near 1e-2 m), large enough to be
    // far above the rounding of the forces.
    for (omega, x0) in [(26.5, 1e-6), (15.0, 1e-3)] {
        let set = [("c_zeta_factor_1", 0.0), ("Omega", omega)];
        let rate = analyse(model(&set).as_ref(), omega, &options).unwrap().largest_real_part();
        let simulated = simulated_growth(HAMMOND, &set, x0, 10.0, 30.0);
        eprintln!("Omega = {omega}: Floquet {rate:.5} 1/s, nonlinear run {simulated:.5} 1/s ({:+.2} %)", 100.0 * (simulated / rate - 1.0));
        assert!((simulated / rate - 1.0).abs() < 0.02, "Omega = {omega}: simulated {simulated} vs Floquet {rate}");
    }
}

#[test]
fn two_bladed_rotor_needs_floquet_and_grows_at_its_rate() {
    let name = "ground_resonance_two_blades";
    let undamped = [("c_zeta", 0.0), ("c_x", 0.0), ("c_y", 0.0)];
    let m = rotor(name, &undamped);
    let mbc = StabilityOptions { method: StabilityMethod::Mbc, ..StabilityOptions::default() };
    let err = analyse(m.as_ref(), 18.0, &mbc).unwrap_err();
    assert!(err.to_string().contains("multiblade coordinates leave this system periodic"), "{err}");
    let p = analyse(m.as_ref(), 18.0, &StabilityOptions::default()).unwrap();
    assert_eq!(p.method, StabilityMethod::Floquet);
    let rate = p.largest_real_part();
    assert!(rate > 0.1, "the undamped two-bladed rotor is unstable at 18 rad/s: {rate}");
    // The nonlinear run from a small hub displacement grows at the Floquet rate.
    let mut set = undamped.to_vec();
    set.push(("Omega", 18.0));
    let simulated = simulated_growth(name, &set, 1e-9, 10.0, 20.0);
    eprintln!("two blades, undamped, Omega = 18: Floquet {rate:.5} 1/s, nonlinear run {simulated:.5} 1/s ({:+.2} %)", 100.0 * (simulated / rate - 1.0));
    assert!((simulated / rate - 1.0).abs() < 0.02, "simulated {simulated} vs Floquet {rate}");
}

#[test]
fn the_papers_lag_dampers_are_not_enough_on_a_tuned_landing_gear() {
    // Three of the paper's L-F blades on a hub tuned to the regressing lag mode at the paper's speed.
    let options = StabilityOptions::default();
    let omegas: Vec<f64> = (60..=160).step_by(4).map(f64::from).collect();
    let paper = sweep(rotor("paper_rotor_lag_flap", &[]).as_ref(), &omegas, &options);
    assert!(paper.points.iter().all(|p| p.as_ref().is_ok_and(|p| p.method == StabilityMethod::Mbc && p.mbc_residual.unwrap() < 1e-12)));
    let at_paper_speed = analyse(rotor("paper_rotor_lag_flap", &[]).as_ref(), 109.22, &options).unwrap();
    assert!(at_paper_speed.growth_margin() > 1.0, "unstable at the paper's rotor speed with its 500 N m s/rad: {}", at_paper_speed.largest_real_part());
    assert_eq!(at_paper_speed.modes.iter().max_by(|a, b| a.real_part.total_cmp(&b.real_part)).unwrap().name, "1L regressing");
    // Fifty-five times the paper's damper removes the instability over the whole range.
    let damped = sweep(rotor("paper_rotor_lag_flap", &[("cz", 30000.0)]).as_ref(), &omegas, &options);
    assert!(damped.ranges.is_empty(), "{:?}", damped.ranges);
}
