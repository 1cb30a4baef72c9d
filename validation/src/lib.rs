//! The discretised blades against the independent references: shared by the validation tests
//! (`tests/validation.rs`) and the tables of `docs/validation.md` (`examples/report.rs`).
//!
//! A blade file is resolved and discretised by `blade-discretise`, its description written and
//! read back by the schema, evaluated by `blade-interp` and analysed by the runtime's modal
//! analysis (the equilibrium under the centrifugal load, then the modes of the linearisation);
//! the same blade is converted to the rod of `blade-reference` and analysed there. The two share
//! nothing but the blade file's parser.

use std::path::Path;

use blade_discretise::{BladeProperties, Distribution, Field};
use blade_interp::Interpreted;

/// A blade from blade-file text (named `name` unless the text names it).
pub fn blade(text: &str, name: &str) -> BladeProperties {
    let file = blade_discretise::parse_blade_file(text, "validation.toml", Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    file.inputs.resolve(Some(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// The blade with `segments` segments and the refinement `refine`.
pub fn with_mesh(p: &BladeProperties, segments: usize, refine: usize) -> BladeProperties {
    BladeProperties { segments, refine, ..p.clone() }
}

/// The discretised blade as a model evaluated by the interpreter.
pub fn chain_model(p: &BladeProperties) -> Interpreted {
    let d = blade_discretise::discretise(p).unwrap_or_else(|e| panic!("{e}"));
    let origin = blade_discretise::Origin { inputs: "the validation".into(), regenerate: String::new() };
    let text = blade_discretise::render(p, &d, &origin);
    Interpreted::parse(Path::new("chain.toml"), &text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The natural frequencies (rad/s) of the chain of `p`, ascending: the equilibrium under the
/// centrifugal load, then the modes of the linearisation (gyroscopic terms included).
pub fn chain_frequencies(p: &BladeProperties) -> Vec<f64> {
    let m = chain_model(p);
    let a = blade::modal::modal_analysis(&m, &blade::modal::NewtonOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut f: Vec<f64> = a.modes.iter().map(|m| 2.0 * std::f64::consts::PI * m.natural_hz).collect();
    f.sort_by(f64::total_cmp);
    f
}

/// `(4 f_2N - f_N)/3`, mode by mode.
pub fn richardson(coarse: &[f64], fine: &[f64]) -> Vec<f64> {
    coarse.iter().zip(fine).map(|(c, f)| (4.0 * f - c) / 3.0).collect()
}

/// The blade as the reference's rod.
pub fn reference_blade(p: &BladeProperties) -> blade_reference::Blade {
    let mut s: Vec<f64> = p.sections.breakpoints();
    s.push(0.0);
    s.push(p.length);
    s.retain(|&x| x >= 0.0 && x <= p.length);
    s.sort_by(f64::total_cmp);
    s.dedup();
    let stations = s
        .iter()
        .map(|&r| {
            let (i_flap, i_lag) = p.sections.inertias(r);
            let at = |f: Field| p.at(f, r);
            let or_rigid = |f: Field| if p.sections.get(f).is_some() { at(f) } else { 1e6 * p.sections.get(Field::FlapStiffness).map_or(1.0, |d| d.at(r)) };
            blade_reference::Station {
                s: r,
                mass: at(Field::Mass),
                ei_flap: or_rigid(Field::FlapStiffness),
                ei_lag: or_rigid(Field::LagStiffness),
                gj: or_rigid(Field::TorsionalStiffness),
                ea: p.sections.get(Field::AxialStiffness).map(|d| d.at(r)),
                i_flap,
                i_lag,
                twist: at(Field::Twist),
                cg: at(Field::CgOffset),
                elastic_axis: at(Field::ElasticAxis),
                sweep: at(Field::Sweep),
                droop: at(Field::Droop),
            }
        })
        .collect();
    blade_reference::Blade {
        length: p.length,
        hub_radius: p.hub_radius,
        precone: p.precone,
        rotor_speed: p.rotor_speed,
        stations,
        kinks: p.kinks.iter().map(|k| blade_reference::Kink { at: k.at, sweep: k.sweep, droop: k.droop }).collect(),
        hinges: p
            .root_hinges
            .iter()
            .map(|h| blade_reference::Hinge {
                axis: match h.kind {
                    blade_schema::Hinge::Lag => blade_reference::HingeAxis::Lag,
                    blade_schema::Hinge::Flap => blade_reference::HingeAxis::Flap,
                    blade_schema::Hinge::Pitch => blade_reference::HingeAxis::Pitch,
                },
                at: h.at,
                spring: h.spring,
            })
            .collect(),
        stiff: 1e7,
    }
}

/// The reference's natural frequencies (rad/s), ascending.
pub fn reference_frequencies(p: &BladeProperties, elements: usize) -> Vec<f64> {
    let b = reference_blade(p);
    blade_reference::analyse(&b, blade_reference::Mesh { elements, order: 3 }).unwrap_or_else(|e| panic!("{e}")).frequencies
}

/// Whether a table (rather than uniform values) gives the field.
pub fn tabulated(p: &BladeProperties, f: Field) -> bool {
    matches!(p.sections.get(f), Some(Distribution::Table(_)))
}

/// `(a - b)/b`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}
