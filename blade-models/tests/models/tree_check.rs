//! Models with rigid bodies on a tree of joints against an independent
//! Lagrange computation.
//!
//! # Method
//!
//! Nothing here uses the computer algebra, the generator or the description
//! files: the tree of each model (which parameter is which length, mass,
//! inertia, spring) is typed in below from the documented conventions
//! (`docs/model-description.md`, "Trees" and "Chains").
//!
//! 1. Orientations are products of 3x3 rotation matrices written here
//!    (Rodrigues' formula about each joint's axis), positions are sums of the
//!    rotated offsets; every number is a dual number along the trajectory
//!    `(t + e, q + q' e)`, so the dual parts are the velocities `c'` and the
//!    rates `R'`, and the body angular velocity is `w = vee(R^T R')`.
//! 2. `T = sum m |c'|^2 / 2 + w^T I w / 2`, `V = sum m g c_z + sum k q^2 / 2`,
//!    `D = sum c q'^2 / 2`.
//! 3. Lagrange's equations by forward-mode AD (`num_dual`): `p = dL/dq'` by a
//!    gradient over `q'`; `M` column by column as the derivative of `p` along
//!    each `q'_j`; `F = dL/dq - (d/dt p at q'' = 0) - c q'`, the time
//!    derivative as the derivative of `p` along `(1, q')` in `(t, q)`; the
//!    Jacobi integral `h = q' . p - L`.
//! 4. Aerodynamic sections (`articulated_blade_aero`): the generalised forces by
//!    virtual work, `Q_i = sum_g w_g f_g . dp_g/dq_i`, with each quadrature point's
//!    position from the same kinematics (a gradient over `q` for `dp/dq`, the dual part
//!    along the trajectory for its velocity) and the small-angle strip-theory force of
//!    the documented convention, added to `F` ([`aero_forces`]).
//! 5. The Jacobians are checked along random directions `v`: the generated
//!    `dF/dq v_q + dF/dq' v_q'` against one more forward-mode level through
//!    steps 3 and 4 (`F(q + v_q e, q' + v_q' e)`), exact to rounding.
//!
//! Error measure and randomness as in `chain_check.rs` (max-norm relative error,
//! fixed seeds).

#![allow(non_snake_case)]

use blade_models::{find, Model};
use nalgebra::{Const, U1};
use num_dual::{Derivative, Dual, Dual64, DualNum, DualVec};

const TOL: f64 = 1e-10;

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

// ---------------------------------------------------------------------------
// The trees, typed in

#[derive(Debug, Clone, Copy)]
enum Motion {
    /// Driven by coordinate `i`.
    Free(usize),
    /// Turning at a constant rate (rad/s) from the angle `phase` (rad) at `t = 0`.
    Spin(f64, f64),
}

#[derive(Debug, Clone, Copy)]
struct Joint {
    /// Sweep: the joint frame turned by `-sweep` about the lag axis before the joint's own motion.
    sweep: f64,
    parent: Option<usize>,
    /// Slides along `axis` (by the motion, m) instead of turning about it.
    prismatic: bool,
    axis: [f64; 3],
    offset: [f64; 3],
    preset: f64,
    motion: Motion,
    k: f64,
    c: f64,
}

#[derive(Debug, Clone, Copy)]
struct Body {
    m: f64,
    com: [f64; 3],
    /// Principal moments about the centre of mass in body axes.
    inertia: [f64; 3],
}

#[derive(Debug, Clone)]
struct Tree {
    joints: Vec<Joint>,
    bodies: Vec<Body>,
    /// Joints of three hinges (lag, flap, pitch coordinates) whose springs store the energy of
    /// the rotation vector, `1/2 sum k_c phi_c^2` with `phi = (q_l + q_f q_p/2, q_f - q_l q_p/2,
    /// q_p + q_l q_f/2)` (`docs/model-description.md`, "Blade files"); their joints have `k = 0`.
    triples: Vec<([usize; 3], [f64; 3])>,
    g: f64,
    /// Blade-element sections, if any.
    aero: Option<Aero>,
}

/// Sections as `docs/model-description.md` ("Aerodynamics") defines them.
#[derive(Debug, Clone)]
struct Aero {
    rho: f64,
    /// Downward inflow (m/s) in the ground frame.
    inflow: f64,
    /// Flight speed (m/s) along the ground's `+y` (the free stream blows along `-y`).
    forward: f64,
    sections: Vec<Section>,
}

#[derive(Debug, Clone, Copy)]
struct Section {
    body: usize,
    span: [f64; 3],
    leading: [f64; 3],
    from: f64,
    to: f64,
    chord: f64,
    a: f64,
    cd: f64,
    /// Pitch at the body origin (rad), plus `twist` per m of span position.
    pitch: f64,
    twist: f64,
    /// Cyclic pitch `c cos(psi) + s sin(psi)` with `psi = omega t + phase`.
    cyclic: [f64; 2],
    azimuth: (f64, f64),
    /// Aerodynamic centre ahead of the span axis (m) and the section moment coefficient.
    ac: f64,
    cm: f64,
    points: usize,
}

const Z: [f64; 3] = [0.0, 0.0, 1.0];
const LAG: [f64; 3] = [0.0, 0.0, 1.0];
const FLAP: [f64; 3] = [-1.0, 0.0, 0.0];
const PITCH: [f64; 3] = [0.0, -1.0, 0.0];

fn spin(omega: f64) -> (Joint, Body) {
    let j = Joint { sweep: 0.0, parent: None, prismatic: false, axis: Z, offset: [0.0; 3], preset: 0.0, motion: Motion::Spin(omega, 0.0), k: 0.0, c: 0.0 };
    (j, Body { m: 0.0, com: [0.0; 3], inertia: [0.0; 3] })
}

/// `articulated_blade`: flap, lag and pitch hinges at the offset `e_h`, one flat rigid blade.
fn articulated(m: &dyn Model) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let (r, e, c, mb) = (p("R"), p("e_h"), p("chord"), p("m_b"));
    let l = r - e;
    let (j0, hub) = spin(p("Omega"));
    let frame = Body { m: 0.0, com: [0.0; 3], inertia: [0.0; 3] };
    let blade = Body { m: mb, com: [0.0, -l / 2.0, 0.0], inertia: [mb * l * l / 12.0, mb * c * c / 12.0, mb * (l * l + c * c) / 12.0] };
    let joints = vec![
        j0,
        Joint { sweep: 0.0, parent: Some(0), prismatic: false, axis: FLAP, offset: [0.0, -e, 0.0], preset: 0.0, motion: Motion::Free(0), k: p("k_beta"), c: 0.0 },
        Joint { sweep: 0.0, parent: Some(1), prismatic: false, axis: LAG, offset: [0.0; 3], preset: 0.0, motion: Motion::Free(1), k: p("k_zeta"), c: p("c_zeta") },
        Joint { sweep: 0.0, parent: Some(2), prismatic: false, axis: PITCH, offset: [0.0; 3], preset: p("theta_0"), motion: Motion::Free(2), k: p("k_theta"), c: 0.0 },
    ];
    Tree { joints, bodies: vec![hub, frame, frame, blade], triples: Vec::new(), g: p("g"), aero: None }
}

/// A uniform chain from `blade chain` with `hinges` at every one of `n` joints (lag, flap,
/// pitch in that order); the last hinge of a joint carries the segment, a rigid rod of mass
/// `m D` at `D/2` with the rod's `m D^3/12` about `x` and `z` and the thin section's `i_p D` about
/// `y` and `z`; springs `EI/D` (`2 EI/D` at the root), three hinges with the rotation vector's
/// energy.
fn uniform_chain(m: &dyn Model, n: usize, hinges: &[[f64; 3]]) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let d = p("L") / n as f64;
    let (j0, hub) = spin(p("Omega"));
    let mut joints = vec![j0];
    let mut bodies = vec![hub];
    let pitch = hinges.contains(&PITCH);
    let ip = if pitch { p("i_p") * d } else { 0.0 };
    let rod = p("m") * d * d * d / 12.0;
    let mut carrier = 0;
    let mut triples = Vec::new();
    for j in 0..n {
        let mut springs = Vec::new();
        for (h, axis) in hinges.iter().enumerate() {
            let stiffness = match *axis {
                LAG => p("EI_lag"),
                FLAP => p("EI_flap"),
                _ => p("GJ"),
            };
            let k = if j == 0 { 2.0 * stiffness / d } else { stiffness / d };
            springs.push(k);
            let offset = if h > 0 { [0.0; 3] } else if j == 0 { [0.0, -p("a"), 0.0] } else { [0.0, -d, 0.0] };
            let parent = if h > 0 { bodies.len() - 1 } else { carrier };
            joints.push(Joint { sweep: 0.0, parent: Some(parent), prismatic: false, axis: *axis, offset, preset: 0.0, motion: Motion::Free(joints.len() - 1), k: if pitch { 0.0 } else { k }, c: p("c_joint") });
            let carries = h + 1 == hinges.len();
            bodies.push(if carries { Body { m: p("m") * d, com: [0.0, -d / 2.0, 0.0], inertia: [rod, ip, rod + ip] } } else { Body { m: 0.0, com: [0.0; 3], inertia: [0.0; 3] } });
        }
        if pitch {
            let c = joints.len() - 1;
            triples.push(([c - 3, c - 2, c - 1], [springs[0], springs[1], springs[2]]));
        }
        carrier = bodies.len() - 1;
    }
    Tree { joints, bodies, triples, g: p("g"), aero: None }
}

/// A ground-resonance rotor: the hub on two carriages (prismatic x, then y, with springs and
/// dampers; carriage masses `m_x - m_y` and `m_y`), `nb` blades at `Omega t + 2 pi k/nb`, each a
/// rigid body on a lag hinge at `e_h` (centre of mass at `S_b/m_b`, `I_zz = I_b - S_b^2/m_b`), its
/// damper scaled by `c_zeta_factor_k`.
fn rotor(m: &dyn Model, nb: usize) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let (mb, sb, ib) = (p("m_b"), p("S_b"), p("I_b"));
    let icg = ib - sb * sb / mb;
    let mut joints = vec![
        Joint { sweep: 0.0, parent: None, prismatic: true, axis: [1.0, 0.0, 0.0], offset: [0.0; 3], preset: 0.0, motion: Motion::Free(0), k: p("k_x"), c: p("c_x") },
        Joint { sweep: 0.0, parent: Some(0), prismatic: true, axis: [0.0, 1.0, 0.0], offset: [0.0; 3], preset: 0.0, motion: Motion::Free(1), k: p("k_y"), c: p("c_y") },
    ];
    let mut bodies = vec![Body { m: p("m_x") - p("m_y"), com: [0.0; 3], inertia: [0.0; 3] }, Body { m: p("m_y"), com: [0.0; 3], inertia: [0.0; 3] }];
    for k in 0..nb {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / nb as f64;
        joints.push(Joint { sweep: 0.0, parent: Some(1), prismatic: false, axis: Z, offset: [0.0; 3], preset: 0.0, motion: Motion::Spin(p("Omega"), phase), k: 0.0, c: 0.0 });
        bodies.push(Body { m: 0.0, com: [0.0; 3], inertia: [0.0; 3] });
        let damper = p("c_zeta") * p(&format!("c_zeta_factor_{}", k + 1));
        joints.push(Joint { sweep: 0.0, parent: Some(joints.len() - 1), prismatic: false, axis: LAG, offset: [p("e_h"), 0.0, 0.0], preset: 0.0, motion: Motion::Free(2 + k), k: p("k_zeta"), c: damper });
        bodies.push(Body { m: mb, com: [sb / mb, 0.0, 0.0], inertia: [0.0, icg, icg] });
    }
    Tree { joints, bodies, triples: Vec::new(), g: 0.0, aero: None }
}

/// `paper_rotor_lag_flap`: the hub as in [`rotor`] (isotropic, massless x carriage), three of the
/// paper's L-F blades: the hub point mass at `(0, -a, 0)` of the azimuth frame (a fixed joint), the lag
/// hinge there, the first segment's mass at `(0, -b, 0)`, the flap hinge at `(0, -B, 0)` swept by
/// `gamma`, the second segment's mass at `(0, -c, 0)`; gravity along `-z`.
fn paper_rotor(m: &dyn Model) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let point = |mass: f64, com: [f64; 3]| Body { m: mass, com, inertia: [0.0; 3] };
    let mut joints = vec![
        Joint { sweep: 0.0, parent: None, prismatic: true, axis: [1.0, 0.0, 0.0], offset: [0.0; 3], preset: 0.0, motion: Motion::Free(0), k: p("k_h"), c: p("c_h") },
        Joint { sweep: 0.0, parent: Some(0), prismatic: true, axis: [0.0, 1.0, 0.0], offset: [0.0; 3], preset: 0.0, motion: Motion::Free(1), k: p("k_h"), c: p("c_h") },
    ];
    let mut bodies = vec![point(0.0, [0.0; 3]), point(p("m_h"), [0.0; 3])];
    for k in 0..3 {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
        let spin = joints.len();
        joints.push(Joint { sweep: 0.0, parent: Some(1), prismatic: false, axis: Z, offset: [0.0; 3], preset: 0.0, motion: Motion::Spin(p("Omega"), phase), k: 0.0, c: 0.0 });
        bodies.push(point(0.0, [0.0; 3]));
        // The fixed joint: no axis, no motion.
        joints.push(Joint { sweep: 0.0, parent: Some(spin), prismatic: false, axis: [0.0; 3], offset: [0.0, -p("a"), 0.0], preset: 0.0, motion: Motion::Spin(0.0, 0.0), k: 0.0, c: 0.0 });
        bodies.push(point(p("M_hub"), [0.0; 3]));
        let cz = p("cz") * p(&format!("cz_factor_{}", k + 1));
        joints.push(Joint { sweep: 0.0, parent: Some(spin + 1), prismatic: false, axis: LAG, offset: [0.0; 3], preset: 0.0, motion: Motion::Free(2 + 2 * k), k: p("kz"), c: cz });
        bodies.push(point(p("M_seg1"), [0.0, -p("b"), 0.0]));
        joints.push(Joint { sweep: p("gamma"), parent: Some(spin + 2), prismatic: false, axis: FLAP, offset: [0.0, -p("B"), 0.0], preset: 0.0, motion: Motion::Free(3 + 2 * k), k: p("kb"), c: p("cb") });
        bodies.push(point(p("M_seg2"), [0.0, -p("c"), 0.0]));
    }
    Tree { joints, bodies, triples: Vec::new(), g: p("g"), aero: None }
}

/// `ground_resonance_roll_pitch`: the airframe rolls about the ground's x, then pitches about its own y
/// (principal inertias `I_xx`, `I_yy`, `I_zz` about the pivot, mass `m_f` there), the hub mass `m_h` at
/// `(0, 0, h)` of the airframe (a fixed joint), Hammond's four blades on it as in [`rotor`]; gravity.
fn roll_pitch(m: &dyn Model) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let (mb, sb, ib) = (p("m_b"), p("S_b"), p("I_b"));
    let icg = ib - sb * sb / mb;
    let mut joints = vec![
        Joint { sweep: 0.0, parent: None, prismatic: false, axis: [1.0, 0.0, 0.0], offset: [0.0; 3], preset: 0.0, motion: Motion::Free(0), k: p("k_phi"), c: p("c_phi") },
        Joint { sweep: 0.0, parent: Some(0), prismatic: false, axis: [0.0, 1.0, 0.0], offset: [0.0; 3], preset: 0.0, motion: Motion::Free(1), k: p("k_theta"), c: p("c_theta") },
        Joint { sweep: 0.0, parent: Some(1), prismatic: false, axis: [0.0; 3], offset: [0.0, 0.0, p("h")], preset: 0.0, motion: Motion::Spin(0.0, 0.0), k: 0.0, c: 0.0 },
    ];
    let mut bodies = vec![
        Body { m: 0.0, com: [0.0; 3], inertia: [0.0; 3] },
        Body { m: p("m_f"), com: [0.0; 3], inertia: [p("I_xx"), p("I_yy"), p("I_zz")] },
        Body { m: p("m_h"), com: [0.0; 3], inertia: [0.0; 3] },
    ];
    for k in 0..4 {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / 4.0;
        joints.push(Joint { sweep: 0.0, parent: Some(2), prismatic: false, axis: Z, offset: [0.0; 3], preset: 0.0, motion: Motion::Spin(p("Omega"), phase), k: 0.0, c: 0.0 });
        bodies.push(Body { m: 0.0, com: [0.0; 3], inertia: [0.0; 3] });
        let damper = p("c_zeta") * p(&format!("c_zeta_factor_{}", k + 1));
        joints.push(Joint { sweep: 0.0, parent: Some(joints.len() - 1), prismatic: false, axis: LAG, offset: [p("e_h"), 0.0, 0.0], preset: 0.0, motion: Motion::Free(2 + k), k: p("k_zeta"), c: damper });
        bodies.push(Body { m: mb, com: [sb / mb, 0.0, 0.0], inertia: [0.0, icg, icg] });
    }
    Tree { joints, bodies, triples: Vec::new(), g: p("g"), aero: None }
}

/// `articulated_blade_aero`: [`articulated`] with one section on the blade from the hinges to the tip
/// (span `-y`, leading edge `+x`, 8 points), the density from the Lock number, uniform inflow.
fn articulated_aero(m: &dyn Model) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let mut tr = articulated(m);
    let (r, e) = (p("R"), p("e_h"));
    let rho = p("gamma_lock") * p("m_b") * (r - e).powi(2) / (3.0 * p("a") * p("chord") * r.powi(4));
    let section = Section { body: 3, span: [0.0, -1.0, 0.0], leading: [1.0, 0.0, 0.0], from: 0.0, to: r - e, chord: p("chord"), a: p("a"), cd: p("cd0"), pitch: 0.0, twist: 0.0, cyclic: [p("theta_1c"), p("theta_1s")], azimuth: (p("Omega"), 0.0), ac: p("x_ac"), cm: p("cm0"), points: 8 };
    tr.aero = Some(Aero { rho, inflow: p("lambda_i") * p("Omega") * r, forward: p("mu") * p("Omega") * r, sections: vec![section] });
    tr
}

/// `flap_blade_aero`: a flat uniform blade on a flap hinge at `e_h` with a flap spring, one section
/// from the cutout to the tip with collective, linear twist and cyclic pitch, forward flight.
fn flap_blade_aero(m: &dyn Model) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let (r, e, c, mb) = (p("R"), p("e_h"), p("chord"), p("m_b"));
    let l = r - e;
    let (j0, hub) = spin(p("Omega"));
    let blade = Body { m: mb, com: [0.0, -l / 2.0, 0.0], inertia: [mb * l * l / 12.0, mb * c * c / 12.0, mb * (l * l + c * c) / 12.0] };
    let joints = vec![j0, Joint { sweep: 0.0, parent: Some(0), prismatic: false, axis: FLAP, offset: [0.0, -e, 0.0], preset: 0.0, motion: Motion::Free(0), k: p("k_beta"), c: 0.0 }];
    let rho = p("gamma_lock") * mb * l * l / (3.0 * p("a") * c * r.powi(4));
    let section = Section {
        body: 1,
        span: [0.0, -1.0, 0.0],
        leading: [1.0, 0.0, 0.0],
        from: p("cutout") * r - e,
        to: l,
        chord: c,
        a: p("a"),
        cd: p("cd0"),
        pitch: p("theta_0") + p("theta_tw") * e / r,
        twist: p("theta_tw") / r,
        cyclic: [p("theta_1c"), p("theta_1s")],
        azimuth: (p("Omega"), 0.0),
        ac: 0.0,
        cm: 0.0,
        points: 8,
    };
    Tree { joints, bodies: vec![hub, blade], triples: Vec::new(), g: 0.0, aero: Some(Aero { rho, inflow: p("lambda_i") * p("Omega") * r, forward: p("mu") * p("Omega") * r, sections: vec![section] }) }
}

/// `ground_resonance_aero`: [`rotor`] with a section on every blade (span `+x`, leading edge `+y`,
/// from the lag hinge to `L_b`), the rotor radius `e_h + L_b`.
fn rotor_aero(m: &dyn Model) -> Tree {
    let p = |s: &str| m.param(s).unwrap();
    let mut tr = rotor(m, 4);
    let r = p("e_h") + p("L_b");
    let sections = (0..4)
        .map(|k| Section {
            body: 3 + 2 * k,
            span: [1.0, 0.0, 0.0],
            leading: [0.0, 1.0, 0.0],
            from: 0.0,
            to: p("L_b"),
            chord: p("chord"),
            a: p("a_lift"),
            cd: p("cd0"),
            pitch: p("theta_0"),
            twist: 0.0,
            cyclic: [0.0, 0.0],
            azimuth: (p("Omega"), 2.0 * std::f64::consts::PI * k as f64 / 4.0),
            ac: 0.0,
            cm: 0.0,
            points: 8,
        })
        .collect();
    tr.aero = Some(Aero { rho: p("rho"), inflow: p("lambda_i") * p("Omega") * r, forward: p("mu") * p("Omega") * r, sections });
    tr
}

fn tree_of(name: &str, m: &dyn Model) -> Tree {
    match name {
        "articulated_blade" => articulated(m),
        "articulated_blade_aero" => articulated_aero(m),
        "flap_blade_aero" => flap_blade_aero(m),
        "ground_resonance_aero" => rotor_aero(m),
        "ground_resonance_hammond" => rotor(m, 4),
        "ground_resonance_three_blades" => rotor(m, 3),
        "ground_resonance_two_blades" => rotor(m, 2),
        "paper_rotor_lag_flap" => paper_rotor(m),
        "ground_resonance_roll_pitch" => roll_pitch(m),
        "uniform_lag_flap_16" => uniform_chain(m, 16, &[LAG, FLAP]),
        "uniform_lfp_20" => uniform_chain(m, 20, &[LAG, FLAP, PITCH]),
        other => panic!("no tree typed in for `{other}`"),
    }
}

// ---------------------------------------------------------------------------
// Kinematics and energies

type M3<S> = [[S; 3]; 3];

/// Rodrigues: `cos p 1 + sin p [a]x + (1 - cos p) a a^T` for a unit `a`.
fn rotation<S: DualNum<f64> + Copy>(a: [f64; 3], p: S) -> M3<S> {
    let (s, c) = p.sin_cos();
    let v = S::one() - c;
    let cross = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    std::array::from_fn(|i| std::array::from_fn(|j| (if i == j { c } else { S::zero() }) + s * cross[i][j] + v * (a[i] * a[j])))
}

fn mat_mul<S: DualNum<f64> + Copy>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

fn apply<S: DualNum<f64> + Copy>(r: &M3<S>, x: [f64; 3]) -> [S; 3] {
    std::array::from_fn(|i| r[i][0] * x[0] + r[i][1] * x[1] + r[i][2] * x[2])
}

/// `(T, V)` at `(t, q, q')`: the velocities from a dual number along the trajectory.
fn energies<S: DualNum<f64> + Copy>(tr: &Tree, t: S, q: &[S], qd: &[S]) -> (S, S) {
    let (rot, origin) = kinematics(tr, t, q, qd);
    let (mut kinetic, mut potential) = (S::zero(), S::zero());
    for (k, b) in tr.bodies.iter().enumerate() {
        // Every body with mass or inertia (random parameters may make a carriage mass `m_x - m_y` or a
        // centroidal inertia `I_b - S_b^2/m_b` negative: the comparison is algebraic).
        if b.m != 0.0 || b.inertia.iter().any(|x| *x != 0.0) {
            let (r, o) = (&rot[k], &origin[k]);
            let rc = apply(r, b.com);
            let c = [o[0] + rc[0], o[1] + rc[1], o[2] + rc[2]];
            kinetic += (c[0].eps * c[0].eps + c[1].eps * c[1].eps + c[2].eps * c[2].eps) * (0.5 * b.m);
            potential += c[2].re * (b.m * tr.g);
            // Body angular velocity: [w]x = R^T R'.
            let w = |i: usize, j: usize| (0..3).fold(S::zero(), |acc, l| acc + r[l][i].re * r[l][j].eps);
            let omega = [w(2, 1), w(0, 2), w(1, 0)];
            for (i, inertia) in b.inertia.iter().enumerate() {
                kinetic += omega[i] * omega[i] * (0.5 * *inertia);
            }
        }
    }
    for j in &tr.joints {
        if let Motion::Free(i) = j.motion {
            potential += q[i] * q[i] * (0.5 * j.k);
        }
    }
    for ([l, f, p], k) in &tr.triples {
        let (l, f, p) = (q[*l], q[*f], q[*p]);
        let phi = [l + f * p * 0.5, f - l * p * 0.5, p + l * f * 0.5];
        for (c, kc) in phi.iter().zip(k) {
            potential += *c * *c * (0.5 * *kc);
        }
    }
    (kinetic, potential)
}

/// Every body's rotation and origin, along the trajectory.
type Frames<S> = (Vec<M3<Dual<S, f64>>>, Vec<[Dual<S, f64>; 3]>);

/// Rotations and origins of every body: products of the joints' rotations and sums of their rotated offsets.
fn kinematics<S: DualNum<f64> + Copy>(tr: &Tree, t: S, q: &[S], qd: &[S]) -> Frames<S> {
    let time = Dual::new(t, S::one());
    let angle = |j: &Joint| -> Dual<S, f64> {
        match j.motion {
            Motion::Free(i) => Dual::new(q[i] + j.preset, qd[i]),
            Motion::Spin(w, phase) => time * w + phase,
        }
    };
    let one = Dual::<S, f64>::from(1.0);
    let zero = Dual::<S, f64>::from(0.0);
    let mut rot: Vec<M3<Dual<S, f64>>> = Vec::new();
    let mut origin: Vec<[Dual<S, f64>; 3]> = Vec::new();
    for j in &tr.joints {
        let (rp, op) = match j.parent {
            None => ([[one, zero, zero], [zero, one, zero], [zero, zero, one]], [zero; 3]),
            Some(p) => (rot[p], origin[p]),
        };
        let d = apply(&rp, j.offset);
        let o = [op[0] + d[0], op[1] + d[1], op[2] + d[2]];
        let (o, r) = if j.prismatic {
            let a = apply(&rp, j.axis);
            let s = angle(j);
            ([o[0] + a[0] * s, o[1] + a[1] * s, o[2] + a[2] * s], rp)
        } else if j.sweep != 0.0 {
            (o, mat_mul(&mat_mul(&rp, &rotation(LAG, Dual::<S, f64>::from(-j.sweep))), &rotation(j.axis, angle(j))))
        } else {
            (o, mat_mul(&rp, &rotation(j.axis, angle(j))))
        };
        rot.push(r);
        origin.push(o);
    }
    (rot, origin)
}

/// The aerodynamic generalised forces by virtual work, `Q_i = sum_g w_g f_g . dp_g/dq_i`: each
/// quadrature point's position `p_g` from [`kinematics`] with a gradient over `q` (so `dp/dq` is
/// exact) and a dual part along the trajectory (its velocity); the small-angle strip-theory force
/// of the documented convention.
fn aero_forces<D: DualNum<f64> + Copy, const N: usize>(tr: &Tree, t: D, q: &[D; N], qd: &[D; N]) -> [D; N] {
    let mut out = [D::zero(); N];
    let Some(aero) = &tr.aero else { return out };
    let qg: [G<D, N>; N] = std::array::from_fn(|i| seeded(q[i], i));
    let (rot, origin) = kinematics(tr, lift::<D, N>(t), &qg, &qd.map(lift::<D, N>));
    let air = [D::zero(), D::from(-aero.forward), D::from(-aero.inflow)];
    for s in &aero.sections {
        let k = s.body;
        let normal = [s.span[1] * s.leading[2] - s.span[2] * s.leading[1], s.span[2] * s.leading[0] - s.span[0] * s.leading[2], s.span[0] * s.leading[1] - s.span[1] * s.leading[0]];
        let l = apply(&rot[k], s.leading);
        let n = apply(&rot[k], normal);
        let (half_lift, half_drag) = (0.5 * aero.rho * s.chord * s.a, 0.5 * aero.rho * s.chord * s.cd);
        let psi = t * s.azimuth.0 + s.azimuth.1;
        let cyclic = psi.cos() * s.cyclic[0] + psi.sin() * s.cyclic[1];
        for (x, w) in blade_schema::aero::gauss_legendre(s.points) {
            let r = s.from + (s.to - s.from) * (x + 1.0) / 2.0;
            let weight = (s.to - s.from) * w / 2.0;
            let along = apply(&rot[k], s.span.map(|c| c * r));
            // The loads act at the aerodynamic centre, `ac` ahead of the span axis along l.
            let pos: [Dual<G<D, N>, f64>; 3] = std::array::from_fn(|c| origin[k][c] + along[c] + l[c] * s.ac);
            // Velocity (value part) and the wind relative to the section.
            let wind: [D; 3] = std::array::from_fn(|c| air[c] - pos[c].eps.re);
            let lv: [D; 3] = std::array::from_fn(|c| l[c].re.re);
            let nv: [D; 3] = std::array::from_fn(|c| n[c].re.re);
            let uc = -(wind[0] * lv[0] + wind[1] * lv[1] + wind[2] * lv[2]);
            let un = wind[0] * nv[0] + wind[1] * nv[1] + wind[2] * nv[2];
            // The small-angle form with the sign of u_c (reverse flow): L' = A |u_c| (theta u_c + u_n).
            let theta = cyclic + s.pitch + s.twist * r;
            let (abs_uc, sign) = if uc.re() < 0.0 { (-uc, -1.0) } else { (uc, if uc.re() > 0.0 { 1.0 } else { 0.0 }) };
            let angle = theta * uc + un;
            let f_n = abs_uc * angle * half_lift;
            let f_l = un * angle * (half_lift * sign) - uc * abs_uc * half_drag;
            let force: [D; 3] = std::array::from_fn(|c| (nv[c] * f_n + lv[c] * f_l) * weight);
            // The section moment M about the span axis s = l x n, as a couple of forces M/h n at
            // +-h/2 l: its virtual work is M n . dl/dq_i, whatever h.
            let moment = uc * abs_uc * (0.5 * aero.rho * s.chord * s.chord * s.cm) * weight;
            for (i, slot) in out.iter_mut().enumerate() {
                *slot += (0..3).fold(D::zero(), |acc, c| acc + force[c] * gradient_part(&pos[c].re, i));
                *slot += (0..3).fold(D::zero(), |acc, c| acc + moment * nv[c] * gradient_part(&l[c].re, i));
            }
        }
    }
    out
}

/// The chordwise velocity `u_c` of every quadrature point, sections then points in order: what
/// the generated switching functions must equal (the loads of the small-angle form have their
/// kinks and jumps where it changes sign).
fn aero_switching<const N: usize>(tr: &Tree, t: f64, q: &[f64; N], qd: &[f64; N]) -> Vec<f64> {
    let mut out = Vec::new();
    let Some(aero) = &tr.aero else { return out };
    let qg: [G<f64, N>; N] = std::array::from_fn(|i| seeded(q[i], i));
    let (rot, origin) = kinematics(tr, lift::<f64, N>(t), &qg, &qd.map(lift::<f64, N>));
    let air = [0.0, -aero.forward, -aero.inflow];
    for s in &aero.sections {
        let k = s.body;
        let l = apply(&rot[k], s.leading);
        for (x, _) in blade_schema::aero::gauss_legendre(s.points) {
            let r = s.from + (s.to - s.from) * (x + 1.0) / 2.0;
            let along = apply(&rot[k], s.span.map(|c| c * r));
            let pos: [Dual<G<f64, N>, f64>; 3] = std::array::from_fn(|c| origin[k][c] + along[c] + l[c] * s.ac);
            out.push(-(0..3).map(|c| (air[c] - pos[c].eps.re) * l[c].re.re).sum::<f64>());
        }
    }
    out
}

type G<D, const N: usize> = DualVec<D, f64, Const<N>>;

fn seeded<D: DualNum<f64> + Copy, const N: usize>(x: D, i: usize) -> G<D, N> {
    G::<D, N>::new(x, Derivative::derivative_generic(Const::<N>, U1, i))
}

fn gradient_part<D: DualNum<f64> + Copy, const N: usize>(g: &G<D, N>, i: usize) -> D {
    g.eps.unwrap_generic(Const::<N>, U1)[i]
}

fn lift<D: DualNum<f64> + Copy, const N: usize>(x: D) -> G<D, N> {
    G::<D, N>::new(x, Derivative::none())
}

/// `F = dL/dq - d/dt(dL/dq') - c q'` at `q'' = 0`, and `p = dL/dq'`, over any scalar.
fn forces<D: DualNum<f64> + Copy, const N: usize>(tr: &Tree, t: D, q: &[D; N], qd: &[D; N]) -> ([D; N], [D; N]) {
    // dL/dq: a gradient over q.
    let qg: [G<D, N>; N] = std::array::from_fn(|i| seeded(q[i], i));
    let (k, v) = energies(tr, lift::<D, N>(t), &qg, &qd.map(lift::<D, N>));
    let dl_dq = k - v;
    // p = dL/dq' (a gradient over q') and its derivative along (t, q) -> (1, q').
    type S<D, const N: usize> = Dual<G<D, N>, f64>;
    let ts: S<D, N> = Dual::new(lift(t), lift(D::one()));
    let qs: [S<D, N>; N] = std::array::from_fn(|i| Dual::new(lift(q[i]), lift(qd[i])));
    let qds: [S<D, N>; N] = std::array::from_fn(|i| Dual::new(seeded(qd[i], i), lift(D::zero())));
    let (k, v) = energies(tr, ts, &qs, &qds);
    let l = k - v;
    let mut damping = [D::zero(); N];
    for j in &tr.joints {
        if let Motion::Free(i) = j.motion {
            damping[i] = qd[i] * j.c;
        }
    }
    let aero = aero_forces(tr, t, q, qd);
    let f = std::array::from_fn(|i| gradient_part(&dl_dq, i) - gradient_part(&l.eps, i) - damping[i] + aero[i]);
    let p = std::array::from_fn(|i| gradient_part(&l.re, i));
    (f, p)
}

/// `M`, column-major: column `j` is the derivative of `p` along `q'_j`.
fn mass_matrix<const N: usize>(tr: &Tree, t: f64, q: &[f64; N], qd: &[f64; N]) -> Vec<f64> {
    let mut out = vec![0.0; N * N];
    for j in 0..N {
        let qdj: [Dual64; N] = std::array::from_fn(|i| Dual64::new(qd[i], if i == j { 1.0 } else { 0.0 }));
        let (_, p) = forces(tr, Dual64::from(t), &q.map(Dual64::from), &qdj);
        for i in 0..N {
            out[i + N * j] = p[i].eps;
        }
    }
    out
}

fn rel_err(a: &[f64], r: &[f64], floor: f64) -> f64 {
    let scale = r.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(floor);
    let diff = a.iter().zip(r).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale > 0.0 { diff / scale } else { diff }
}

/// Random parameters by unit, as in `chain_check.rs` (zero defaults get a
/// physical range, so springs, dampers, gravity and the collective are exercised).
fn randomise(model: &mut dyn Model, rng: &mut Rng) {
    for p in model.info().parameters {
        let v = match p.unit {
            "rad" => rng.uniform(-0.3, 0.3),
            "rad/s" if p.default == 0.0 => rng.uniform(0.0, 20.0),
            "rad/s" => rng.uniform(0.0, 2.0 * p.default),
            "m/s^2" => rng.uniform(0.0, 10.0),
            "m" if p.default == 0.0 => rng.uniform(0.0, 0.5),
            // An advance ratio (mu) and other ratios that default to zero.
            "1" if p.default == 0.0 => rng.uniform(0.0, 0.6),
            "N m/rad" if p.default == 0.0 => rng.uniform(0.0, 1000.0),
            "N m s/rad" if p.default == 0.0 => rng.uniform(0.0, 1.0),
            _ => p.default * rng.uniform(0.5, 2.0),
        };
        model.set_param(p.name, v).unwrap();
    }
}

fn tree_check<const N: usize>(name: &str, cases: usize) {
    let mut rng = Rng(0x7ee5_0001 ^ name.len() as u64);
    let mut model = find(name).unwrap();
    assert_eq!(model.info().dof(), N);
    let mut worst = [0.0f64; 4];
    let mut worst_switching = 0.0f64;
    for _ in 0..cases {
        randomise(model.as_mut(), &mut rng);
        let tr = tree_of(name, model.as_ref());
        let t = rng.uniform(0.0, 10.0);
        let q: [f64; N] = std::array::from_fn(|_| rng.uniform(-0.5, 0.5));
        let qd: [f64; N] = std::array::from_fn(|_| rng.uniform(-5.0, 5.0));
        let vq: [f64; N] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
        let vqd: [f64; N] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));

        let (mut m, mut f, mut jq, mut jqd) = (vec![0.0; N * N], vec![0.0; N], vec![0.0; N * N], vec![0.0; N * N]);
        model.mass_matrix(t, &q, &mut m);
        model.forces(t, &q, &qd, &mut f);
        model.forces_jacobian_q(t, &q, &qd, &mut jq);
        model.forces_jacobian_qdot(t, &q, &qd, &mut jqd);
        let e = model.energies(t, &q, &qd);
        let jv: Vec<f64> = (0..N).map(|i| (0..N).map(|j| jq[i + N * j] * vq[j] + jqd[i + N * j] * vqd[j]).sum()).collect();

        let m_ref = mass_matrix(&tr, t, &q, &qd);
        let qdual: [Dual64; N] = std::array::from_fn(|i| Dual64::new(q[i], vq[i]));
        let qddual: [Dual64; N] = std::array::from_fn(|i| Dual64::new(qd[i], vqd[i]));
        let (fd, pd) = forces(&tr, Dual64::from(t), &qdual, &qddual);
        let f_ref: Vec<f64> = fd.iter().map(|x| x.re).collect();
        let jv_ref: Vec<f64> = fd.iter().map(|x| x.eps).collect();
        let (k, v) = energies(&tr, t, &q, &qd);
        let h = (0..N).map(|i| qd[i] * pd[i].re).sum::<f64>() - (k - v);
        let f_scale = f_ref.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let errs = [rel_err(&m, &m_ref, 0.0), rel_err(&f, &f_ref, 0.0), rel_err(&jv, &jv_ref, f_scale), rel_err(&[e.kinetic, e.potential, e.jacobi], &[k, v, h], 0.0)];
        // The switching functions: every point's chordwise velocity (the small-angle form).
        let g_ref = aero_switching(&tr, t, &q, &qd);
        assert_eq!(model.switching_count(), g_ref.len(), "{name}: one switching function per quadrature point");
        let mut g = vec![0.0; g_ref.len()];
        model.switching(t, &q, &qd, &mut g);
        let g_err = rel_err(&g, &g_ref, 0.0);
        assert!(g_err < TOL, "{name}: the switching functions differ from the sections' u_c by {g_err:e}");
        worst_switching = worst_switching.max(g_err);
        for (w, (err, what)) in worst.iter_mut().zip(errs.iter().zip(["M", "F", "dF/dq v + dF/dq' v'", "energies (T, V, h)"])) {
            *w = w.max(*err);
            assert!(*err < TOL, "{name}: {what} differs from the AD reference by {err:e} at t = {t}, q = {q:?}, q' = {qd:?}");
        }
    }
    println!("{name}: worst relative errors vs AD (M, F, J v, energies) {worst:?}, switching functions {worst_switching:e}");
}

/// The nested dual numbers of the larger trees are big stack values: run on a thread with room.
fn with_big_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new().stack_size(1 << 30).spawn(f).unwrap().join().unwrap();
}

#[test]
fn articulated_blade_matches_an_independent_derivation() {
    with_big_stack(|| tree_check::<3>("articulated_blade", 200));
}

/// The aerodynamic forces too: section positions and velocities from the kinematics written here,
/// generalised forces by virtual work with exact `dp/dq`.
#[test]
fn articulated_blade_with_aerodynamics_matches_an_independent_derivation() {
    with_big_stack(|| {
        tree_check::<3>("articulated_blade_aero", 200);
        tree_check::<1>("flap_blade_aero", 200);
        tree_check::<6>("ground_resonance_aero", 50);
    });
}

#[test]
fn rotors_match_an_independent_derivation() {
    with_big_stack(|| {
        tree_check::<6>("ground_resonance_hammond", 100);
        tree_check::<5>("ground_resonance_three_blades", 50);
        tree_check::<4>("ground_resonance_two_blades", 50);
        tree_check::<8>("paper_rotor_lag_flap", 50);
        tree_check::<6>("ground_resonance_roll_pitch", 50);
    });
}

#[test]
fn uniform_lag_flap_16_matches_an_independent_derivation() {
    with_big_stack(|| tree_check::<32>("uniform_lag_flap_16", 3));
}

#[test]
fn uniform_lfp_20_matches_an_independent_derivation() {
    with_big_stack(|| tree_check::<60>("uniform_lfp_20", 2));
}

