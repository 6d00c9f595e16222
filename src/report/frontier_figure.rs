//! frontier.svg: the admissible region of two-component errors in the plane of the short-wave
//! std σ and the long-wave std r·σ — each ray from the origin (one ratio r) is admissible up to
//! its σ* — with the paper's ±3 cm for orientation (the quarter circle of absolute std 30 mm / k).

use plotters::prelude::*;

use super::style::{Key, LIMIT_GREY, NOMINAL_RED, axes, canvas, err, legend_strip};
use crate::tolerance::frontier::Frontier;

/// The paper's recommended tolerance [mm] (±3 cm, by judgement).
const PAPER_TOLERANCE_MM: f64 = 30.0;
/// Fill of the admissible region.
const ADMISSIBLE: RGBColor = RGBColor(199, 233, 192);

/// The figure of `f`; None when no ray has an admissible σ.
pub fn frontier(f: &Frontier, title: &str) -> Result<Option<String>, String> {
    let pts: Vec<(f64, f64)> = f
        .points
        .iter()
        .filter_map(|p| Some((p.sigma_mm?, p.long_wave_sigma_mm?)))
        .collect();
    if pts.is_empty() {
        return Ok(None);
    }
    let paper = PAPER_TOLERANCE_MM / f.k;
    let right = pts.iter().map(|p| p.0).fold(paper, f64::max) * 1.15;
    let top = pts.iter().map(|p| p.1).fold(paper, f64::max) * 1.1;
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 620);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let keys = vec![
            (
                "admissible (below σ* on every ray)".to_string(),
                Key::Box(ADMISSIBLE),
            ),
            (
                "σ* along the ray of ratio r".to_string(),
                Key::Marker(NOMINAL_RED),
            ),
            (
                format!(
                    "paper's ±3 cm: absolute std {} mm = 30 mm / k",
                    crate::units::short((paper * 1000.0).round() / 1000.0)
                ),
                Key::Dashed(LIMIT_GREY),
            ),
        ];
        let area = legend_strip(&rest, &keys)?;
        let mut chart = axes(
            &area,
            None,
            (0.0, right),
            (0.0, top),
            "short-wave std σ [mm]",
            "long-wave std r·σ [mm]",
        )?;
        let mut region = vec![(0.0, 0.0)];
        region.extend(pts.iter().copied());
        chart
            .draw_series(std::iter::once(Polygon::new(region, ADMISSIBLE.filled())))
            .map_err(err)?;
        for &(a, b) in &pts {
            // the ray from the origin to its σ* (beyond it the errors are not admissible)
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, 0.0), (a, b)],
                    3,
                    5,
                    RGBColor(150, 150, 150).stroke_width(1),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                NOMINAL_RED.stroke_width(2),
            ))
            .map_err(err)?;
        let arc: Vec<(f64, f64)> = (0..=90)
            .map(|i| {
                let t = i as f64 * std::f64::consts::FRAC_PI_2 / 90.0;
                (paper * t.cos(), paper * t.sin())
            })
            .collect();
        chart
            .draw_series(DashedLineSeries::new(arc, 6, 4, LIMIT_GREY.stroke_width(2)))
            .map_err(err)?;
        let font = ("sans-serif", 15).into_font().color(&LIMIT_GREY);
        for (p, &(a, b)) in f.points.iter().filter(|p| p.sigma_mm.is_some()).zip(&pts) {
            let label = format!("r = {}", crate::units::short(p.ratio));
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((a, b))
                        + TriangleMarker::new((0, 0), 6, NOMINAL_RED.filled())
                        + Text::new(label, (9, -22), font.clone()),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(Some(svg))
}
