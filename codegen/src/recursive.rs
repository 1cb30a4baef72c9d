//! The recursive derivation: the computer algebra forms each joint's local
//! quantities (its rotation `C Rot(a, preset + q)`, axis, position, the rate
//! and acceleration of a prescribed motion, spring forces from potentials),
//! and [`crate::spatial`] composes them down and up the tree into shared
//! intermediates. Runs on the Symbolica worker thread like the closed form.

use std::time::Instant;

use symbolica::atom::{Atom, AtomCore};

use blade_schema::{Ast, Description, JointKind, JointSpring, Motion};

use crate::error::CodegenError;
use crate::graph::{M3, V3};
use crate::ir::{DerivedModel, Expr, Form, Leaf};
use crate::rational::Rational;
use crate::spatial::{self, Local, LocalBody, LocalJoint, LocalSpring};
use crate::symbolic::{rational_atom, Deriver, TrigBasis};

type A3 = [Atom; 3];
type A33 = [[Atom; 3]; 3];

fn num(v: i64) -> Atom {
    Atom::num(v)
}

fn identity() -> A33 {
    std::array::from_fn(|i| std::array::from_fn(|j| num(i64::from(i == j))))
}

fn mat_mul(a: &A33, b: &A33) -> A33 {
    std::array::from_fn(|i| std::array::from_fn(|j| Atom::add_many((0..3).map(|k| &a[i][k] * &b[k][j]).collect::<Vec<_>>().iter())))
}

fn mat_vec(a: &A33, x: &A3) -> A3 {
    std::array::from_fn(|i| Atom::add_many((0..3).map(|k| &a[i][k] * &x[k]).collect::<Vec<_>>().iter()))
}

fn transpose(a: &A33) -> A33 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i].clone()))
}

/// Rodrigues: `Rot(a, p) = cos p 1 + sin p [a]x + (1 - cos p) a a^T` for a unit `a`.
fn rotation(a: &A3, angle: &Atom) -> A33 {
    let (s, c) = (angle.sin(), angle.cos());
    let one_minus = num(1) - &c;
    let cross: A33 = [[num(0), -&a[2], a[1].clone()], [a[2].clone(), num(0), -&a[0]], [-&a[1], a[0].clone(), num(0)]];
    std::array::from_fn(|i| std::array::from_fn(|j| {
        let diagonal = if i == j { c.clone() } else { num(0) };
        diagonal + &s * &cross[i][j] + &one_minus * &a[i] * &a[j]
    }))
}

impl Deriver {
    fn atoms3(&self, v: &[Ast; 3]) -> Result<A3, CodegenError> {
        Ok([self.atom(&v[0])?, self.atom(&v[1])?, self.atom(&v[2])?])
    }

    fn ir_expanded(&self, a: &Atom) -> Result<Expr, CodegenError> {
        self.ir(a.expand().as_view())
    }

    fn ir3(&self, v: &A3) -> Result<V3, CodegenError> {
        Ok([self.ir_expanded(&v[0])?, self.ir_expanded(&v[1])?, self.ir_expanded(&v[2])?])
    }

    fn ir33(&self, m: &A33) -> Result<M3, CodegenError> {
        Ok([self.ir3(&m[0])?, self.ir3(&m[1])?, self.ir3(&m[2])?])
    }

    /// The fixed orientation `C = Rot(lag, lag_turn) Rot(flap, flap_turn) Rot(pitch, pitch_turn)`.
    fn orientation(&self, j: &blade_schema::Joint) -> Result<A33, CodegenError> {
        let mut c = identity();
        if let Some(t) = &j.lag_turn {
            c = mat_mul(&c, &rotation(&[num(0), num(0), num(1)], &self.atom(t)?));
        }
        if let Some(t) = &j.flap_turn {
            c = mat_mul(&c, &rotation(&[num(-1), num(0), num(0)], &self.atom(t)?));
        }
        if let Some(t) = &j.pitch_turn {
            c = mat_mul(&c, &rotation(&[num(0), num(-1), num(0)], &self.atom(t)?));
        }
        Ok(c)
    }
}

/// Derives a tree's equations recursively.
/// Runs on the caller's thread: call it through [`crate::symbolic::run_on_worker`].
pub(crate) fn derive(desc: &Description) -> Result<DerivedModel, CodegenError> {
    let Some(tree) = desc.body.tree() else {
        return Err(CodegenError::Internal { model: desc.name.clone(), message: "the recursive derivation needs a tree or a chain in relative angles".into() });
    };
    let names: Vec<String> = desc.coordinates.iter().map(|c| c.name.clone()).collect();
    let d = Deriver::new(desc, &names)?;
    let (d, tree) = (&d, &tree);
    let start = Instant::now();
    let mut joints = Vec::with_capacity(tree.joints.len());
    let mut root_frame: Option<(A33, A3)> = None;
    for (k, j) in tree.joints.iter().enumerate() {
        let axis = d.atoms3(&j.axis)?;
        // An axis written with expressions is normalised (numbers and names already are).
        let numeric = j.axis.iter().all(|a| matches!(a, Ast::Num(_)));
        let axis = if numeric || j.kind == JointKind::Fixed {
            axis
        } else {
            let norm = Atom::add_many(axis.iter().map(|a| a * a).collect::<Vec<_>>().iter()).sqrt();
            axis.map(|a| a / &norm)
        };
        let c = d.orientation(j)?;
        let offset = d.atoms3(&j.offset)?;
        let preset = j.preset.as_ref().map(|p| d.atom(p)).transpose()?;
        let with_preset = |x: Atom| match &preset {
            Some(p) => p + x,
            None => x,
        };
        let (motion, rate, accel, coordinate, prescribed) = match &j.motion {
            Motion::Coordinate(i) => (with_preset(Atom::var(d.syms.q[*i])), Atom::var(d.syms.qd[*i]), num(0), Some(*i), false),
            Motion::Prescribed(e) => {
                let m = d.atom(e)?;
                let rate = m.derivative(d.syms.t);
                let accel = rate.derivative(d.syms.t);
                (with_preset(m), rate, accel, None, true)
            }
            Motion::None => (num(0), num(0), num(0), None, false),
        };
        let axis_parent = mat_vec(&c, &axis);
        let (rotation_local, position) = match j.kind {
            JointKind::Revolute => (mat_mul(&c, &rotation(&axis, &motion)), offset),
            JointKind::Prismatic => (c.clone(), std::array::from_fn(|i| &offset[i] + &axis_parent[i] * &motion)),
            JointKind::Fixed => (c.clone(), offset),
        };
        if k == 0 {
            root_frame = Some((rotation_local.clone(), position.clone()));
        }
        joints.push(LocalJoint {
            parent: j.parent,
            kind: j.kind,
            coordinate,
            rotation: d.ir33(&rotation_local)?,
            axis_parent: d.ir3(&axis_parent)?,
            axis_child: d.ir3(&axis)?,
            position: d.ir3(&position)?,
            rate: d.ir_expanded(&rate)?,
            prescribed,
            accel: d.ir_expanded(&accel)?,
        });
    }
    // The reference frame is the root joint's child's: the inertial origin and
    // gravity seen from it, brought to trigonometric normal form so that a
    // steady spin about the gravity axis leaves no trace of `t`.
    let (root_rotation, root_position) = root_frame.expect("a tree has a root joint");
    let to_reference = transpose(&root_rotation);
    let origin = mat_vec(&to_reference, &root_position);
    let gravity = match &desc.gravity {
        Some(g) => {
            let acc = d.atom(&g.acceleration)?;
            let dir: A3 = std::array::from_fn(|k| decimal_atom(g.direction[k]) * &acc);
            Some(mat_vec(&to_reference, &dir))
        }
        None => None,
    };
    // The air's velocity in the reference frame: the free stream against the flight along the
    // heading, and the inflow down along -z of the ground.
    let air = match &desc.aerodynamics {
        Some(a) => {
            let forward = d.atom(&a.forward)?;
            let stream: A3 = [-(decimal_atom(a.heading[0]) * &forward), -(decimal_atom(a.heading[1]) * &forward), -(decimal_atom(a.heading[2]) * &forward) - d.atom(&a.inflow)?];
            Some(mat_vec(&to_reference, &stream))
        }
        None => None,
    };
    let up = desc.aerodynamics.as_ref().map(|_| mat_vec(&to_reference, &[num(0), num(0), num(1)]));
    let mut frame_exprs: Vec<Atom> = origin.to_vec();
    if let Some(g) = &gravity {
        frame_exprs.extend(g.iter().cloned());
    }
    if let Some(a) = &air {
        frame_exprs.extend(a.iter().cloned());
    }
    if let Some(u) = &up {
        frame_exprs.extend(u.iter().cloned());
    }
    let basis = TrigBasis::from_expressions(d, frame_exprs.iter())?;
    let normal3 = |v: &A3| -> Result<V3, CodegenError> {
        Ok([d.ir(basis.normal_form(d, &v[0])?.as_view())?, d.ir(basis.normal_form(d, &v[1])?.as_view())?, d.ir(basis.normal_form(d, &v[2])?.as_view())?])
    };
    let root_origin = normal3(&origin)?;
    let gravity = gravity.as_ref().map(normal3).transpose()?;
    let aero = match (&desc.aerodynamics, &air, &up) {
        (Some(a), Some(air), Some(up)) => Some(local_aero(d, desc, a, [normal3(air)?, normal3(up)?])?),
        _ => None,
    };

    let bodies = tree
        .bodies
        .iter()
        .map(|b| {
            let i = &b.inertia;
            Ok(LocalBody {
                mass: d.ir_expanded(&d.atom(&b.mass)?)?,
                com: d.ir3(&d.atoms3(&b.com)?)?,
                inertia: [
                    d.ir_expanded(&d.atom(&i.xx)?)?,
                    d.ir_expanded(&d.atom(&i.yy)?)?,
                    d.ir_expanded(&d.atom(&i.zz)?)?,
                    d.ir_expanded(&d.atom(&i.xy)?)?,
                    d.ir_expanded(&d.atom(&i.xz)?)?,
                    d.ir_expanded(&d.atom(&i.yz)?)?,
                ],
            })
        })
        .collect::<Result<Vec<_>, CodegenError>>()?;

    let half = rational_atom(Rational::new(1, 2));
    let mut springs = Vec::new();
    let mut dampers = Vec::new();
    for j in &tree.joints {
        let Motion::Coordinate(i) = j.motion else { continue };
        let q = Atom::var(d.syms.q[i]);
        if let Some(spring) = &j.spring {
            let potential = match spring {
                JointSpring::Linear { stiffness, rest } => {
                    let k = d.atom(stiffness)?;
                    let stretch = match rest {
                        Some(r) => &q - d.atom(r)?,
                        None => q.clone(),
                    };
                    &half * &k * &stretch * &stretch
                }
                JointSpring::Potential(v) => d.atom(v)?,
            };
            let force = -potential.derivative(d.syms.q[i]);
            springs.push(LocalSpring { forces: vec![(i, d.ir_expanded(&force)?)], potential: d.ir_expanded(&potential)? });
        }
        if let Some(c) = &j.damper {
            let f = -d.atom(c)? * Atom::var(d.syms.qd[i]);
            dampers.push((i, d.ir_expanded(&f)?));
        }
    }

    for v in &tree.potentials {
        let potential = d.atom(&v.expression)?;
        let forces = v.coordinates.iter().map(|&i| Ok((i, d.ir_expanded(&-potential.derivative(d.syms.q[i]))?))).collect::<Result<Vec<_>, CodegenError>>()?;
        springs.push(LocalSpring { forces, potential: d.ir_expanded(&potential)? });
    }

    let names = tree.joints.iter().zip(&tree.bodies).map(|(j, b)| (j.name.clone(), b.name.clone())).collect();
    let local = Local { dof: desc.coordinates.len(), joints, bodies, names, gravity, root_origin, springs, dampers, aero };
    let out = spatial::recursive(&local);
    let model = DerivedModel {
        header: crate::ir::Header::of(desc),
        time_dependent: false,
        mass_matrix: out.mass_matrix,
        forces: out.forces,
        form: Form::Recursive { intermediates: out.intermediates, mass_factors: out.mass_factors, mass_parent: out.mass_parent, energy_parts: [out.kinetic, out.potential, out.kinetic_prescribed], accelerations: out.accelerations, aerodynamics: out.aerodynamics, switching: out.switching, labels: out.labels },
        compound: None,
        derivation_seconds: 0.0,
    };
    let mut model = model;
    model.time_dependent = mentions_time(&model);
    check_mass_matrix(&model, desc)?;
    model.derivation_seconds = start.elapsed().as_secs_f64();
    Ok(model)
}

/// The sections' quadrature points and coefficients: `r_g = from + (to - from)(x_g + 1)/2` with
/// weight `(to - from) w_g/2` for the Gauss-Legendre nodes `x_g` and weights `w_g` on `[-1, 1]`.
fn local_aero(d: &Deriver, desc: &Description, a: &blade_schema::aero::Aerodynamics, [air, up]: [V3; 2]) -> Result<spatial::LocalAero, CodegenError> {
    let nodes = blade_schema::aero::gauss_legendre(a.points);
    let rho = d.atom(&a.density)?;
    let half = rational_atom(Rational::new(1, 2));
    let mut sections = Vec::with_capacity(a.sections.len());
    let vec3 = |v: [f64; 3]| -> Result<V3, CodegenError> { d.ir3(&v.map(decimal_atom)) };
    for s in &a.sections {
        let normal = [s.span[1] * s.leading[2] - s.span[2] * s.leading[1], s.span[2] * s.leading[0] - s.span[0] * s.leading[2], s.span[0] * s.leading[1] - s.span[1] * s.leading[0]];
        let (from, to) = (d.atom(&s.from)?, d.atom(&s.to)?);
        let length = &to - &from;
        let points = nodes
            .iter()
            .map(|&(x, w)| {
                let r = &from + &length * &half * (decimal_atom(x) + num(1));
                let weight = &length * &half * decimal_atom(w);
                Ok((d.ir_expanded(&r)?, d.ir_expanded(&weight)?))
            })
            .collect::<Result<Vec<_>, CodegenError>>()?;
        let chord = d.atom(&s.chord)?;
        let mut pitch = d.atom(&s.pitch)?;
        if let Some(c) = &s.cyclic {
            pitch += d.atom(c)?;
        }
        let lift = &half * &rho * &chord * d.atom(&s.lift_slope)?;
        let drag = &half * &rho * &chord * d.atom(&s.drag)?;
        sections.push(spatial::LocalSection {
            body: s.body,
            span: vec3(s.span)?,
            leading: vec3(s.leading)?,
            normal: vec3(normal)?,
            points,
            lift: d.ir_expanded(&lift)?,
            drag: d.ir_expanded(&drag)?,
            pitch: d.ir_expanded(&pitch)?,
            twist: d.ir_expanded(&d.atom(&s.twist)?)?,
            ac: d.ir_expanded(&d.atom(&s.ac_offset)?)?,
            moment: d.ir_expanded(&(&half * &rho * &chord * &chord * d.atom(&s.moment)?))?,
        });
    }
    // The operating values momentum theory needs (spatial::AERO_OUTPUTS).
    let (area, blades, climb) = match &a.momentum {
        Some(m) => {
            let disc = Ast::Mul(Box::new(Ast::Pi), Box::new(Ast::Pow(Box::new(m.radius.clone()), Box::new(Ast::Num(2.0)))));
            (d.atom(&disc)?, d.atom(&m.blades)?, d.atom(&m.climb)?)
        }
        None => (num(0), num(1), num(0)),
    };
    let (area, climb) = match &a.pitt_peters {
        // Pitt–Peters: the disc and the free stream's axial part down through it (momentum theory's
        // climb: the total inflow is the induced part and it).
        Some(pp) => {
            let disc = Ast::Mul(Box::new(Ast::Pi), Box::new(Ast::Pow(Box::new(pp.radius.clone()), Box::new(Ast::Num(2.0)))));
            (d.atom(&disc)?, d.atom(&a.inflow)?)
        }
        None => (area, climb),
    };
    let state = [d.ir_expanded(&rho)?, d.ir_expanded(&area)?, d.ir_expanded(&blades)?, d.ir_expanded(&climb)?, d.ir_expanded(&d.atom(&a.forward)?)?, d.ir_expanded(&d.atom(&a.inflow)?)?];
    let pitt_peters = a.pitt_peters.as_ref().map(|pp| pitt_peters(d, desc, a, pp)).transpose()?;
    Ok(spatial::LocalAero { air, up, state, form: a.form, sections, pitt_peters })
}

/// The parameter-only values of Pitt–Peters inflow ([`spatial::LocalPittPeters`]).
fn pitt_peters(d: &Deriver, desc: &Description, a: &blade_schema::aero::Aerodynamics, pp: &blade_schema::aero::PittPeters) -> Result<spatial::LocalPittPeters, CodegenError> {
    use blade_schema::aero::INFLOW_GAUGE;
    let speed = desc.rotor_speed.expect("the schema refuses Pitt–Peters inflow without a rotor speed");
    let b = |x: &Ast| Box::new(x.clone());
    let mul = |x: &Ast, y: &Ast| Ast::Mul(b(x), b(y));
    let div = |x: &Ast, y: &Ast| Ast::Div(b(x), b(y));
    let omega = Ast::Sym { name: desc.parameters[speed].name.clone(), offset: 0 };
    let r = &pp.radius;
    let tip = mul(&omega, r);
    let scale = mul(&mul(&mul(&a.density, &Ast::Pi), &mul(r, r)), &mul(&tip, &tip));
    // Pitt and Peters' apparent masses 8/(3 pi), 16/(45 pi), 16/(45 pi), exactly.
    let apparent_mass = [(8.0, 3.0), (16.0, 45.0), (16.0, 45.0)].map(|(n, m)| div(&Ast::Num(n), &mul(&Ast::Num(m), &Ast::Pi)));
    let ir = |x: &Ast| -> Result<crate::ir::Expr, CodegenError> { d.ir_expanded(&d.atom(x)?) };
    let apparent = [ir(&div(&mul(&scale, &apparent_mass[0]), &omega))?, ir(&div(&mul(&scale, &apparent_mass[1]), &omega))?, ir(&div(&mul(&scale, &apparent_mass[2]), &omega))?];
    let rate = mul(&Ast::Num(INFLOW_GAUGE), &omega);
    let state_mass = |m: &Ast| div(&mul(&scale, m), &mul(&omega, &rate));
    let masses = [ir(&state_mass(&apparent_mass[0]))?, ir(&state_mass(&apparent_mass[1]))?, ir(&state_mass(&apparent_mass[2]))?];
    let downstream = a.heading.map(|h| -h);
    let lateral = [-downstream[1], downstream[0], 0.0];
    let vec3 = |v: [f64; 3]| -> Result<V3, CodegenError> { d.ir3(&v.map(decimal_atom)) };
    Ok(spatial::LocalPittPeters {
        hub: pp.hub,
        coordinates: pp.coordinates,
        axes: [vec3(downstream)?, vec3(lateral)?],
        tip_speed: ir(&tip)?,
        inv_radius: ir(&div(&Ast::Num(1.0), r))?,
        scale: ir(&scale)?,
        inv_rate: ir(&div(&Ast::Num(1.0), &rate))?,
        apparent,
        masses,
        mu: ir(&div(&a.forward, &tip))?,
        free: ir(&div(&a.inflow, &tip))?,
    })
}

/// A number of the description (a node, a weight, an axis component) as an exact atom ([`Rational::nearest`]).
fn decimal_atom(v: f64) -> Atom {
    rational_atom(Rational::nearest(v))
}

/// Whether `M` or `F` read `t`, directly or through an intermediate.
fn mentions_time(m: &DerivedModel) -> bool {
    let defs = m.intermediates();
    let mut timed = vec![false; defs.len()];
    for (i, e) in defs.iter().enumerate() {
        timed[i] = reads(e, &|l| l == Leaf::Time || matches!(l, Leaf::Tmp(j) if timed[j]));
    }
    m.mass_matrix.iter().chain(&m.forces).any(|e| reads(e, &|l| l == Leaf::Time || matches!(l, Leaf::Tmp(j) if timed[j])))
}

fn reads(e: &Expr, f: &impl Fn(Leaf) -> bool) -> bool {
    match e {
        Expr::Num(_) | Expr::Pi => false,
        Expr::Leaf(l) => f(*l),
        Expr::Add(v) | Expr::Mul(v) => v.iter().any(|x| reads(x, f)),
        Expr::Pow(b, _) | Expr::Call(_, b) => reads(b, f),
        Expr::PowF(b, x) => reads(b, f) || reads(x, f),
    }
}

/// A coordinate whose diagonal mass-matrix entry vanishes at the defaults (the
/// straight configuration) moves no mass or inertia there: point masses on a
/// pitch axis, a massless subtree, a prismatic joint carrying nothing.
fn check_mass_matrix(m: &DerivedModel, desc: &Description) -> Result<(), CodegenError> {
    let n = m.dof();
    let params: Vec<f64> = m.header.parameters.iter().map(|p| p.default).collect();
    let values = crate::eval::eval_all::<f64>(m.intermediates(), &m.mass_matrix, &|l| match l {
        Leaf::Param(i) => params[i],
        Leaf::Time | Leaf::Q(_) | Leaf::Qd(_) => 0.0,
        Leaf::Ext(_) => 0.0,
        Leaf::Const(_) | Leaf::Tmp(_) => f64::NAN,
    });
    let scale = (0..n).map(|i| values[i + n * i].abs()).fold(0.0, f64::max);
    for i in 0..n {
        let mii = values[i + n * i];
        if mii.abs() <= 1e-12 * scale || !mii.is_finite() {
            return Err(CodegenError::SingularMassMatrix { model: desc.name.clone(), coordinate: desc.coordinates[i].name.clone() });
        }
    }
    Ok(())
}

