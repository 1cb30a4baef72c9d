//! Span tables in CSV: a header of field names, each with an optional unit in brackets
//! (`r [m], mass_per_length [kg/m], twist [deg], ...`), then one row per station. Blank lines
//! and lines starting with `#` are skipped. Errors name the file, the line and the column.

use std::collections::BTreeMap;

use crate::file::BladeFileError;
use crate::properties::{Field, Station};

type Places = BTreeMap<String, (String, usize, usize)>;

fn err(file: &str, line: usize, col: usize, field: Option<String>, message: String) -> BladeFileError {
    BladeFileError { file: file.to_owned(), position: Some((line, col)), field, message }
}

/// The cells of a line with their 1-based columns (in characters), trimmed.
fn cells(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in line.char_indices().chain([(line.len(), ',')]) {
        if c == ',' {
            let raw = &line[start..i];
            let lead = raw.len() - raw.trim_start().len();
            out.push((line[..start + lead].chars().count() + 1, raw.trim()));
            start = i + 1;
        }
    }
    out
}

/// Reads a table: the stations and where each value is (`span[i].field` -> file, line, column).
pub(crate) fn read(text: &str, file: &str) -> Result<(Vec<Station>, Places), BladeFileError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l)).filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Err(BladeFileError::file(file, "the table is empty; its first line names the columns, e.g. `r [m], mass_per_length [kg/m], flap_stiffness [N m^2]`"));
    };
    // Columns: (field or None for r, unit as written).
    let mut columns: Vec<(Option<Field>, String, usize)> = Vec::new();
    for (col, cell) in cells(header) {
        let (name, unit) = match cell.split_once('[') {
            Some((n, rest)) => {
                let Some(u) = rest.strip_suffix(']') else {
                    return Err(err(file, hline, col, None, format!("column `{cell}`: a unit is written in brackets, `name [unit]`")));
                };
                (n.trim(), u.trim().to_owned())
            }
            None => (cell, String::new()),
        };
        let field = if name == "r" {
            None
        } else {
            Some(Field::named(name).ok_or_else(|| {
                let hint = blade_schema::did_you_mean(blade_schema::closest(name, Field::ALL.iter().map(|f| f.name()).chain(["r"])));
                err(file, hline, col, None, format!("unknown column `{name}`{hint}"))
            })?)
        };
        if columns.iter().any(|c| c.0 == field) {
            return Err(err(file, hline, col, None, format!("the column `{name}` appears twice")));
        }
        // Check the unit once, on a unit value.
        let si = field.map_or("m", |f| f.unit());
        if !unit.is_empty() {
            blade_schema::units::parse_value(&format!("1 {unit}"), si).map_err(|e| err(file, hline, col, None, format!("column `{name}`: {e}")))?;
        }
        columns.push((field, unit, col));
    }
    if !columns.iter().any(|c| c.0.is_none()) {
        return Err(err(file, hline, 1, None, "the table needs a column `r` (the station, m from the root)".into()));
    }
    let mut stations = Vec::new();
    let mut places = Places::new();
    for (line, text) in lines {
        let row = cells(text);
        let i = stations.len();
        if row.len() != columns.len() {
            return Err(err(file, line, 1, Some(format!("span[{i}]")), format!("the row has {} values for {} columns", row.len(), columns.len())));
        }
        let mut st = Station::at(0.0);
        for ((field, unit, _), (col, cell)) in columns.iter().zip(&row) {
            let name = field.map_or("r", |f| f.name());
            let key = format!("span[{i}].{name}");
            let si = field.map_or("m", |f| f.unit());
            let v = cell.parse::<f64>().map_err(|_| err(file, line, *col, Some(key.clone()), format!("`{cell}` is not a number")))?;
            let v = if unit.is_empty() { v } else { blade_schema::units::parse_value(&format!("{v:e} {unit}"), si).map_err(|e| err(file, line, *col, Some(key.clone()), e.to_string()))? };
            if !v.is_finite() {
                return Err(err(file, line, *col, Some(key), "must be a finite number".into()));
            }
            places.insert(key, (file.to_owned(), line, *col));
            match field {
                None => st.r = v,
                Some(f) => st.set(*f, Some(v)),
            }
        }
        stations.push(st);
    }
    if let Some((_, _, col)) = columns.first() {
        places.insert("span".into(), (file.to_owned(), hline, *col));
    }
    Ok((stations, places))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_with_units_and_its_errors() {
        let t = "# a blade\nr [m], mass_per_length [kg/m], twist [deg]\n0, 10, 0\n\n 2.5 ,  9, -5\n";
        let (st, places) = read(t, "t.csv").unwrap();
        assert_eq!(st.len(), 2);
        assert_eq!(st[1].r, 2.5);
        assert!((st[1].get(Field::Twist).unwrap() + 5f64.to_radians()).abs() < 1e-15);
        assert_eq!(places["span[1].twist"], ("t.csv".to_owned(), 5, 12));
        let e = read("r, mas_per_length\n0, 1\n", "t.csv").unwrap_err();
        assert_eq!(e.position, Some((1, 4)));
        assert!(e.message.contains("mass_per_length"), "{e}");
        let e = read("r, mass_per_length\n0, x\n", "t.csv").unwrap_err();
        assert_eq!((e.position, e.field.as_deref()), (Some((2, 4)), Some("span[0].mass_per_length")));
        let e = read("r, twist [m]\n", "t.csv").unwrap_err();
        assert!(e.message.contains("rad"), "{e}");
        let e = read("r, chord\n0\n", "t.csv").unwrap_err();
        assert!(e.message.contains("1 values for 2 columns"), "{e}");
    }
}
