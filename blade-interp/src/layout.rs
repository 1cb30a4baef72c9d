//! A description compiled for evaluation: every expression resolved to indices
//! ([`Layout`]), and the parameter-only values evaluated at the current parameters
//! ([`Numbers`]).

use blade_schema::{Body, Description, JointKind, JointSpring, Motion};

use crate::eval::{Expr, Symbols};
use crate::math::{mat_mul, rotation_f64};
use crate::InterpError;

/// Names of a description: its parameters, its coordinates and `t`.
struct Names<'a>(&'a Description);

impl Symbols for Names<'_> {
    fn resolve(&self, name: &str) -> Option<Expr> {
        if name == "t" {
            return Some(Expr::T);
        }
        if let Some(i) = self.0.coordinates.iter().position(|c| c.name == name) {
            return Some(Expr::Q(i));
        }
        self.0.parameters.iter().position(|p| p.name == name).map(Expr::Param)
    }
}

fn compile(desc: &Description, ast: &blade_schema::Ast) -> Result<Expr, InterpError> {
    Expr::compile(ast, &Names(desc)).ok_or_else(|| InterpError::Unsupported { model: desc.name.clone(), what: format!("the expression `{ast}` reads a name that is neither a parameter nor a coordinate") })
}

fn compile3(desc: &Description, v: &[blade_schema::Ast; 3]) -> Result<[Expr; 3], InterpError> {
    Ok([compile(desc, &v[0])?, compile(desc, &v[1])?, compile(desc, &v[2])?])
}

fn optional(desc: &Description, a: &Option<blade_schema::Ast>) -> Result<Option<Expr>, InterpError> {
    a.as_ref().map(|a| compile(desc, a)).transpose()
}

/// How a joint moves.
#[derive(Debug, Clone)]
pub enum Drive {
    /// Coordinate `i`.
    Coordinate(usize),
    /// A prescribed motion of `t` and the parameters.
    Prescribed(Expr),
    /// A fixed joint.
    None,
}

/// A spring of one joint.
#[derive(Debug, Clone)]
pub enum SpringExpr {
    /// `V = k/2 (q - rest)^2`.
    Linear { stiffness: Expr, rest: Option<Expr> },
    /// `V(q)`.
    Potential(Expr),
}

/// A joint's expressions.
#[derive(Debug, Clone)]
pub struct JointExpr {
    pub parent: Option<usize>,
    pub kind: JointKind,
    pub axis: [Expr; 3],
    pub offset: [Expr; 3],
    /// Fixed turns about the lag, flap and pitch axes (the joint frame's `C`).
    pub turns: [Option<Expr>; 3],
    pub preset: Option<Expr>,
    pub drive: Drive,
    pub spring: Option<SpringExpr>,
    pub damper: Option<Expr>,
}

/// A body's expressions.
#[derive(Debug, Clone)]
pub struct BodyExpr {
    pub name: String,
    pub mass: Expr,
    pub com: [Expr; 3],
    /// `[xx, yy, zz, xy, xz, yz]` about the centre of mass in body axes.
    pub inertia: [Expr; 6],
}

/// A potential energy of several coordinates with the coordinates it reads.
#[derive(Debug, Clone)]
pub struct PotentialExpr {
    pub expression: Expr,
    pub coordinates: Vec<usize>,
}

/// A tree's expressions.
#[derive(Debug, Clone)]
pub struct TreeExpr {
    pub joints: Vec<JointExpr>,
    pub bodies: Vec<BodyExpr>,
    pub potentials: Vec<PotentialExpr>,
}

/// The explicit points' expressions.
#[derive(Debug, Clone)]
pub struct PointsExpr {
    /// Inertial positions of the points, `(name, [x, y, z])`.
    pub points: Vec<(String, [Expr; 3])>,
    /// `(point, mass)`.
    pub masses: Vec<(usize, Expr)>,
    /// `(coordinate, stiffness, rest)`.
    pub springs: Vec<(usize, Expr, Option<Expr>)>,
    /// `(coordinate, coefficient)`.
    pub dampers: Vec<(usize, Expr)>,
}

/// What moves.
#[derive(Debug, Clone)]
pub enum Form {
    Tree(TreeExpr),
    Points(PointsExpr),
}

/// A description compiled for evaluation.
#[derive(Debug, Clone)]
pub struct Layout {
    pub form: Form,
    /// Gravity: the acceleration and its unit direction.
    pub gravity: Option<(Expr, [f64; 3])>,
}

impl Layout {
    /// Compiles a validated description; refuses what the interpreter does not evaluate.
    pub fn of(desc: &Description) -> Result<Layout, InterpError> {
        let unsupported = |what: &str| InterpError::Unsupported { model: desc.name.clone(), what: what.to_owned() };
        if desc.aerodynamics.is_some() {
            return Err(unsupported("its [aerodynamics] sections are evaluated by the derived code only; run `cargo xtask derive` and use the model by name"));
        }
        let form = match &desc.body {
            Body::Points(p) => Form::Points(PointsExpr {
                points: p.points.iter().map(|pt| Ok((pt.name.clone(), compile3(desc, &pt.position)?))).collect::<Result<_, InterpError>>()?,
                masses: p.masses.iter().map(|m| Ok((m.point, compile(desc, &m.mass)?))).collect::<Result<_, InterpError>>()?,
                springs: p.springs.iter().map(|s| Ok((s.coordinate, compile(desc, &s.stiffness)?, optional(desc, &s.rest)?))).collect::<Result<_, InterpError>>()?,
                dampers: p.dampers.iter().map(|d| Ok((d.coordinate, compile(desc, &d.coefficient)?))).collect::<Result<_, InterpError>>()?,
            }),
            body => {
                let Some(tree) = body.tree() else {
                    return Err(unsupported("a chain in absolute flap angles is derived in closed form only; write it in relative angles or use the derived model by name"));
                };
                let joints = tree
                    .joints
                    .iter()
                    .map(|j| {
                        Ok(JointExpr {
                            parent: j.parent,
                            kind: j.kind,
                            axis: compile3(desc, &j.axis)?,
                            offset: compile3(desc, &j.offset)?,
                            turns: [optional(desc, &j.lag_turn)?, optional(desc, &j.flap_turn)?, optional(desc, &j.pitch_turn)?],
                            preset: optional(desc, &j.preset)?,
                            drive: match &j.motion {
                                Motion::Coordinate(i) => Drive::Coordinate(*i),
                                Motion::Prescribed(e) => Drive::Prescribed(compile(desc, e)?),
                                Motion::None => Drive::None,
                            },
                            spring: match &j.spring {
                                None => None,
                                Some(JointSpring::Linear { stiffness, rest }) => Some(SpringExpr::Linear { stiffness: compile(desc, stiffness)?, rest: optional(desc, rest)? }),
                                Some(JointSpring::Potential(v)) => Some(SpringExpr::Potential(compile(desc, v)?)),
                            },
                            damper: optional(desc, &j.damper)?,
                        })
                    })
                    .collect::<Result<Vec<_>, InterpError>>()?;
                let bodies = tree
                    .bodies
                    .iter()
                    .map(|b| {
                        let i = &b.inertia;
                        Ok(BodyExpr {
                            name: b.name.clone(),
                            mass: compile(desc, &b.mass)?,
                            com: compile3(desc, &b.com)?,
                            inertia: [compile(desc, &i.xx)?, compile(desc, &i.yy)?, compile(desc, &i.zz)?, compile(desc, &i.xy)?, compile(desc, &i.xz)?, compile(desc, &i.yz)?],
                        })
                    })
                    .collect::<Result<Vec<_>, InterpError>>()?;
                let potentials = tree.potentials.iter().map(|v| Ok(PotentialExpr { expression: compile(desc, &v.expression)?, coordinates: v.coordinates.clone() })).collect::<Result<Vec<_>, InterpError>>()?;
                Form::Tree(TreeExpr { joints, bodies, potentials })
            }
        };
        let gravity = desc.gravity.as_ref().map(|g| Ok::<_, InterpError>((compile(desc, &g.acceleration)?, g.direction))).transpose()?;
        Ok(Layout { form, gravity })
    }

    /// The parameter-only values at `p`.
    pub fn numbers(&self, p: &[f64]) -> Numbers {
        let gravity = self.gravity.as_ref().map_or([0.0; 3], |(a, d)| {
            let a = a.constant(p);
            [a * d[0], a * d[1], a * d[2]]
        });
        let (joints, bodies) = match &self.form {
            Form::Points(_) => (Vec::new(), Vec::new()),
            Form::Tree(t) => (t.joints.iter().map(|j| JointNumbers::of(j, p)).collect(), t.bodies.iter().map(|b| BodyNumbers::of(b, p)).collect()),
        };
        Numbers { gravity, joints, bodies }
    }
}

/// A joint's parameter-only values.
#[derive(Debug, Clone)]
pub struct JointNumbers {
    /// The unit axis in the joint frame (zero for a fixed joint).
    pub axis: [f64; 3],
    /// The joint frame's position in the parent frame.
    pub offset: [f64; 3],
    /// The joint frame's orientation in the parent frame, `C`.
    pub orientation: [[f64; 3]; 3],
    /// Fixed part of the motion.
    pub preset: f64,
    /// Linear spring `(k, rest)`, if any.
    pub linear: Option<(f64, f64)>,
    /// Damper coefficient (0 without one).
    pub damper: f64,
}

/// The named axes of the fixed turns: lag `+z`, flap `-x`, pitch `-y`.
const TURN_AXES: [[f64; 3]; 3] = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];

impl JointNumbers {
    fn of(j: &JointExpr, p: &[f64]) -> JointNumbers {
        let raw = j.axis.clone().map(|a| a.constant(p));
        let norm = (raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2]).sqrt();
        let axis = if norm > 0.0 { raw.map(|a| a / norm) } else { [0.0; 3] };
        let mut orientation = crate::math::identity::<f64>();
        for (turn, axis) in j.turns.iter().zip(TURN_AXES) {
            if let Some(t) = turn {
                orientation = mat_mul(&orientation, &rotation_f64(axis, t.constant(p)));
            }
        }
        let linear = match &j.spring {
            Some(SpringExpr::Linear { stiffness, rest }) => Some((stiffness.constant(p), rest.as_ref().map_or(0.0, |r| r.constant(p)))),
            _ => None,
        };
        JointNumbers {
            axis,
            offset: j.offset.clone().map(|o| o.constant(p)),
            orientation,
            preset: j.preset.as_ref().map_or(0.0, |x| x.constant(p)),
            linear,
            damper: j.damper.as_ref().map_or(0.0, |c| c.constant(p)),
        }
    }
}

/// A body's parameter-only values.
#[derive(Debug, Clone)]
pub struct BodyNumbers {
    pub mass: f64,
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass in body axes.
    pub inertia: [[f64; 3]; 3],
}

impl BodyNumbers {
    fn of(b: &BodyExpr, p: &[f64]) -> BodyNumbers {
        let [xx, yy, zz, xy, xz, yz] = b.inertia.clone().map(|e| e.constant(p));
        BodyNumbers { mass: b.mass.constant(p), com: b.com.clone().map(|c| c.constant(p)), inertia: [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]] }
    }
}

/// Everything that depends on the parameters only.
#[derive(Debug, Clone)]
pub struct Numbers {
    /// The gravitational acceleration vector in the inertial frame.
    pub gravity: [f64; 3],
    pub joints: Vec<JointNumbers>,
    pub bodies: Vec<BodyNumbers>,
}
