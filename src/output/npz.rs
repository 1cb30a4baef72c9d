//! NumPy `.npz` files: a zip archive (stored, uncompressed, as `numpy.savez` writes it) of
//! `.npy` arrays, readable by `numpy.load`.
//!
//! The `.npy` format (version 1.0): the magic `\x93NUMPY`, the version bytes `1 0`, a little-endian
//! `u16` header length, and a header that is a Python dict literal
//! (`{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }`) padded with spaces and ended by a
//! newline so that the data starts at a multiple of 64 bytes; then the data in C order. Floats are
//! `<f8`; strings `<U{w}` (UTF-32LE code units, each padded with zeros to the longest). Every entry has
//! the same timestamp (1980-01-01), so that equal arrays give equal files.

use std::io::{Cursor, Write};

/// One array of an `.npz` file.
#[derive(Debug, Clone, PartialEq)]
pub enum Array {
    /// A `float64` array of `shape` (C order).
    Float {
        /// Dimensions.
        shape: Vec<usize>,
        /// Values, C order (`shape.iter().product()` of them).
        data: Vec<f64>,
    },
    /// A one-dimensional array of strings.
    Text(Vec<String>),
}

impl Array {
    /// A matrix of `rows` rows (each the same length).
    pub fn matrix(rows: usize, cols: usize, row_major: impl IntoIterator<Item = f64>) -> Array {
        Array::Float { shape: vec![rows, cols], data: row_major.into_iter().collect() }
    }

    /// A vector.
    pub fn vector(v: &[f64]) -> Array {
        Array::Float { shape: vec![v.len()], data: v.to_vec() }
    }
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        dims => format!("({})", dims.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// The `.npy` bytes of one array.
pub fn npy(array: &Array) -> Vec<u8> {
    let (descr, shape, body) = match array {
        Array::Float { shape, data } => {
            debug_assert_eq!(shape.iter().product::<usize>(), data.len());
            ("<f8".to_owned(), shape.clone(), data.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>())
        }
        Array::Text(items) => {
            let width = items.iter().map(|s| s.chars().count()).max().unwrap_or(0).max(1);
            let mut body = Vec::with_capacity(items.len() * width * 4);
            for s in items {
                let n = s.chars().count();
                body.extend(s.chars().flat_map(|c| u32::from(c).to_le_bytes()));
                body.extend(std::iter::repeat_n(0u8, (width - n) * 4));
            }
            (format!("<U{width}"), vec![items.len()], body)
        }
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {}, }}", shape_text(&shape));
    // magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + body.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&u16::try_from(header.len()).unwrap_or(u16::MAX).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&body);
    out
}

/// The bytes of an `.npz` file holding `arrays` (`name` -> `name.npy`), in the order given.
///
/// # Errors
/// The zip writer's error (it writes to memory, so only on a malformed entry).
pub fn npz(arrays: &[(&str, Array)]) -> Result<Vec<u8>, zip::result::ZipError> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored).last_modified_time(zip::DateTime::default());
    for (name, array) in arrays {
        zip.start_file(format!("{name}.npy"), options)?;
        zip.write_all(&npy(array))?;
    }
    Ok(zip.finish()?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_headers_are_aligned_and_data_little_endian() {
        let b = npy(&Array::matrix(2, 3, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]));
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + len]).unwrap();
        assert!(header.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"), "{header}");
        assert!(header.ends_with('\n'));
        assert_eq!(b.len(), 10 + len + 48);
        assert_eq!(f64::from_le_bytes(b[10 + len + 8..10 + len + 16].try_into().unwrap()), 2.0);
        let t = npy(&Array::Text(vec!["ab".into(), "c".into()]));
        let len = u16::from_le_bytes([t[8], t[9]]) as usize;
        assert!(std::str::from_utf8(&t[10..10 + len]).unwrap().contains("'descr': '<U2'"));
        assert_eq!(&t[10 + len..], &[b'a', 0, 0, 0, b'b', 0, 0, 0, b'c', 0, 0, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn npz_is_deterministic() {
        let a = [("A", Array::vector(&[1.0, 2.0]))];
        assert_eq!(npz(&a).unwrap(), npz(&a).unwrap());
    }
}
