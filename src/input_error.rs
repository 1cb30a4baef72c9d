//! Errors in the files users edit by hand (case files, blade files), with the
//! place: `file:line:column: field `path`: message`.

use std::fmt;

/// An error in an input file, with its place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileError {
    /// File name as given.
    pub file: String,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// Field path (`time.end`, `span[2].r`), when known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((l, c)) = self.position {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for FileError {}

/// 1-based line and column (in characters) of byte `offset` in `text`; an
/// offset inside a multi-byte character counts as that character.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_rendering() {
        assert_eq!(line_col("ab\ncé\nx", 6), (2, 3));
        assert_eq!(line_col("ab\ncé\nx", 5), (2, 2), "inside `é`");
        let e = FileError { file: "case.toml".into(), position: Some((3, 7)), field: Some("time.end".into()), message: "must be finite".into() };
        assert_eq!(e.to_string(), "case.toml:3:7: field `time.end`: must be finite");
    }
}
