//! The rare-event figure: P(contact loss in the window) against σ on a log scale, the
//! importance-sampling estimate with its 95 % interval, the bounds [max P_t, ΣP_t] as a band,
//! and the plain Monte Carlo estimate with its Clopper–Pearson interval where it resolves
//! (at least one sample lost contact); the study's `limits.p_loss_max` as a dashed line.

use plotters::prelude::*;

use super::style::{
    Key, LIMIT_GREY, NOMINAL_RED, X_TICKS, canvas, err, legend_strip, tick_formatter,
};

/// One σ of the figure.
pub struct RarePoint {
    /// σ [mm].
    pub sigma_mm: f64,
    /// IS estimate and its 95 % interval.
    pub is: (f64, f64, f64),
    /// [max P_t, min(1, ΣP_t)].
    pub bounds: (f64, f64),
    /// Plain Monte Carlo estimate and its 95 % interval, when it resolves (> 0).
    pub mc: Option<(f64, f64, f64)>,
}

/// The figure (SVG text), with the admissible probability `p_loss_max` [-] where the study
/// gives it. Points whose estimate is 0 (σ = 0) are left out.
pub fn rare_events(
    points: &[RarePoint],
    p_loss_max: Option<f64>,
    title: &str,
) -> Result<String, String> {
    let pts: Vec<&RarePoint> = points.iter().filter(|p| p.is.0 > 0.0).collect();
    if pts.is_empty() {
        return Err("no σ with a positive estimate".into());
    }
    let blue = RGBColor(31, 119, 180);
    let band = RGBColor(215, 225, 240);
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 520);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let mut keys = vec![
            (
                "importance sampling, 95 % interval".to_string(),
                Key::Line(blue, 2),
            ),
            ("bounds max P_t … ΣP_t".to_string(), Key::Box(band)),
            (
                "plain Monte Carlo, 95 % interval".to_string(),
                Key::Marker(NOMINAL_RED),
            ),
        ];
        if let Some(p) = p_loss_max {
            keys.push((format!("p_loss_max = {p}"), Key::Dashed(LIMIT_GREY)));
        }
        let area = legend_strip(&rest, &keys)?;
        let x0 = pts.first().map_or(0.0, |p| p.sigma_mm);
        let x1 = pts.last().map_or(1.0, |p| p.sigma_mm);
        let pad = 0.03 * (x1 - x0).max(1.0);
        let lo = pts
            .iter()
            .map(|p| p.bounds.0.min(p.is.1))
            .filter(|v| *v > 0.0)
            .chain(p_loss_max.map(|p| p / 2.0))
            .fold(1.0f64, f64::min);
        let ylo = 10f64.powf(lo.log10().floor());
        let mut chart = ChartBuilder::on(&area)
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d((x0 - pad)..(x1 + pad), (ylo..1.0).log_scale())
            .map_err(err)?;
        let x_tick = tick_formatter((x0 - pad, x1 + pad), X_TICKS);
        chart
            .configure_mesh()
            .x_labels(X_TICKS)
            .x_label_formatter(&x_tick)
            .x_desc("standard deviation of the support height errors σ [mm]")
            .y_desc("P(contact loss in the window) [-]")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        let mut poly: Vec<(f64, f64)> = pts
            .iter()
            .map(|p| (p.sigma_mm, p.bounds.1.max(ylo)))
            .collect();
        poly.extend(pts.iter().rev().map(|p| (p.sigma_mm, p.bounds.0.max(ylo))));
        chart
            .draw_series(std::iter::once(Polygon::new(poly, band.filled())))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p.sigma_mm, p.is.0)),
                blue.stroke_width(2),
            ))
            .map_err(err)?;
        chart
            .draw_series(pts.iter().map(|p| {
                ErrorBar::new_vertical(
                    p.sigma_mm,
                    p.is.1.max(ylo),
                    p.is.0,
                    p.is.2,
                    blue.stroke_width(2),
                    8,
                )
            }))
            .map_err(err)?;
        let mc: Vec<(f64, (f64, f64, f64))> = pts
            .iter()
            .filter_map(|p| p.mc.map(|m| (p.sigma_mm, m)))
            .collect();
        chart
            .draw_series(mc.iter().map(|&(s, (e, a, b))| {
                ErrorBar::new_vertical(s, a.max(ylo), e, b, NOMINAL_RED.stroke_width(1), 6)
            }))
            .map_err(err)?;
        chart
            .draw_series(
                mc.iter()
                    .map(|&(s, (e, _, _))| TriangleMarker::new((s, e), 5, NOMINAL_RED.filled())),
            )
            .map_err(err)?;
        if let Some(p) = p_loss_max {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0 - pad, p), (x1 + pad, p)],
                    8,
                    5,
                    LIMIT_GREY.stroke_width(2),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}
