//! The reference before it is trusted: closed forms, published tables, an independent series
//! solution, static large-deflection solutions and rigid-body dynamics written out here.

use blade_reference::{analyse, static_tip, Blade, Hinge, HingeAxis, Kink, Mesh, Station, TipLoad};

/// Wright, Smith, Thresher and Wang (1982), first three flap frequencies of the uniform rotating
/// cantilever, `[lambda, w1, w2, w3]` (as in `src/beam.rs`).
const WRIGHT: [[f64; 4]; 13] = [
    [0.0, 3.5160, 22.0345, 61.6972],
    [1.0, 3.6817, 22.1810, 61.8418],
    [2.0, 4.1373, 22.6149, 62.2732],
    [3.0, 4.7973, 23.3203, 62.9850],
    [4.0, 5.5850, 24.2733, 63.9668],
    [5.0, 6.4495, 25.4461, 65.2050],
    [6.0, 7.3604, 26.8091, 66.6840],
    [7.0, 8.2996, 28.3341, 68.3860],
    [8.0, 9.2568, 29.9954, 70.2930],
    [9.0, 10.2257, 31.7705, 72.3867],
    [10.0, 11.2023, 33.6404, 74.6493],
    [11.0, 12.1843, 35.5889, 77.0638],
    [12.0, 13.1702, 37.6031, 79.6145],
];

/// Frobenius series of the uniform rotating cantilever `w'''' - (T w')' = w^2 w`,
/// `T = lambda^2 (1 - x^2)/2` (no hub, `L = m = EI = 1`): the determinant of the free-end
/// conditions `w''(1) = w'''(1) = 0` over the two clamped solutions.
fn frobenius_det(lambda: f64, omega: f64) -> f64 {
    let l2 = lambda * lambda;
    let ends = |a2: f64, a3: f64| {
        let mut a = vec![0.0; 260];
        a[2] = a2;
        a[3] = a3;
        for n in 0..a.len() - 4 {
            let nf = n as f64;
            let rhs = l2 / 2.0 * (nf + 2.0) * (nf + 1.0) * a[n + 2] - l2 / 2.0 * nf * (nf + 1.0) * a[n] + omega * omega * a[n];
            a[n + 4] = rhs / ((nf + 4.0) * (nf + 3.0) * (nf + 2.0) * (nf + 1.0));
        }
        let d2: f64 = (2..a.len()).map(|n| (n * (n - 1)) as f64 * a[n]).sum();
        let d3: f64 = (3..a.len()).map(|n| (n * (n - 1) * (n - 2)) as f64 * a[n]).sum();
        (d2, d3)
    };
    let (p2, p3) = ends(1.0, 0.0);
    let (q2, q3) = ends(0.0, 1.0);
    p2 * q3 - q2 * p3
}

/// The first `k` roots of [`frobenius_det`] by scanning and bisection.
fn frobenius(lambda: f64, k: usize) -> Vec<f64> {
    let mut roots = Vec::new();
    let mut w = 0.5;
    let mut prev = frobenius_det(lambda, w);
    while roots.len() < k {
        let next = w + 0.02;
        let d = frobenius_det(lambda, next);
        if d.signum() != prev.signum() {
            let (mut lo, mut hi) = (w, next);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if frobenius_det(lambda, mid).signum() == frobenius_det(lambda, lo).signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        prev = d;
        w = next;
    }
    roots
}

fn uniform(lambda: f64, ei_lag: f64) -> Blade {
    Blade {
        length: 1.0,
        hub_radius: 0.0,
        precone: 0.0,
        rotor_speed: lambda,
        stations: vec![Station::plain(0.0, 1.0, 1.0, ei_lag, 0.25), Station::plain(1.0, 1.0, 1.0, ei_lag, 0.25)],
        kinks: vec![],
        hinges: vec![],
        stiff: 1e7,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Frequencies of the modes whose displacement is mostly along `dir` (rotating frame).
fn family(a: &blade_reference::Analysis, dir: usize, k: usize) -> Vec<f64> {
    a.modes
        .iter()
        .filter(|m| {
            let e = |c: usize| m.displacement.iter().map(|u| u[c].norm_sqr()).sum::<f64>();
            let total = e(0) + e(1) + e(2);
            e(dir) > 0.5 * total
        })
        .map(|m| m.frequency)
        .take(k)
        .collect()
}

#[test]
fn the_frobenius_series_reproduces_wright_et_al() {
    for row in WRIGHT {
        let f = frobenius(row[0], 3);
        for k in 0..3 {
            assert!(rel(f[k], row[k + 1]) < 6e-5, "lambda {} mode {}: {} vs {}", row[0], k + 1, f[k], row[k + 1]);
        }
    }
    // Non-rotating: beta^2 with cos(beta) cosh(beta) = -1.
    let beta = [1.875_104_068_7, 4.694_091_132_9, 7.854_757_438_2, 10.995_540_734_9, 14.137_168_391_0, 17.278_759_532_1];
    let f = frobenius(0.0, 6);
    for k in 0..6 {
        assert!(rel(f[k], beta[k] * beta[k]) < 1e-9, "mode {}", k + 1);
    }
}

#[test]
fn uniform_cantilever_against_the_series_and_the_lag_relation() {
    let mesh = Mesh { elements: 24, order: 3 };
    for lambda in [0.0, 3.0, 6.0, 9.0, 12.0] {
        let exact = frobenius(lambda, 6);
        let a = analyse(&uniform(lambda, 4.0), mesh).unwrap();
        let flap = family(&a, 2, 6);
        let lag = family(&a, 0, 6);
        for k in 0..6 {
            assert!(rel(flap[k], exact[k]) < 2e-5, "lambda {lambda} flap {}: {} vs {}", k + 1, flap[k], exact[k]);
            // In-plane: w_lag^2 = w_flap^2 - Omega^2 for equal stiffness; with EI_lag = 4 EI_flap
            // the in-plane equation is the flap one at 4 times the stiffness: w_lag^2 + Omega^2
            // = (the flap frequency of lambda/2 ... ) -- compare with the series directly.
            let lag_exact = (4.0 * frobenius(lambda / 2.0, 6)[k].powi(2) - lambda * lambda).sqrt();
            assert!(rel(lag[k], lag_exact) < 2e-5, "lambda {lambda} lag {}: {} vs {}", k + 1, lag[k], lag_exact);
        }
    }
}

#[test]
fn torsion_of_the_uniform_shaft() {
    // A section with polar inertia i_p = 0.001 (all about the normal axis: i_lag) and GJ = 0.25:
    // w_k = (2k - 1) pi/2 sqrt(GJ/(i_p L^2)) without rotation; rotation adds the propeller
    // moment: w_k^2 + Omega^2 (i_lag - i_flap)/i_p.
    for omega in [0.0, 8.0] {
        let mut b = uniform(omega, 1.0);
        for s in &mut b.stations {
            s.i_lag = 0.001;
        }
        let a = analyse(&b, Mesh { elements: 12, order: 3 }).unwrap();
        let torsion: Vec<f64> = a
            .modes
            .iter()
            .filter(|m| {
                let rot: f64 = m.rotation.iter().map(|r| r[1].norm_sqr()).sum();
                let all: f64 = m.rotation.iter().map(|r| r.iter().map(|c| c.norm_sqr()).sum::<f64>()).sum();
                rot > 0.9 * all
            })
            .map(|m| m.frequency)
            .take(3)
            .collect();
        for (k, w) in torsion.iter().enumerate() {
            let w0 = (2 * k + 1) as f64 * std::f64::consts::FRAC_PI_2 * (0.25f64 / 0.001).sqrt();
            let exact = (w0 * w0 + omega * omega).sqrt();
            assert!(rel(*w, exact) < 1e-5, "Omega {omega} torsion {}: {w} vs {exact}", k + 1);
        }
    }
}

#[test]
fn the_elements_converge_at_twice_their_order() {
    let exact = frobenius(6.0, 6);
    for order in [1, 2, 3] {
        let err = |n: usize| {
            let a = analyse(&uniform(6.0, 4.0), Mesh { elements: n, order }).unwrap();
            rel(family(&a, 2, 6)[3], exact[3])
        };
        let (e1, e2) = (err(8), err(16));
        let rate = (e1 / e2).log2();
        assert!((rate - 2.0 * order as f64).abs() < 0.6, "order {order}: errors {e1:e} {e2:e}, rate {rate}");
    }
}

#[test]
fn the_stiff_shear_and_extension_do_not_show() {
    let mesh = Mesh { elements: 12, order: 3 };
    let mut a = uniform(12.0, 4.0);
    let f7 = analyse(&a, mesh).unwrap().frequencies;
    a.stiff = 1e8;
    let f8 = analyse(&a, mesh).unwrap().frequencies;
    // The penalty's own effect (a Timoshenko shear correction of about (kL)^2/(2 stiff)) and
    // its rounding: below 3e-5 for the first twelve modes (the sixth flap mode has kL = 17).
    for k in 0..12 {
        assert!(rel(f7[k], f8[k]) < 3e-5, "{k}: {} {}", f7[k], f8[k]);
    }
}

#[test]
fn a_cantilever_under_an_end_moment_rolls_into_an_arc() {
    // Exact: curvature M/EI; the tip at (0, -sin(kL)/k, -(1 - cos kL)/k) from the root, turned by kL.
    for kl in [0.5, 2.0] {
        // GJ = 1: the end moment stays below the lateral-torsional buckling load (about pi sqrt(EI GJ)/L).
        let mut b = uniform(0.0, 1.0);
        for s in &mut b.stations {
            s.gj = 1.0;
        }
        let t = static_tip(&b, Mesh { elements: 16, order: 3 }, TipLoad { force: [0.0; 3], moment: [kl, 0.0, 0.0] }).unwrap();
        let y = -(kl.sin()) / kl + 1.0;
        let z = -(1.0 - kl.cos()) / kl;
        assert!((t.displacement[1] - y).abs() < 1e-7 && (t.displacement[2] - z).abs() < 1e-7, "kL {kl}: {:?} vs {y} {z}", t.displacement);
        assert!((t.rotation[0] - kl).abs() < 1e-8);
    }
}

/// The elastica of a cantilever under a dead tip force across it: `EI phi'' = -P cos phi`,
/// `phi(0) = 0`, `phi'(L) = 0`, by shooting with RK4; returns the tip's along- and
/// cross-axis deflections.
fn elastica(p: f64) -> (f64, f64) {
    let run = |k0: f64| {
        let n = 4000;
        let h = 1.0 / n as f64;
        let (mut phi, mut k, mut x, mut y) = (0.0f64, k0, 0.0f64, 0.0f64);
        let f = |phi: f64, k: f64| (k, -p * phi.cos(), phi.cos(), phi.sin());
        for _ in 0..n {
            let a = f(phi, k);
            let b = f(phi + h / 2.0 * a.0, k + h / 2.0 * a.1);
            let c = f(phi + h / 2.0 * b.0, k + h / 2.0 * b.1);
            let d = f(phi + h * c.0, k + h * c.1);
            phi += h / 6.0 * (a.0 + 2.0 * b.0 + 2.0 * c.0 + d.0);
            k += h / 6.0 * (a.1 + 2.0 * b.1 + 2.0 * c.1 + d.1);
            x += h / 6.0 * (a.2 + 2.0 * b.2 + 2.0 * c.2 + d.2);
            y += h / 6.0 * (a.3 + 2.0 * b.3 + 2.0 * c.3 + d.3);
        }
        (k, x, y)
    };
    let (mut lo, mut hi) = (0.0, 10.0 * p);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if run(mid).0 > 0.0 { hi = mid } else { lo = mid }
    }
    let (_, x, y) = run(0.5 * (lo + hi));
    (1.0 - x, y)
}

#[test]
fn a_cantilever_under_a_large_end_force_follows_the_elastica() {
    for p in [1.0, 3.0] {
        let (along, across) = elastica(p);
        let b = uniform(0.0, 1.0);
        // Force down (-z) on a blade along -y: the tip comes towards the root (+y) and down.
        let t = static_tip(&b, Mesh { elements: 16, order: 3 }, TipLoad { force: [0.0, 0.0, -p], moment: [0.0; 3] }).unwrap();
        assert!((t.displacement[1] - along).abs() < 2e-6 && (t.displacement[2] + across).abs() < 2e-6, "P {p}: {:?} vs {along} {across}", t.displacement);
    }
}

#[test]
fn a_pretwisted_cantilever_has_the_compliance_of_its_rotated_sections() {
    // Linear theory: a tip force F deflects the tip by int (L - s)^2 C(s) F ds with C(s) the
    // bending compliance turned by the twist; a tip torque by int ds/GJ.
    let twist = 1.2;
    let (ef, el, gj) = (1.0, 9.0, 0.3);
    let mut b = uniform(0.0, el);
    b.stations = vec![Station { twist: 0.0, ..Station::plain(0.0, 1.0, ef, el, gj) }, Station { twist, ..Station::plain(1.0, 1.0, ef, el, gj) }];
    let t = static_tip(&b, Mesh { elements: 16, order: 3 }, TipLoad::default()).unwrap();
    // In the (x, z) plane: section chord x turned by th about -y: c = (cos th, sin th), n = (-sin th, cos th).
    let (mut cxx, mut cxz, mut czz) = (0.0, 0.0, 0.0);
    let n = 20000;
    for i in 0..n {
        let s = (i as f64 + 0.5) / n as f64;
        let th = twist * s;
        let (c, sn) = (th.cos(), th.sin());
        // Force along x bends about z of the rotor frame: the compliance about the section's
        // axes chord (flap, EI_flap) and normal (lag, EI_lag).
        let w = (1.0 - s) * (1.0 - s) / n as f64;
        // Displacement direction d = chord * (chord . F)/EI_lag + normal * (normal . F)/EI_flap.
        cxx += w * (c * c / el + sn * sn / ef);
        czz += w * (sn * sn / el + c * c / ef);
        cxz += w * (c * sn / el - sn * c / ef);
    }
    assert!(rel(t.compliance[0][0], cxx) < 1e-5, "{} {cxx}", t.compliance[0][0]);
    assert!(rel(t.compliance[2][2], czz) < 1e-5, "{} {czz}", t.compliance[2][2]);
    assert!((t.compliance[0][2] - cxz).abs() < 1e-5 * cxx, "{} {cxz}", t.compliance[0][2]);
    assert!(rel(t.compliance[4][4], 1.0 / gj) < 1e-5, "{}", t.compliance[4][4]);
}

/// A rigid blade on one hinge: the equilibrium and the frequency from its mass distribution,
/// written out with the geometry of the test (a polyline kinked at `kink`, swept by `sweep`,
/// the centre of mass `cg` ahead of the axis, section inertias), by quadrature and finite
/// differences of the effective potential `1/2 k b^2 - T0(b)`.
#[allow(clippy::too_many_arguments)] // the blade's few numbers, spelled out
fn rigid_hinge(omega: f64, a: f64, sweep: f64, kink: f64, cg: f64, i_flap: f64, i_lag: f64, axis: [f64; 3], spring: f64) -> f64 {
    // Mass elements: (mass, position, section frame) along the blade, hinge at (0, -a, 0).
    let n = 4000;
    let mut elems = Vec::new();
    for i in 0..n {
        let s = (i as f64 + 0.5) / n as f64;
        let (dir, chord, along) = if s < kink {
            ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], s)
        } else {
            ([-sweep.sin(), -sweep.cos(), 0.0], [sweep.cos(), -sweep.sin(), 0.0], s - kink)
        };
        let base = if s < kink { [0.0, -a, 0.0] } else { [0.0, -a - kink, 0.0] };
        let p: [f64; 3] = std::array::from_fn(|k| base[k] + along * dir[k] + cg * chord[k]);
        let normal = [0.0, 0.0, 1.0];
        // J = i_flap chord chord^T + (i_flap + i_lag) dir dir^T + i_lag normal normal^T.
        let j: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| i_flap * chord[r] * chord[c] + (i_flap + i_lag) * dir[r] * dir[c] + i_lag * normal[r] * normal[c]));
        elems.push((1.0 / n as f64, p, j));
    }
    let h = [0.0, -a, 0.0];
    let rot = |b: f64| {
        let (s, c) = b.sin_cos();
        let k = [[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]];
        let r: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|jj| if i == jj { c } else { 0.0 } + s * k[i][jj] + (1.0 - c) * axis[i] * axis[jj]));
        r
    };
    let veff = |b: f64| {
        let r = rot(b);
        let mut t0 = 0.0;
        for (m, p, j) in &elems {
            let rel: [f64; 3] = std::array::from_fn(|k| p[k] - h[k]);
            let x: [f64; 3] = std::array::from_fn(|k| h[k] + (0..3).map(|l| r[k][l] * rel[l]).sum::<f64>());
            // z^T R J R^T z * (its share m of the blade: J is per length).
            let rz: [f64; 3] = std::array::from_fn(|l| r[2][l]);
            let jz: f64 = (0..3).map(|p1| (0..3).map(|p2| rz[p1] * j[p1][p2] * rz[p2]).sum::<f64>()).sum();
            t0 += 0.5 * omega * omega * (m * (x[0] * x[0] + x[1] * x[1]) + m * jz);
        }
        0.5 * spring * b * b - t0
    };
    let d = 1e-4;
    let mut b = 0.0;
    for _ in 0..50 {
        let g = (veff(b + d) - veff(b - d)) / (2.0 * d);
        let k = (veff(b + d) - 2.0 * veff(b) + veff(b - d)) / (d * d);
        b -= g / k;
    }
    let k = (veff(b + d) - 2.0 * veff(b) + veff(b - d)) / (d * d);
    let r = rot(b);
    let mut inertia = 0.0;
    for (m, p, j) in &elems {
        let rel: [f64; 3] = std::array::from_fn(|kk| (0..3).map(|l| r[kk][l] * (p[l] - h[l])).sum::<f64>());
        let c = [axis[1] * rel[2] - axis[2] * rel[1], axis[2] * rel[0] - axis[0] * rel[2], axis[0] * rel[1] - axis[1] * rel[0]];
        let ra: [f64; 3] = std::array::from_fn(|l| (0..3).map(|q| r[q][l] * axis[q]).sum::<f64>());
        let ja: f64 = (0..3).map(|p1| (0..3).map(|p2| ra[p1] * j[p1][p2] * ra[p2]).sum::<f64>()).sum();
        inertia += m * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) + m * ja;
    }
    (k / inertia).sqrt()
}

#[test]
fn a_stiff_swept_blade_on_a_hinge_moves_as_the_rigid_body_says() {
    // The centrifugal terms of a swept tip and an offset centre of mass, which tension
    // stiffening and centrifugal softening alone miss by tens of percent near 1/rev.
    let (omega, a, sweep, kink, cg) = (1.0, 0.1, 0.6, 0.7, 0.03);
    let (i_flap, i_lag) = (2e-5, 1e-3);
    for (axis, hinge, spring) in [([-1.0, 0.0, 0.0], HingeAxis::Flap, 0.2), ([0.0, 0.0, 1.0], HingeAxis::Lag, 0.05), ([0.0, -1.0, 0.0], HingeAxis::Pitch, 0.002)] {
        let expected = rigid_hinge(omega, a, sweep, kink, cg, i_flap, i_lag, axis, spring);
        let stiff = 1e5;
        let row = |s: f64| Station { cg, i_flap, i_lag, ..Station::plain(s, 1.0, stiff, stiff, stiff) };
        let b = Blade {
            length: 1.0,
            hub_radius: a,
            precone: 0.0,
            rotor_speed: omega,
            stations: vec![row(0.0), row(1.0)],
            kinks: vec![Kink { at: kink, sweep, droop: 0.0 }],
            hinges: vec![Hinge { axis: hinge, at: 0.0, spring }],
            stiff: 1e7,
        };
        let got = analyse(&b, Mesh { elements: 8, order: 3 }).unwrap().frequencies[0];
        assert!(rel(got, expected) < 2e-4, "{hinge:?}: {got} vs {expected}");
    }
}
