//! The discretisation: rigid segments joined by hinge groups whose stiffness is the compliance
//! of the blade around them (the crate documentation states the method and its order).

use nalgebra::{Matrix3, Vector3};

use blade_schema::Hinge;

use crate::geometry::{integrate, Geometry};
use crate::properties::{BladeProperties, Field, PropertyError, RootHinge};

/// A degree of freedom of a hinge group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    /// Rotation about the group frame's normal `+z`.
    Lag,
    /// Rotation about its chordwise axis `-x`.
    Flap,
    /// Rotation about its span axis `-y`.
    Pitch,
    /// Sliding along the span axis `-y`.
    Axial,
}

impl Dof {
    /// The named axis of the joint (`lag`, `flap`, `pitch`).
    pub fn axis(self) -> &'static str {
        match self {
            Dof::Lag => "lag",
            Dof::Flap => "flap",
            Dof::Pitch | Dof::Axial => "pitch",
        }
    }
    /// The coordinate's prefix.
    pub fn prefix(self) -> &'static str {
        match self {
            Dof::Lag => "zeta",
            Dof::Flap => "beta",
            Dof::Pitch => "theta",
            Dof::Axial => "u",
        }
    }
    fn of(h: Hinge) -> Dof {
        match h {
            Hinge::Lag => Dof::Lag,
            Hinge::Flap => Dof::Flap,
            Hinge::Pitch => Dof::Pitch,
        }
    }
    /// Row of the rotation in hinge coordinates (`lag`, `flap`, `pitch`).
    fn row(self) -> usize {
        match self {
            Dof::Lag => 0,
            Dof::Flap => 1,
            Dof::Pitch | Dof::Axial => 2,
        }
    }
}

/// How a rotation of a group is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Holding {
    /// A hinge without a spring.
    Free,
    /// A hinge with a spring (N m/rad), in series with the blade's compliance there.
    Hinge(f64),
    /// The blade's compliance only.
    Elastic,
}

/// One degree of freedom of a group.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupDof {
    /// What moves.
    pub dof: Dof,
    /// The coordinate's name.
    pub coordinate: String,
    /// How it is held.
    pub holding: Holding,
    /// Damper (N m s/rad).
    pub damper: f64,
}

/// A rigid segment (or the hub): its mass properties in its body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Body name.
    pub name: String,
    /// Stations it spans.
    pub from: f64,
    /// End station.
    pub to: f64,
    /// kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass in body axes, kg m^2.
    pub inertia: Matrix3<f64>,
    /// The body frame (inertial axes at rest) and its origin.
    pub frame: Matrix3<f64>,
    /// Origin.
    pub origin: Vector3<f64>,
}

/// A hinge group: the joints at one station, carrying the next segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// 1-based joint number.
    pub number: usize,
    /// Station.
    pub at: f64,
    /// Position in the parent body frame.
    pub offset: Vector3<f64>,
    /// The fixed orientation in the parent frame: `C = Rot(lag, a) Rot(flap, b) Rot(pitch, c)`,
    /// `[a, b, c]`.
    pub turns: [f64; 3],
    /// A sweep written as a parameter (its name and value), instead of the lag turn.
    pub sweep_parameter: Option<(String, f64)>,
    /// Degrees of freedom, in joint order.
    pub dofs: Vec<GroupDof>,
    /// Stiffness of the rotations (in the order of the rotational `dofs`), N m/rad.
    pub stiffness: Vec<Vec<f64>>,
    /// Axial stiffness, N/m.
    pub axial: Option<f64>,
    /// Whether the rotations' energy is that of the rotation vector (three elastic rotations).
    pub rotation_vector: bool,
    /// The span whose compliance the group carries.
    pub span: (f64, f64),
    /// Whether it holds a hinge of the blade file (`[[hinge]]` or a hinged root).
    pub hinged: bool,
}

impl Group {
    /// The rotational degrees of freedom.
    pub fn rotations(&self) -> impl Iterator<Item = &GroupDof> {
        self.dofs.iter().filter(|d| d.dof != Dof::Axial)
    }
}

/// The discretised blade.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretisation {
    /// Masses inboard of the first joint (turning with the hub), if any.
    pub hub: Option<Segment>,
    /// Groups, root to tip; `groups[k]` carries `segments[k]`.
    pub groups: Vec<Group>,
    /// Segments.
    pub segments: Vec<Segment>,
}

impl Discretisation {
    /// Sum of the segments' masses (and the hub's), kg.
    pub fn total_mass(&self) -> f64 {
        self.segments.iter().map(|s| s.mass).sum::<f64>() + self.hub.as_ref().map_or(0.0, |h| h.mass)
    }

    /// The coordinates, in equation order.
    pub fn coordinates(&self) -> impl Iterator<Item = &GroupDof> {
        self.groups.iter().flat_map(|g| g.dofs.iter())
    }
}

/// The joints' stations: the elastic part from the first hinge (or the root) to the tip in
/// pieces between hinges and kinks, each piece with a share of the segments by its length
/// (at least one), equal within a piece; every segment split `refine` times.
pub fn stations(p: &BladeProperties) -> Result<Vec<f64>, PropertyError> {
    let start = p.root_hinges.first().map_or(0.0, |h| h.at);
    let mut hard: Vec<f64> = p.root_hinges.iter().map(|h| h.at).chain(p.kinks.iter().map(|k| k.at)).filter(|&s| s > start && s < p.length).collect();
    hard.push(start);
    hard.push(p.length);
    hard.sort_by(f64::total_cmp);
    hard.dedup();
    if p.segments == 0 {
        // A rigid blade: one body from each hinge to the next and from the last to the tip. A
        // kink away from a hinge would have to bend a body, and bodies are cut only at joints.
        if let Some(k) = p.kinks.iter().find(|k| k.at > start && k.at < p.length && !p.root_hinges.iter().any(|h| h.at == k.at)) {
            let pieces = hard.len() - 1;
            return Err(PropertyError::new(
                "segments",
                format!("a rigid blade (0 segments) has no joint at the kink at {} m, and its bodies are straight between joints; give at least {pieces} segments (with stiff joints for a rigid blade)", k.at),
            ));
        }
        return Ok(hard);
    }
    let pieces = hard.len() - 1;
    if p.segments < pieces {
        return Err(PropertyError::new("segments", format!("the hinges and kinks cut the blade into {pieces} pieces, each needing a segment; give at least {pieces} segments")));
    }
    // Largest remainder: each piece its share of N by length, at least one.
    let span = p.length - start;
    let ideal: Vec<f64> = hard.windows(2).map(|w| (w[1] - w[0]) / span * p.segments as f64).collect();
    let mut count: Vec<usize> = ideal.iter().map(|x| (x.floor() as usize).max(1)).collect();
    while count.iter().sum::<usize>() > p.segments {
        let k = (0..pieces).filter(|&k| count[k] > 1).min_by(|&a, &b| (ideal[a] - count[a] as f64).total_cmp(&(ideal[b] - count[b] as f64))).expect("more segments than pieces");
        count[k] -= 1;
    }
    while count.iter().sum::<usize>() < p.segments {
        let k = (0..pieces).max_by(|&a, &b| (ideal[a] - count[a] as f64).total_cmp(&(ideal[b] - count[b] as f64))).expect("a piece");
        count[k] += 1;
    }
    let mut x = vec![start];
    for (w, n) in hard.windows(2).zip(count) {
        let n = n * p.refine;
        for i in 1..=n {
            x.push(if i == n { w[1] } else { w[0] + (w[1] - w[0]) * i as f64 / n as f64 });
        }
    }
    Ok(x)
}

/// The turns `[a, b, c]` with `C = Rot(z, a) Rot(-x, b) Rot(-y, c)`.
pub(crate) fn turns(c: &Matrix3<f64>) -> [f64; 3] {
    // C = Rz(a) Rx(-b) Ry(-c): third row (-cos b' sin c', sin b', cos b' cos c') with b' = -b, c' = -c.
    let bp = c[(2, 1)].clamp(-1.0, 1.0).asin();
    let cp = (-c[(2, 0)]).atan2(c[(2, 2)]);
    let a = (-c[(0, 1)]).atan2(c[(1, 1)]);
    [a, -bp, -cp]
}

/// The rotation of [`turns`].
pub(crate) fn from_turns(t: [f64; 3]) -> Matrix3<f64> {
    let r = |axis: [f64; 3], x: f64| *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::from(axis)), x).matrix();
    r([0.0, 0.0, 1.0], t[0]) * r([-1.0, 0.0, 0.0], t[1]) * r([0.0, -1.0, 0.0], t[2])
}

/// Rotation-vector components along the hinge axes (`lag = z`, `flap = -x`, `pitch = -y`) of a
/// vector in the frame's `x, y, z`.
fn hinge_rows() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0)
}

/// Integrates `f` over `[a, b]` piece by piece between the blade's breakpoints.
fn over<T: std::ops::AddAssign + std::ops::Mul<f64, Output = T> + Copy>(g: &Geometry, a: f64, b: f64, zero: T, f: impl Fn(f64) -> T) -> T {
    let mut cuts: Vec<f64> = g.breakpoints().into_iter().filter(|&s| s > a && s < b).collect();
    cuts.insert(0, a);
    cuts.push(b);
    let mut sum = zero;
    for w in cuts.windows(2) {
        if w[1] > w[0] {
            sum += integrate(w[0], w[1], 8, zero, &f);
        }
    }
    sum
}

/// Which end stations of a body hold the concentrated masses there.
#[derive(Debug, Clone, Copy)]
struct Ends {
    start: bool,
    end: bool,
}

/// The rigid body of the blade between `a` and `b` (distributed mass and the concentrated
/// masses between, with those at the ends as `ends` says), in the frame `frame` at `origin`.
fn segment(p: &BladeProperties, g: &Geometry, name: String, (a, b): (f64, f64), ends: Ends, frame: Matrix3<f64>, origin: Vector3<f64>) -> Segment {
    let local = |x: Vector3<f64>| frame.transpose() * (x - origin);
    let mass = over(g, a, b, 0.0, |s| p.at(Field::Mass, s));
    let first = over(g, a, b, Vector3::zeros(), |s| local(g.centre_of_mass(s)) * p.at(Field::Mass, s));
    let points: Vec<(f64, Vector3<f64>)> = p
        .masses
        .iter()
        .filter(|m| (m.at > a || (ends.start && m.at == a)) && (m.at < b || (ends.end && m.at == b)))
        .map(|m| (m.mass, local(g.along_chord(m.at, m.offset))))
        .collect();
    let total = mass + points.iter().map(|x| x.0).sum::<f64>();
    let com = if total > 0.0 { (first + points.iter().map(|(m, x)| x * *m).sum::<Vector3<f64>>()) / total } else { Vector3::zeros() };
    let second = |m: f64, d: Vector3<f64>| (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * m;
    let sections = over(g, a, b, Matrix3::zeros(), |s| {
        let q = frame.transpose() * g.section_frame(s);
        let (i_flap, i_lag) = p.sections.inertias(s);
        let j = Matrix3::from_diagonal(&Vector3::new(i_flap, i_flap + i_lag, i_lag));
        q * j * q.transpose() + second(p.at(Field::Mass, s), local(g.centre_of_mass(s)) - com)
    });
    let inertia = sections + points.iter().map(|(m, x)| second(*m, x - com)).sum::<Matrix3<f64>>();
    Segment { name, from: a, to: b, mass: total, com, inertia: (inertia + inertia.transpose()) * 0.5, frame, origin }
}

/// `(C_SS - C_SN C_NN^+ C_NS)^-1` for the held (`S`) and rigid (`N`) directions of a compliance.
fn condensed(c: &Matrix3<f64>, held: &[usize], rigid: &[usize]) -> nalgebra::DMatrix<f64> {
    let pick = |rows: &[usize], cols: &[usize]| nalgebra::DMatrix::from_fn(rows.len(), cols.len(), |i, j| c[(rows[i], cols[j])]);
    let css = pick(held, held);
    if rigid.is_empty() {
        return css.try_inverse().unwrap_or_else(|| nalgebra::DMatrix::zeros(held.len(), held.len()));
    }
    let csn = pick(held, rigid);
    let cnn = pick(rigid, rigid);
    let scale = cnn.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(c.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    let pinv = cnn.pseudo_inverse(1e-12 * scale.max(f64::MIN_POSITIVE)).unwrap_or_else(|_| nalgebra::DMatrix::zeros(rigid.len(), rigid.len()));
    let schur = css - &csn * pinv * csn.transpose();
    schur.try_inverse().unwrap_or_else(|| nalgebra::DMatrix::zeros(held.len(), held.len()))
}

/// Discretises the blade: see the crate documentation.
pub fn discretise(p: &BladeProperties) -> Result<Discretisation, PropertyError> {
    crate::properties::validate(p)?;
    let g = Geometry::new(p);
    let x = stations(p)?;
    let n = x.len() - 1;
    let elastic = p.segments > 0;
    // Hard points: compliance spans do not cross them (hinges, kinks).
    let hard = |s: f64| p.root_hinges.iter().any(|h| h.at == s) || p.kinks.iter().any(|k| k.at == s);
    let mid = |j: usize| 0.5 * (x[j] + x[j + 1]);
    let hub = {
        let hub_frame = Matrix3::identity();
        let inboard = p.masses.iter().any(|m| m.at <= x[0]) || (x[0] > 0.0 && over(&g, 0.0, x[0], 0.0, |s| p.at(Field::Mass, s)) > 0.0);
        inboard.then(|| segment(p, &g, "hub".into(), (0.0, x[0]), Ends { start: true, end: true }, hub_frame, Vector3::zeros()))
    };
    let mut groups = Vec::with_capacity(n);
    let mut segments: Vec<Segment> = Vec::with_capacity(n);
    for j in 0..n {
        let at = x[j];
        let here: Vec<&RootHinge> = p.root_hinges.iter().filter(|h| h.at == at).collect();
        let hinged = !here.is_empty();
        // Hinge groups sit on the pitch axis in the untwisted axis frame; elastic joints on the
        // elastic axis in the section frame.
        let (frame, point) = if hinged { (g.axis_frame(at), g.pitch_axis(at)) } else { (g.section_frame(at), g.elastic_axis(at)) };
        let (parent_frame, parent_point) = match segments.last() {
            Some(s) => (s.frame, s.origin),
            None => (Matrix3::identity(), Vector3::zeros()),
        };
        let c = parent_frame.transpose() * frame;
        let mut group_turns = turns(&c);
        let sweep_parameter = match p.kinks.iter().find(|k| k.at == at && k.sweep_parameter.is_some()) {
            Some(k) => {
                let name = k.sweep_parameter.clone().unwrap_or_default();
                // The rest of the orientation must be the sweep alone for the angle to stay a
                // parameter of every value.
                let rest = from_turns([k.sweep, 0.0, 0.0]) * c;
                if (rest - Matrix3::identity()).abs().max() > 1e-9 {
                    return Err(PropertyError::new("kink", format!("the sweep `{name}` stays a parameter only where the blade is otherwise straight and untwisted (no twist, precone or droop at r = {} m)", at)));
                }
                group_turns = [0.0; 3];
                Some((name, k.sweep))
            }
            None => None,
        };
        // Degrees of freedom: the hinges here in the file's order, then the pattern's others.
        let mut dofs: Vec<GroupDof> = here.iter().map(|h| GroupDof { dof: Dof::of(h.kind), coordinate: String::new(), holding: if h.spring > 0.0 { Holding::Hinge(h.spring) } else { Holding::Free }, damper: h.damper }).collect();
        if elastic {
            for (on, dof) in [(p.hinges.lag, Dof::Lag), (p.hinges.flap, Dof::Flap), (p.hinges.pitch, Dof::Pitch)] {
                if on && !dofs.iter().any(|d| d.dof == dof) {
                    dofs.push(GroupDof { dof, coordinate: String::new(), holding: Holding::Elastic, damper: p.joint_damping });
                }
            }
        }
        // A legacy hinged root: the pattern's hinges at the root with the root spring.
        if j == 0 && p.root == crate::properties::Root::Hinged && p.root_hinges.is_empty() {
            for d in &mut dofs {
                d.holding = if p.root_spring > 0.0 { Holding::Hinge(p.root_spring) } else { Holding::Free };
            }
        }
        // The span whose compliance this group carries.
        let lo = if j == 0 || hard(at) { at } else { mid(j - 1) };
        let hi = if j + 1 < n && hard(x[j + 1]) { x[j + 1] } else { mid(j) };
        let compliance = if elastic {
            over(&g, lo, hi, Matrix3::zeros(), |s| {
                let q = frame.transpose() * g.section_frame(s);
                let inv = |v: f64| if v > 0.0 { 1.0 / v } else { 0.0 };
                let d = Vector3::new(inv(p.at(Field::FlapStiffness, s)), inv(p.at(Field::TorsionalStiffness, s)), inv(p.at(Field::LagStiffness, s)));
                q * Matrix3::from_diagonal(&d) * q.transpose()
            })
        } else {
            Matrix3::zeros()
        };
        let ch = hinge_rows() * compliance * hinge_rows().transpose();
        let mut ctot = ch;
        let rotations: Vec<GroupDof> = dofs.iter().filter(|d| d.dof != Dof::Axial).cloned().collect();
        let mut held = Vec::new();
        for d in &rotations {
            if let Holding::Hinge(k) = d.holding {
                ctot[(d.dof.row(), d.dof.row())] += 1.0 / k;
            }
            if d.holding != Holding::Free {
                held.push(d.dof.row());
            }
        }
        let rigid: Vec<usize> = (0..3).filter(|r| !rotations.iter().any(|d| d.dof.row() == *r)).collect();
        let k_held = if held.is_empty() { nalgebra::DMatrix::zeros(0, 0) } else { condensed(&ctot, &held, &rigid) };
        let stiffness: Vec<Vec<f64>> = rotations
            .iter()
            .map(|a| {
                rotations
                    .iter()
                    .map(|b| match (held.iter().position(|&r| r == a.dof.row()), held.iter().position(|&r| r == b.dof.row())) {
                        (Some(i), Some(k)) => k_held[(i, k)],
                        _ => 0.0,
                    })
                    .collect()
            })
            .collect();
        let axial = (elastic && p.hinges.axial).then(|| 1.0 / over(&g, lo, hi, 0.0, |s| 1.0 / p.at(Field::AxialStiffness, s)));
        if axial.is_some() {
            dofs.push(GroupDof { dof: Dof::Axial, coordinate: String::new(), holding: Holding::Elastic, damper: 0.0 });
        }
        let number = j + 1;
        for d in &mut dofs {
            d.coordinate = format!("{}_{number}", d.dof.prefix());
        }
        let rotation_vector = rotations.len() == 3 && rotations.iter().all(|d| d.holding == Holding::Elastic);
        drop(rotations);
        groups.push(Group {
            number,
            at,
            offset: parent_frame.transpose() * (point - parent_point),
            turns: group_turns,
            sweep_parameter,
            dofs,
            stiffness,
            axial,
            rotation_vector,
            span: (lo, hi),
            hinged,
        });
        segments.push(segment(p, &g, format!("seg_{number}"), (at, x[j + 1]), Ends { start: j > 0, end: j + 1 == n }, frame, point));
    }
    let mut outboard = 0.0;
    for s in segments.iter().rev() {
        outboard += s.mass;
        if outboard <= 0.0 {
            return Err(PropertyError::new("mass_per_length", format!("the segment `{}` and every one outboard of it carry no mass, so their joints would move nothing", s.name)));
        }
    }
    Ok(Discretisation { hub, groups, segments })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_round_trip() {
        for t in [[0.1, -0.2, 0.3], [-1.0, 0.4, 2.5], [0.0, 0.0, -0.7], [2.0, -0.1, 0.0]] {
            let back = turns(&from_turns(t));
            for k in 0..3 {
                assert!((back[k] - t[k]).abs() < 1e-12, "{t:?} -> {back:?}");
            }
        }
    }
}
