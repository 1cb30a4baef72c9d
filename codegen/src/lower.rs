//! Lowering: the derived equations ([`DerivedModel`]) as the straight-line
//! programs the emitter prints ([`Lowered`]). This pass does all the
//! optimisation: parameter-only subexpressions of the per-step code are hoisted
//! into `Constants` ([`crate::hoist`]), every function is factored and its common
//! subexpressions shared ([`crate::optimize`]), and the operation counts and the
//! equations' fingerprint are taken here. [`crate::emit`] only prints.

use std::collections::BTreeSet;

use crate::ir::{DerivedModel, Expr, Function, Leaf, OpCount};
use crate::optimize::{tree_count, Node, Program};

/// Operation counts of one model, before and after factoring and elimination.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counts {
    /// As derived (expanded normal form, no sharing).
    pub before: OpCount,
    /// As emitted.
    pub after: OpCount,
}

/// One function as straight-line code.
#[derive(Debug, Clone)]
pub struct LoweredFunction {
    /// The factored, shared program; one output per emitted value (matrices column-major).
    pub program: Program,
    /// The leaves the program reads (reachable from its outputs).
    pub leaves: BTreeSet<Leaf>,
    /// Operation counts as derived and as emitted.
    pub counts: Counts,
}

impl LoweredFunction {
    fn build(exprs: &[Expr]) -> LoweredFunction {
        LoweredFunction::from_program(Program::build(exprs), exprs.iter().map(tree_count))
    }

    /// The program of `exprs` reading intermediates; counted as derived over
    /// the intermediates it reaches (each once) and the expressions.
    fn build_with(defs: &[Expr], exprs: &[Expr]) -> LoweredFunction {
        let used = crate::optimize::reachable(defs, exprs);
        let derived = defs.iter().zip(&used).filter(|(_, u)| **u).map(|(d, _)| tree_count(d)).chain(exprs.iter().map(tree_count)).collect::<Vec<_>>();
        LoweredFunction::from_program(Program::build_with(defs, exprs), derived.into_iter())
    }

    fn from_program(program: Program, derived: impl Iterator<Item = OpCount>) -> LoweredFunction {
        let mut before = OpCount::default();
        for c in derived {
            before += c;
        }
        let counts = Counts { before, after: program.count() };
        let uses = program.uses();
        let leaves = program.nodes.iter().enumerate().filter(|(id, _)| uses[*id] > 0).filter_map(|(_, n)| if let Node::Leaf(l) = n { Some(*l) } else { None }).collect();
        LoweredFunction { program, leaves, counts }
    }

    /// Whether the program reads a leaf of this kind.
    pub fn reads(&self, f: impl Fn(&Leaf) -> bool) -> bool {
        self.leaves.iter().any(f)
    }
}

/// A hoisted parameter-only subexpression: `Constants::k<index>`.
#[derive(Debug, Clone)]
pub struct Constant {
    /// The expression, in the parameters.
    pub expr: Expr,
}

/// The programs only a recursive model has.
#[derive(Debug, Clone)]
pub struct RecursivePrograms {
    /// `forces_generic`: `F` for any scalar (dual numbers give the Jacobians), reading the constants.
    pub forces: LoweredFunction,
    /// `energy_parts`: `[T, V, T0]`, reading the constants.
    pub energy_parts: LoweredFunction,
    /// `acceleration_with`: `q''` by the articulated-body algorithm, reading the constants.
    pub accelerations: LoweredFunction,
    /// `aerodynamics_with`: the thrust and momentum theory's operating values, with sections.
    pub aerodynamics: Option<LoweredFunction>,
    /// `switching_with`: the switching functions (the chordwise velocities `u_c` of the
    /// quadrature points whose loads are not smooth at `u_c = 0`), with sections.
    pub switching: Option<LoweredFunction>,
    /// Whether `Model::acceleration` uses the articulated-body algorithm rather
    /// than `M`, `F` and a Cholesky solve: always, for a recursive model (measured
    /// faster from three coordinates on, `docs/performance.md`, "Trees").
    pub articulated: bool,
    /// By coordinate, the nearest ancestor joint's coordinate: the chains over which
    /// `mass_matrix_with` assembles `M` from the step's factors.
    pub mass_parent: Vec<Option<usize>>,
}

/// A derived model, lowered to the programs the emitter prints.
#[derive(Debug, Clone)]
pub struct Lowered {
    /// The derived model (names, parameters, roles, compound angles).
    pub model: DerivedModel,
    /// Closed form: `mass_matrix`, `forces`, the Jacobians and the energies, by
    /// [`Function`] (in [`Function::ALL`] order). Empty for a recursive model, whose
    /// functions are built on `step` and [`Lowered::recursive`].
    pub functions: Vec<(Function, LoweredFunction)>,
    /// The programs of a recursive model.
    pub recursive: Option<RecursivePrograms>,
    /// The parameter-only subexpressions of the per-step code, in `Constants` order.
    pub constants: Vec<Constant>,
    /// `Constants::new`: one output per constant.
    pub constants_new: LoweredFunction,
    /// `mass_matrix_and_forces_with`: `N*N` mass-matrix outputs then `N` forces, reading
    /// the constants as [`Leaf::Const`]; for a recursive model `mass_matrix_with`, the
    /// `12 N` factors of `M` (see [`lower_recursive`]).
    pub step: LoweredFunction,
    /// For chains: `compound_angles`, the `N` values `q_i + offset_i` before accumulation.
    pub compound_offsets: Option<LoweredFunction>,
    /// Counts over every evaluation function (not `Constants::new`).
    pub counts: Counts,
    /// A hash of the lowered equations: `fnv1a64:<16 hex digits>`.
    pub fingerprint: String,
}

impl Lowered {
    /// Operation counts of `M` and `F`: the closed form's fused step, or a recursive model's
    /// `mass_matrix_with` (with its assembly) and `forces_generic`.
    pub fn right_side_counts(&self) -> Counts {
        let mut c = self.step.counts;
        if let Some(r) = &self.recursive {
            c.before += r.forces.counts.before;
            c.after += r.forces.counts.after;
        }
        c
    }

    /// The lowered function of a kind.
    pub fn function(&self, kind: Function) -> &LoweredFunction {
        &self.functions.iter().find(|(k, _)| *k == kind).expect("every kind is lowered").1
    }
}

/// Lowers a derived model.
pub fn lower(m: &DerivedModel) -> Lowered {
    if let crate::ir::Form::Recursive { intermediates, mass_factors, mass_parent, energy_parts, accelerations, aerodynamics, switching, .. } = &m.form {
        return lower_recursive(m, intermediates, mass_factors, mass_parent, energy_parts, accelerations, aerodynamics.as_deref(), switching.as_deref());
    }
    let mut counts = Counts::default();
    let functions: Vec<(Function, LoweredFunction)> = Function::ALL
        .iter()
        .map(|&k| {
            let f = LoweredFunction::build(m.outputs(k).expect("a closed form has every function"));
            counts.before += f.counts.before;
            counts.after += f.counts.after;
            (k, f)
        })
        .collect();
    let fused: Vec<Expr> = m.mass_matrix.iter().chain(&m.forces).cloned().collect();
    let (step_exprs, hoisted) = crate::hoist::hoist(&fused);
    let constants_new = LoweredFunction::build(&hoisted.constants);
    let mut step = LoweredFunction::build(&step_exprs);
    // The per-step work is counted against the fused expressions as derived.
    step.counts.before = fused.iter().map(tree_count).fold(OpCount::default(), |mut a, c| {
        a += c;
        a
    });
    let compound_offsets = m.compound.as_ref().map(|c| {
        let exprs: Vec<Expr> = c
            .offsets
            .iter()
            .enumerate()
            .map(|(i, o)| match o {
                Some(o) => Expr::Add(vec![Expr::Leaf(Leaf::Q(i)), o.clone()]),
                None => Expr::Leaf(Leaf::Q(i)),
            })
            .collect();
        LoweredFunction::build(&exprs)
    });
    let constants = hoisted.constants.into_iter().map(|expr| Constant { expr }).collect();
    let mut lowered = Lowered { model: m.clone(), functions, recursive: None, constants, constants_new, step, compound_offsets, counts, fingerprint: String::new() };
    lowered.fingerprint = fingerprint(&lowered);
    lowered
}

/// A recursive model: one hoisting over the mass-matrix factors, `F`, the energy parts, the
/// accelerations and the sections, so every function reads the same `Constants`. The step
/// is `mass_matrix_with`: the factors `I^c_i S_i` and `S_i` of every coordinate, which the
/// emitted code assembles into `M` over the ancestor chains (`blade_core::mass`); `F` is
/// `forces_generic` alone (the integrators use the articulated-body accelerations).
#[allow(clippy::too_many_arguments)]
fn lower_recursive(m: &DerivedModel, defs: &[Expr], factors: &[[Expr; 12]], mass_parent: &[Option<usize>], energy_parts: &[Expr; 3], accelerations: &[Expr], aerodynamics: Option<&[Expr]>, switching: Option<&[Expr]>) -> Lowered {
    let n = m.dof();
    let flat: Vec<Expr> = factors.iter().flatten().cloned().collect();
    let all: Vec<Expr> = flat.iter().chain(&m.forces).chain(energy_parts.iter()).chain(accelerations).chain(aerodynamics.unwrap_or_default()).chain(switching.unwrap_or_default()).cloned().collect();
    let (defs_h, all_h, hoisted) = crate::hoist::hoist_with(defs, &all);
    let (mass, rest) = all_h.split_at(12 * n);
    let (f, rest) = rest.split_at(n);
    let (parts, rest) = rest.split_at(3);
    let (acc, rest) = rest.split_at(accelerations.len());
    let (aero, switches) = rest.split_at(aerodynamics.map_or(0, <[Expr]>::len));
    let aerodynamics = aerodynamics.map(|_| LoweredFunction::build_with(&defs_h, aero));
    let switching = switching.map(|_| LoweredFunction::build_with(&defs_h, switches));
    let mut step = LoweredFunction::build_with(&defs_h, mass);
    let forces = LoweredFunction::build_with(&defs_h, f);
    let energy = LoweredFunction::build_with(&defs_h, parts);
    let accelerations = LoweredFunction::build_with(&defs_h, acc);
    let articulated = true;
    // As derived: the factors before hoisting, each intermediate once.
    step.counts.before = LoweredFunction::build_with(defs, &flat).counts.before;
    // The assembly's six-term dot products, one per nonzero entry on and below the diagonal.
    let entries: usize = (0..n).map(|i| std::iter::successors(Some(i), |&j| mass_parent[j]).count()).sum();
    let assembly = OpCount { add: 5 * entries, mul: 6 * entries, div: 0, calls: 0 };
    step.counts.before += assembly;
    step.counts.after += assembly;
    let constants_new = LoweredFunction::from_program(Program::build_chained(&hoisted.constants), hoisted.constants.iter().map(tree_count));
    let mut counts = Counts::default();
    for f in [&step, &forces, &energy].into_iter().chain(articulated.then_some(&accelerations)) {
        counts.before += f.counts.before;
        counts.after += f.counts.after;
    }
    let constants = hoisted.constants.into_iter().map(|expr| Constant { expr }).collect();
    let mut lowered = Lowered {
        model: m.clone(),
        functions: Vec::new(),
        recursive: Some(RecursivePrograms { forces, energy_parts: energy, accelerations, aerodynamics, switching, articulated, mass_parent: mass_parent.to_vec() }),
        constants,
        constants_new,
        step,
        compound_offsets: None,
        counts,
        fingerprint: String::new(),
    };
    lowered.fingerprint = fingerprint(&lowered);
    lowered
}

/// FNV-1a over a canonical text of everything the generated evaluation code
/// computes: coordinates, parameter names and units, roles, compound map and
/// every lowered program. Parameter defaults are not part of it (a run's own
/// fingerprint records the values it used).
fn fingerprint(l: &Lowered) -> String {
    let m = &l.model;
    let mut text = String::new();
    for c in &m.header.coordinates {
        text.push_str(&format!("q {} {} {}\n", c.name, c.unit, c.forcible));
    }
    for p in &m.header.parameters {
        text.push_str(&format!("p {} {}\n", p.name, p.unit));
    }
    text.push_str(&format!("rotor_speed {:?}\n", m.header.rotor_speed));
    if m.header.inflow_parameter.is_some() {
        text.push_str(&format!("inflow {:?}\n", m.header.inflow_parameter));
    }
    if let Some(c) = &m.compound {
        text.push_str(&format!("previous {:?}\n", c.previous));
    }
    let mut program = |name: &str, f: &LoweredFunction| {
        text.push_str(name);
        text.push('\n');
        for n in &f.program.nodes {
            text.push_str(&format!("{n:?}\n"));
        }
        text.push_str(&format!("outputs {:?}\n", f.program.outputs));
    };
    for (k, f) in &l.functions {
        program(&format!("{k:?}"), f);
    }
    program("constants", &l.constants_new);
    // A recursive step's outputs are the factors of `M`; its tree says where they go.
    let step = match &l.recursive {
        Some(r) => format!("step mass_parent {:?}", r.mass_parent),
        None => "step".to_owned(),
    };
    program(&step, &l.step);
    if let Some(r) = &l.recursive {
        program("forces_generic", &r.forces);
        program("energy_parts", &r.energy_parts);
        if r.articulated {
            program("acceleration_with", &r.accelerations);
        }
        if let Some(a) = &r.aerodynamics {
            program("aerodynamics_with", a);
        }
        if let Some(s) = &r.switching {
            program("switching_with", s);
        }
    }
    if let Some(c) = &l.compound_offsets {
        program("compound", c);
    }
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    format!("fnv1a64:{hash:016x}")
}
