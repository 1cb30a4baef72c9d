//! Chain models against the explicit models and against an independent
//! Lagrange computation.
//!
//! 1. **Equivalence.** The paper's Lag-Flap written as a chain (`lag_flap_chain`,
//!    relative angles) and its Flap-Flap written as a chain in the paper's
//!    absolute flap angles (`flap_flap_chain`) must give the same `M`, `F`,
//!    Jacobians and energies as the explicit descriptions `lag_flap` and
//!    `flap_flap`, at random parameters and states, to 1e-10 relative.
//! 2. **Independent derivation.** For every shipped chain, the positions are
//!    built here from the chain convention of `docs/model-description.md` with
//!    plain 3x3 rotation matrices (`R_i = R_{i-1} Rz(-gamma_i) H_i(offset_i + q_i)`,
//!    or the absolute-elevation convention), and Lagrange's equations are
//!    evaluated by automatic differentiation (`num_dual`, as in
//!    `independent_check.rs`): `M = d2L/dq'dq'`,
//!    `F = dL/dq - d2L/dq'dq q' - d2L/dq'dt - dD/dq'`. Nothing here reads the
//!    description files or shares code with the generator; the link data of each
//!    chain (which parameter is which length, mass, spring) are typed in below.
//!    The Jacobians are checked by a further level of AD on the smaller chains.
//!
//! Error measure: max-norm relative error `max |A - R| / max |R|`. Fixed-seed
//! random numbers: deterministic.

#![allow(non_snake_case)]

use blade_models::{find, Model};
use nalgebra::{DMatrix, DVector, SVector};
use num_dual::{hessian, jacobian, Dual2Vec, DualNum, DualVec};

const TOL: f64 = 1e-10;

// ---------------------------------------------------------------------------
// Random numbers and parameters

struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        let u = (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Random physical parameters for a model, by unit: angles in [-0.3, 0.3] rad
/// (sweeps to +-pi/4), positive quantities scaled by [0.5, 2], zero defaults drawn
/// from a physical range.
fn randomise(model: &mut dyn Model, rng: &mut Rng) -> Vec<(&'static str, f64)> {
    let mut set = Vec::new();
    for p in model.info().parameters {
        let v = match p.unit {
            "rad" if p.name.starts_with("gamma") => rng.uniform(-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4),
            "rad" => rng.uniform(-0.3, 0.3),
            "rad/s" if p.default == 0.0 => rng.uniform(0.0, 20.0),
            "rad/s" => rng.uniform(0.0, 150.0),
            "m/s^2" if p.default == 0.0 => rng.uniform(0.0, 10.0),
            "m" if p.default == 0.0 => rng.uniform(0.0, 0.5),
            "N m s/rad" if p.default == 0.0 => rng.uniform(0.0, 1.0),
            _ => p.default * rng.uniform(0.5, 2.0),
        };
        model.set_param(p.name, v).unwrap();
        set.push((p.name, v));
    }
    set
}

fn state(n: usize, rng: &mut Rng) -> (f64, Vec<f64>, Vec<f64>) {
    let t = rng.uniform(0.0, 100.0);
    let q = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
    let qd = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();
    (t, q, qd)
}

fn rel_err(a: &[f64], r: &[f64]) -> f64 {
    let scale = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a.iter().zip(r).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale > 0.0 { diff / scale } else { diff }
}

/// `M`, `F`, `dF/dq`, `dF/dq'`, `(T, V, h)` of a model at a state.
fn evaluate(m: &dyn Model, t: f64, q: &[f64], qd: &[f64]) -> [Vec<f64>; 5] {
    let n = q.len();
    let (mut mm, mut f, mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
    m.mass_matrix(t, q, &mut mm);
    m.forces(t, q, qd, &mut f);
    m.forces_jacobian_q(t, q, qd, &mut jq);
    m.forces_jacobian_qdot(t, q, qd, &mut jqd);
    let e = m.energies(t, q, qd);
    [mm, f, jq, jqd, vec![e.kinetic, e.potential, e.jacobi]]
}

const WHAT: [&str; 5] = ["M", "F", "dF/dq", "dF/dq'", "energies"];

// ---------------------------------------------------------------------------
// 1. Equivalence with the explicit descriptions

fn equivalent(chain: &str, explicit: &str) {
    let mut rng = Rng(0x5eed_c4a1);
    let mut a = find(chain).unwrap();
    let mut b = find(explicit).unwrap();
    let n = a.info().dof();
    assert_eq!(n, b.info().dof());
    let mut worst = [0.0f64; 5];
    for _ in 0..300 {
        for (name, v) in randomise(a.as_mut(), &mut rng) {
            b.set_param(name, v).unwrap();
        }
        let (t, q, qd) = state(n, &mut rng);
        let (ea, eb) = (evaluate(a.as_ref(), t, &q, &qd), evaluate(b.as_ref(), t, &q, &qd));
        for k in 0..5 {
            let e = rel_err(&ea[k], &eb[k]);
            worst[k] = worst[k].max(e);
            assert!(e < TOL, "{chain} vs {explicit}: {} differs by {e:e} at t={t}, q={q:?}, q'={qd:?}", WHAT[k]);
        }
    }
    println!("{chain} vs {explicit}: worst relative differences {worst:?}");
}

#[test]
fn lag_flap_as_a_chain_equals_lag_flap() {
    equivalent("lag_flap_chain", "lag_flap");
}

#[test]
fn flap_flap_as_a_chain_in_absolute_angles_equals_flap_flap() {
    equivalent("flap_flap_chain", "flap_flap");
}

// ---------------------------------------------------------------------------
// 2. The chain convention by hand, and Lagrange by automatic differentiation

#[derive(Debug, Clone, Copy)]
struct Link {
    lag: bool,
    r: f64,
    l: f64,
    m: f64,
    k: f64,
    c: f64,
    offset: f64,
    sweep: f64,
}

#[derive(Debug, Clone)]
struct Chain {
    a: f64,
    hub_mass: f64,
    omega: f64,
    g: f64,
    absolute: bool,
    links: Vec<Link>,
}

/// The link data of each shipped chain, from the model's parameter values.
fn chain_of(name: &str, m: &dyn Model) -> Chain {
    let p = |s: &str| m.param(s).unwrap();
    let link = |lag, r, l, mass, k, c| Link { lag, r, l, m: mass, k, c, offset: 0.0, sweep: 0.0 };
    match name {
        "lag_flap_chain" | "flap_flap_chain" => {
            let first_lag = name == "lag_flap_chain";
            let l1 = Link { offset: p("zeta_0"), ..link(first_lag, p("b"), p("B"), p("M_seg1"), p("kz"), p("cz")) };
            let l2 = Link { offset: p("beta_0"), sweep: p("gamma"), ..link(false, p("c"), 0.0, p("M_seg2"), p("kb"), p("cb")) };
            Chain { a: p("a"), hub_mass: p("M_hub"), omega: p("Omega"), g: p("g"), absolute: !first_lag, links: vec![l1, l2] }
        }
        "flap_chain_3" => {
            let c = p("c_joint");
            let links = vec![
                link(false, p("l1") / 2.0, p("l1"), p("m1"), p("k1"), c),
                link(false, p("l2") / 2.0, p("l2"), p("m2"), p("k2"), c),
                Link { sweep: p("gamma"), ..link(false, p("l3") / 2.0, 0.0, p("m3"), p("k3"), c) },
            ];
            Chain { a: p("a"), hub_mass: p("M_hub"), omega: p("Omega"), g: p("g"), absolute: false, links }
        }
        "lag_flap_flap" => {
            let links = vec![
                link(true, p("b"), p("B"), p("M_seg1"), p("kz"), p("cz")),
                link(false, p("c1"), p("C1"), p("M_seg2"), p("kb"), p("cb")),
                Link { sweep: p("gamma"), ..link(false, p("c2"), 0.0, p("M_seg3"), p("kb2"), p("cb")) },
            ];
            Chain { a: p("a"), hub_mass: p("M_hub"), omega: p("Omega"), g: p("g"), absolute: false, links }
        }
        other => panic!("no link data for `{other}` (the blades written by `blade chain` are trees: tests/models/interpreted.rs and tree_check.rs check them)"),
    }
}

type M3<S> = [[S; 3]; 3];

fn rz<S: DualNum<f64> + Copy>(a: S) -> M3<S> {
    let (s, c, o, z) = (a.sin(), a.cos(), S::one(), S::zero());
    [[c, -s, z], [s, c, z], [z, z, o]]
}

fn rx<S: DualNum<f64> + Copy>(a: S) -> M3<S> {
    let (s, c, o, z) = (a.sin(), a.cos(), S::one(), S::zero());
    [[o, z, z], [z, c, -s], [z, s, c]]
}

fn mat_mul<S: DualNum<f64> + Copy>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    let mut out = [[S::zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                out[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    out
}

/// `R u0` with `u0 = (0, -1, 0)`.
fn direction<S: DualNum<f64> + Copy>(r: &M3<S>) -> [S; 3] {
    [-r[0][1], -r[1][1], -r[2][1]]
}

/// Positions of the point masses (hub first) at time `t` and angles `q`.
fn positions<S: DualNum<f64> + Copy>(ch: &Chain, t: S, q: &[S]) -> Vec<(f64, [S; 3])> {
    let r0 = rz(t * ch.omega);
    let mut hinge = direction(&r0).map(|x| x * ch.a);
    let mut out = vec![(ch.hub_mass, hinge)];
    let mut r = r0;
    let (mut azimuth, mut elevation) = (t * ch.omega, S::zero());
    for (i, l) in ch.links.iter().enumerate() {
        let angle = q[i] + l.offset;
        let d = if ch.absolute {
            azimuth -= S::from(l.sweep);
            if l.lag {
                azimuth += angle;
            } else {
                elevation = angle;
            }
            direction(&mat_mul(&rz(azimuth), &rx(-elevation)))
        } else {
            let h = if l.lag { rz(angle) } else { rx(-angle) };
            r = mat_mul(&mat_mul(&r, &rz(S::from(-l.sweep))), &h);
            direction(&r)
        };
        out.push((l.m, [0, 1, 2].map(|k| hinge[k] + d[k] * l.r)));
        hinge = [0, 1, 2].map(|k| hinge[k] + d[k] * l.l);
    }
    out
}

/// `L = T - V` at `x = (t, q, q')`; velocities by a dual number along `(t + e, q + q' e)`.
fn lagrangian<S: DualNum<f64> + Copy>(ch: &Chain, x: &[S]) -> (S, S) {
    let n = ch.links.len();
    let t = num_dual::Dual::new(x[0], S::one());
    let q: Vec<_> = (0..n).map(|i| num_dual::Dual::new(x[1 + i], x[1 + n + i])).collect();
    let pos = positions(ch, t, &q);
    let mut kin = S::zero();
    let mut pot = S::zero();
    for (m, p) in pos {
        kin += (p[0].eps * p[0].eps + p[1].eps * p[1].eps + p[2].eps * p[2].eps) * (0.5 * m);
        pot += p[2].re * (m * ch.g);
    }
    for (i, l) in ch.links.iter().enumerate() {
        pot += x[1 + i] * x[1 + i] * (0.5 * l.k);
    }
    (kin, pot)
}

/// `(M, F, T, V, h)` by AD at `x = (t, q, q')` (`D = 2N + 1`) over a generic scalar.
fn lagrange<S: DualNum<f64> + Copy, const D: usize>(ch: &Chain, x: &SVector<S, D>) -> (DMatrix<S>, DVector<S>, [S; 3]) {
    let n = ch.links.len();
    assert_eq!(D, 2 * n + 1);
    let (l, g, h) = hessian(
        |x: SVector<Dual2Vec<S, f64, nalgebra::Const<D>>, D>| {
            let (k, v) = lagrangian(ch, x.as_slice());
            k - v
        },
        *x,
    );
    let qd = |i: usize| x[1 + n + i];
    let m = DMatrix::from_fn(n, n, |i, j| h[(1 + n + i, 1 + n + j)]);
    let f = DVector::from_fn(n, |i, _| {
        let mut fi = g[1 + i] - h[(1 + n + i, 0)] - qd(i) * ch.links[i].c;
        for j in 0..n {
            fi -= h[(1 + n + i, 1 + j)] * qd(j);
        }
        fi
    });
    let (kin, pot) = lagrangian(ch, x.as_slice());
    let mut jacobi = -l;
    for i in 0..n {
        jacobi += qd(i) * g[1 + n + i];
    }
    (m, f, [kin, pot, jacobi])
}

/// Compares a chain model with the AD reference; `D = 2N + 1`, `Z = 2N`.
fn ad_check<const D: usize, const Z: usize>(name: &str, cases: usize, with_jacobians: bool) {
    let mut rng = Rng(0xc4a1_0001 ^ name.len() as u64);
    let mut model = find(name).unwrap();
    let n = model.info().dof();
    assert_eq!((D, Z), (2 * n + 1, 2 * n));
    let mut worst = [0.0f64; 5];
    for _ in 0..cases {
        randomise(model.as_mut(), &mut rng);
        let ch = chain_of(name, model.as_ref());
        let (t, q, qd) = state(n, &mut rng);
        let got = evaluate(model.as_ref(), t, &q, &qd);
        let x = SVector::<f64, D>::from_iterator(std::iter::once(t).chain(q.iter().copied()).chain(qd.iter().copied()));
        let (m, f, e) = lagrange(&ch, &x);
        let mut reference: Vec<(usize, Vec<f64>)> = vec![(0, m.as_slice().to_vec()), (1, f.as_slice().to_vec()), (4, e.to_vec())];
        if with_jacobians {
            let z = SVector::<f64, Z>::from_iterator(q.iter().copied().chain(qd.iter().copied()));
            let (_, j) = jacobian(
                |z: SVector<DualVec<f64, f64, nalgebra::Const<Z>>, Z>| {
                    let x = SVector::<DualVec<f64, f64, nalgebra::Const<Z>>, D>::from_iterator(std::iter::once(DualVec::from(t)).chain(z.iter().copied()));
                    let f = lagrange(&ch, &x).1;
                    SVector::<DualVec<f64, f64, nalgebra::Const<Z>>, Z>::from_fn(|i, _| if i < n { f[i] } else { DualVec::from(0.0) })
                },
                z,
            );
            let rows = |c0: usize| -> Vec<f64> { (c0..c0 + n).flat_map(|c| (0..n).map(move |r| (r, c))).map(|(r, c)| j[(r, c)]).collect() };
            reference.push((2, rows(0)));
            reference.push((3, rows(n)));
        }
        for (k, r) in reference {
            let err = rel_err(&got[k], &r);
            worst[k] = worst[k].max(err);
            assert!(err < TOL, "{name}: {} differs from the AD reference by {err:e} at t={t}, q={q:?}, q'={qd:?}", WHAT[k]);
        }
    }
    println!("{name}: worst relative errors vs AD (M, F, dF/dq, dF/dq', energies) {worst:?}");
}

#[test]
fn lag_flap_chain_matches_an_independent_derivation() {
    ad_check::<5, 4>("lag_flap_chain", 100, true);
}

#[test]
fn flap_flap_chain_matches_an_independent_derivation() {
    ad_check::<5, 4>("flap_flap_chain", 100, true);
}

#[test]
fn flap_chain_3_matches_an_independent_derivation() {
    ad_check::<7, 6>("flap_chain_3", 100, true);
}

#[test]
fn lag_flap_flap_matches_an_independent_derivation() {
    ad_check::<7, 6>("lag_flap_flap", 100, true);
}

