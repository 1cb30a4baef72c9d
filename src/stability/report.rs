//! What `blade stability` writes and prints: `stability.csv` (per speed and
//! tracked mode: frequency, damping ratio, real part), `stability.json` (the
//! points with their methods and MBC residuals, the tracks, the unstable ranges),
//! `frequency.png`/`.svg` (fixed-frame frequencies with the `Omega - omega_lag`
//! line) and `real_part.png`/`.svg` (real parts, the unstable ranges shaded).
//! Files are staged and committed together (see [`crate::output`]).

use std::fmt::Write as _;
use std::path::Path;

use blade_core::{Fixed, ModelInfo};

use super::StabilitySweep;
use crate::output::{stage_json, stage_plot, Column, FileRecord, OutputError, Plot, Series, SeriesStyle, StagedSet, Table};

/// Track names made unique (`x_h`, `x_h (2)`).
fn track_names(s: &StabilitySweep) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for t in &s.tracks {
        let mut name = t.name.clone();
        let mut k = 2;
        while out.contains(&name) {
            name = format!("{} ({k})", t.name);
            k += 1;
        }
        out.push(name);
    }
    out
}

fn column(s: &StabilitySweep, track: usize, f: &dyn Fn(&super::RotorMode) -> f64) -> Vec<f64> {
    s.points
        .iter()
        .zip(&s.tracks[track].modes)
        .map(|(p, m)| match (p, m) {
            (Ok(p), Some(i)) => f(&p.modes[*i]),
            _ => f64::NAN,
        })
        .collect()
}

/// What `blade stability` prints: the unstable ranges and the least stable mode per speed.
pub fn stability_text(s: &StabilitySweep, info: &ModelInfo) -> String {
    let mut out = String::new();
    let speed = info.rotor_speed().map_or("rotor speed", |p| p.name);
    let _ = writeln!(out, "{}: {} rotor speeds, {} tracked modes", info.name, s.omegas.len(), s.tracks.len());
    if s.ranges.is_empty() {
        let _ = writeln!(out, "stable at every {speed} analysed");
    }
    for r in &s.ranges {
        let from = r.from.map_or_else(|| "below the first speed".to_owned(), |v| format!("{} rad/s", Fixed(v, 4)));
        let to = r.to.map_or_else(|| "above the last speed".to_owned(), |v| format!("{} rad/s", Fixed(v, 4)));
        let _ = writeln!(out, "unstable from {from} to {to}: {} (largest real part {} 1/s at {speed} = {} rad/s)", r.mode, Fixed(r.largest_real_part, 4), Fixed(r.at, 3));
    }
    let _ = writeln!(out, "  {:>10} {:>8} {:>10} {:>12} {:>12}  least stable mode", speed, "method", "residual", "real [1/s]", "freq [Hz]");
    for (w, p) in s.omegas.iter().zip(&s.points) {
        match p {
            Ok(p) => {
                let m = p.modes.iter().max_by(|a, b| a.real_part.total_cmp(&b.real_part));
                let method = p.method.name();
                let residual = p.mbc_residual.map_or_else(|| "-".to_owned(), |r| format!("{r:.1e}"));
                if let Some(m) = m {
                    let _ = writeln!(out, "  {:>10} {method:>8} {residual:>10} {:>12} {:>12}  {}", Fixed(*w, 3), Fixed(m.real_part, 5), Fixed(m.frequency_hz, 4), m.name);
                }
            }
            Err(e) => {
                let _ = writeln!(out, "  {:>10} failed: {e}", Fixed(*w, 3));
            }
        }
    }
    out
}

/// The content of `stability.json` (also what the Python package's `blade.stability` returns):
/// every speed's modes, the tracks and the unstable ranges.
pub fn stability_json(s: &StabilitySweep, info: &ModelInfo) -> serde_json::Value {
    let names = track_names(s);
    let points: Vec<serde_json::Value> = s
        .omegas
        .iter()
        .zip(&s.points)
        .map(|(w, p)| match p {
            Ok(p) => serde_json::json!({ "omega": w, "method": p.method, "mbc_residual": p.mbc_residual, "modes": p.modes }),
            Err(e) => serde_json::json!({ "omega": w, "error": e.to_string() }),
        })
        .collect();
    let tracks: Vec<serde_json::Value> = names.iter().zip(&s.tracks).map(|(n, t)| serde_json::json!({ "name": n, "modes": t.modes })).collect();
    serde_json::json!({ "model": info.name, "points": points, "tracks": tracks, "unstable_ranges": s.ranges })
}

/// Writes the files of `blade stability` into `dir` (which must exist).
///
/// # Errors
/// [`OutputError`] when a file cannot be written (nothing is left half-written).
pub fn write_stability(s: &StabilitySweep, info: &ModelInfo, dir: &Path) -> Result<Vec<FileRecord>, OutputError> {
    let names = track_names(s);
    let mut cols = vec![Column::num("Omega", "rad/s", s.omegas.clone())];
    cols.push(Column::text("method", s.points.iter().map(|p| p.as_ref().map_or("failed".to_owned(), |p| format!("{:?}", p.method).to_lowercase())).collect()));
    cols.push(Column::num_unitless("mbc_residual", s.points.iter().map(|p| p.as_ref().ok().and_then(|p| p.mbc_residual).unwrap_or(f64::NAN)).collect()));
    for (k, name) in names.iter().enumerate() {
        let id = name.replace(' ', "_");
        cols.push(Column::num(format!("{id}_frequency"), "Hz", column(s, k, &|m| m.frequency_hz)));
        cols.push(Column::num_unitless(format!("{id}_damping_ratio"), column(s, k, &|m| m.damping_ratio)));
        cols.push(Column::num(format!("{id}_real_part"), "1/s", column(s, k, &|m| m.real_part)));
    }
    let mut set = StagedSet::new();
    set.push(Table::new(cols).stage_csv(&dir.join("stability.csv"))?);
    set.push(stage_json(&dir.join("stability.json"), &stability_json(s, info))?);

    // Frequencies, with the regressing-lag line Omega - omega_lag (omega_lag: the collective mode of the
    // first blade coordinate, the rotating lag frequency).
    let mut freq = Plot::new(format!("{}: fixed-frame frequencies", info.name), "rotor speed Omega [rad/s]", "frequency [Hz]");
    for (k, name) in names.iter().enumerate() {
        freq = freq.with_series(Series::from_xy(name.clone(), &s.omegas, &column(s, k, &|m| m.frequency_hz), SeriesStyle::LineMarkers));
    }
    if let Some(base) = info.rotor.and_then(|r| r.blade_coordinate_names.first().copied())
        && let Some(k) = names.iter().position(|n| n == &format!("{base} collective"))
    {
        let line: Vec<f64> = s.omegas.iter().zip(column(s, k, &|m| m.imag_part)).map(|(w, l)| (w - l) / (2.0 * std::f64::consts::PI)).collect();
        freq = freq.with_series(Series::from_xy(format!("(Omega - omega_{base})/(2 pi)"), &s.omegas, &line, SeriesStyle::Line));
    }
    let mut real = Plot::new(format!("{}: real parts (unstable ranges shaded)", info.name), "rotor speed Omega [rad/s]", "real part sigma [1/s]");
    for (k, name) in names.iter().enumerate() {
        real = real.with_series(Series::from_xy(name.clone(), &s.omegas, &column(s, k, &|m| m.real_part), SeriesStyle::LineMarkers));
    }
    let (first, last) = (s.omegas.first().copied().unwrap_or(0.0), s.omegas.last().copied().unwrap_or(0.0));
    for r in &s.ranges {
        real = real.with_band(r.from.unwrap_or(first), r.to.unwrap_or(last));
    }
    real = real.with_series(Series::line("", vec![(first, 0.0), (last, 0.0)]));
    for (plot, stem) in [(&freq, "frequency"), (&real, "real_part")] {
        set.push(stage_plot(plot, &dir.join(format!("{stem}.png")))?);
        set.push(stage_plot(plot, &dir.join(format!("{stem}.svg")))?);
    }
    set.commit()
}
