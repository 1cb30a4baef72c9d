//! The paper's blade, rigid and elastic, against the sweep angle: the rigid two-segment model
//! (`blade-models/blades/paper_lag_flap.toml`, the equations of `lag_flap`) against the same blade
//! with elastic segments (`paper_lag_flap_elastic.toml`) at 16 and 32 segments and their
//! Richardson extrapolation. Writes `docs/img/paper_rigid_elastic.csv`, `.png` and `.svg`, and
//! prints the table of `docs/validation.md`.
//!
//! `cargo run --release -p blade-validation --example paper_sweep`

use std::path::Path;

use blade::modal::{modal_analysis, NewtonOptions};
use blade::output::{Plot, Series, SeriesStyle};
use blade::request::BladeSpec;
use blade_core::Model;

fn frequencies(m: &mut dyn Model, gamma: f64) -> (f64, f64, f64) {
    let g = m.info().parameters.iter().position(|p| p.name == "gamma").expect("gamma");
    m.set_param_by_index(g, gamma);
    let a = modal_analysis(m, &NewtonOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let find = |name: &str| a.modes.iter().find(|x| x.name() == name).unwrap_or_else(|| panic!("no {name}")).natural_hz;
    (find("1L"), find("1F"), a.modes.iter().find(|x| x.name() == "2F").map_or(f64::NAN, |x| x.natural_hz))
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let blades = root.join("blade-models/blades");
    let rigid = BladeSpec { file: blades.join("paper_lag_flap.toml"), segments: None };
    let elastic = BladeSpec { file: blades.join("paper_lag_flap_elastic.toml"), segments: Some(16) };
    let mut r = rigid.model(1).expect("rigid");
    let mut e16 = elastic.model(1).expect("16");
    let mut e32 = elastic.model(2).expect("32");
    let mut rows = Vec::new();
    println!("| gamma [deg] | 1L rigid | 1L 16 | 1L 32 | 1L extrapolated | 1F rigid | 1F 16 | 1F 32 | 1F extrapolated | 2F 16 | 2F 32 | 2F extrapolated |");
    println!("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for k in -9..=9 {
        let deg = 5.0 * f64::from(k);
        let gamma = deg.to_radians();
        let (lr, fr, _) = frequencies(r.as_mut(), gamma);
        let (l16, f16, s16) = frequencies(e16.as_mut(), gamma);
        let (l32, f32_, s32) = frequencies(e32.as_mut(), gamma);
        let (lx, fx, sx) = ((4.0 * l32 - l16) / 3.0, (4.0 * f32_ - f16) / 3.0, (4.0 * s32 - s16) / 3.0);
        if k % 3 == 0 {
            println!("| {deg:.0} | {lr:.4} | {l16:.4} | {l32:.4} | {lx:.4} | {fr:.3} | {f16:.3} | {f32_:.3} | {fx:.3} | {s16:.3} | {s32:.3} | {sx:.3} |");
        }
        rows.push([deg, lr, l16, l32, lx, fr, f16, f32_, fx, s16, s32, sx]);
    }
    let mut csv = String::from("gamma [deg],lag_rigid [Hz],lag_16 [Hz],lag_32 [Hz],lag_extrapolated [Hz],flap_rigid [Hz],flap_16 [Hz],flap_32 [Hz],flap_extrapolated [Hz],flap2_16 [Hz],flap2_32 [Hz],flap2_extrapolated [Hz]\n");
    for r in &rows {
        csv.push_str(&r.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(","));
        csv.push('\n');
    }
    let img = root.join("docs/img");
    std::fs::write(img.join("paper_rigid_elastic.csv"), csv).expect("csv");
    let col = |i: usize| rows.iter().map(|r| (r[0], r[i])).collect::<Vec<_>>();
    let plot = Plot::new("The paper's L-F blade: rigid segments and elastic ones", "sweep angle gamma [deg]", "frequency [Hz]")
        .with_series(Series::new("1F rigid (paper)", col(5), SeriesStyle::LineMarkers))
        .with_series(Series::new("1F elastic, 16 segments", col(6), SeriesStyle::LineMarkers))
        .with_series(Series::new("1F elastic, extrapolated", col(8), SeriesStyle::Line))
        .with_series(Series::new("2F elastic, 16 segments", col(9), SeriesStyle::LineMarkers))
        .with_series(Series::new("2F elastic, extrapolated", col(11), SeriesStyle::Line))
        .with_series(Series::new("1L rigid (paper)", col(1), SeriesStyle::LineMarkers))
        .with_series(Series::new("1L elastic, extrapolated", col(4), SeriesStyle::Line));
    for ext in ["png", "svg"] {
        blade::output::plot::render(&plot, &img.join(format!("paper_rigid_elastic.{ext}"))).expect("plot");
    }
}
