//! Hub loads (`blade::stability::loads`): the reactions of the held hub of `articulated_rotor_aero`
//! against what must reach the hub (`docs/validation.md`, "Trim and hub loads"): only multiples
//! of `Nb`/rev from identical blades, the mean vertical force equal to the thrust, the centrifugal
//! force of a heavier blade, the hinge shear of a blade pitched differently (each blade's thrust
//! from the separately derived single-blade model `flap_blade_aero`).

use blade::hold::Held;
use blade::stability::inflow::Inflow;
use blade::stability::loads::{hub_loads, states, HubLoads, LoadOptions};
use blade::stability::orbit::ShootingOptions;
use blade::stability::trim::{trim, Target, TrimOptions};
use blade::stability::{Periodic, Steady};
use blade::modal::NewtonOptions;
use blade_core::Model;

const HUB: [&str; 6] = ["x_h", "y_h", "z_h", "phi_h", "theta_h", "psi_h"];

fn rotor(sets: &[(&str, f64)]) -> Held {
    let mut m = blade_models::find("articulated_rotor_aero").unwrap();
    for (n, v) in sets {
        m.set_param(n, *v).unwrap();
    }
    Held::new(m, &HUB.map(String::from)).unwrap()
}

fn steady(m: &dyn Model) -> Steady {
    let omega = m.param("Omega").unwrap();
    Periodic::with_shooting(m, omega, &NewtonOptions::default(), &ShootingOptions::default()).unwrap().steady
}

fn loads(m: &Held) -> HubLoads {
    let s = steady(m);
    hub_loads(m, &s, m.param("Omega").unwrap(), &LoadOptions::default(), &ShootingOptions::default()).unwrap()
}

/// One blade's coning (rad) and thrust (N) in hover, from `flap_blade_aero`.
fn blade_hover(sets: &[(&str, f64)]) -> (f64, f64) {
    let mut m = blade_models::find("flap_blade_aero").unwrap();
    for (n, v) in sets {
        m.set_param(n, *v).unwrap();
    }
    match steady(m.as_ref()) {
        Steady::Equilibrium(e) => (e.q[0], m.aerodynamics(0.0, &e.q, &[0.0]).unwrap().thrust),
        Steady::Orbit(_) => panic!("hover has an equilibrium"),
    }
}

/// The hover strip theory of docs/model-description.md, "Aerodynamics", written out for a blade
/// coned by `beta` (span `s` from the hinge, `r = e + s cos(beta)`): `u_c = Omega r`,
/// `u_n = -v cos(beta)`, `f_n = A u_c (theta u_c + u_n)`, `f_l = A u_n (theta u_c + u_n) - B u_c^2`;
/// returns the thrust `int f_n cos(beta) ds` and `int s sin(beta) f_l ds` (the in-plane force's
/// moment about the radial axis through the hinge), by Simpson's rule (the integrands are
/// polynomials of degree 3: exact).
fn strip(beta: f64, theta: f64, p: &Rotor) -> (f64, f64) {
    let rho = p.gamma * p.m * (p.r - p.e).powi(2) / (3.0 * p.a * p.c * p.r.powi(4));
    let (a, b) = (rho * p.c * p.a / 2.0, rho * p.c * p.cd0 / 2.0);
    let (from, to) = (p.cutout * p.r - p.e, p.r - p.e);
    let v = p.lambda * p.omega * p.r;
    let n = 2000;
    let (mut thrust, mut moment) = (0.0, 0.0);
    for k in 0..=n {
        let s = from + (to - from) * k as f64 / n as f64;
        let w = (to - from) / n as f64 / 3.0 * if k == 0 || k == n { 1.0 } else if k % 2 == 1 { 4.0 } else { 2.0 };
        let (uc, un) = (p.omega * (p.e + s * beta.cos()), -v * beta.cos());
        let (fnorm, flead) = (a * uc * (theta * uc + un), a * un * (theta * uc + un) - b * uc * uc);
        thrust += w * fnorm * beta.cos();
        moment += w * s * beta.sin() * flead;
    }
    (thrust, moment)
}

struct Rotor {
    gamma: f64,
    m: f64,
    r: f64,
    e: f64,
    a: f64,
    c: f64,
    cd0: f64,
    cutout: f64,
    lambda: f64,
    omega: f64,
}

/// Forward flight below the sections' reverse-flow circle (cutout 0.2 > mu): with identical
/// blades only multiples of 4/rev reach the hub, and the mean vertical force is the thrust.
#[test]
fn identical_blades_pass_only_multiples_of_the_blade_count() {
    let m = rotor(&[("mu", 0.15), ("lambda_i", 0.02), ("theta_0", 0.2), ("theta_1s", -0.04), ("theta_1c", 0.01), ("theta_tw", -0.1)]);
    let l = loads(&m);
    assert_eq!(l.names, HUB);
    assert_eq!(l.units, ["N", "N", "N", "N m", "N m", "N m"]);
    let thrust = l.thrust.unwrap();
    assert!(thrust > 1e4, "{thrust}");
    assert!((l.harmonics[2][0] - thrust).abs() < 1e-10 * thrust, "mean F_z {} vs thrust {thrust}", l.harmonics[2][0]);
    for i in 0..6 {
        let scale = if l.units[i] == "N" { thrust } else { thrust * 8.18 };
        let mut passed = 0.0f64;
        for k in 1..=12 {
            let a = l.amplitude(i, k);
            if k % 4 == 0 {
                passed = passed.max(a);
            } else {
                assert!(a < 1e-9 * scale, "{} {k}/rev: {a:e} (scale {scale:e})", l.names[i]);
            }
        }
        // The 4/rev and 8/rev loads are there (the vibratory loads of a four-bladed rotor).
        assert!(passed > 1e-5 * scale, "{}: no 4p load ({passed:e})", l.names[i]);
        println!("{}: mean {:.4e}, 4/rev {:.4e}, 8/rev {:.4e} {}", l.names[i], l.harmonics[i][0], l.amplitude(i, 4), l.amplitude(i, 8), l.units[i]);
    }
}

/// In vacuum (Lock number 0) the blades stay in the plane; blade 1 heavier by 10 % puts its extra
/// centrifugal force `0.1 m_b Omega^2 r_cg` (`r_cg = e_h + (R - e_h)/2`) on the hub at 1/rev; with
/// identical blades the in-plane forces cancel.
#[test]
fn a_heavier_blade_puts_its_centrifugal_force_on_the_hub_at_one_per_rev() {
    let sets = [("gamma_lock", 0.0), ("mu", 0.0)];
    let even = loads(&rotor(&sets));
    for i in 0..2 {
        assert!(even.harmonics[i].iter().all(|c| c.abs() < 1e-9), "{:?}", even.harmonics[i]);
    }
    let heavy = loads(&rotor(&[sets[0], sets[1], ("m_b_factor_1", 1.1)]));
    let (m, omega, r, e) = (100.0, 27.0, 8.18, 0.3);
    let expected = 0.1 * m * omega * omega * (e + (r - e) / 2.0);
    for i in 0..2 {
        assert!((heavy.amplitude(i, 1) - expected).abs() < 1e-9 * expected, "{}: {} vs {expected}", heavy.names[i], heavy.amplitude(i, 1));
    }
    // Blade 1 at psi = 0 points aft (+x): its outward pull is along +x then.
    assert!((heavy.harmonics[0][1] - expected).abs() < 1e-9 * expected);
}

/// Hover with blade 1's collective 20 % higher. Blade `k`'s hinge carries its thrust `T_k` at the
/// offset `e_h` and, since the hinge frees only the flap, the moment of its in-plane forces about the
/// radial axis, `M_k = -int s sin(beta_k) f_l ds`; so the hub moments carry at 1/rev the amplitude
/// `sqrt((e_h (T_1 - T))^2 + (M_1 - M)^2)` and the mean vertical force is `3 T + T_1`. The coning
/// and thrust of each blade come from the single-blade model `flap_blade_aero`, the in-plane
/// moments from the strip theory written out here (whose thrust must equal the model's).
#[test]
fn a_blade_pitched_higher_brings_a_one_per_rev_hub_moment() {
    let common = [("mu", 0.0), ("lambda_i", 0.05), ("theta_0", 0.12), ("e_h", 0.3), ("cd0", 0.01)];
    let mut sets = common.to_vec();
    sets.push(("theta_0_factor_1", 1.2));
    let l = loads(&rotor(&sets));
    let (beta, t) = blade_hover(&common);
    let mut high = common.to_vec();
    high[2] = ("theta_0", 0.144);
    let (beta1, t1) = blade_hover(&high);
    let p = Rotor { gamma: 8.0, m: 100.0, r: 8.18, e: 0.3, a: 5.73, c: 0.53, cd0: 0.01, cutout: 0.2, lambda: 0.05, omega: 27.0 };
    let ((ts, m), (t1s, m1)) = (strip(beta, 0.12, &p), strip(beta1, 0.144, &p));
    assert!((ts - t).abs() < 1e-9 * t && (t1s - t1).abs() < 1e-9 * t1, "strip theory {ts} {t1s} vs the model {t} {t1}");
    let expected = (0.3 * (t1 - t)).hypot(m1 - m);
    println!("beta {beta:.6} {beta1:.6} rad, T {t:.6} T_1 {t1:.6} N, in-plane moments {m:.6} {m1:.6} N m; hub moment 1/rev {:.6} {:.6} vs {expected:.6} N m", l.amplitude(3, 1), l.amplitude(4, 1));
    for i in [3, 4] {
        assert!((l.amplitude(i, 1) - expected).abs() < 1e-9 * expected, "{}: {} vs {expected}", l.names[i], l.amplitude(i, 1));
    }
    assert!((l.harmonics[2][0] - (3.0 * t + t1)).abs() < 1e-9 * t);
}

/// The rotor on its held hub at the controls trimmed for the single blade (`flap_blade_aero`,
/// momentum inflow, wind-tunnel trim at mu 0.25 with reverse flow on the sections) has the blade's
/// thrust coefficient and a tip-path plane perpendicular to the shaft (multiblade `beta_1c`,
/// `beta_1s` zero).
#[test]
fn the_rotor_at_its_blades_trim_meets_the_blades_targets() {
    let sets = [("e_h", 0.4), ("cutout", 0.2), ("cd0", 0.01), ("mu", 0.25), ("theta_tw", -0.14), ("gamma_lock", 7.0)];
    let mut one = blade_models::find("flap_blade_aero").unwrap();
    for (n, v) in sets {
        one.set_param(n, v).unwrap();
    }
    let mut one = Held::new(one, &[]).unwrap();
    let controls: Vec<usize> = ["theta_0", "theta_1c", "theta_1s"].iter().map(|n| one.info().parameter_index(n).unwrap()).collect();
    let targets = [Target::ThrustCoefficient(0.005), Target::Flapping { coordinate: "beta".into(), cos: 0.0, sin: 0.0 }];
    let t = trim(&mut one, &controls, &targets, Inflow::Momentum, &TrimOptions::default()).unwrap();
    let mut all = sets.to_vec();
    all.extend(t.unknowns.iter().map(|(n, v)| (*n, *v)));
    let m = rotor(&all);
    let s = steady(&m);
    let at = states(&m, &s, 27.0, LoadOptions::default().samples, &ShootingOptions::default()).unwrap();
    let r = m.info().rotor.unwrap();
    let (mut b1c, mut b1s, mut thrust) = (0.0, 0.0, 0.0);
    for (time, x) in &at {
        for (b, ph) in r.blade_coordinates.iter().zip(r.phases) {
            let psi = 27.0 * time + ph;
            b1c += 2.0 / 4.0 * x[b[0]] * psi.cos() / at.len() as f64;
            b1s += 2.0 / 4.0 * x[b[0]] * psi.sin() / at.len() as f64;
        }
        thrust += m.aerodynamics(*time, &x[..4], &x[4..]).unwrap().thrust / at.len() as f64;
    }
    println!("rotor at the blade's trim {:?}: beta_1c {b1c:.3e}, beta_1s {b1s:.3e}, thrust {thrust:.6} vs {:.6}", t.unknowns, t.thrust);
    assert!(b1c.abs() < 1e-9 && b1s.abs() < 1e-9);
    assert!((thrust - t.thrust).abs() < 1e-9 * t.thrust);
}

#[test]
fn loads_need_a_held_coordinate_and_the_resolution() {
    let mut m = blade_models::find("articulated_rotor_aero").unwrap();
    m.set_param("mu", 0.0).unwrap();
    let free = Held::new(m.boxed_clone(), &[]).unwrap();
    let s = steady(&rotor(&[]));
    let e = hub_loads(&free, &s, 27.0, &LoadOptions::default(), &ShootingOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no coordinate is held"), "{e}");
    let held = rotor(&[]);
    let e = hub_loads(&held, &s, 27.0, &LoadOptions { samples: 20, harmonics: 12 }, &ShootingOptions::default()).unwrap_err().to_string();
    assert!(e.contains("20 instants per revolution cannot resolve harmonics up to 12/rev"), "{e}");
    let e = Held::new(m.boxed_clone(), &["x_hub".to_owned()]).unwrap_err().to_string();
    assert!(e.contains("no coordinate `x_hub`") && e.contains("x_h"), "{e}");
    let e = Held::new(m.boxed_clone(), &["x_h".to_owned(), "x_h".to_owned()]).unwrap_err().to_string();
    assert!(e.contains("held twice"), "{e}");
}

const ROOT: [&str; 5] = ["u_r", "u_l", "u_z", "phi_r", "psi_r"];

fn root_loads(sets: &[(&str, f64)]) -> (HubLoads, Held) {
    let mut m = blade_models::find("flap_blade_root_loads").unwrap();
    for (n, v) in sets {
        m.set_param(n, *v).unwrap();
    }
    let held = Held::new(m, &ROOT.map(String::from)).unwrap();
    (loads(&held), held)
}

/// Hover: the blade's root loads at its hinge by hand. In vacuum the radial shear is the
/// centrifugal force `m_b Omega^2 (e_h + L/2)` and nothing else loads the root; in air, with the
/// coning `beta` of `flap_blade_aero` and the strip theory written out above, the radial shear is
/// `m_b Omega^2 (e_h + L/2 cos(beta)) - sin(beta) int f_n`, the lead shear `int f_l`, the vertical
/// shear `cos(beta) int f_n` (the thrust), the moment about the span axis `-sin(beta) int s f_l`
/// and the lag moment `cos(beta) int s f_l`.
#[test]
fn a_blades_root_shear_is_its_centrifugal_force_and_its_air_loads() {
    let (m, omega, r, e) = (100.0, 27.0, 8.18, 0.3);
    let (vacuum, _) = root_loads(&[("gamma_lock", 0.0), ("e_h", e)]);
    let centrifugal = m * omega * omega * (e + (r - e) / 2.0);
    assert!((vacuum.harmonics[0][0] - centrifugal).abs() < 1e-9 * centrifugal, "{} vs {centrifugal}", vacuum.harmonics[0][0]);
    for l in 1..5 {
        assert!(vacuum.harmonics[l][0].abs() < 1e-9 * centrifugal, "{}: {}", vacuum.names[l], vacuum.harmonics[l][0]);
    }
    let sets = [("e_h", e), ("cd0", 0.01), ("theta_0", 0.12), ("lambda_i", 0.05), ("mu", 0.0)];
    let (air, held) = root_loads(&sets);
    let (beta, thrust) = blade_hover(&sets);
    assert!((held_beta(&held) - beta).abs() < 1e-10, "the coning of the two models");
    let p = Rotor { gamma: 8.0, m, r, e, a: 5.73, c: 0.53, cd0: 0.01, cutout: 0.2, lambda: 0.05, omega };
    let s = strip_all(beta, 0.12, &p);
    let (sb, cb) = beta.sin_cos();
    let expected = [m * omega * omega * (e + (r - e) / 2.0 * cb) - sb * s[0], s[1], cb * s[0], -sb * s[2], cb * s[2]];
    println!("root loads {:?} by hand {expected:?} (thrust {thrust})", air.harmonics.iter().map(|h| h[0]).collect::<Vec<_>>());
    assert!((expected[2] - thrust).abs() < 1e-9 * thrust);
    for (l, want) in expected.iter().enumerate() {
        let scale = if l < 3 { centrifugal } else { centrifugal * r };
        assert!((air.harmonics[l][0] - want).abs() < 1e-9 * scale, "{}: {} vs {want}", air.names[l], air.harmonics[l][0]);
    }
}

fn held_beta(held: &Held) -> f64 {
    match steady(held) {
        Steady::Equilibrium(e) => e.q[0],
        Steady::Orbit(_) => panic!("hover"),
    }
}

/// `[int f_n, int f_l, int s f_l]` of the hover strip theory of [`strip`] (Simpson, exact).
fn strip_all(beta: f64, theta: f64, p: &Rotor) -> [f64; 3] {
    let rho = p.gamma * p.m * (p.r - p.e).powi(2) / (3.0 * p.a * p.c * p.r.powi(4));
    let (a, b) = (rho * p.c * p.a / 2.0, rho * p.c * p.cd0 / 2.0);
    let (from, to) = (p.cutout * p.r - p.e, p.r - p.e);
    let v = p.lambda * p.omega * p.r;
    let n = 2000;
    let mut out = [0.0; 3];
    for k in 0..=n {
        let s = from + (to - from) * k as f64 / n as f64;
        let w = (to - from) / n as f64 / 3.0 * if k == 0 || k == n { 1.0 } else if k % 2 == 1 { 4.0 } else { 2.0 };
        let (uc, un) = (p.omega * (p.e + s * beta.cos()), -v * beta.cos());
        let (fnorm, flead) = (a * uc * (theta * uc + un), a * un * (theta * uc + un) - b * uc * uc);
        out[0] += w * fnorm;
        out[1] += w * flead;
        out[2] += w * s * flead;
    }
    out
}

/// Forward flight: the hub loads of the four-bladed `articulated_rotor_aero` are one blade's root
/// loads (`flap_blade_root_loads`, a separately derived model) turned into the hub axes at each
/// blade's azimuth and summed: `F = f_r e_r + f_l e_l + f_z z`,
/// `M = e_h e_r x F + m_r e_r + m_z z`, `e_r = (cos psi, sin psi, 0)`, `e_l = (-sin psi, cos psi, 0)`.
#[test]
fn the_hub_loads_are_the_blades_root_loads_summed() {
    let sets = [("mu", 0.2), ("lambda_i", 0.02), ("theta_0", 0.2), ("theta_1s", -0.04), ("theta_1c", 0.01), ("theta_tw", -0.1), ("e_h", 0.3), ("cd0", 0.01), ("cutout", 0.2)];
    let (blade, _) = root_loads(&sets);
    let hub = loads(&rotor(&sets));
    let n = hub.time.len();
    assert_eq!(blade.time.len(), n);
    let e = 0.3;
    let mut worst: f64 = 0.0;
    for s in 0..n {
        let mut sum = [0.0; 6];
        for k in 0..4 {
            let j = (s + k * n / 4) % n;
            let psi = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
            let (sp, cp) = psi.sin_cos();
            let f = &blade.values[j];
            let (fr, fl, fz, mr, mz) = (f[0], f[1], f[2], f[3], f[4]);
            sum[0] += fr * cp - fl * sp;
            sum[1] += fr * sp + fl * cp;
            sum[2] += fz;
            sum[3] += e * fz * sp + mr * cp;
            sum[4] += -e * fz * cp + mr * sp;
            sum[5] += e * fl + mz;
        }
        for (l, total) in sum.iter().enumerate() {
            let scale = hub.harmonics[2][0] * if l < 3 { 1.0 } else { 8.18 };
            worst = worst.max((total - hub.values[s][l]).abs() / scale);
        }
    }
    println!("hub loads against the summed root loads: {worst:.2e} of the thrust (times R for moments)");
    assert!(worst < 1e-9, "{worst:e}");
}

/// Energy: the small-angle strip theory's section force does the work `f . w = B |u_c|^3` per span
/// on the air moving past it at `w` (the lift terms cancel exactly), zero without profile drag; so
/// the mean shaft power is the rotor force's work on the uniform air stream,
/// `-Omega mean(Q_hub) = T v - H V` (`v` the inflow down through the disc, `V` the flight speed
/// along -x, `H` the mean aft force, `T` the mean thrust), in hover and forward flight with cyclic
/// pitch and flapping. Below the sections' reverse-flow circle (`mu` < cutout) the loads are smooth
/// in `psi` and the 120-instant means exact; at `mu = 0.4` the reverse flow makes them only C^1 and
/// the means agree to the sampling's 3e-6.
#[test]
fn the_shaft_power_is_the_rotor_forces_work_on_the_air() {
    for (mu, bound) in [(0.0, 1e-9), (0.1, 1e-9), (0.19, 1e-9), (0.4, 1e-5)] {
        let (lambda, omega, r) = (0.03, 27.0, 8.18);
        let l = loads(&rotor(&[("mu", mu), ("cd0", 0.0), ("lambda_i", lambda), ("theta_0", 0.15), ("theta_1s", -0.05), ("theta_1c", 0.01), ("theta_tw", -0.1)]));
        let (h, t, q) = (l.harmonics[0][0], l.harmonics[2][0], l.harmonics[5][0]);
        let power = -omega * q;
        let work = t * lambda * omega * r - h * mu * omega * r;
        println!("mu {mu}: shaft power {power:.6} W, T v - H V {work:.6} W");
        assert!(power > 0.0 && (power - work).abs() < bound * power, "mu {mu}: {power} vs {work}");
    }
}
