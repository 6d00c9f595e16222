//! The report's figures (plotters, SVG), each from data that the result files hold: the report
//! computes no physics. Every axis has its quantity and unit, every figure a title, a legend in
//! its own strip where there is more than one series, and the same colour per σ throughout.

use plotters::prelude::*;

use super::style::{
    BEYOND_FILL, Key, LIMIT_GREY, NOMINAL_RED, WIDTH, WINDOW_FILL, axes, axes_with_y_ticks, canvas,
    decimate, err, legend_strip, range, shade_x, sigma_colour, sigma_colour_index, vline,
};

/// Plot-area width in pixels used for decimation (the canvas less the axis label area).
const PLOT_PX: usize = (WIDTH - 100) as usize;

/// The contact force along the section: raw (thin, dark, on top) and 20 Hz filtered (wide,
/// light, below), the window shaded, contact losses (raw force ≤ 0) marked, and each force
/// limit of `limits` (label, level [N]) as a dashed line across the window.
pub fn nominal_force(
    x: &[f64],
    raw: &[f64],
    filtered: &[f64],
    window: (f64, f64),
    limits: &[(String, f64)],
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 470);
        root.fill(&WHITE).map_err(err)?;
        let losses: Vec<f64> = x
            .iter()
            .zip(raw)
            .filter(|(_, f)| **f <= 0.0)
            .map(|(x, _)| *x)
            .collect();
        let mut keys = vec![
            (
                format!("window {:.0}–{:.0} m", window.0, window.1),
                Key::Box(WINDOW_FILL),
            ),
            ("raw".to_string(), Key::Line(RGBColor(20, 40, 120), 1)),
            (
                "filtered (20 Hz)".to_string(),
                Key::Line(RGBColor(240, 140, 60), 4),
            ),
        ];
        if !losses.is_empty() {
            keys.push((
                format!("contact loss ({} records)", losses.len()),
                Key::Marker(NOMINAL_RED),
            ));
        }
        for (label, _) in limits {
            keys.push((label.clone(), Key::Dashed(NOMINAL_RED)));
        }
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let area = legend_strip(&rest, &keys)?;
        let (x0, x1) = (x[0], *x.last().unwrap_or(&1.0));
        let (ylo, yhi) = range(
            raw.iter()
                .chain(filtered)
                .copied()
                .chain([0.0])
                .chain(limits.iter().map(|l| l.1)),
        );
        let mut chart = axes(
            &area,
            None,
            (x0, x1),
            (ylo, yhi),
            "position of the contact point x [m]",
            "contact force [N]",
        )?;
        shade_x(&mut chart, (window.0, window.1), (ylo, yhi), WINDOW_FILL)?;
        chart
            .draw_series(LineSeries::new(
                decimate(x, filtered, x0, x1, PLOT_PX),
                RGBColor(240, 140, 60).stroke_width(4),
            ))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                decimate(x, raw, x0, x1, PLOT_PX),
                RGBColor(20, 40, 120).stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(
                losses
                    .iter()
                    .map(|&x| TriangleMarker::new((x, 0.0), 5, NOMINAL_RED.filled())),
            )
            .map_err(err)?;
        for &(_, level) in limits {
            chart
                .draw_series(DashedLineSeries::new(
                    [(window.0, level), (window.1, level)],
                    8,
                    5,
                    NOMINAL_RED.stroke_width(2),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One rail shape of the static-equilibrium figure.
pub struct Profile {
    /// Legend label (e.g. "nominal", "σ = 10 mm").
    pub label: String,
    /// Colour index: the σ's index in the study's σ list (0, black, for the nominal).
    pub colour: usize,
    /// Rail height at the mesh nodes [mm].
    pub rail_mm: Vec<f64>,
    /// Installed support heights [mm].
    pub supports_mm: Vec<f64>,
}

/// Static equilibrium of the rail for each profile, with the installed support heights (the
/// window shaded when given); the vertical scale is exaggerated (said in the title).
pub fn profiles(
    node_x: &[f64],
    support_x: &[f64],
    shapes: &[Profile],
    window: Option<(f64, f64)>,
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 470);
        root.fill(&WHITE).map_err(err)?;
        let mut keys = Vec::new();
        if let Some(w) = window {
            keys.push((
                format!("window {:.0}–{:.0} m", w.0, w.1),
                Key::Box(WINDOW_FILL),
            ));
        }
        for p in shapes {
            keys.push((p.label.clone(), Key::Line(sigma_colour(p.colour), 2)));
        }
        keys.push(("support (installed)".into(), Key::Marker(BLACK)));
        let (title_area, rest) = root.split_vertically(36);
        let (x0, x1) = (node_x[0], *node_x.last().unwrap_or(&1.0));
        let (ylo, yhi) = range(
            shapes
                .iter()
                .flat_map(|p| p.rail_mm.iter().chain(&p.supports_mm))
                .copied(),
        );
        // the plot is ~900 × 330 px: metres along, millimetres up
        let exaggeration = ((x1 - x0) / 900.0) / ((yhi - ylo) * 1e-3 / 330.0);
        title_area
            .titled(
                &format!("{title} (vertical scale exaggerated ×{exaggeration:.0})"),
                ("sans-serif", 22),
            )
            .map_err(err)?;
        let area = legend_strip(&rest, &keys)?;
        let mut chart = axes(
            &area,
            None,
            (x0, x1),
            (ylo, yhi),
            "x [m]",
            "height above the nominal contact height [mm]",
        )?;
        if let Some(w) = window {
            shade_x(&mut chart, w, (ylo, yhi), WINDOW_FILL)?;
        }
        for p in shapes {
            let c = sigma_colour(p.colour);
            chart
                .draw_series(LineSeries::new(
                    decimate(node_x, &p.rail_mm, x0, x1, PLOT_PX),
                    c.stroke_width(2),
                ))
                .map_err(err)?;
            chart
                .draw_series(
                    support_x
                        .iter()
                        .zip(&p.supports_mm)
                        .map(|(&x, &h)| TriangleMarker::new((x, h), 4, c.filled())),
                )
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// An acceptance limit on the quantity of a histogram: its legend label and, per panel, its
/// value and the words that say how it was set (shown in the panel's title, not over the data).
pub struct PanelLimit {
    /// Legend label, e.g. "std limit (limits.std_max_ratio)".
    pub legend: String,
    /// Per panel, in the order of the cases: the value and its words.
    pub panels: Vec<(f64, String)>,
}

/// Histograms of one window indicator, one panel per σ on a shared x axis, each with the
/// nominal value as a dashed red line (the source paper's figures 5–7) and the limit, where
/// there is one, as a solid dark grey line.
pub fn histograms(
    quantity: &str,
    unit: &str,
    cases: &[(f64, Vec<f64>)],
    nominal: f64,
    limit: Option<&PanelLimit>,
    title: &str,
) -> Result<String, String> {
    let limit_at = |i: usize| limit.and_then(|l| l.panels.get(i));
    let panels = cases.len().max(1);
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 100 + 170 * panels as u32);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let keys: Vec<(String, Key)> = cases
            .iter()
            .enumerate()
            .map(|(i, (s, _))| {
                (
                    format!("σ = {s} mm"),
                    Key::Box(sigma_colour(sigma_colour_index(i, *s))),
                )
            })
            .chain(std::iter::once((
                format!("nominal {nominal:.2} {unit}"),
                Key::Dashed(NOMINAL_RED),
            )))
            .chain(limit.map(|l| (l.legend.clone(), Key::Line(LIMIT_GREY, 2))))
            .collect();
        let area = legend_strip(&rest, &keys)?;
        let (xlo, xhi) = range(
            cases
                .iter()
                .flat_map(|c| c.1.iter())
                .copied()
                .chain([nominal])
                .chain(limit.iter().flat_map(|l| l.panels.iter().map(|p| p.0))),
        );
        let bins = 60usize;
        let width = (xhi - xlo) / bins as f64;
        let rows = area.split_evenly((panels, 1));
        for (i, ((s, v), a)) in cases.iter().zip(rows.iter()).enumerate() {
            let mut counts = vec![0usize; bins];
            for &x in v.iter().filter(|x| x.is_finite()) {
                let b = (((x - xlo) / width) as usize).min(bins - 1);
                counts[b] += 1;
            }
            let n = v.len().max(1) as f64;
            let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 / n * 1.1;
            let last = i + 1 == cases.len();
            let x_desc = if last {
                format!("window {quantity} [{unit}]")
            } else {
                String::new()
            };
            let label = match limit_at(i) {
                Some((_, words)) => format!("σ = {s} mm, {} samples; {words}", v.len()),
                None => format!("σ = {s} mm, {} samples", v.len()),
            };
            // a panel's plot is about 70 px high: 4 ticks keep its labels apart
            let mut chart = axes_with_y_ticks(
                a,
                Some(&label),
                (xlo, xhi),
                (0.0, top),
                (&x_desc, "fraction [-]"),
                4,
            )?;
            let colour = sigma_colour(sigma_colour_index(i, *s));
            chart
                .draw_series(
                    counts
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| **c > 0)
                        .map(|(b, &c)| {
                            let x0 = xlo + b as f64 * width;
                            Rectangle::new(
                                [(x0, 0.0), (x0 + width, c as f64 / n)],
                                colour.mix(0.75).filled(),
                            )
                        }),
                )
                .map_err(err)?;
            chart
                .draw_series(DashedLineSeries::new(
                    [(nominal, 0.0), (nominal, top)],
                    6,
                    4,
                    NOMINAL_RED.stroke_width(2),
                ))
                .map_err(err)?;
            if let Some(&(at, _)) = limit_at(i) {
                chart
                    .draw_series(LineSeries::new(
                        [(at, 0.0), (at, top)],
                        LIMIT_GREY.stroke_width(2),
                    ))
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One limit's exceedance probability over σ: the estimate, its one-sided upper confidence
/// bound (shaded between them), the admissible probability, the clarabel fit and σ*.
#[allow(clippy::too_many_arguments)]
pub fn exceedance(
    sigma_mm: &[f64],
    estimate: &[f64],
    upper: &[f64],
    fit: &[f64],
    limit: f64,
    sigma_star_mm: f64,
    own_star_mm: Option<f64>,
    resolved_to_mm: Option<f64>,
    confidence: f64,
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 470);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let band = RGBColor(190, 210, 240);
        let own = own_star_mm.filter(|o| (o - sigma_star_mm).abs() > 1e-9 && o.is_finite());
        let mut keys = vec![
            ("estimate".to_string(), Key::Line(RGBColor(31, 119, 180), 2)),
            (format!("{:.0} % bound", confidence * 100.0), Key::Box(band)),
            (format!("limit {limit}"), Key::Dashed(NOMINAL_RED)),
            (format!("σ* = {sigma_star_mm:.3} mm"), Key::Line(BLACK, 1)),
        ];
        if let Some(o) = own {
            keys.push((format!("own σ* {o:.3} mm"), Key::Dashed(BLACK)));
        }
        if fit.iter().any(|f| f.is_finite()) {
            keys.push(("fit".into(), Key::Line(RGBColor(44, 160, 44), 2)));
        }
        let x1 = sigma_mm.iter().copied().fold(0.0, f64::max);
        let beyond = resolved_to_mm.filter(|c| *c < x1);
        if let Some(c) = beyond {
            keys.push((
                format!("lower bounds beyond {c:.2} mm"),
                Key::Box(BEYOND_FILL),
            ));
        }
        let area = legend_strip(&rest, &keys)?;
        let ytop = (2.0 * limit).max(
            upper
                .iter()
                .zip(sigma_mm)
                .filter(|(_, s)| **s <= sigma_star_mm * 1.2)
                .map(|(u, _)| *u)
                .fold(0.0, f64::max),
        ) * 1.05;
        let mut chart = axes(
            &area,
            None,
            (0.0, x1),
            (0.0, ytop),
            "standard deviation of the support height errors σ [mm]",
            "probability of exceeding [-]",
        )?;
        if let Some(c) = beyond {
            shade_x(&mut chart, (c, x1), (0.0, ytop), BEYOND_FILL)?;
        }
        // the curves end where they leave the plot (no clamping at its top)
        let inside = |v: &[f64]| -> Vec<(f64, f64)> {
            sigma_mm
                .iter()
                .zip(v)
                .take_while(|(_, y)| **y <= ytop)
                .map(|(s, y)| (*s, *y))
                .collect()
        };
        let pts_up = inside(upper);
        let pts_est: Vec<(f64, f64)> = inside(estimate).into_iter().take(pts_up.len()).collect();
        let mut poly = pts_up.clone();
        poly.extend(pts_est.iter().rev());
        chart
            .draw_series(std::iter::once(Polygon::new(poly, band.filled())))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                pts_est,
                RGBColor(31, 119, 180).stroke_width(2),
            ))
            .map_err(err)?;
        if fit.iter().any(|f| f.is_finite()) {
            chart
                .draw_series(LineSeries::new(
                    sigma_mm
                        .iter()
                        .zip(fit)
                        .filter(|(_, f)| f.is_finite() && **f <= ytop)
                        .map(|(s, f)| (*s, *f)),
                    RGBColor(44, 160, 44).stroke_width(2),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, limit), (x1, limit)],
                8,
                5,
                NOMINAL_RED.stroke_width(2),
            ))
            .map_err(err)?;
        vline(&mut chart, sigma_star_mm, (0.0, ytop))?;
        if let Some(o) = own {
            chart
                .draw_series(DashedLineSeries::new(
                    [(o, 0.0), (o, ytop)],
                    6,
                    4,
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Empirical CDF of the per-sample thresholds of every limit (fraction of samples failing at σ).
pub fn threshold_cdf(
    criteria: &[(String, Vec<f64>)],
    sigma_star_mm: f64,
    x_max_mm: f64,
    resolved_to_mm: Option<f64>,
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 470);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let colours = [
            RGBColor(31, 119, 180),
            RGBColor(255, 127, 14),
            RGBColor(44, 160, 44),
            RGBColor(148, 103, 189),
        ];
        let mut keys: Vec<(String, Key)> = criteria
            .iter()
            .enumerate()
            .map(|(i, (n, _))| (n.clone(), Key::Line(colours[i % 4], 2)))
            .collect();
        keys.push((format!("σ* = {sigma_star_mm:.3} mm"), Key::Line(BLACK, 1)));
        let beyond = resolved_to_mm.filter(|c| *c < x_max_mm);
        if let Some(c) = beyond {
            keys.push((
                format!("lower bounds beyond {c:.2} mm"),
                Key::Box(BEYOND_FILL),
            ));
        }
        let area = legend_strip(&rest, &keys)?;
        let mut ytop: f64 = 0.0;
        let curves: Vec<Vec<(f64, f64)>> = criteria
            .iter()
            .map(|(_, t)| {
                let n = t.len().max(1) as f64;
                let mut s: Vec<f64> = t.iter().copied().filter(|v| *v <= x_max_mm).collect();
                s.sort_by(f64::total_cmp);
                let mut pts = vec![(0.0, 0.0)];
                for (k, v) in s.iter().enumerate() {
                    pts.push((*v, k as f64 / n));
                    pts.push((*v, (k + 1) as f64 / n));
                }
                pts.push((x_max_mm, s.len() as f64 / n));
                ytop = ytop.max(s.len() as f64 / n);
                pts
            })
            .collect();
        let ytop = (ytop * 1.1).max(1e-3);
        let mut chart = axes(
            &area,
            None,
            (0.0, x_max_mm),
            (0.0, ytop),
            "σ [mm]",
            "fraction of samples whose threshold ≤ σ [-]",
        )?;
        if let Some(c) = beyond {
            shade_x(&mut chart, (c, x_max_mm), (0.0, ytop), BEYOND_FILL)?;
        }
        for (i, c) in curves.into_iter().enumerate() {
            // a staircase of one step per sample: min/max-decimated per pixel column
            let (xs, ys): (Vec<f64>, Vec<f64>) = c.into_iter().unzip();
            chart
                .draw_series(LineSeries::new(
                    decimate(&xs, &ys, 0.0, x_max_mm, PLOT_PX),
                    colours[i % 4].stroke_width(2),
                ))
                .map_err(err)?;
        }
        vline(&mut chart, sigma_star_mm, (0.0, ytop))?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// p50 and p95 of the window std over σ, with their fits and the std limit.
pub fn std_quantiles(
    sigma_mm: &[f64],
    p50: &[f64],
    p95: &[f64],
    fits: (&[f64], &[f64]),
    limit: Option<(f64, String)>,
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 470);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let (c50, c95) = (RGBColor(31, 119, 180), RGBColor(255, 127, 14));
        let mut keys = vec![
            ("p50".to_string(), Key::Line(c50, 2)),
            ("p95".to_string(), Key::Line(c95, 2)),
            (
                "fits (clarabel)".to_string(),
                Key::Dashed(RGBColor(90, 90, 90)),
            ),
        ];
        if let Some((_, l)) = &limit {
            keys.push((l.clone(), Key::Dashed(NOMINAL_RED)));
        }
        let area = legend_strip(&rest, &keys)?;
        let x1 = sigma_mm.iter().copied().fold(0.0, f64::max);
        let (ylo, yhi) = range(
            p50.iter()
                .chain(p95)
                .copied()
                .chain(limit.iter().map(|l| l.0))
                .chain([0.0]),
        );
        let mut chart = axes(
            &area,
            None,
            (0.0, x1),
            (ylo.max(0.0), yhi),
            "σ [mm]",
            "window std of the contact force [N]",
        )?;
        for (v, c) in [(p50, c50), (p95, c95)] {
            chart
                .draw_series(LineSeries::new(
                    sigma_mm
                        .iter()
                        .copied()
                        .zip(v.iter().copied())
                        .filter(|p| p.1.is_finite()),
                    c.stroke_width(2),
                ))
                .map_err(err)?;
        }
        for f in [fits.0, fits.1] {
            let pts: Vec<(f64, f64)> = sigma_mm
                .iter()
                .copied()
                .zip(f.iter().copied())
                .filter(|p| p.1.is_finite() && p.1 <= yhi)
                .collect();
            if pts.len() > 1 {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts,
                        6,
                        4,
                        RGBColor(90, 90, 90).stroke_width(1),
                    ))
                    .map_err(err)?;
            }
        }
        if let Some((l, _)) = limit {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, l), (x1, l)],
                    8,
                    5,
                    NOMINAL_RED.stroke_width(2),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Sensitivity per support: the window RMS of its column of the affine map, as bars along x.
pub fn sensitivity(x: &[f64], rms: &[f64], title: &str) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 420);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let (x0, x1) = range(x.iter().copied());
        let top = rms
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
            * 1.1;
        let mut chart = axes(
            &rest,
            None,
            (x0, x1),
            (0.0, top.max(1e-9)),
            "support position x [m]",
            "window RMS of ∂F/∂δ [N/mm]",
        )?;
        let half = 0.35 * (x1 - x0) / x.len().max(1) as f64;
        chart
            .draw_series(
                x.iter()
                    .zip(rms)
                    .filter(|(_, r)| r.is_finite())
                    .map(|(&x, &r)| {
                        Rectangle::new(
                            [(x - half, 0.0), (x + half, r)],
                            RGBColor(31, 119, 180).filled(),
                        )
                    }),
            )
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One series of a span study: σ* and the nominal std against a parameter (span length or
/// speed), two panels sharing the x axis, with the best point marked where there is one and
/// named in the legend as `best_label` says (a refined optimum or a grid point).
pub fn span_study(
    x_desc: &str,
    points: &[(f64, Option<f64>, f64)],
    best: Option<(f64, f64)>,
    best_label: &str,
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 640);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let blue = RGBColor(31, 119, 180);
        let grey = RGBColor(90, 90, 90);
        let mut keys = vec![
            ("σ* [mm]".to_string(), Key::Line(blue, 2)),
            ("nominal window std [N]".to_string(), Key::Line(grey, 2)),
        ];
        if best.is_some() {
            keys.push((best_label.to_string(), Key::Marker(NOMINAL_RED)));
        }
        let area = legend_strip(&rest, &keys)?;
        let (top, bottom) = area.split_vertically(285);
        let (x0, x1) = range(points.iter().map(|p| p.0).chain(best.iter().map(|b| b.0)));
        let stars: Vec<(f64, f64)> = points
            .iter()
            .filter_map(|p| p.1.map(|s| (p.0, s)))
            .collect();
        let (ylo, yhi) = range(stars.iter().map(|p| p.1).chain(best.iter().map(|b| b.1)));
        let mut chart = axes(&top, None, (x0, x1), (ylo, yhi), "", "σ* [mm]")?;
        if stars.is_empty() {
            chart
                .draw_series(std::iter::once(Text::new(
                    "no layout has an admissible σ at this sample count",
                    (x0 + 0.3 * (x1 - x0), 0.5 * (ylo + yhi)),
                    ("sans-serif", 18).into_font(),
                )))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(stars.clone(), blue.stroke_width(2)))
            .map_err(err)?;
        chart
            .draw_series(stars.iter().map(|&p| Circle::new(p, 4, blue.filled())))
            .map_err(err)?;
        if let Some(b) = best {
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    b,
                    8,
                    NOMINAL_RED.filled(),
                )))
                .map_err(err)?;
        }
        let stds: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.2)).collect();
        let (slo, shi) = range(stds.iter().map(|p| p.1));
        let mut chart = axes(
            &bottom,
            None,
            (x0, x1),
            (slo, shi),
            x_desc,
            "nominal std [N]",
        )?;
        chart
            .draw_series(LineSeries::new(stds.clone(), grey.stroke_width(2)))
            .map_err(err)?;
        chart
            .draw_series(stds.iter().map(|&p| Circle::new(p, 4, grey.filled())))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
