//! The recursive derivation's algorithm: kinematics down the tree, composite
//! inertias and Newton-Euler forces up it, as shared intermediates
//! ([`crate::graph`]). CAS-free: its inputs are the per-joint quantities the
//! computer algebra formed ([`Local`], from [`crate::recursive`]).
//!
//! # Conventions
//!
//! Every vector is expressed in the frame of the root joint's child (the
//! *reference frame*; for a rotor, the hub) and measured from the inertial
//! origin. A spatial velocity is `V = (w, v)`: the angular velocity and the
//! velocity of the body-fixed point at the origin; a joint's motion subspace is
//! `S = (s, o x s)` for a revolute joint of world axis `s` through the point `o`,
//! and `S = (0, s)` for a prismatic one. Spatial forces are `(n, f)`: the moment
//! about the origin and the force. With `m` the mass, `h = m c` the first moment
//! and `J_O` the rotational inertia about the origin, a body's spatial inertia
//! applied to `V` is `I V = (J_O w + h x v, m v + w x h)`.
//!
//! 1. Down the tree: `R_k = R_p L_k`, `o_k = o_p + R_p p_k`, `s_k = R_p (C a)_k`,
//!    `V_k = V_p + S_k q'_k`, and the velocity-product acceleration with
//!    `q'' = 0`, `A_k = A_p + (V_k x S_k) q'_k + S_k q''_k` (prescribed `q''`
//!    only). Gravity enters as the ground's acceleration `A_0 = (0, -g)`.
//! 2. Up the tree: body forces `f_k = I_k A_k + V_k x* (I_k V_k)`, accumulated
//!    into the joints, `tau_k = S_k . f_k^c`; `F = -tau + springs + dampers`.
//! 3. Composite inertias `I^c_k = I_k + sum over children I^c`, and
//!    `M_ij = S_i . (I^c_i S_j)` for `j` the joint of `i` or one of its
//!    ancestors (zero otherwise): `O(N d)` entries for depth `d`.
//! 4. Energies: `T = sum V^T I V / 2`, `T0` the same with the prescribed rates
//!    only, `V = springs - sum h . g`.
//! 5. Aerodynamic sections (if any) apply a spatial force to their body, computed
//!    from its velocity at each quadrature point ([`aerodynamic_forces`]): it enters
//!    step 2 and the articulated-body algorithm as a negative bias force, so `F`
//!    (and, through the dual-number Jacobians of the emitted code, `dF/dq` and
//!    `dF/dq'`) include the aerodynamic damping and stiffness.
//!
//! These are Lagrange's equations with Rayleigh dissipation; the equivalence is
//! shown in `docs/ARCHITECTURE.md` ("Two derivations").

use blade_schema::aero::Form as AeroForm;
use blade_schema::JointKind;

use crate::graph::{identity, is_zero, num, zero, zero3, Graph, M3, V3};
use crate::ir::{Call, Expr, Leaf};

/// A joint's quantities, formed symbolically, in its parent's frame.
#[derive(Debug, Clone)]
pub struct LocalJoint {
    /// Parent body (`None`: the ground).
    pub parent: Option<usize>,
    /// Kind of joint.
    pub kind: JointKind,
    /// Coordinate driving the joint, if free.
    pub coordinate: Option<usize>,
    /// `L = C Rot(a, angle)`: the child frame's axes in the parent frame (columns).
    pub rotation: M3,
    /// The axis in the parent frame, `C a`.
    pub axis_parent: V3,
    /// The axis in the child frame, `a`.
    pub axis_child: V3,
    /// The child origin in the parent frame.
    pub position: V3,
    /// Rate of the joint's motion (`q'_i`, or the prescribed rate).
    pub rate: Expr,
    /// Whether the motion is prescribed.
    pub prescribed: bool,
    /// Acceleration of a prescribed motion (zero for a free joint).
    pub accel: Expr,
}

/// A body's inertial data in its own frame.
#[derive(Debug, Clone)]
pub struct LocalBody {
    /// Mass.
    pub mass: Expr,
    /// Centre of mass in the body frame.
    pub com: V3,
    /// Inertia tensor about the centre of mass, `[xx, yy, zz, xy, xz, yz]`.
    pub inertia: [Expr; 6],
}

/// A spring on one or more coordinates: its generalised forces and potential energy.
#[derive(Debug, Clone)]
pub struct LocalSpring {
    /// `(coordinate i, -dV/dq_i)` for every coordinate `V` reads.
    pub forces: Vec<(usize, Expr)>,
    /// `V`.
    pub potential: Expr,
}

/// Everything the recursion reads.
#[derive(Debug, Clone)]
pub struct Local {
    /// Number of coordinates.
    pub dof: usize,
    /// Joints, parents first; `joints[k]` carries `bodies[k]`.
    pub joints: Vec<LocalJoint>,
    /// Bodies.
    pub bodies: Vec<LocalBody>,
    /// The names of joint `k` and its body `k`, for the names of the intermediates.
    pub names: Vec<(String, String)>,
    /// The gravitational acceleration in the reference frame, if any.
    pub gravity: Option<V3>,
    /// The reference frame's origin from the inertial origin, in the reference frame.
    pub root_origin: V3,
    /// Springs.
    pub springs: Vec<LocalSpring>,
    /// Dampers: coordinate and the generalised force `-c q'`.
    pub dampers: Vec<(usize, Expr)>,
    /// Aerodynamic sections, if any.
    pub aero: Option<LocalAero>,
}

/// Aerodynamic sections (see `blade_schema::aero` for the convention).
#[derive(Debug, Clone)]
pub struct LocalAero {
    /// The air's velocity in the reference frame (the free stream and the inflow).
    pub air: V3,
    /// The ground's `+z` in the reference frame (the thrust direction).
    pub up: V3,
    /// Density, disc area, blades, climb, forward speed, inflow (parameters only).
    pub state: [Expr; 6],
    /// The section-load formula.
    pub form: AeroForm,
    /// The sections.
    pub sections: Vec<LocalSection>,
    /// Pitt–Peters dynamic inflow, if the induced inflow is carried as states.
    pub pitt_peters: Option<LocalPittPeters>,
}

/// Pitt–Peters inflow (`blade_schema::aero::PittPeters`): the parameter-only values, every one in
/// the recursion's terms.
///
/// The induced inflow (m/s, along `-z_h` of the hub) at a point `p` of the disc is
/// `Omega R (lambda_0 + lambda_c (p - o_h).d/R + lambda_s (p - o_h).s/R)` with `d` the downstream
/// direction (`-heading`) and `s = z x d` in the hub's axes, and `lambda_i = nu_i + nu_i'/c`
/// (`c = INFLOW_GAUGE Omega`). The states' equations, in force units (`S = rho pi R^2 (Omega R)^2`,
/// Peters & HaQuang 1988):
///
/// ```text
/// S (M_i/Omega) lambda_i' + S G_i(lambda) = (T, M_d/R, M_s/R)_i
/// G = diag(V_T, V, V) Lbar^-1 lambda,   Lbar = [[1/2, -k, 0], [k, 4 cos(chi)/(1 + cos(chi)), 0], [0, 0, 4/(1 + cos(chi))]]
/// k = (15 pi/64) tan(chi/2),  V_T = sqrt(mu^2 + lambda_t^2),  V = (mu^2 + lambda_t (lambda_t + lambda_0))/V_T
/// cos(chi) = lambda_t/V_T,  tan(chi/2) = mu/(V_T + lambda_t),  lambda_t = lambda_free + lambda_0
/// ```
///
/// with `T` the sections' force along `z_h` and `M_d`, `M_s` its first moments about the hub
/// along `d` and `s`. As second-order coordinates `nu_i` with the masses `S M_i/(Omega c)` (alone on
/// `M`'s diagonal: the coordinates move no body) the generalised force on `nu_i` is the right-hand
/// side less `S (M_i/Omega) nu_i' + S G_i`.
#[derive(Debug, Clone)]
pub struct LocalPittPeters {
    /// The hub body.
    pub hub: usize,
    /// The coordinates `nu_0`, `nu_c`, `nu_s`.
    pub coordinates: [usize; 3],
    /// Downstream `d` and lateral `s` in the hub's frame (numbers).
    pub axes: [V3; 2],
    /// `Omega R` (m/s).
    pub tip_speed: Expr,
    /// `1/R` (1/m).
    pub inv_radius: Expr,
    /// `S = rho pi R^2 (Omega R)^2` (N).
    pub scale: Expr,
    /// `1/c = 1/(INFLOW_GAUGE Omega)` (s).
    pub inv_rate: Expr,
    /// `S M_i/Omega` (N s).
    pub apparent: [Expr; 3],
    /// The states' masses `S M_i/(Omega c)` (N s^2): the coordinates move no body, so these
    /// are their whole diagonal of `M` (and their kinetic energy `m nu'^2/2` is fictitious).
    pub masses: [Expr; 3],
    /// `mu = forward/(Omega R)`.
    pub mu: Expr,
    /// The free stream's part through the disc, `inflow/(Omega R)`.
    pub free: Expr,
}

/// What the sections give the recursion and the outputs.
struct AeroLoads {
    /// Spatial force on each body with sections.
    forces: Vec<Option<Sv>>,
    /// The sections' total force along the ground's `+z` (N).
    thrust: Expr,
    /// The first moments of the disc loading about the hub, along `d` and `s` (N m).
    moments: [Expr; 2],
    /// Generalised forces on the inflow states.
    inflow_forces: Vec<(usize, Expr)>,
    /// The induced inflow `Omega R lambda_0` (m/s, down), zero without Pitt–Peters.
    induced: Expr,
    /// The chordwise velocity `u_c` of every quadrature point whose load has a kink or a jump
    /// where `u_c` changes sign (`|u_c|`, `sgn(u_c)`: the small-angle form and the section
    /// moment), in section and point order: the model's switching functions.
    switching: Vec<Expr>,
}

/// `EPS^2` as a fraction, `EPS = 1e-10` m/s: the full-angle form's `U = sqrt(u_c^2 + u_n^2 + EPS^2)`
/// is regularised so that a section in still air has zero load and finite derivatives; the
/// relative change of `U` is `EPS^2/(2 U^2)`, below rounding for `U > 1e-2` m/s.
const STILL_AIR_SQUARED: (i128, i128) = (1, 100_000_000_000_000_000_000);

/// One section: its quadrature points and coefficients, in its body's frame.
#[derive(Debug, Clone)]
pub struct LocalSection {
    /// The body.
    pub body: usize,
    /// Unit span axis.
    pub span: V3,
    /// Unit leading-edge direction.
    pub leading: V3,
    /// Unit normal `span x leading`.
    pub normal: V3,
    /// Quadrature points: span position `r` (m) and weight (m).
    pub points: Vec<(Expr, Expr)>,
    /// `rho c a / 2`.
    pub lift: Expr,
    /// `rho c cd / 2`.
    pub drag: Expr,
    /// Section pitch at the body origin (rad), with any cyclic pitch (a function of `t`).
    pub pitch: Expr,
    /// Linear twist (rad/m of span position).
    pub twist: Expr,
    /// Aerodynamic centre ahead of the span axis (m).
    pub ac: Expr,
    /// `rho c^2 c_m / 2`.
    pub moment: Expr,
}

/// The recursion's results: expressions reading the intermediates.
#[derive(Debug, Clone)]
pub struct Outputs {
    /// `Leaf::Tmp(i)` is `intermediates[i]`.
    pub intermediates: Vec<Expr>,
    /// `M`, column-major (for the derivation's own checks and evaluation; the emitted code
    /// assembles `M` from [`Outputs::mass_factors`]).
    pub mass_matrix: Vec<Expr>,
    /// `M` as the composite-inertia algorithm leaves it, by coordinate `i`: the composite
    /// inertia times the motion subspace, `I^c_i S_i = (n, f)`, then `S_i = (s, u)`; with
    /// [`Outputs::mass_parent`], `M_ij = (I^c_i S_i) . S_j` for `j` = `i` or an ancestor's
    /// coordinate, zero otherwise.
    pub mass_factors: Vec<[Expr; 12]>,
    /// By coordinate: the coordinate of the nearest ancestor joint that has one (`None` at a root).
    pub mass_parent: Vec<Option<usize>>,
    /// `F`.
    pub forces: Vec<Expr>,
    /// `T`.
    pub kinetic: Expr,
    /// `V`.
    pub potential: Expr,
    /// `T0`.
    pub kinetic_prescribed: Expr,
    /// `q'' = M^-1 (F + Q)` by the articulated-body algorithm, reading the
    /// external forces as [`Leaf::Ext`].
    pub accelerations: Vec<Expr>,
    /// With sections: [`AERO_OUTPUTS`] values, the aerodynamic thrust first.
    pub aerodynamics: Option<Vec<Expr>>,
    /// With sections: the switching functions, the chordwise velocity `u_c` (m/s) of each
    /// quadrature point whose load is not smooth where `u_c` changes sign.
    pub switching: Option<Vec<Expr>>,
    /// What the emitted code calls the intermediates.
    pub labels: crate::ir::Labels,
}

/// What a model with sections reports of its aerodynamics (`aerodynamics_with`): the thrust (N,
/// the sections' total force along the ground's `+z`), then the operating values momentum theory
/// needs: density (kg/m^3), disc area (m^2), blades carried, climb velocity (m/s), flight speed
/// (m/s), the inflow (m/s down; with Pitt–Peters states the free stream's part and `Omega R
/// lambda_0`), then the first moments of the disc loading about the hub along the downstream and
/// lateral axes (N m; zero without Pitt–Peters). Without
/// `[aerodynamics.momentum]` or `[aerodynamics.pitt_peters]` the area is 0 and the blades 1.
pub const AERO_OUTPUTS: usize = 9;

/// A spatial vector `(angular, linear)`.
#[derive(Debug, Clone)]
struct Sv {
    ang: V3,
    lin: V3,
}

impl Sv {
    fn zero() -> Sv {
        Sv { ang: zero3(), lin: zero3() }
    }

    fn is_zero(&self) -> bool {
        self.ang.iter().chain(&self.lin).all(is_zero)
    }
}

/// A body's (or a subtree's) inertia about the origin: `m`, `h = m c`, `J_O`
/// as `[xx, yy, zz, xy, xz, yz]`.
#[derive(Debug, Clone)]
struct Inertia {
    m: Expr,
    h: V3,
    j: [Expr; 6],
}

impl Inertia {
    fn is_zero(&self) -> bool {
        is_zero(&self.m) && self.h.iter().all(is_zero) && self.j.iter().all(is_zero)
    }
}

fn sv_add(g: &mut Graph, a: &Sv, b: &Sv) -> Sv {
    Sv { ang: g.add3(&a.ang, &b.ang), lin: g.add3(&a.lin, &b.lin) }
}

fn sv_scale(g: &mut Graph, s: &Expr, a: &Sv) -> Sv {
    Sv { ang: g.scale3(s, &a.ang), lin: g.scale3(s, &a.lin) }
}

fn sv_dot(g: &mut Graph, a: &Sv, b: &Sv) -> Expr {
    let x = g.dot(&a.ang, &b.ang);
    let y = g.dot(&a.lin, &b.lin);
    let s = g.add([x, y]);
    g.bind(s)
}

/// Motion cross product `V x S = (w x s, w x u + v x s)`.
fn cross_motion(g: &mut Graph, v: &Sv, s: &Sv) -> Sv {
    let ang = g.cross(&v.ang, &s.ang);
    let a = g.cross(&v.ang, &s.lin);
    let b = g.cross(&v.lin, &s.ang);
    Sv { ang, lin: g.add3(&a, &b) }
}

/// Force cross product `V x* F = (w x n + v x f, w x f)`.
fn cross_force(g: &mut Graph, v: &Sv, f: &Sv) -> Sv {
    let a = g.cross(&v.ang, &f.ang);
    let b = g.cross(&v.lin, &f.lin);
    Sv { ang: g.add3(&a, &b), lin: g.cross(&v.ang, &f.lin) }
}

/// `I V = (J_O w + h x v, m v + w x h)`.
fn apply(g: &mut Graph, i: &Inertia, v: &Sv) -> Sv {
    let jw = g.sym_vec(&i.j, &v.ang);
    let hv = g.cross(&i.h, &v.lin);
    let mv = g.scale3(&i.m, &v.lin);
    let wh = g.cross(&v.ang, &i.h);
    Sv { ang: g.add3(&jw, &hv), lin: g.add3(&mv, &wh) }
}

fn inertia_add(g: &mut Graph, a: &Inertia, b: &Inertia) -> Inertia {
    let m = g.add([a.m.clone(), b.m.clone()]);
    Inertia { m: g.bind(m), h: g.add3(&a.h, &b.h), j: std::array::from_fn(|k| {
        let s = g.add([a.j[k].clone(), b.j[k].clone()]);
        g.bind(s)
    }) }
}

/// A body's inertia about the origin from its data and placement.
fn body_inertia(g: &mut Graph, b: &LocalBody, r: &M3, o: &V3) -> Inertia {
    if is_zero(&b.mass) && b.inertia.iter().all(is_zero) {
        return Inertia { m: zero(), h: zero3(), j: std::array::from_fn(|_| zero()) };
    }
    // Centre of mass and first moment.
    let rc = g.mat_vec(r, &b.com);
    let c = g.add3(o, &rc);
    let h = g.scale3(&b.mass, &c);
    // Rotational inertia about the centre of mass, in the reference frame: R J R^T.
    let [xx, yy, zz, xy, xz, yz] = b.inertia.clone();
    let jb: M3 = [[xx, xy.clone(), xz.clone()], [xy, yy, yz.clone()], [xz, yz, zz]];
    let rj = g.mat_mul(r, &jb);
    let jc = |g: &mut Graph, i: usize, k: usize| g.dot(&rj[i].clone(), &r[k].clone());
    let jc: [Expr; 6] = [jc(g, 0, 0), jc(g, 1, 1), jc(g, 2, 2), jc(g, 0, 1), jc(g, 0, 2), jc(g, 1, 2)];
    // J_O = J_c + m (|c|^2 1 - c c^T) = J_c + (h . c) 1 - h c^T.
    let hc: [[Expr; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| g.mul2(&h[i], &c[k])));
    let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    let j = std::array::from_fn(|e| {
        let (i, k) = pairs[e];
        let s = if i == k {
            let others: Vec<Expr> = (0..3).filter(|&l| l != i).map(|l| hc[l][l].clone()).collect();
            g.add([jc[e].clone(), others[0].clone(), others[1].clone()])
        } else {
            let m = g.neg(hc[i][k].clone());
            g.add([jc[e].clone(), m])
        };
        g.bind(s)
    });
    Inertia { m: b.mass.clone(), h, j }
}

/// Runs the recursion (see the module docs).
pub fn recursive(local: &Local) -> Outputs {
    let mut g = Graph::default();
    let n = local.joints.len();
    let dof = local.dof;
    let mut rot: Vec<M3> = Vec::with_capacity(n);
    let mut origin: Vec<V3> = Vec::with_capacity(n);
    let mut subspace: Vec<Option<Sv>> = Vec::with_capacity(n);
    let mut vel: Vec<Sv> = Vec::with_capacity(n);
    let mut vel0: Vec<Sv> = Vec::with_capacity(n);
    let mut acc: Vec<Sv> = Vec::with_capacity(n);
    // The acceleration a joint adds at q'' = 0: (V_p x S) q' + S q''_prescribed.
    let mut bias: Vec<Sv> = Vec::with_capacity(n);
    let ground_acc = Sv { ang: zero3(), lin: match &local.gravity {
        Some(gv) => std::array::from_fn(|k| {
            let m = g.neg(gv[k].clone());
            g.bind(m)
        }),
        None => zero3(),
    } };

    // 1. Down the tree.
    for (k, j) in local.joints.iter().enumerate() {
        let (joint, body) = &local.names[k];
        g.block(format!("{joint} -> {body}: kinematics (rotation, origin, axis, velocity, acceleration)"));
        let (r, o, s) = match j.parent {
            None => (identity(), local.root_origin.clone(), j.axis_child.clone()),
            Some(p) => {
                let r = g.mat_mul(&rot[p], &j.rotation);
                let dp = g.mat_vec(&rot[p], &j.position);
                let o = g.add3(&origin[p], &dp);
                let s = g.mat_vec(&rot[p], &j.axis_parent);
                (r, o, s)
            }
        };
        let sk = match j.kind {
            JointKind::Revolute => Some(Sv { lin: g.cross(&o, &s), ang: s }),
            JointKind::Prismatic => Some(Sv { ang: zero3(), lin: s }),
            JointKind::Fixed => None,
        };
        let (vp, v0p, ap) = match j.parent {
            None => (Sv::zero(), Sv::zero(), ground_acc.clone()),
            Some(p) => (vel[p].clone(), vel0[p].clone(), acc[p].clone()),
        };
        let (mut v, mut v0, mut a) = (vp.clone(), v0p, ap);
        let mut c = Sv::zero();
        if let Some(sk) = &sk {
            let step = sv_scale(&mut g, &j.rate, sk);
            v = sv_add(&mut g, &vp, &step);
            if j.prescribed {
                v0 = sv_add(&mut g, &v0, &step);
            }
            if !vp.is_zero() && !is_zero(&j.rate) {
                let vs = cross_motion(&mut g, &vp, sk);
                let term = sv_scale(&mut g, &j.rate, &vs);
                c = sv_add(&mut g, &c, &term);
            }
            if !is_zero(&j.accel) {
                let term = sv_scale(&mut g, &j.accel, sk);
                c = sv_add(&mut g, &c, &term);
            }
            if !c.is_zero() {
                a = sv_add(&mut g, &a, &c);
            }
        }
        g.name33(&r, &format!("r_{body}"));
        g.name3(&o, &format!("o_{body}"));
        if let Some(sk) = &sk {
            g.name3(&sk.ang, &format!("s_{joint}"));
            g.name3(&sk.lin, &format!("sl_{joint}"));
        }
        g.name3(&v.ang, &format!("omega_{body}"));
        g.name3(&v.lin, &format!("v_{body}"));
        g.name3(&a.ang, &format!("alpha_{body}"));
        g.name3(&a.lin, &format!("a_{body}"));
        bias.push(c);
        rot.push(r);
        origin.push(o);
        subspace.push(sk);
        vel.push(v);
        vel0.push(v0);
        acc.push(a);
    }

    // Aerodynamic forces on the bodies (moment about the origin, force), from the body velocities.
    let loads = aerodynamic_forces(&mut g, local, &rot, &origin, &vel);
    let aero = loads.forces.clone();

    // 2. Bodies: inertias, forces, energies.
    let mut inertia: Vec<Inertia> = Vec::with_capacity(n);
    let mut force: Vec<Sv> = Vec::with_capacity(n);
    // The velocity-product force of each body, V x* (I V).
    let mut velocity_force: Vec<Sv> = Vec::with_capacity(n);
    let mut kinetic = Vec::new();
    let mut kinetic0 = Vec::new();
    let mut potential = Vec::new();
    for k in 0..n {
        let body = &local.names[k].1;
        g.block(format!("{body}: inertia, forces, energy"));
        let i = body_inertia(&mut g, &local.bodies[k], &rot[k], &origin[k]);
        g.name3(&i.h, &format!("h_{body}"));
        for (e, c) in i.j.iter().zip(["xx", "yy", "zz", "xy", "xz", "yz"]) {
            g.name(e, &format!("j_{body}_{c}"));
        }
        if i.is_zero() {
            force.push(Sv::zero());
            velocity_force.push(Sv::zero());
            inertia.push(i);
            continue;
        }
        let momentum = apply(&mut g, &i, &vel[k]);
        let ia = apply(&mut g, &i, &acc[k]);
        let mut vxh = cross_force(&mut g, &vel[k], &momentum);
        if let Some(f) = &aero[k] {
            // An applied force is a negative velocity-product (bias) force: f_k = I a + v x* I v - f_aero.
            let minus = Sv { ang: std::array::from_fn(|c| g.neg(f.ang[c].clone())), lin: std::array::from_fn(|c| g.neg(f.lin[c].clone())) };
            vxh = sv_add(&mut g, &vxh, &minus);
        }
        let f = sv_add(&mut g, &ia, &vxh);
        g.name3(&f.ang, &format!("n_{body}"));
        g.name3(&f.lin, &format!("f_{body}"));
        force.push(f);
        velocity_force.push(vxh);
        kinetic.push(sv_dot(&mut g, &vel[k], &momentum));
        if !vel0[k].is_zero() {
            let m0 = apply(&mut g, &i, &vel0[k]);
            kinetic0.push(sv_dot(&mut g, &vel0[k], &m0));
        }
        if let Some(gv) = &local.gravity {
            let hg = g.dot(&i.h, gv);
            potential.push(g.neg(hg));
        }
        inertia.push(i);
    }

    // 3. Up the tree: composite inertias and joint forces.
    let rigid = inertia.clone();
    let mut composite = inertia;
    let mut total = force;
    for k in (1..n).rev() {
        if let Some(p) = local.joints[k].parent {
            let parent = &local.names[p].1;
            g.block(format!("{parent}: composite inertia and force (adding {})", local.names[k].1));
            if !composite[k].is_zero() {
                composite[p] = inertia_add(&mut g, &composite[p].clone(), &composite[k].clone());
                g.name3(&composite[p].h, &format!("hc_{parent}"));
            }
            if !total[k].is_zero() {
                total[p] = sv_add(&mut g, &total[p].clone(), &total[k].clone());
                g.name3(&total[p].ang, &format!("nc_{parent}"));
                g.name3(&total[p].lin, &format!("fc_{parent}"));
            }
        }
    }
    let mut forces = vec![zero(); dof];
    let mut mass_matrix = vec![zero(); dof * dof];
    let mut mass_factors: Vec<[Expr; 12]> = vec![std::array::from_fn(|_| zero()); dof];
    let mut mass_parent: Vec<Option<usize>> = vec![None; dof];
    for k in 0..n {
        let (Some(i), Some(sk)) = (local.joints[k].coordinate, &subspace[k]) else { continue };
        let joint = &local.names[k].0;
        g.block(format!("{joint}: joint force and mass-matrix column"));
        let tau = sv_dot(&mut g, sk, &total[k]);
        g.name(&tau, &format!("tau_{joint}"));
        forces[i] = g.neg(tau);
        // M: the composite inertia of k times S_k, against S_j of k and its ancestors.
        let fk = apply(&mut g, &composite[k], sk);
        mass_factors[i] = std::array::from_fn(|c| match c {
            0..3 => fk.ang[c].clone(),
            3..6 => fk.lin[c - 3].clone(),
            6..9 => sk.ang[c - 6].clone(),
            _ => sk.lin[c - 9].clone(),
        });
        let mut j = Some(k);
        while let Some(a) = j {
            if let (Some(ia), Some(sa)) = (local.joints[a].coordinate, &subspace[a]) {
                if a != k && mass_parent[i].is_none() {
                    mass_parent[i] = Some(ia);
                }
                let e = sv_dot(&mut g, &fk, sa);
                mass_matrix[i + dof * ia] = e.clone();
                mass_matrix[ia + dof * i] = e;
            }
            j = local.joints[a].parent;
        }
    }
    // Pitt–Peters inflow states: coordinates of no joint, their mass alone on the diagonal of M
    // (the factors (0, m e_x) and (0, e_x) give M_ii = m and no coupling).
    let inflow_masses: Vec<(usize, Expr)> = local.aero.as_ref().and_then(|a| a.pitt_peters.as_ref()).map_or_else(Vec::new, |pp| pp.coordinates.iter().copied().zip(pp.masses.iter().cloned()).collect());
    for (i, m) in &inflow_masses {
        mass_factors[*i] = std::array::from_fn(|c| match c {
            3 => m.clone(),
            9 => num(1),
            _ => zero(),
        });
        mass_matrix[*i + dof * *i] = m.clone();
        let rate = Expr::Leaf(Leaf::Qd(*i));
        kinetic.push(g.mul([m.clone(), rate.clone(), rate]));
    }
    // The joint forces of springs and dampers.
    let mut joint_force = vec![zero(); dof];
    for s in &local.springs {
        for (c, f) in &s.forces {
            joint_force[*c] = g.add([joint_force[*c].clone(), f.clone()]);
        }
        potential.push(s.potential.clone());
    }
    for (c, f) in local.dampers.iter().chain(&loads.inflow_forces) {
        joint_force[*c] = g.add([joint_force[*c].clone(), f.clone()]);
    }
    for i in 0..dof {
        forces[i] = g.add([forces[i].clone(), joint_force[i].clone()]);
    }
    g.block("springs and dampers".to_owned());
    let mut accelerations = articulated(&mut g, local, &rigid, &subspace, &bias, &velocity_force, &ground_acc, &joint_force);
    for (i, m) in &inflow_masses {
        let f = g.add([Expr::Leaf(Leaf::Ext(*i)), joint_force[*i].clone()]);
        let inv = g.bind(Expr::Pow(Box::new(m.clone()), -1));
        let a = g.mul2(&f, &inv);
        accelerations[*i] = g.bind(a);
    }
    g.block("energies".to_owned());
    let half = |g: &mut Graph, terms: Vec<Expr>| {
        let s = g.add(terms);
        let s = g.bind(s);
        g.mul([Expr::Num(crate::rational::Rational::new(1, 2)), s])
    };
    let kinetic = half(&mut g, kinetic);
    let kinetic_prescribed = half(&mut g, kinetic0);
    let potential = g.add(potential);
    let aerodynamics = local.aero.as_ref().map(|a| {
        let mut out: Vec<Expr> = std::iter::once(loads.thrust.clone()).chain(a.state.iter().cloned()).collect();
        out[6] = g.add([out[6].clone(), loads.induced.clone()]);
        out.extend(loads.moments.iter().cloned());
        out
    });
    let switching = local.aero.as_ref().map(|_| loads.switching.clone());
    Outputs { intermediates: g.defs, mass_matrix, mass_factors, mass_parent, forces, kinetic, potential, kinetic_prescribed, accelerations, aerodynamics, switching, labels: g.labels }
}

/// The aerodynamic spatial force `(moment about the origin, force)` on each body with sections
/// (`None` for the others). At each quadrature point `p = o + R (span r)` of a section the air's
/// velocity relative to it is `w = v_air - (v + w_b x p)`; with `u_c = -w . l`, `u_n = w . n`
/// (`l`, `n` the section's leading edge and normal in the reference frame) and the local pitch
/// `theta = pitch + twist r`, the force per unit span along `n` and `l` is (`A = rho c a/2`,
/// `B = rho c cd/2`; `blade_schema::aero` documents both forms)
///
/// * small-angle: `f_n = A |u_c| (theta u_c + u_n)`, `f_l = A sgn(u_c) u_n (theta u_c + u_n) - B u_c |u_c|`;
/// * full-angle: `f_n = A S u_c + B U u_n`, `f_l = A S u_n - B U u_c` with
///   `S = (sin(2 theta)(u_c^2 - u_n^2)/2 + cos(2 theta) u_c u_n)/U` and
///   `U = sqrt(u_c^2 + u_n^2 + EPS^2)`, `EPS = 1e-10` m/s ([`STILL_AIR_SQUARED`]);
///
/// acting at the aerodynamic centre (`ac` ahead of the span axis along `l`), with the section
/// moment `C u_c |u_c|` (`C = rho c^2 c_m/2`) about the span axis, nose up.
fn aerodynamic_forces(g: &mut Graph, local: &Local, rot: &[M3], origin: &[V3], vel: &[Sv]) -> AeroLoads {
    let mut out: Vec<Option<Sv>> = vec![None; local.joints.len()];
    let Some(aero) = &local.aero else { return AeroLoads { forces: out, thrust: zero(), moments: [zero(), zero()], inflow_forces: Vec::new(), induced: zero(), switching: Vec::new() } };
    let mut thrust = Vec::new();
    let call = |g: &mut Graph, c: Call, x: &Expr| g.bind(Expr::Call(c, Box::new(x.clone())));
    // Pitt–Peters: the disc's axes (the hub's) and the inflow states.
    let disc = aero.pitt_peters.as_ref().map(|pp| {
        g.block("Pitt–Peters inflow: the disc's axes and the inflow states".to_owned());
        let h = pp.hub;
        let z = g.mat_vec(&rot[h], &[num(0), num(0), num(1)]);
        let dd = g.mat_vec(&rot[h], &pp.axes[0]);
        let ss = g.mat_vec(&rot[h], &pp.axes[1]);
        let lambda: [Expr; 3] = std::array::from_fn(|i| {
            let c = pp.coordinates[i];
            let rate = g.mul2(&Expr::Leaf(Leaf::Qd(c)), &pp.inv_rate);
            let l = g.add([Expr::Leaf(Leaf::Q(c)), rate]);
            g.bind(l)
        });
        for (l, n) in lambda.iter().zip(["lambda_0", "lambda_c", "lambda_s"]) {
            g.name(l, n);
        }
        (z, dd, ss, origin[h].clone(), lambda)
    });
    let mut disc_thrust = Vec::new();
    let mut switching = Vec::new();
    let mut disc_moments: [Vec<Expr>; 2] = [Vec::new(), Vec::new()];
    for s in &aero.sections {
        let k = s.body;
        g.block(format!("{}: aerodynamic section", local.names[k].1));
        let l = g.mat_vec(&rot[k], &s.leading);
        let n = g.mat_vec(&rot[k], &s.normal);
        let dir = g.mat_vec(&rot[k], &s.span);
        let mut total = out[k].take().unwrap_or_else(Sv::zero);
        // Along the span the relative air velocity is affine in r: w(r) = w_0 - r (w_b x d) with
        // w_0 = v_air - (v + w_b x o), so u_c = c_0 + c_1 r and u_n = n_0 + n_1 r; and the force and
        // moment sums need only four scalars: F = (sum f_n) n + (sum f_l) l and
        // M_O = a x F + (sum r f_n) (d x n) + (sum r f_l) (d x l) (+ the section moments about d),
        // a = o + ac l the aerodynamic centre at the span's origin.
        // The loads act at the aerodynamic centre, `ac` ahead of the span axis along l.
        let ac_l = g.scale3(&s.ac, &l);
        let at = g.add3(&origin[k], &ac_l);
        let spin_o = g.cross(&vel[k].ang, &at);
        let v_o = g.add3(&vel[k].lin, &spin_o);
        // Pitt–Peters: the section's line from the hub, p(r) - o_h = (at - o_h) + r dir, along d and
        // s, and the induced inflow along the span, Omega R (a0 + a1 r) down along z_h.
        let line = disc.as_ref().map(|(_, d_h, s_h, o_h, _)| {
            let minus_o: V3 = std::array::from_fn(|c| g.neg(o_h[c].clone()));
            let rel = g.add3(&at, &minus_o);
            let (rel_d, rel_s) = (g.dot(&rel, d_h), g.dot(&rel, s_h));
            let (rel_d, rel_s) = (g.bind(rel_d), g.bind(rel_s));
            let (dir_d, dir_s) = (g.dot(&dir, d_h), g.dot(&dir, s_h));
            (rel_d, rel_s, g.bind(dir_d), g.bind(dir_s))
        });
        let induced = aero.pitt_peters.as_ref().zip(disc.as_ref()).zip(line.as_ref()).map(|((pp, (_, _, _, _, lambda)), (rel_d, rel_s, dir_d, dir_s))| {
            let grad0 = { let x_ = g_mul(g, &lambda[1], rel_d); let y_ = g_mul(g, &lambda[2], rel_s); g.add([x_, y_]) };
            let grad0 = g.mul2(&grad0, &pp.inv_radius);
            let a0 = g.add([lambda[0].clone(), grad0]);
            let a0 = g.mul2(&a0, &pp.tip_speed);
            let a0 = g.bind(a0);
            let grad1 = { let x_ = g_mul(g, &lambda[1], dir_d); let y_ = g_mul(g, &lambda[2], dir_s); g.add([x_, y_]) };
            let a1 = g.mul([grad1, pp.inv_radius.clone(), pp.tip_speed.clone()]);
            let a1 = g.bind(a1);
            (a0, a1)
        });
        let w0: V3 = std::array::from_fn(|c| {
            let m = g.neg(v_o[c].clone());
            let mut terms = vec![aero.air[c].clone(), m];
            if let (Some((a0, _)), Some((z_h, ..))) = (&induced, &disc) {
                let down = g.mul2(a0, &z_h[c]);
                let down = g.neg(down);
                terms.push(down);
            }
            let e = g.add(terms);
            g.bind(e)
        });
        let spin_d = g.cross(&vel[k].ang, &dir);
        let w0l = g.dot(&w0, &l);
        let c0 = g.neg(w0l);
        let c0 = g.bind(c0);
        let mut c1 = g.dot(&spin_d, &l);
        if let (Some((_, a1)), Some((z_h, ..))) = (&induced, &disc) {
            let zl = g.dot(z_h, &l);
            let dc = g.mul2(a1, &zl);
            c1 = g.add([c1, dc]);
        }
        let c1 = g.bind(c1);
        let n0 = g.dot(&w0, &n);
        let n0 = g.bind(n0);
        let mut n1 = g.dot(&spin_d, &n);
        if let (Some((_, a1)), Some((z_h, ..))) = (&induced, &disc) {
            let zn = g.dot(z_h, &n);
            let dn = g.mul2(a1, &zn);
            n1 = g.add([n1, dn]);
        }
        let n1 = g.neg(n1);
        let n1 = g.bind(n1);
        let (mut sum_n, mut sum_l, mut moment_n, mut moment_l, mut pitching) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (r, weight) in &s.points {
            let c1r = g.mul2(&c1, r);
            let uc = g.add([c0.clone(), c1r]);
            let uc = g.bind(uc);
            let n1r = g.mul2(&n1, r);
            let un = g.add([n0.clone(), n1r]);
            let un = g.bind(un);            let twisted = g.mul2(&s.twist, r);
            let theta = g.add([s.pitch.clone(), twisted]);
            let theta = g.bind(theta);
            let (fnorm, fl) = match aero.form {
                AeroForm::SmallAngle => {
                    let abs_uc = call(g, Call::Abs, &uc);
                    let sgn_uc = call(g, Call::Sign, &uc);
                    let theta_uc = g.mul2(&theta, &uc);
                    let angle = g.add([theta_uc, un.clone()]);
                    let angle = g.bind(angle);
                    let fnorm = g.mul([weight.clone(), s.lift.clone(), abs_uc.clone(), angle.clone()]);
                    let lift_l = g.mul([s.lift.clone(), sgn_uc, un.clone(), angle]);
                    let drag_l = g.mul([s.drag.clone(), uc.clone(), abs_uc]);
                    let drag_l = g.neg(drag_l);
                    let fl = g.add([lift_l, drag_l]);
                    (fnorm, g.mul([weight.clone(), fl]))
                }
                AeroForm::FullAngle => {
                    let uc2 = g.mul2(&uc, &uc);
                    let un2 = g.mul2(&un, &un);
                    let still = Expr::Num(crate::rational::Rational::new(STILL_AIR_SQUARED.0, STILL_AIR_SQUARED.1));
                    let speed2 = g.add([uc2.clone(), un2.clone(), still]);
                    let speed = call(g, Call::Sqrt, &speed2);
                    let double = g.mul2(&num(2), &theta);
                    let (s2, c2) = (call(g, Call::Sin, &double), call(g, Call::Cos, &double));
                    let neg_un2 = g.neg(un2);
                    let diff = g.add([uc2, neg_un2]);
                    let half_s2 = g.mul([Expr::Num(crate::rational::Rational::new(1, 2)), s2, diff]);
                    let ucun = g.mul2(&uc, &un);
                    let cross_term = g.mul2(&c2, &ucun);
                    let top = g.add([half_s2, cross_term]);
                    let inv = g.bind(Expr::Pow(Box::new(speed.clone()), -1));
                    let big_s = g.mul2(&top, &inv);
                    let big_s = g.bind(big_s);
                    let lift_n = g.mul([s.lift.clone(), big_s.clone(), uc.clone()]);
                    let drag_n = g.mul([s.drag.clone(), speed.clone(), un.clone()]);
                    let fnorm = g.add([lift_n, drag_n]);
                    let lift_l = g.mul([s.lift.clone(), big_s, un.clone()]);
                    let drag_l = g.mul([s.drag.clone(), speed, uc.clone()]);
                    let drag_l = g.neg(drag_l);
                    let fl = g.add([lift_l, drag_l]);
                    (g.mul([weight.clone(), fnorm]), g.mul([weight.clone(), fl]))
                }
            };
            let fnorm = g.bind(fnorm);
            let fl = g.bind(fl);
            if aero.form == AeroForm::SmallAngle || !is_zero(&s.moment) {
                switching.push(uc.clone());
            }
            if !is_zero(&s.moment) {
                // The section moment about the span axis, nose up, with the lift's sign rule.
                let abs_uc = call(g, Call::Abs, &uc);
                pitching.push(g.mul([weight.clone(), s.moment.clone(), uc.clone(), abs_uc]));
            }
            moment_n.push(g.mul2(r, &fnorm));
            moment_l.push(g.mul2(r, &fl));
            sum_n.push(fnorm);
            sum_l.push(fl);
        }
        let (sum_n, sum_l) = (g.add(sum_n), g.add(sum_l));
        let (sum_n, sum_l) = (g.bind(sum_n), g.bind(sum_l));
        let (moment_n, moment_l) = (g.add(moment_n), g.add(moment_l));
        let (moment_n, moment_l) = (g.bind(moment_n), g.bind(moment_l));
        let fn_vec = g.scale3(&sum_n, &n);
        let fl_vec = g.scale3(&sum_l, &l);
        let f = g.add3(&fn_vec, &fl_vec);
        let up_n = g.dot(&n, &aero.up);
        let up_l = g.dot(&l, &aero.up);
        let t_n = g.mul2(&sum_n, &up_n);
        let t_l = g.mul2(&sum_l, &up_l);
        thrust.push(t_n);
        thrust.push(t_l);
        // Pitt–Peters: the disc's loading, the force along z_h and its first moments about the hub.
        if let (Some((z_h, ..)), Some((rel_d, rel_s, dir_d, dir_s))) = (&disc, &line) {
            let (zn, zl) = (g.dot(&n, z_h), g.dot(&l, z_h));
            let fz = { let x_ = g_mul(g, &sum_n, &zn); let y_ = g_mul(g, &sum_l, &zl); g.add([x_, y_]) };
            let fz = g.bind(fz);
            let rfz = { let x_ = g_mul(g, &moment_n, &zn); let y_ = g_mul(g, &moment_l, &zl); g.add([x_, y_]) };
            let rfz = g.bind(rfz);
            disc_moments[0].push(g_mul(g, rel_d, &fz));
            disc_moments[0].push(g_mul(g, dir_d, &rfz));
            disc_moments[1].push(g_mul(g, rel_s, &fz));
            disc_moments[1].push(g_mul(g, dir_s, &rfz));
            disc_thrust.push(fz);
        }
        let o_f = g.cross(&at, &f);
        let d_n = g.cross(&dir, &n);
        let d_l = g.cross(&dir, &l);
        let m_n = g.scale3(&moment_n, &d_n);
        let m_l = g.scale3(&moment_l, &d_l);
        let m_nl = g.add3(&m_n, &m_l);
        let mut m = g.add3(&o_f, &m_nl);
        if !pitching.is_empty() {
            let sum_m = g.add(pitching);
            let sum_m = g.bind(sum_m);
            let about_span = g.scale3(&sum_m, &dir);
            m = g.add3(&m, &about_span);
        }
        total = sv_add(g, &total, &Sv { ang: m, lin: f });
        out[k] = Some(total);
    }
    let thrust = g.add(thrust);
    let [md, ms] = disc_moments;
    let (md, ms) = (g.add(md), g.add(ms));
    let moments = [g.bind(md), g.bind(ms)];
    let Some(pp) = &aero.pitt_peters else { return AeroLoads { forces: out, thrust, moments, inflow_forces: Vec::new(), induced: zero(), switching } };
    g.block("Pitt–Peters inflow: the states' equations".to_owned());
    let tz = g.add(disc_thrust);
    let tz = g.bind(tz);
    g.name(&tz, "disc_thrust");
    let [l0, lc, ls] = disc.expect("Pitt–Peters has its disc").4;
    let mu2 = g.mul2(&pp.mu, &pp.mu);
    let lt = g.add([pp.free.clone(), l0.clone()]);
    let lt = g.bind(lt);
    let lt2 = g.mul2(&lt, &lt);
    let still = Expr::Num(crate::rational::Rational::new(STILL_AIR_SQUARED.0, STILL_AIR_SQUARED.1));
    let vt2 = g.add([mu2.clone(), lt2, still]);
    let vt = call(g, Call::Sqrt, &vt2);
    let inv_vt = g.bind(Expr::Pow(Box::new(vt.clone()), -1));
    let lt_l0 = g.add([lt.clone(), l0.clone()]);
    let lt_flow = g_mul(g, &lt, &lt_l0);
    let flow = g.add([mu2, lt_flow]);
    let v = g.mul2(&flow, &inv_vt);
    let v = g.bind(v);
    g.name(&vt, "mass_flow_total");
    g.name(&v, "mass_flow");
    // With tan^2(chi/2) = (V_T - lambda_t)/(V_T + lambda_t) (cos(chi) = lambda_t/V_T) the factor
    // (V_T + lambda_t) cancels from Lbar's inverse: with D = 2 lambda_t + K^2 (V_T - lambda_t),
    // K = 15 pi/64,
    //   G_0 = V_T (4 lambda_t lambda_0 + K mu lambda_c)/D
    //   G_c = V (-K mu lambda_0 + (V_T + lambda_t) lambda_c/2)/D
    //   G_s = V (V_T + lambda_t) lambda_s/(4 V_T)
    // finite at rest (lambda = mu = 0, where V_T is the regularised EPS).
    let vt_lt = g.add([vt.clone(), lt.clone()]);
    let vt_lt = g.bind(vt_lt);
    let big_k = Expr::Mul(vec![Expr::Num(crate::rational::Rational::new(15, 64)), Expr::Pi]);
    let big_k2 = Expr::Mul(vec![Expr::Num(crate::rational::Rational::new(225, 4096)), Expr::Pi, Expr::Pi]);
    let minus_lt = g.neg(lt.clone());
    let vt_minus_lt = g.add([vt.clone(), minus_lt]);
    let two_lt = g.mul2(&num(2), &lt);
    let skew_term = g.mul2(&big_k2, &vt_minus_lt);
    let d = g.add([two_lt, skew_term]);
    let inv_d = g.bind(Expr::Pow(Box::new(d), -1));
    let k_mu = g.mul2(&big_k, &pp.mu);
    let k_mu = g.bind(k_mu);
    let four_lt_l0 = g.mul([num(4), lt.clone(), l0.clone()]);
    let k_lc = g.mul2(&k_mu, &lc);
    let g0 = g.add([four_lt_l0, k_lc]);
    let g0 = g.mul([vt.clone(), g0, inv_d.clone()]);
    let k_l0 = g.mul2(&k_mu, &l0);
    let k_l0 = g.neg(k_l0);
    let half = Expr::Num(crate::rational::Rational::new(1, 2));
    let lc_half = g.mul([half, vt_lt.clone(), lc]);
    let gc = g.add([k_l0, lc_half]);
    let gc = g.mul([v.clone(), gc, inv_d]);
    let quarter = Expr::Num(crate::rational::Rational::new(1, 4));
    let gs = g.mul([v, ls, vt_lt, inv_vt, quarter]);
    let (load_d, load_s) = (g_mul(g, &moments[0], &pp.inv_radius), g_mul(g, &moments[1], &pp.inv_radius));
    let loads = [tz, load_d, load_s];
    let mut inflow_forces = Vec::with_capacity(3);
    for (i, (gi, load)) in [g0, gc, gs].into_iter().zip(loads).enumerate() {
        let c = pp.coordinates[i];
        let wake = g.mul2(&pp.scale, &gi);
        let apparent = g.mul2(&pp.apparent[i], &Expr::Leaf(Leaf::Qd(c)));
        let (wake, apparent) = (g.neg(wake), g.neg(apparent));
        let f = g.add([load, wake, apparent]);
        let f = g.bind(f);
        inflow_forces.push((c, f));
    }
    let induced = g.mul2(&l0, &pp.tip_speed);
    AeroLoads { forces: out, thrust, moments, inflow_forces, induced, switching }
}

/// `a b` in the graph (a helper for nested products in argument lists).
fn g_mul(g: &mut Graph, a: &Expr, b: &Expr) -> Expr {
    g.mul2(a, b)
}

/// A symmetric 6x6 spatial matrix (an articulated-body inertia), `[ang; lin]` order.
type Sym6 = [[Expr; 6]; 6];

fn sv_to6(v: &Sv) -> [Expr; 6] {
    [v.ang[0].clone(), v.ang[1].clone(), v.ang[2].clone(), v.lin[0].clone(), v.lin[1].clone(), v.lin[2].clone()]
}

fn sv_from6(x: [Expr; 6]) -> Sv {
    let [a, b, c, d, e, f] = x;
    Sv { ang: [a, b, c], lin: [d, e, f] }
}

/// The matrix of a rigid body's spatial inertia about the origin:
/// `[[J_O, [h]x], [[h]x^T, m 1]]`.
fn sym6_of(i: &Inertia) -> Sym6 {
    let [xx, yy, zz, xy, xz, yz] = i.j.clone();
    let [hx, hy, hz] = i.h.clone();
    let neg = |e: &Expr| match e {
        Expr::Num(q) => Expr::Num(-*q),
        other => Expr::Mul(vec![Expr::Num(crate::rational::Rational::int(-1)), other.clone()]),
    };
    let z = zero();
    let m = i.m.clone();
    // [h]x = [[0, -hz, hy], [hz, 0, -hx], [-hy, hx, 0]]
    let hxm = [[z.clone(), neg(&hz), hy.clone()], [hz.clone(), z.clone(), neg(&hx)], [neg(&hy), hx.clone(), z.clone()]];
    let j = [[xx, xy.clone(), xz.clone()], [xy, yy, yz.clone()], [xz, yz, zz]];
    std::array::from_fn(|r| {
        std::array::from_fn(|c| match (r < 3, c < 3) {
            (true, true) => j[r][c].clone(),
            (true, false) => hxm[r][c - 3].clone(),
            (false, true) => hxm[c][r - 3].clone(),
            (false, false) => if r == c { m.clone() } else { z.clone() },
        })
    })
}

fn sym6_is_zero(a: &Sym6) -> bool {
    a.iter().flatten().all(is_zero)
}

fn sym6_vec(g: &mut Graph, a: &Sym6, x: &Sv) -> Sv {
    let x6 = sv_to6(x);
    sv_from6(std::array::from_fn(|r| {
        let terms: Vec<Expr> = (0..6).map(|c| g.mul2(&a[r][c], &x6[c])).collect();
        let s = g.add(terms);
        g.bind(s)
    }))
}

fn sym6_add(g: &mut Graph, a: &Sym6, b: &Sym6) -> Sym6 {
    let mut out: Sym6 = a.clone();
    for r in 0..6 {
        for c in r..6 {
            let s = g.add([a[r][c].clone(), b[r][c].clone()]);
            let s = g.bind(s);
            out[r][c] = s.clone();
            out[c][r] = s;
        }
    }
    out
}

/// The articulated-body algorithm (Featherstone, *Rigid Body Dynamics
/// Algorithms*, ch. 7) in the reference frame about the origin: articulated
/// inertias and bias forces up the tree, then the accelerations down it, with
/// gravity as the ground's acceleration. `O(N)` operations and no mass matrix:
/// `q'' = M^-1 (F + Q)` for the forces `Q` applied at the free joints
/// ([`Leaf::Ext`]), the springs and the dampers.
#[allow(clippy::too_many_arguments)]
fn articulated(g: &mut Graph, local: &Local, rigid: &[Inertia], subspace: &[Option<Sv>], bias: &[Sv], velocity_force: &[Sv], ground: &Sv, joint_force: &[Expr]) -> Vec<Expr> {
    let n = local.joints.len();
    let mut ia: Vec<Sym6> = rigid.iter().map(sym6_of).collect();
    let mut pa: Vec<Sv> = velocity_force.to_vec();
    // Per free joint: U = I^A S, 1/D, u = tau - S . p^A.
    let mut solved: Vec<Option<(Sv, Expr, Expr)>> = vec![None; n];
    for k in (0..n).rev() {
        let j = &local.joints[k];
        let (joint, body) = &local.names[k];
        g.block(format!("{joint} -> {body}: articulated inertia and bias force"));
        let (ia_k, pa_k) = (ia[k].clone(), pa[k].clone());
        let (ia_up, pa_up) = match (j.coordinate, &subspace[k]) {
            (Some(i), Some(s)) => {
                let u_vec = sym6_vec(g, &ia_k, s);
                let d = sv_dot(g, s, &u_vec);
                let inv_d = g.bind(Expr::Pow(Box::new(d), -1));
                let sp = sv_dot(g, s, &pa_k);
                let tau = g.add([Expr::Leaf(Leaf::Ext(i)), joint_force[i].clone()]);
                let m_sp = g.neg(sp);
                let u = g.add([tau, m_sp]);
                let u = g.bind(u);
                g.name(&inv_d, &format!("inv_d_{joint}"));
                g.name(&u, &format!("u_{joint}"));
                // I^a = I^A - U U^T / D; p^a = p^A + I^a c + U u / D.
                let u6 = sv_to6(&u_vec);
                let mut ia_art = ia_k.clone();
                for r in 0..6 {
                    for c in r..6 {
                        let p = g.mul([u6[r].clone(), u6[c].clone(), inv_d.clone()]);
                        let m = g.neg(p);
                        let e = g.add([ia_k[r][c].clone(), m]);
                        let e = g.bind(e);
                        ia_art[r][c] = e.clone();
                        ia_art[c][r] = e;
                    }
                }
                let iac = sym6_vec(g, &ia_art, &bias[k]);
                let ud = g.mul([u.clone(), inv_d.clone()]);
                let ud = g.bind(ud);
                let uu = sv_scale(g, &ud, &u_vec);
                let pa_art = sv_add(g, &pa_k, &iac);
                let pa_art = sv_add(g, &pa_art, &uu);
                solved[k] = Some((u_vec, inv_d, u));
                (ia_art, pa_art)
            }
            _ => {
                // A prescribed or fixed joint passes its inertia on whole; its
                // known acceleration is in the bias.
                let iac = if bias[k].is_zero() || sym6_is_zero(&ia_k) { Sv::zero() } else { sym6_vec(g, &ia_k, &bias[k]) };
                (ia_k.clone(), sv_add(g, &pa_k, &iac))
            }
        };
        if let Some(p) = j.parent {
            if !sym6_is_zero(&ia_up) {
                ia[p] = sym6_add(g, &ia[p].clone(), &ia_up);
            }
            if !pa_up.is_zero() {
                pa[p] = sv_add(g, &pa[p].clone(), &pa_up);
            }
        }
    }
    let mut qdd = vec![zero(); local.dof];
    let mut acc: Vec<Sv> = Vec::with_capacity(n);
    for k in 0..n {
        let j = &local.joints[k];
        let (joint, body) = &local.names[k];
        g.block(format!("{joint} -> {body}: acceleration"));
        let ap = match j.parent {
            None => ground.clone(),
            Some(p) => acc[p].clone(),
        };
        let a = if bias[k].is_zero() { ap } else { sv_add(g, &ap, &bias[k]) };
        let a = match (&solved[k], j.coordinate, &subspace[k]) {
            (Some((u_vec, inv_d, u)), Some(i), Some(s)) => {
                let ua = sv_dot(g, u_vec, &a);
                let m = g.neg(ua);
                let num = g.add([u.clone(), m]);
                let x = g.mul([inv_d.clone(), num]);
                let x = g.bind(x);
                g.name(&x, &format!("qdd_{joint}"));
                qdd[i] = x.clone();
                let sx = sv_scale(g, &x, s);
                sv_add(g, &a, &sx)
            }
            _ => a,
        };
        acc.push(a);
    }
    qdd
}

