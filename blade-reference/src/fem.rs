//! Finite elements of the rod: assembly of the energies and their derivatives, Newton's
//! method for the equilibrium, the linearisation and the modes.

use nalgebra::{Complex, DMatrix, DVector, SMatrix, U1};
use num_dual::{Derivative, Dual2Vec};

use crate::geometry::{gauss, Geometry};
use crate::rotation::{exp, tangent};
use crate::{Blade, HingeAxis, Mesh, RefError, TipLoad};

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

/// Slots of an element's local vector before its nodes: the (up to three) hinge angles.
const HINGE_SLOTS: usize = 3;

/// A mode of the linearised rod.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Natural frequency (rad/s).
    pub frequency: f64,
    /// Amplitudes of the hinge angles (rad), root to tip.
    pub hinges: Vec<Complex<f64>>,
    /// Per node of the elastic part (root first): displacement of the elastic axis (m) and
    /// rotation vector (rad), rotating frame, relative to the cuff's frame.
    pub displacement: Vec<[Complex<f64>; 3]>,
    /// Per node: rotation vector.
    pub rotation: Vec<[Complex<f64>; 3]>,
}

/// The result of [`crate::analyse`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Undamped natural frequencies (rad/s), ascending.
    pub frequencies: Vec<f64>,
    /// The modes (when the eigenproblem is symmetric definite; empty otherwise).
    pub modes: Vec<Mode>,
    /// Nodes of the elastic part: arc length (m).
    pub stations: Vec<f64>,
    /// Per node: the untwisted axis frame `A(s)` (for the flap, lag and torsion directions).
    pub frames: Vec<M3>,
    /// Tip displacement at the equilibrium (m), rotating frame.
    pub tip_displacement: V3,
    /// Hinge angles at the equilibrium (rad).
    pub hinge_angles: Vec<f64>,
    /// Number of degrees of freedom.
    pub dofs: usize,
}

/// The tip's static state under a load.
#[derive(Debug, Clone)]
pub struct TipState {
    /// Tip displacement (m).
    pub displacement: V3,
    /// Tip rotation vector (rad).
    pub rotation: V3,
    /// `d(tip displacement, tip rotation)/d(force, moment)` at the equilibrium: the tangent
    /// compliance, 6 x 6.
    pub compliance: [[f64; 6]; 6],
}

struct HingeData {
    point: V3,
    axis: V3,
    spring: f64,
}

/// The discretised rod.
struct Rod {
    geo: Geometry,
    order: usize,
    /// Node stations of the elastic part.
    nodes: Vec<f64>,
    /// The elastic part's elements: first node index (nodes `first ..= first + order`).
    elements: Vec<usize>,
    hinges: Vec<HingeData>,
    /// The cuff's pieces `[a, b]` (inboard of the last hinge) and how many hinges act there.
    cuff: Vec<(f64, f64, usize)>,
    omega: f64,
    dof: usize,
}

impl Rod {
    fn new(blade: &Blade, mesh: Mesh) -> Result<Rod, RefError> {
        if !(1..=3).contains(&mesh.order) || mesh.elements == 0 {
            return Err(RefError::Blade("the mesh needs at least one element of order 1 to 3".into()));
        }
        if blade.hinges.len() > HINGE_SLOTS || blade.hinges.windows(2).any(|w| w[1].at < w[0].at) {
            return Err(RefError::Blade("at most three hinges, in increasing stations".into()));
        }
        let geo = Geometry::new(blade)?;
        let start = blade.hinges.last().map_or(0.0, |h| h.at);
        // Element boundaries at the kinks; elements shared by length.
        let mut cuts: Vec<f64> = vec![start];
        cuts.extend(blade.kinks.iter().map(|k| k.at).filter(|&s| s > start + 1e-12 && s < blade.length - 1e-12));
        cuts.push(blade.length);
        cuts.sort_by(f64::total_cmp);
        let span = blade.length - start;
        let pieces = cuts.len() - 1;
        if mesh.elements < pieces {
            return Err(RefError::Blade(format!("{pieces} pieces between kinks need at least as many elements")));
        }
        let mut nodes = vec![start];
        let mut elements = Vec::new();
        let mut left = mesh.elements;
        for (k, w) in cuts.windows(2).enumerate() {
            let share = if k == pieces - 1 { left } else { (((w[1] - w[0]) / span * mesh.elements as f64).round() as usize).clamp(1, left - (pieces - 1 - k)) };
            left -= share;
            for e in 0..share {
                elements.push(nodes.len() - 1);
                for i in 1..=mesh.order {
                    let f = (e as f64 + i as f64 / mesh.order as f64) / share as f64;
                    nodes.push(w[0] + f * (w[1] - w[0]));
                }
            }
        }
        let hinges = blade
            .hinges
            .iter()
            .map(|h| {
                let (point, a) = geo.hinge_frame(h.at);
                let local = match h.axis {
                    HingeAxis::Lag => [0.0, 0.0, 1.0],
                    HingeAxis::Flap => [-1.0, 0.0, 0.0],
                    HingeAxis::Pitch => [0.0, -1.0, 0.0],
                };
                HingeData { point, axis: mat_vec(&a, local), spring: h.spring }
            })
            .collect();
        let mut cuff = Vec::new();
        let mut stops: Vec<f64> = blade.hinges.iter().map(|h| h.at).chain(blade.kinks.iter().map(|k| k.at)).chain(blade.stations.iter().map(|s| s.s)).filter(|&s| s > 0.0 && s < start).collect();
        stops.push(0.0);
        stops.push(start);
        stops.sort_by(f64::total_cmp);
        stops.dedup();
        for w in stops.windows(2) {
            let acting = blade.hinges.iter().filter(|h| h.at <= w[0]).count();
            if w[1] > w[0] {
                cuff.push((w[0], w[1], acting));
            }
        }
        let dof = blade.hinges.len() + 6 * (nodes.len() - 1);
        Ok(Rod { geo, order: mesh.order, nodes, elements, hinges, cuff, omega: blade.rotor_speed, dof })
    }

    /// Global index of local slot `k` of an element starting at node `first` (`None`: unused
    /// hinge slot or the clamped root node).
    fn global(&self, first: usize, k: usize) -> Option<usize> {
        let nh = self.hinges.len();
        if k < HINGE_SLOTS {
            return (k < nh).then_some(k);
        }
        let node = first + (k - HINGE_SLOTS) / 6;
        (node > 0).then(|| nh + 6 * (node - 1) + (k - HINGE_SLOTS) % 6)
    }
}

fn mat_vec(a: &M3, v: V3) -> V3 {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// Lagrange shape functions of `order` on equally spaced nodes of `[0, 1]`, and their
/// derivatives, at `x`.
fn shape(order: usize, x: f64) -> (Vec<f64>, Vec<f64>) {
    let xs: Vec<f64> = (0..=order).map(|i| i as f64 / order as f64).collect();
    let mut n = vec![0.0; order + 1];
    let mut d = vec![0.0; order + 1];
    for a in 0..=order {
        let mut v = 1.0;
        for (b, xb) in xs.iter().enumerate() {
            if b != a {
                v *= (x - xb) / (xs[a] - xb);
            }
        }
        n[a] = v;
        let mut s = 0.0;
        for (c, xc) in xs.iter().enumerate() {
            if c == a {
                continue;
            }
            let mut p = 1.0 / (xs[a] - xc);
            for (b, xb) in xs.iter().enumerate() {
                if b != a && b != c {
                    p *= (x - xb) / (xs[a] - xb);
                }
            }
            s += p;
        }
        d[a] = s;
    }
    (n, d)
}

/// The energies' derivatives at one state: potential `V = U - T0 - W`, its gradient and
/// Hessian, the mass and gyroscopic matrices.
struct Assembled {
    energy: f64,
    gradient: DVector<f64>,
    stiffness: DMatrix<f64>,
    mass: DMatrix<f64>,
    gyro: DMatrix<f64>,
}

type D2<const N: usize> = Dual2Vec<f64, f64, nalgebra::Const<N>>;

fn var<const N: usize>(v: f64, k: usize) -> D2<N> {
    let mut g = SMatrix::<f64, 1, N>::zeros();
    g[k] = 1.0;
    Dual2Vec::new(v, Derivative::some(g), Derivative::none())
}

fn cst<const N: usize>(v: f64) -> D2<N> {
    Dual2Vec::from_re(v)
}

fn grad<const N: usize>(x: &D2<N>) -> SMatrix<f64, 1, N> {
    x.v1.unwrap_generic(U1, nalgebra::Const::<N>)
}

fn hess<const N: usize>(x: &D2<N>) -> SMatrix<f64, N, N> {
    x.v2.unwrap_generic(nalgebra::Const::<N>, nalgebra::Const::<N>)
}

fn mm<S: num_dual::DualNum<f64> + Copy>(a: &[[S; 3]; 3], b: &[[S; 3]; 3]) -> [[S; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

fn mv<S: num_dual::DualNum<f64> + Copy>(a: &[[S; 3]; 3], v: &[S; 3]) -> [S; 3] {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

fn tv<S: num_dual::DualNum<f64> + Copy>(a: &[[S; 3]; 3], v: &[S; 3]) -> [S; 3] {
    std::array::from_fn(|i| a[0][i] * v[0] + a[1][i] * v[1] + a[2][i] * v[2])
}

fn lift<const N: usize>(m: &M3) -> [[D2<N>; 3]; 3] {
    m.map(|r| r.map(cst))
}

/// `G(y) = h_1 + R_1 (h_2 - h_1 + R_2 (... - h_m + R_m (y - h_m)))` and `R_G = R_1 ... R_m`
/// over the first `acting` hinges.
fn hinge_map<const N: usize>(rod: &Rod, z: &[D2<N>; N], acting: usize, y: [D2<N>; 3]) -> ([D2<N>; 3], [[D2<N>; 3]; 3]) {
    let mut y = y;
    let mut r: [[D2<N>; 3]; 3] = lift(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    for k in (0..acting).rev() {
        let h = &rod.hinges[k];
        let rk = rotation_about(h.axis, z[k]);
        let rel: [D2<N>; 3] = std::array::from_fn(|i| y[i] - h.point[i]);
        let turned = mv(&rk, &rel);
        y = std::array::from_fn(|i| turned[i] + h.point[i]);
        r = mm(&rk, &r);
    }
    (y, r)
}

fn rotation_about<const N: usize>(a: V3, p: D2<N>) -> [[D2<N>; 3]; 3] {
    let t: [D2<N>; 3] = std::array::from_fn(|i| p * a[i]);
    exp(&t)
}

/// One integration point's contribution to the assembled quantities, over the local slots.
struct Local<const N: usize> {
    energy: f64,
    gradient: SMatrix<f64, 1, N>,
    hessian: SMatrix<f64, N, N>,
    mass: SMatrix<f64, N, N>,
    gyro: SMatrix<f64, N, N>,
}

impl<const N: usize> Local<N> {
    fn zero() -> Self {
        Local { energy: 0.0, gradient: SMatrix::zeros(), hessian: SMatrix::zeros(), mass: SMatrix::zeros(), gyro: SMatrix::zeros() }
    }
}

/// Inertial terms at a point with centre of mass `x`, section rotation `r` and section data:
/// `-T0` into the energy, and `M`, `G` from the kinematic gradients.
fn inertial<const N: usize>(out: &mut Local<N>, w: f64, omega: f64, x: &[D2<N>; 3], r: &[[D2<N>; 3]; 3], mass: f64, inertia: V3) {
    // -T0 = -(1/2 m |W z x x|^2 + 1/2 W^2 zeta^T J zeta), zeta = R^T z.
    let zeta: [D2<N>; 3] = [r[2][0], r[2][1], r[2][2]];
    let t0 = (x[0] * x[0] + x[1] * x[1]) * (0.5 * mass * omega * omega) + (zeta[0] * zeta[0] * inertia[0] + zeta[1] * zeta[1] * inertia[1] + zeta[2] * zeta[2] * inertia[2]) * (0.5 * omega * omega);
    let v = -t0 * w;
    out.energy += v.re;
    out.gradient += grad(&v);
    out.hessian += hess(&v);
    // Kinematic gradients: x_i and the body-frame w_i = axial(R^T R_i).
    let xg: [SMatrix<f64, 1, N>; 3] = std::array::from_fn(|k| grad(&x[k]));
    let rv: M3 = r.map(|row| row.map(|e| e.re));
    let rg: [[SMatrix<f64, 1, N>; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| grad(&r[i][j])));
    let mut wi = [[0.0; 3]; N];
    for (k, wk) in wi.iter_mut().enumerate() {
        // (R^T R_k)[a][b] = sum_i R[i][a] R_k[i][b]
        let m = |a: usize, b: usize| (0..3).map(|i| rv[i][a] * rg[i][b][k]).sum::<f64>();
        *wk = [0.5 * (m(2, 1) - m(1, 2)), 0.5 * (m(0, 2) - m(2, 0)), 0.5 * (m(1, 0) - m(0, 1))];
    }
    let zv: V3 = [rv[2][0], rv[2][1], rv[2][2]];
    let cross = |a: V3, b: V3| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let jw = |v: V3| [inertia[0] * v[0], inertia[1] * v[1], inertia[2] * v[2]];
    let dot = |a: V3, b: V3| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for i in 0..N {
        let xi = [xg[0][i], xg[1][i], xg[2][i]];
        for j in 0..N {
            let xj = [xg[0][j], xg[1][j], xg[2][j]];
            out.mass[(i, j)] += w * (mass * dot(xi, xj) + dot(wi[i], jw(wi[j])));
            let coriolis = 2.0 * omega * mass * dot(xi, cross([0.0, 0.0, 1.0], xj));
            let spin = omega * (dot(cross(zv, wi[j]), jw(wi[i])) - dot(cross(zv, wi[i]), jw(wi[j])) + dot(zv, jw(cross(wi[i], wi[j]))));
            out.gyro[(i, j)] += w * (coriolis + spin);
        }
    }
}

fn point_elastic<const N: usize>(rod: &Rod, first: usize, ql: &[f64; N], s: f64, w: f64, out: &mut Local<N>) {
    let geo = &rod.geo;
    let (n, d) = shape(rod.order, (s - rod.nodes[first]) / (rod.nodes[first + rod.order] - rod.nodes[first]));
    let h = rod.nodes[first + rod.order] - rod.nodes[first];
    let z: [D2<N>; N] = std::array::from_fn(|k| var(ql[k], k));
    let mut du = [cst::<N>(0.0); 3];
    let mut th = du;
    let mut dth = du;
    for a in 0..=rod.order {
        for k in 0..3 {
            du[k] += z[HINGE_SLOTS + 6 * a + k] * (d[a] / h);
            th[k] += z[HINGE_SLOTS + 6 * a + 3 + k] * n[a];
            dth[k] += z[HINGE_SLOTS + 6 * a + 3 + k] * (d[a] / h);
        }
    }
    let s0 = lift::<N>(&geo.section_frame(s));
    let (_, r0d) = geo.elastic_axis(s);
    let sec = geo.section(s);
    let e = exp(&th);
    let tt = tangent(&th);
    // Gamma = S0^T E^T (r0' + u') - S0^T r0'; kappa = S0^T T^T theta'.
    let tangent_now: [D2<N>; 3] = std::array::from_fn(|k| du[k] + r0d[k]);
    let gamma_full = tv(&s0, &tv(&e, &tangent_now));
    let r0dd: [D2<N>; 3] = r0d.map(cst);
    let gamma_ref = tv(&s0, &r0dd);
    let kappa = tv(&s0, &tv(&tt, &dth));
    let mut energy = cst::<N>(0.0);
    for k in 0..3 {
        let g = gamma_full[k] - gamma_ref[k];
        energy += g * g * (0.5 * sec.extension[k]) + kappa[k] * kappa[k] * (0.5 * sec.bending[k]);
    }
    let v = energy * w;
    out.energy += v.re;
    out.gradient += grad(&v);
    out.hessian += hess(&v);
}

fn point_inertial<const N: usize>(rod: &Rod, first: usize, ql: &[f64; N], s: f64, w: f64, out: &mut Local<N>) {
    let geo = &rod.geo;
    let (n, _) = shape(rod.order, (s - rod.nodes[first]) / (rod.nodes[first + rod.order] - rod.nodes[first]));
    let z: [D2<N>; N] = std::array::from_fn(|k| var(ql[k], k));
    let mut u = [cst::<N>(0.0); 3];
    let mut th = u;
    for a in 0..=rod.order {
        for k in 0..3 {
            u[k] += z[HINGE_SLOTS + 6 * a + k] * n[a];
            th[k] += z[HINGE_SLOTS + 6 * a + 3 + k] * n[a];
        }
    }
    let s0 = lift::<N>(&geo.section_frame(s));
    let (r0, _) = geo.elastic_axis(s);
    let sec = geo.section(s);
    let e = exp(&th);
    let es0 = mm(&e, &s0);
    let off: [D2<N>; 3] = sec.offset.map(cst);
    let turned = mv(&es0, &off);
    let y: [D2<N>; 3] = std::array::from_fn(|k| u[k] + turned[k] + r0[k]);
    let (x, rg) = hinge_map(rod, &z, rod.hinges.len(), y);
    let r = mm(&rg, &es0);
    inertial(out, w, rod.omega, &x, &r, sec.mass, sec.inertia);
}

fn point_cuff<const N: usize>(rod: &Rod, ql: &[f64; N], s: f64, w: f64, acting: usize, out: &mut Local<N>) {
    let geo = &rod.geo;
    let z: [D2<N>; N] = std::array::from_fn(|k| var(ql[k], k));
    let s0 = lift::<N>(&geo.section_frame(s));
    let (r0, _) = geo.elastic_axis(s);
    let sec = geo.section(s);
    let off: [D2<N>; 3] = sec.offset.map(cst);
    let turned = mv(&s0, &off);
    let y: [D2<N>; 3] = std::array::from_fn(|k| turned[k] + r0[k]);
    let (x, rg) = hinge_map(rod, &z, acting, y);
    let r = mm(&rg, &s0);
    inertial(out, w, rod.omega, &x, &r, sec.mass, sec.inertia);
}

/// The tip load's work `W = F . (x_tip - x_tip at rest) + M . theta_tip`, entered as `-W`.
fn point_tip<const N: usize>(rod: &Rod, first: usize, ql: &[f64; N], load: &TipLoad, out: &mut Local<N>) {
    let z: [D2<N>; N] = std::array::from_fn(|k| var(ql[k], k));
    let last = HINGE_SLOTS + 6 * rod.order;
    let (r0, _) = rod.geo.elastic_axis(rod.nodes[first + rod.order]);
    let y: [D2<N>; 3] = std::array::from_fn(|k| z[last + k] + r0[k]);
    let (x, _) = hinge_map(rod, &z, rod.hinges.len(), y);
    let mut work = cst::<N>(0.0);
    for k in 0..3 {
        work += (x[k] - r0[k]) * load.force[k] + z[last + 3 + k] * load.moment[k];
    }
    let v = -work;
    out.energy += v.re;
    out.gradient += grad(&v);
    out.hessian += hess(&v);
}

fn scatter<const N: usize>(rod: &Rod, first: usize, l: &Local<N>, out: &mut Assembled) {
    out.energy += l.energy;
    for a in 0..N {
        let Some(ga) = rod.global(first, a) else { continue };
        out.gradient[ga] += l.gradient[a];
        for b in 0..N {
            let Some(gb) = rod.global(first, b) else { continue };
            out.stiffness[(ga, gb)] += l.hessian[(a, b)];
            out.mass[(ga, gb)] += l.mass[(a, b)];
            out.gyro[(ga, gb)] += l.gyro[(a, b)];
        }
    }
}

fn local_values<const N: usize>(rod: &Rod, first: usize, q: &DVector<f64>) -> [f64; N] {
    std::array::from_fn(|k| rod.global(first, k).map_or(0.0, |g| q[g]))
}

fn assemble_n<const N: usize>(rod: &Rod, q: &DVector<f64>, load: &TipLoad) -> Assembled {
    let n = rod.dof;
    let mut out = Assembled { energy: 0.0, gradient: DVector::zeros(n), stiffness: DMatrix::zeros(n, n), mass: DMatrix::zeros(n, n), gyro: DMatrix::zeros(n, n) };
    let strain = gauss(rod.order);
    let inert = gauss(rod.order + 2);
    for &first in &rod.elements {
        let ql: [f64; N] = local_values(rod, first, q);
        let (a, b) = (rod.nodes[first], rod.nodes[first + rod.order]);
        let mut l = Local::<N>::zero();
        for &(x, w) in &strain {
            point_elastic(rod, first, &ql, a + (b - a) * (x + 1.0) / 2.0, w * (b - a) / 2.0, &mut l);
        }
        for &(x, w) in &inert {
            point_inertial(rod, first, &ql, a + (b - a) * (x + 1.0) / 2.0, w * (b - a) / 2.0, &mut l);
        }
        scatter(rod, first, &l, &mut out);
    }
    // The cuff (rigid, moved by the hinges acting on it) and the hinge springs.
    if !rod.hinges.is_empty() {
        let ql: [f64; N] = local_values(rod, 0, q);
        let mut l = Local::<N>::zero();
        for &(a, b, acting) in &rod.cuff {
            for (x, w) in gauss(6) {
                point_cuff(rod, &ql, a + (b - a) * (x + 1.0) / 2.0, w * (b - a) / 2.0, acting, &mut l);
            }
        }
        for (k, h) in rod.hinges.iter().enumerate() {
            l.energy += 0.5 * h.spring * ql[k] * ql[k];
            l.gradient[k] += h.spring * ql[k];
            l.hessian[(k, k)] += h.spring;
        }
        // Only the hinge slots: the root node's are the clamped ones (global None).
        scatter(rod, 0, &l, &mut out);
    }
    if load.force.iter().chain(&load.moment).any(|&v| v != 0.0) {
        let first = *rod.elements.last().expect("one element");
        let ql: [f64; N] = local_values(rod, first, q);
        let mut l = Local::<N>::zero();
        point_tip(rod, first, &ql, load, &mut l);
        scatter(rod, first, &l, &mut out);
    }
    out
}

fn assemble(rod: &Rod, q: &DVector<f64>, load: &TipLoad) -> Assembled {
    match rod.order {
        1 => assemble_n::<15>(rod, q, load),
        2 => assemble_n::<21>(rod, q, load),
        _ => assemble_n::<27>(rod, q, load),
    }
}

/// Newton's method on `grad V = 0`, with the load (rotor speed squared and tip load) raised in
/// steps when a full step does not converge.
fn equilibrium(rod: &mut Rod, load: &TipLoad) -> Result<(DVector<f64>, Assembled), RefError> {
    let full_omega = rod.omega;
    let mut q = DVector::zeros(rod.dof);
    let mut factor: f64 = 0.0;
    let mut step: f64 = 1.0;
    while factor < 1.0 {
        let target = (factor + step).min(1.0);
        rod.omega = full_omega * target.sqrt();
        let scaled = TipLoad { force: load.force.map(|f| f * target), moment: load.moment.map(|m| m * target) };
        match newton(rod, q.clone(), &scaled) {
            Ok(x) => {
                q = x;
                factor = target;
                step = (step * 2.0).min(1.0);
            }
            Err(e) => {
                step /= 4.0;
                if step < 1e-4 {
                    rod.omega = full_omega;
                    return Err(e);
                }
            }
        }
    }
    rod.omega = full_omega;
    let a = assemble(rod, &q, load);
    Ok((q, a))
}

fn newton(rod: &Rod, mut q: DVector<f64>, load: &TipLoad) -> Result<DVector<f64>, RefError> {
    let length = rod.geo.blade().length;
    let nh = rod.hinges.len();
    for _ in 0..60 {
        let a = assemble(rod, &q, load);
        if a.gradient.iter().all(|&g| g == 0.0) {
            return Ok(q);
        }
        let dq = match a.stiffness.clone().cholesky() {
            Some(chol) => chol.solve(&(-&a.gradient)),
            None => a.stiffness.clone().lu().solve(&(-&a.gradient)).ok_or_else(|| RefError::Equilibrium("the tangent stiffness is singular (an unconstrained motion)".into()))?,
        };
        // A step of more than 0.2 rad, or 0.2 of the length, is cut back (large deflections).
        let biggest = dq.iter().enumerate().fold(0.0f64, |m, (i, v)| {
            let displacement = i >= nh && (i - nh) % 6 < 3;
            m.max(if displacement { v.abs() / length } else { v.abs() })
        });
        let damp = if biggest > 0.2 { 0.2 / biggest } else { 1.0 };
        q += &dq * damp;
        if damp == 1.0 && biggest <= 1e-13 {
            return Ok(q);
        }
    }
    Err(RefError::Equilibrium("Newton's method did not converge in 60 iterations".into()))
}

pub(crate) fn analyse(blade: &Blade, mesh: Mesh, load: TipLoad) -> Result<Analysis, RefError> {
    let mut rod = Rod::new(blade, mesh)?;
    let (q, a) = equilibrium(&mut rod, &load)?;
    let (frequencies, vectors) = crate::eigen::modes(&a.mass, &a.gyro, &a.stiffness, rod.omega)?;
    let nh = rod.hinges.len();
    let nodes = rod.nodes.len();
    let modes = vectors
        .into_iter()
        .zip(&frequencies)
        .map(|(v, &frequency)| {
            let at = |node: usize, k: usize| if node == 0 { Complex::new(0.0, 0.0) } else { v[nh + 6 * (node - 1) + k] };
            Mode {
                frequency,
                hinges: (0..nh).map(|k| v[k]).collect(),
                displacement: (0..nodes).map(|i| [at(i, 0), at(i, 1), at(i, 2)]).collect(),
                rotation: (0..nodes).map(|i| [at(i, 3), at(i, 4), at(i, 5)]).collect(),
            }
        })
        .collect();
    let last = rod.dof - 6;
    Ok(Analysis {
        frequencies,
        modes,
        stations: rod.nodes.clone(),
        frames: rod.nodes.iter().map(|&s| rod.geo.axis_frame(s)).collect(),
        tip_displacement: [q[last], q[last + 1], q[last + 2]],
        hinge_angles: (0..nh).map(|k| q[k]).collect(),
        dofs: rod.dof,
    })
}

pub(crate) fn static_tip(blade: &Blade, mesh: Mesh, load: TipLoad) -> Result<TipState, RefError> {
    let mut rod = Rod::new(blade, mesh)?;
    let (q, a) = equilibrium(&mut rod, &load)?;
    let last = rod.dof - 6;
    let chol = a.stiffness.clone().cholesky().ok_or_else(|| RefError::Equilibrium("singular tangent stiffness".into()))?;
    let mut compliance = [[0.0; 6]; 6];
    for j in 0..6 {
        let mut e = DVector::zeros(rod.dof);
        e[last + j] = 1.0;
        let c = chol.solve(&e);
        for (i, row) in compliance.iter_mut().enumerate() {
            row[j] = c[last + i];
        }
    }
    Ok(TipState { displacement: [q[last], q[last + 1], q[last + 2]], rotation: [q[last + 3], q[last + 4], q[last + 5]], compliance })
}
