//! A blade file as the model of an analysis (`--blade FILE --segments N`, `blade=` in Python):
//! discretised (`blade-discretise`) and evaluated from its description (`blade-interp`) at run
//! time, without deriving or building anything, so a blade file can be analysed at once and at
//! any segment count (the Richardson pair of `blade modes --richardson` among them).

use std::path::PathBuf;

use blade_core::Model;
use blade_discretise::{BladeFile, BladeProperties, Discretisation};
use blade_interp::Interpreted;
use serde::{Deserialize, Serialize};

use super::{Field, RequestError};

/// A blade file and the mesh to discretise it with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BladeSpec {
    /// The blade file.
    pub file: PathBuf,
    /// Segments (the file's `segments` when `None`).
    #[serde(default)]
    pub segments: Option<u32>,
}

/// A blade file read, resolved and discretised.
#[derive(Debug, Clone)]
pub struct DiscretisedBlade {
    /// The blade's properties (with the mesh).
    pub properties: BladeProperties,
    /// The chain.
    pub chain: Discretisation,
    /// Its model description (TOML).
    pub text: String,
}

impl BladeSpec {
    /// The blade of the file, its segments multiplied by `refine` (1: as given).
    ///
    /// # Errors
    /// [`Field::Blade`]: the file cannot be read, or a field is wrong (with its file:line:column).
    pub fn discretise(&self, refine: u32) -> Result<DiscretisedBlade, RequestError> {
        let shown = self.file.display().to_string();
        let text = std::fs::read_to_string(&self.file).map_err(|e| RequestError::new(Field::Blade, format!("cannot read the blade file `{shown}`: {e}")))?;
        let dir = self.file.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
        let file: BladeFile = blade_discretise::parse_blade_file(&text, &shown, &dir).map_err(|e| RequestError::new(Field::Blade, e))?;
        let mut inputs = file.inputs.clone();
        if let Some(n) = self.segments {
            inputs.segments = Some(i64::from(n));
        }
        if refine > 1 {
            inputs.refine = Some(inputs.refine.unwrap_or(1) * i64::from(refine));
        }
        let stem = self.file.file_stem().and_then(|s| s.to_str()).map(|s| s.replace('-', "_"));
        let locate = |e: blade_discretise::PropertyError| {
            if e.field == "segments" && self.segments.is_some() {
                RequestError::new(Field::Segments, e.message)
            } else if file.has(&e.field) && !e.missing {
                RequestError::new(Field::Blade, file.locate(&e))
            } else {
                RequestError::new(Field::Blade, format!("`{shown}`: {e}"))
            }
        };
        let properties = inputs.resolve(stem.as_deref()).map_err(locate)?;
        let chain = blade_discretise::discretise(&properties).map_err(locate)?;
        let origin = blade_discretise::Origin { inputs: format!("the blade file `{shown}`"), regenerate: String::new() };
        let text = blade_discretise::render(&properties, &chain, &origin);
        Ok(DiscretisedBlade { properties, chain, text })
    }

    /// The model of the blade, segments multiplied by `refine`.
    ///
    /// # Errors
    /// As [`BladeSpec::discretise`]; [`Field::Blade`] when the chain cannot be evaluated.
    pub fn model(&self, refine: u32) -> Result<Box<dyn Model>, RequestError> {
        let d = self.discretise(refine)?;
        let path = self.file.with_extension("chain.toml");
        let m = Interpreted::parse(&path, &d.text).map_err(|e| RequestError::new(Field::Blade, format!("the chain of `{}` cannot be evaluated: {e}", self.file.display())))?;
        Ok(Box::new(m))
    }
}
