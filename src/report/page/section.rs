//! The figures of the simulated section beside the results: its nominal contact force
//! (nominal_force.csv), the rail's static shape (profiles.csv, example_offsets.csv) and each
//! support's sensitivity (sensitivity.csv).

use super::{ReportError, fig_err};
use crate::report::figures::{self, Profile};
use crate::report::html::Figure;
use crate::report::inputs::InputError;
use crate::report::style::sigma_colour_index;
use crate::report::table::Table;

/// The nominal contact force along the section, and the window [m] it shades.
pub(super) fn nominal_force(nf: &Table, study: &str) -> Result<(Figure, (f64, f64)), ReportError> {
    let x = nf.numbers(&["x_m"])?;
    let raw = nf.numbers(&["force_n"])?;
    let filt = nf.numbers(&["filtered_force_n"])?;
    let inw = nf.flags(&["in_window"])?;
    let win: Vec<f64> = x
        .iter()
        .zip(&inw)
        .filter(|(_, w)| **w)
        .map(|(x, _)| *x)
        .collect();
    let window = (
        win.first().copied().unwrap_or(x[0]),
        win.last().copied().unwrap_or(x[0]),
    );
    let svg = figures::nominal_force(
        &x,
        &raw,
        &filt,
        window,
        &[],
        &format!("{study}: contact force of the nominal section (no installation errors)"),
    )
    .map_err(fig_err("nominal_force.svg"))?;
    let losses = match raw.iter().filter(|f| **f <= 0.0).count() {
        0 => "it keeps contact everywhere.".to_string(),
        k => format!(
            "red triangles at 0 N mark the {k} records without contact (none in the window \
             counts unless it lies in the shaded range)."
        ),
    };
    let fig = Figure {
        file: "nominal_force.svg".into(),
        svg,
        caption: format!(
            "Contact force of the nominal section along the contact point's path: raw (thin, \
             dark) and 20 Hz zero-phase filtered (wide, orange); the indicators are taken over \
             the shaded window; {losses}"
        ),
    };
    Ok((fig, window))
}

/// The rail's static shape: nominal, and sample 0 of each σ of profiles.csv (its columns
/// `rail_sigma_<σ>mm_mm`), on the supports of example_offsets.csv.
pub(super) fn profiles(
    prof: &Table,
    ex: &Table,
    window_m: Option<(f64, f64)>,
) -> Result<Figure, ReportError> {
    let x = prof.numbers(&["x_m"])?;
    let sx = ex.numbers(&["x_m"])?;
    let h0 = ex.numbers(&["nominal_height_mm"])?;
    let mut shapes = vec![Profile {
        label: "nominal".into(),
        colour: 0,
        rail_mm: prof.numbers(&["nominal_rail_mm"])?,
        supports_mm: h0.clone(),
    }];
    let cols = prof.header.iter().filter(|h| h.starts_with("rail_sigma_"));
    for (i, col) in cols.enumerate() {
        let s: f64 = col
            .trim_start_matches("rail_sigma_")
            .trim_end_matches("mm_mm")
            .parse()
            .map_err(|_| InputError::new(prof.path(), format!("bad column {col}")))?;
        if s == 0.0 {
            continue; // the nominal section itself
        }
        let off = ex.numbers(&[&col.replace("rail_", "offset_")])?;
        shapes.push(Profile {
            label: format!("σ = {s} mm"),
            colour: sigma_colour_index(i, s),
            rail_mm: prof.numbers(&[col])?,
            supports_mm: h0.iter().zip(&off).map(|(a, b)| a + b).collect(),
        });
    }
    let svg = figures::profiles(
        &x,
        &sx,
        &shapes,
        window_m,
        "Static equilibrium of the rail: nominal, and sample 0 of each σ",
    )
    .map_err(fig_err("profiles.svg"))?;
    Ok(Figure {
        file: "profiles.svg".into(),
        svg,
        caption: "The rail hanging under its own weight on the supports (triangles: installed \
                  heights, end supports raised) for the nominal section and for sample 0 of \
                  each σ; heights are in mm and metres along, so the vertical scale is stretched."
            .into(),
    })
}

/// How much the window force moves per mm of each support's offset.
pub(super) fn sensitivity(sens: &Table) -> Result<Figure, ReportError> {
    let x = sens.numbers(&["x_m"])?;
    let rms = sens.numbers(&["sensitivity_rms_n_per_mm"])?;
    let svg = figures::sensitivity(
        &x,
        &rms,
        "Sensitivity of the window contact force to each support's height",
    )
    .map_err(fig_err("sensitivity.svg"))?;
    Ok(Figure {
        file: "sensitivity.svg".into(),
        svg,
        caption: "Root mean square over the window of how much the contact force moves per \
                  millimetre of one support's offset (its column of the affine map): the taller \
                  the bar, the more that support's installation matters."
            .into(),
    })
}
