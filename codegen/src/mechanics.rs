//! What the derivation differentiates: point masses at positions in the
//! derivation's angles, springs, dampers and gravity ([`Mechanics`]), built
//! from a validated description. Explicit descriptions give their points as
//! they are; a chain is expanded here, after validation, by its convention
//! (`blade_schema::chain`; `docs/model-description.md`, "Chains").
//!
//! # Compound angles
//!
//! Consecutive rotations about the same axis are merged, and each link's
//! position is written in the accumulated angle of its run
//! (`phi_i = offset_i + q_i + phi_previous`). A flap chain without sweep offsets
//! is then a planar chain in absolute link angles, whose kinetic energy has
//! `O(N^2)` terms per mass instead of the nested angle-sum expansions of
//! relative angles. See [`CompoundAngles`].

use blade_schema::{Ast, Body, Chain, Damper, Description, FlapAngles, Func, Gravity, Hinge, Mass, Point, Spring, Turn};

/// Compound hinge angles of a chain: the positions are written in angles
/// `phi_k = offset_k + q_k + phi_previous(k)`, the accumulated angle of a run of
/// hinges about the same axis. `phi = S (q + offset)` with `S` unit lower
/// triangular; the derivation works in `phi` and the emitted code maps back with
/// `M_q = S^T M_phi S`, `F_q = S^T F_phi`.
#[derive(Debug, Clone)]
pub struct CompoundAngles {
    /// Names of the compound angles in positions, one per coordinate (`phi__beta_1`).
    pub names: Vec<String>,
    /// The previous coordinate of the same run, if any.
    pub previous: Vec<Option<usize>>,
    /// Equilibrium offsets (rad, parameters only), if any.
    pub offsets: Vec<Option<Ast>>,
}

/// Point masses, springs, dampers and gravity of a model.
#[derive(Debug, Clone)]
pub struct Mechanics {
    /// Points with inertial positions (in compound angles for chains).
    pub points: Vec<Point>,
    /// Point masses.
    pub masses: Vec<Mass>,
    /// Uniform gravity, if any.
    pub gravity: Option<Gravity>,
    /// Torsional springs on the coordinates.
    pub springs: Vec<Spring>,
    /// Rayleigh dampers on the coordinates.
    pub dampers: Vec<Damper>,
    /// For chains: the compound angles the positions are written in.
    pub compound: Option<CompoundAngles>,
}

impl Mechanics {
    /// The mechanics of a validated description.
    pub fn of(d: &Description) -> Mechanics {
        match &d.body {
            Body::Points(p) => Mechanics {
                points: p.points.clone(),
                masses: p.masses.clone(),
                gravity: d.gravity.clone(),
                springs: p.springs.clone(),
                dampers: p.dampers.clone(),
                compound: None,
            },
            Body::Chain(c) => expand(d, c),
            // `admissible_paths` never sends a tree to the closed form.
            Body::Tree(_) => Mechanics { points: Vec::new(), masses: Vec::new(), gravity: None, springs: Vec::new(), dampers: Vec::new(), compound: None },
        }
    }
}

/// The axes the closed form rotates about, and the sign of a hinge's angle about its named axis
/// ([`Hinge::axis`]: lag `+z`, flap `-x`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Z,
    X,
}

/// The closed form's axis of a hinge and the sign of its angle (`Rot(-x, q) = Rx(-q)`).
fn axis_of(hinge: Hinge) -> (Axis, f64) {
    match hinge.axis() {
        [0.0, 0.0, s] => (Axis::Z, s),
        [s, 0.0, 0.0] => (Axis::X, s),
        _ => unreachable!("pitch hinges are derived recursively (`closed_form_admissible`)"),
    }
}

/// Expands the links into positions in compound angles (see the module docs).
fn expand(d: &Description, chain: &Chain) -> Mechanics {
    let n = chain.links.len();
    let phi_names: Vec<String> = d.coordinates.iter().map(|c| format!("phi__{}", c.name)).collect();
    let phi = |k: usize| Ast::Sym { name: phi_names[k].clone(), offset: 0 };
    let omega_t = mul(chain.rotor_speed.clone(), Ast::Sym { name: "t".into(), offset: 0 });
    let absolute = chain.flap_angles == FlapAngles::Absolute;
    let mut previous = vec![None; n];
    let mut directions: Vec<[Ast; 3]> = Vec::with_capacity(n);
    // A run: axis, fixed (parameter or time) angle terms, the last link in it.
    struct Run {
        axis: Axis,
        fixed: Vec<Ast>,
        last: Option<usize>,
    }
    let run_angle = |run: &Run| -> Ast {
        let mut a = run.fixed.iter().cloned().fold(num(0.0), add);
        if let Some(k) = run.last {
            let sign = axis_of(chain.links[k].hinge).1;
            a = if sign > 0.0 { add(a, phi(k)) } else { sub(a, phi(k)) };
        }
        a
    };
    if absolute {
        let (mut last_lag, mut last_flap) = (None, None);
        let mut sweeps: Vec<Ast> = Vec::new();
        for (i, link) in chain.links.iter().enumerate() {
            if let Some(g) = &link.sweep {
                sweeps.push(neg(g.clone()));
            }
            match axis_of(link.hinge).0 {
                Axis::Z => {
                    previous[i] = last_lag;
                    last_lag = Some(i);
                }
                Axis::X => last_flap = Some(i),
            }
            let mut fixed = vec![omega_t.clone()];
            fixed.extend(sweeps.iter().cloned());
            let mut rs = vec![Run { axis: Axis::Z, fixed, last: last_lag }];
            if last_flap.is_some() {
                rs.push(Run { axis: Axis::X, fixed: Vec::new(), last: last_flap });
            }
            directions.push(rotate(rs.iter().map(|r| (r.axis, run_angle(r)))));
        }
    } else {
        // Relative angles: the chain's rotations, consecutive ones about one axis in one run.
        let mut runs: Vec<Run> = Vec::new();
        for r in chain.rotations() {
            let axis = axis_of(r.axis).0;
            match r.turn {
                Turn::Spin => runs.push(Run { axis, fixed: vec![omega_t.clone()], last: None }),
                Turn::Sweep { angle, .. } => match runs.last_mut() {
                    Some(run) if !r.new_run => run.fixed.push(neg(angle.clone())),
                    _ => runs.push(Run { axis, fixed: vec![neg(angle.clone())], last: None }),
                },
                Turn::Hinge { link } => {
                    match runs.last_mut() {
                        Some(run) if !r.new_run => {
                            previous[link] = run.last;
                            run.last = Some(link);
                        }
                        _ => runs.push(Run { axis, fixed: Vec::new(), last: Some(link) }),
                    }
                    directions.push(rotate(runs.iter().map(|r| (r.axis, run_angle(r)))));
                }
            }
        }
    }

    // Positions: h_1 = a Rz(Omega t) u0; mass_i = h_i + r_i d_i; h_{i+1} = h_i + l_i d_i.
    let mut hinge_at = rotate([(Axis::Z, omega_t.clone())].into_iter()).map(|c| mul(chain.hub_radius.clone(), c));
    let mut points = Vec::new();
    let mut masses = Vec::new();
    if let Some(m) = &chain.hub_mass {
        points.push(Point { name: "hub".into(), position: hinge_at.clone() });
        masses.push(Mass { point: points.len() - 1, mass: m.clone() });
    }
    let mut springs = Vec::new();
    let mut dampers = Vec::new();
    for (i, (link, dir)) in chain.links.iter().zip(&directions).enumerate() {
        let at = |len: &Ast| -> [Ast; 3] { [0, 1, 2].map(|k| add(hinge_at[k].clone(), mul(len.clone(), dir[k].clone()))) };
        if !is_zero(&link.mass) {
            points.push(Point { name: format!("mass_{}", d.coordinates[i].name), position: at(&link.hinge_to_mass) });
            masses.push(Mass { point: points.len() - 1, mass: link.mass.clone() });
        }
        if let Some(l) = &link.hinge_to_next {
            hinge_at = at(l);
        }
        if !is_zero(&link.spring) {
            springs.push(Spring { coordinate: i, stiffness: link.spring.clone(), rest: None });
        }
        if !is_zero(&link.damper) {
            dampers.push(Damper { coordinate: i, coefficient: link.damper.clone() });
        }
    }
    let offsets = chain.links.iter().map(|l| l.offset.clone()).collect();
    Mechanics { points, masses, gravity: d.gravity.clone(), springs, dampers, compound: Some(CompoundAngles { names: phi_names, previous, offsets }) }
}

/// `R_1 R_2 ... R_k u0` for rotations `(axis, angle)` listed left to right.
fn rotate(rotations: impl DoubleEndedIterator<Item = (Axis, Ast)>) -> [Ast; 3] {
    let mut v = [num(0.0), num(-1.0), num(0.0)];
    for (axis, angle) in rotations.rev() {
        let (s, c) = (Ast::Call(Func::Sin, Box::new(angle.clone())), Ast::Call(Func::Cos, Box::new(angle)));
        let [x, y, z] = v;
        v = match axis {
            Axis::Z => [sub(mul(c.clone(), x.clone()), mul(s.clone(), y.clone())), add(mul(s, x), mul(c, y)), z],
            Axis::X => [x, sub(mul(c.clone(), y.clone()), mul(s.clone(), z.clone())), add(mul(s, y), mul(c, z))],
        };
    }
    v
}

fn num(v: f64) -> Ast {
    Ast::Num(v)
}

fn is_zero(a: &Ast) -> bool {
    matches!(a, Ast::Num(v) if *v == 0.0)
}

fn is_one(a: &Ast) -> bool {
    matches!(a, Ast::Num(v) if *v == 1.0)
}

fn add(a: Ast, b: Ast) -> Ast {
    match (is_zero(&a), is_zero(&b)) {
        (true, _) => b,
        (_, true) => a,
        _ => Ast::Add(Box::new(a), Box::new(b)),
    }
}

fn neg(a: Ast) -> Ast {
    match a {
        Ast::Num(v) => Ast::Num(-v),
        Ast::Neg(inner) => *inner,
        other => Ast::Neg(Box::new(other)),
    }
}

fn sub(a: Ast, b: Ast) -> Ast {
    match (is_zero(&a), is_zero(&b)) {
        (_, true) => a,
        (true, _) => neg(b),
        _ => Ast::Sub(Box::new(a), Box::new(b)),
    }
}

fn mul(a: Ast, b: Ast) -> Ast {
    if is_zero(&a) || is_zero(&b) {
        return num(0.0);
    }
    match (&a, &b) {
        _ if is_one(&a) => b,
        _ if is_one(&b) => a,
        (Ast::Num(x), _) if *x == -1.0 => neg(b),
        (_, Ast::Num(y)) if *y == -1.0 => neg(a),
        _ => Ast::Mul(Box::new(a), Box::new(b)),
    }
}
