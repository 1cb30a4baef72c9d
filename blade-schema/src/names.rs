//! The names of a description and the context of its validation: the coordinates and
//! parameters (one namespace), identifiers, which symbols a field may use, and [`Ctx`], the
//! source errors are placed in. Every validating module (chains, trees, rotors, aerodynamics)
//! takes these from here; none of them imports another's.

use std::collections::BTreeMap;

use toml::Spanned;

use crate::error::{FileError, Source};
use crate::expr::{self, Ast};
use crate::suggest::closest;

/// A generalised coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Identifier.
    pub name: String,
    /// Human-readable label.
    pub label: String,
    /// Unit (normally `rad`).
    pub unit: String,
    /// Whether an external generalised force may act on it.
    pub forcible: bool,
}

/// A parameter with its default value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Identifier.
    pub name: String,
    /// Default value in `unit`.
    pub default: f64,
    /// SI unit.
    pub unit: String,
    /// One-line meaning.
    pub meaning: String,
    /// Optional note (sources, alternative values).
    pub note: String,
}

/// Names a user may not take: the time symbol, constants, functions, and
/// single letters the computer-algebra system reserves.
pub const RESERVED_NAMES: [&str; 10] = ["t", "pi", "e", "i", "sin", "cos", "tan", "exp", "log", "sqrt"];

/// Context of a validation: the source and the names declared so far.
#[derive(Clone, Copy)]
pub(crate) struct Ctx<'a> {
    pub(crate) src: &'a Source<'a>,
}

impl Ctx<'_> {
    pub(crate) fn err(&self, span: Option<std::ops::Range<usize>>, field: impl Into<String>, message: impl Into<String>) -> FileError {
        self.src.err(span, field, message)
    }

    /// Parses a number-or-expression field ([`crate::raw::Scalar`]); errors
    /// point inside the string literal.
    pub(crate) fn scalar(&self, value: &Spanned<crate::raw::Scalar>, field: &str) -> Result<Ast, FileError> {
        match value.get_ref() {
            crate::raw::Scalar::Number(v) if v.is_finite() => Ok(Ast::Num(*v)),
            crate::raw::Scalar::Number(_) => Err(self.err(Some(value.span()), field, "must be a finite number")),
            crate::raw::Scalar::Text(t) => self.expr(&Spanned::new(value.span(), t.clone()), field),
        }
    }

    /// Parses an expression field; errors point inside the string literal.
    pub(crate) fn expr(&self, value: &Spanned<String>, field: &str) -> Result<Ast, FileError> {
        let span = value.span();
        expr::parse(value.get_ref()).map_err(|e| {
            // The span covers the quoted literal; the text starts one byte later.
            let at = span.start + 1 + e.offset;
            self.err(Some(at..at + 1), field, format!("syntax error: {}", e.message))
        })
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum SymbolKind {
    Coordinate,
    Parameter,
}

/// Which symbols an expression may mention.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Allowed {
    /// Parameters only (masses, stiffnesses).
    Constants,
    /// Parameters, coordinates and `t` (positions).
    Kinematic,
    /// Parameters and `t` (prescribed motions).
    Time,
}

/// The shared namespace of coordinates and parameters.
pub(crate) struct Names {
    pub(crate) kinds: BTreeMap<String, SymbolKind>,
}

impl Names {
    pub(crate) fn check(&self, ctx: &Ctx, value: &Spanned<String>, ast: &Ast, field: &str, allowed: Allowed) -> Result<(), FileError> {
        for (name, offset) in ast.symbols() {
            let at = value.span().start + 1 + offset;
            let span = Some(at..at + 1);
            match (self.kinds.get(name), allowed) {
                (Some(SymbolKind::Parameter), _) => {}
                (Some(SymbolKind::Coordinate), Allowed::Kinematic) => {}
                (Some(SymbolKind::Coordinate), Allowed::Constants) => {
                    return Err(ctx.err(span, field, format!("`{name}` is a coordinate; this field may only use parameters")));
                }
                (Some(SymbolKind::Coordinate), Allowed::Time) => {
                    return Err(ctx.err(span, field, format!("`{name}` is a coordinate; a prescribed motion may only use parameters and `t`")));
                }
                (None, Allowed::Kinematic | Allowed::Time) if name == "t" => {}
                (None, Allowed::Constants) if name == "t" => {
                    return Err(ctx.err(span, field, "this field may not depend on time `t`"));
                }
                (None, _) => {
                    let hint = closest(name, self.kinds.keys().map(String::as_str))
                        .map(|c| format!(" (did you mean `{c}`?)"))
                        .unwrap_or_else(|| " (declare it under [[parameters]] or [[coordinates]])".to_owned());
                    return Err(ctx.err(span, field, format!("unknown symbol `{name}`{hint}")));
                }
            }
        }
        Ok(())
    }
}

pub(crate) fn check_identifier(ctx: &Ctx, name: &Spanned<String>, field: &str) -> Result<(), FileError> {
    let s = name.get_ref();
    let span = Some(name.span());
    let valid = s.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid {
        return Err(ctx.err(span, field, format!("`{s}` is not a valid name (a letter, then letters, digits or `_`)")));
    }
    if s.ends_with('_') || s.contains("__") {
        return Err(ctx.err(span, field, format!("`{s}` may not end with `_` or contain `__` (reserved for generated names)")));
    }
    if RESERVED_NAMES.contains(&s.as_str()) {
        return Err(ctx.err(span, field, format!("`{s}` is reserved (time, a constant or a function); choose another name")));
    }
    Ok(())
}
