//! Numbers with optional units on the command line and in case files.
//!
//! A value is a number optionally followed by a unit: `2900`, `-45 deg`,
//! `-45deg`, `0.5 rad`, `1043 rpm`. Values are converted to the SI unit of the
//! quantity they set; angles accept `rad` and `deg`, angular speeds `rad/s`,
//! `rpm` and `Hz` (revolutions per second); any other unit must be written
//! exactly as the parameter's own unit (e.g. `N m/rad`).

use std::f64::consts::PI;

/// Why a value could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum UnitError {
    /// The text does not start with a number.
    #[error("`{0}` is not a number (expected e.g. `2900`, `-45 deg`, `1043 rpm`)")]
    NotANumber(String),
    /// The number is not finite.
    #[error("`{0}` is not a finite number")]
    NotFinite(String),
    /// The unit does not fit the quantity.
    #[error("unit `{unit}` does not fit a quantity in `{expected}`{}", alternatives(.expected))]
    WrongUnit {
        /// The unit written.
        unit: String,
        /// The SI unit of the quantity.
        expected: String,
    },
    /// A list longer than [`MAX_POINTS`].
    #[error("{0} values; at most {MAX_POINTS} are accepted")]
    TooMany(usize),
}

fn alternatives(expected: &str) -> String {
    match expected {
        "rad" => " (use `rad` or `deg`)".into(),
        "rad/s" => " (use `rad/s`, `rpm` or `Hz`)".into(),
        _ => String::new(),
    }
}

/// Parses `text` as a value of a quantity whose SI unit is `si_unit`.
pub fn parse_value(text: &str, si_unit: &str) -> Result<f64, UnitError> {
    let text = text.trim();
    if text.parse::<f64>().is_ok_and(|v| !v.is_finite()) {
        return Err(UnitError::NotFinite(text.to_owned()));
    }
    // `5.9 1/rad`: a space ends the number (a unit may start with a digit); `20deg`: the first
    // letter that is not an exponent does.
    let split = text.find(char::is_whitespace).filter(|&i| text[..i].parse::<f64>().is_ok()).unwrap_or_else(|| text
        .char_indices()
        .find(|&(i, c)| {
            c.is_ascii_alphabetic() && !(matches!(c, 'e' | 'E') && text[i + 1..].starts_with(|d: char| d.is_ascii_digit() || d == '-' || d == '+'))
        })
        .map_or(text.len(), |(i, _)| i));
    let (num, unit) = (text[..split].trim(), text[split..].trim());
    let value: f64 = num.parse().map_err(|_| UnitError::NotANumber(text.to_owned()))?;
    if !value.is_finite() {
        return Err(UnitError::NotFinite(text.to_owned()));
    }
    let factor = match (unit, si_unit) {
        ("", _) => 1.0,
        (u, s) if normalise(u) == normalise(s) => 1.0,
        ("deg", "rad") => PI / 180.0,
        ("rpm", "rad/s") => 2.0 * PI / 60.0,
        ("Hz", "rad/s") => 2.0 * PI,
        _ => return Err(UnitError::WrongUnit { unit: unit.to_owned(), expected: si_unit.to_owned() }),
    };
    let si = value * factor;
    if !si.is_finite() {
        return Err(UnitError::NotFinite(text.to_owned()));
    }
    Ok(si)
}

fn normalise(u: &str) -> String {
    u.split_whitespace().collect::<Vec<_>>().join(" ").replace('·', " ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_units() {
        assert_eq!(parse_value("2900", "N m/rad"), Ok(2900.0));
        assert_eq!(parse_value("2900 N m/rad", "N m/rad"), Ok(2900.0));
        assert!((parse_value("-45 deg", "rad").unwrap() + PI / 4.0).abs() < 1e-15);
        assert!((parse_value("-45deg", "rad").unwrap() + PI / 4.0).abs() < 1e-15);
        assert!((parse_value("60 rpm", "rad/s").unwrap() - 2.0 * PI).abs() < 1e-12);
        assert_eq!(parse_value("1.5e-3", "m"), Ok(1.5e-3));
        assert_eq!(parse_value("1e3 m", "m"), Ok(1e3));
        assert!(matches!(parse_value("abc", "m"), Err(UnitError::NotANumber(_))));
        assert!(matches!(parse_value("3 kg", "m"), Err(UnitError::WrongUnit { .. })));
        assert!(matches!(parse_value("inf", "m"), Err(UnitError::NotFinite(_))));
        let e = parse_value("3 m", "rad").unwrap_err().to_string();
        assert!(e.contains("use `rad` or `deg`"), "{e}");
    }
}

/// Most values a list or a range may hold (`--values`, `--omega`): every value
/// is a run or a modal analysis.
pub const MAX_POINTS: usize = 100_000;

/// Parses a comma-separated list of values (`-45,-30,0` with `default_unit`, or
/// `-45deg, 0.1 rad`), converting to `si_unit`. Empty lists, and lists of more
/// than [`MAX_POINTS`] values, are refused.
pub fn parse_list(text: &str, default_unit: Option<&str>, si_unit: &str) -> Result<Vec<f64>, UnitError> {
    let items: Vec<&str> = text.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
    if items.is_empty() {
        return Err(UnitError::NotANumber(text.to_owned()));
    }
    if items.len() > MAX_POINTS {
        return Err(UnitError::TooMany(items.len()));
    }
    items.iter().map(|item| parse_with_default(item, default_unit, si_unit)).collect()
}

fn parse_with_default(item: &str, default_unit: Option<&str>, si_unit: &str) -> Result<f64, UnitError> {
    let has_unit = item.trim_start_matches(['-', '+']).chars().any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E');
    match default_unit {
        Some(u) if !has_unit => parse_value(&format!("{item} {u}"), si_unit),
        _ => parse_value(item, si_unit),
    }
}

/// Parses an inclusive range `FROM:TO:STEP` (`0:120:5`, with `default_unit`), converting to `si_unit`.
pub fn parse_range(text: &str, default_unit: Option<&str>, si_unit: &str) -> Result<Vec<f64>, RangeError> {
    let parts: Vec<&str> = text.split(':').collect();
    let [from, to, step] = parts.as_slice() else {
        return Err(RangeError::Shape(text.to_owned()));
    };
    let from = parse_with_default(from, default_unit, si_unit)?;
    let to = parse_with_default(to, default_unit, si_unit)?;
    let step = parse_with_default(step, default_unit, si_unit)?;
    if step.is_nan() || step <= 0.0 || to < from {
        return Err(RangeError::Empty(text.to_owned()));
    }
    // Counted in floating point first: a tiny step must not overflow the count.
    let count = ((to - from) / step + 1e-9).floor() + 1.0;
    if !count.is_finite() || count > MAX_POINTS as f64 {
        return Err(RangeError::TooLong(text.to_owned(), format_count(count)));
    }
    let n = count as usize;
    Ok((0..n).map(|i| from + step * i as f64).collect())
}

/// Why a range could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RangeError {
    /// Not `FROM:TO:STEP`.
    #[error("`{0}` is not a range; write FROM:TO:STEP, e.g. `0:120:5`")]
    Shape(String),
    /// A bound or the step is not a value.
    #[error(transparent)]
    Value(#[from] UnitError),
    /// Empty or reversed.
    #[error("`{0}` is empty: STEP must be positive and TO >= FROM")]
    Empty(String),
    /// More than [`MAX_POINTS`] points.
    #[error("`{0}` has {1} points; at most {MAX_POINTS}")]
    TooLong(String, String),
}

/// A count for messages: `123456`, or `1.2e15` when huge.
fn format_count(c: f64) -> String {
    if c < 1e12 { format!("{c:.0}") } else { format!("{c:.1e}") }
}

#[cfg(test)]
mod list_tests {
    use super::*;

    #[test]
    fn lists_and_ranges() {
        let v = parse_list("-45,0, 45", Some("deg"), "rad").unwrap();
        assert!((v[0] + PI / 4.0).abs() < 1e-15 && v[1] == 0.0);
        let v = parse_list("0.1 rad, 90deg", Some("deg"), "rad").unwrap();
        assert!((v[0] - 0.1).abs() < 1e-15 && (v[1] - PI / 2.0).abs() < 1e-15);
        assert!(parse_list(" , ", None, "rad").is_err());
        let r = parse_range("0:120:5", None, "rad/s").unwrap();
        assert_eq!(r.len(), 25);
        assert_eq!(r[24], 120.0);
        assert!(matches!(parse_range("0:10", None, "rad/s"), Err(RangeError::Shape(_))));
        assert!(matches!(parse_range("10:0:1", None, "rad/s"), Err(RangeError::Empty(_))));
        assert!(parse_range("0:1000:1", Some("rpm"), "rad/s").unwrap().len() == 1001);
        assert!(matches!(parse_range("0:1e300:1e-300", None, "rad/s"), Err(RangeError::TooLong(..))));
        assert!(matches!(parse_range("0:100000:1", None, "rad/s"), Err(RangeError::TooLong(..))));
        let many = vec!["1"; MAX_POINTS + 1].join(",");
        assert!(matches!(parse_list(&many, None, "rad"), Err(UnitError::TooMany(_))));
    }
}
