//! design_chart.svg: σ* over span and speed as a heat map of the evaluated grid, each cell
//! labelled with its σ* [mm]; the achievable σ's contour through the v_max points the design
//! chart's root searches found, each v_max marked; the spans that the sag limit excludes hatched.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::{self, Key, NOMINAL_RED, err};
use crate::layout::chart::Reach;
use crate::results::spans::SpansReport;

/// Height of the figure [px].
const HEIGHT: u32 = 560;
/// The most span columns whose cells carry their σ* as text (narrower cells would put it over
/// the v_max markers; the colour bar and the table carry the numbers then).
const MAX_LABELLED_SPANS: usize = 8;
/// The grey of the markers for a v_max beyond the evaluated speeds.
const BEYOND: RGBColor = RGBColor(90, 90, 90);
/// Width of the colour bar's strip on the right [px].
const BAR_W: u32 = 110;

/// A light sequential scale at five stops (ColorBrewer YlGnBu: pale yellow for small σ*, dark
/// blue for large), light enough at its low end for the red contour and black labels.
const STOPS: [(f64, f64, f64); 5] = [
    (255.0, 255.0, 204.0),
    (161.0, 218.0, 180.0),
    (65.0, 182.0, 196.0),
    (44.0, 127.0, 184.0),
    (37.0, 52.0, 148.0),
];

/// The colour of σ* `s` on the scale [lo, hi].
fn colour(s: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((s - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The distinct values of `v`, ascending.
fn distinct(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The cell of value `x` among the distinct `values`: halfway to each neighbour, an end cell as
/// wide on its open side as on the other, a lone value ± `half`.
fn cell(values: &[f64], x: f64, half: f64) -> (f64, f64) {
    let i = values.iter().position(|&v| v == x).unwrap_or(0);
    let below = (i > 0).then(|| (x - values[i - 1]) / 2.0);
    let above = values.get(i + 1).map(|n| (n - x) / 2.0);
    (
        x - below.or(above).unwrap_or(half),
        x + above.or(below).unwrap_or(half),
    )
}

/// One evaluated grid point: span [m], speed [km/h], σ* [mm] (None: no admissible σ).
type Point = (f64, f64, Option<f64>);

fn points(r: &SpansReport) -> Vec<Point> {
    let mut p: Vec<Point> = Vec::new();
    for l in r
        .layouts
        .iter()
        .filter(|l| !l.counts_fixed && l.parameters.is_empty())
    {
        if !p.iter().any(|q| q.0 == l.span_m && q.1 == l.speed_kmh) {
            p.push((l.span_m, l.speed_kmh, l.sigma_star_mm));
        }
    }
    p
}

/// The figure, or None without a design chart (or with further keys varied: one chart per set
/// of keys is not drawn).
pub fn design_chart(r: &SpansReport) -> Result<Option<String>, String> {
    let pts = points(r);
    if r.design_chart.is_empty() || pts.is_empty() {
        return Ok(None);
    }
    let spans = distinct(pts.iter().map(|p| p.0).collect());
    let speeds = distinct(pts.iter().map(|p| p.1).collect());
    let (x0, x1) = (
        cell(&spans, spans[0], 0.5).0,
        cell(&spans, spans[spans.len() - 1], 0.5).1,
    );
    let (y0, y1) = (
        cell(&speeds, speeds[0], 10.0).0,
        cell(&speeds, speeds[speeds.len() - 1], 10.0).1,
    );
    let (lo, hi) = style::range(pts.iter().filter_map(|p| p.2));
    let mut svg = String::new();
    {
        let root = style::canvas(&mut svg, HEIGHT);
        root.fill(&WHITE).map_err(err)?;
        let (plot, bar) = root.split_horizontally(style::WIDTH - BAR_W);
        let keys = legend(r);
        let area = style::legend_strip(&plot, &keys)?;
        let mut chart = style::axes(
            &area,
            Some("σ* over span and speed, and the highest speed for the achievable σ"),
            (x0, x1),
            (y0, y1),
            "regular span L [m]",
            "speed [km/h]",
        )?;
        cells(&mut chart, &pts, &spans, &speeds, (lo, hi))?;
        sag_hatch(&mut chart, r, (y0, y1), &spans)?;
        if spans.len() <= MAX_LABELLED_SPANS {
            cell_labels(&mut chart, &pts, &spans, (lo, hi))?;
        }
        contours(&mut chart, r, (y0, y1))?;
        colour_bar(&bar, (lo, hi))?;
        root.present().map_err(err)?;
    }
    Ok(Some(svg))
}

fn legend(r: &SpansReport) -> Vec<(String, Key)> {
    let mut k: Vec<(String, Key)> = Vec::new();
    let mut seen: Vec<f64> = Vec::new();
    for e in &r.design_chart {
        if !seen.contains(&e.achievable_sigma_mm) {
            seen.push(e.achievable_sigma_mm);
            k.push((
                format!(
                    "σ* = {} mm: v_max per span",
                    crate::report::text::design_chart::trimmed(e.achievable_sigma_mm)
                ),
                Key::Line(contour_colour(seen.len() - 1), 3),
            ));
        }
    }
    if r.design_chart.iter().any(|e| e.reach != Reach::Root) {
        k.push((
            "v_max beyond the speeds evaluated (top: above, bottom: below)".into(),
            Key::Marker(BEYOND),
        ));
    }
    if r.design_chart.iter().any(|e| !e.sag_ok) {
        k.push((
            "static sag above its limit".into(),
            Key::Box(RGBColor(120, 120, 120)),
        ));
    }
    k
}

/// The contour colours, one per achievable σ (red, then black and orange: each reads on the
/// scale and on the white legend strip).
fn contour_colour(i: usize) -> RGBColor {
    [NOMINAL_RED, BLACK, RGBColor(255, 127, 14)][i % 3]
}

fn cells(
    chart: &mut style::Chart,
    pts: &[Point],
    spans: &[f64],
    speeds: &[f64],
    (lo, hi): (f64, f64),
) -> Result<(), String> {
    for &(l, v, s) in pts {
        let (xa, xb) = cell(spans, l, 0.5);
        let (ya, yb) = cell(speeds, v, 10.0);
        let fill = s.map_or(RGBColor(200, 200, 200), |s| colour(s, lo, hi));
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xa, ya), (xb, yb)],
                fill.filled(),
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// σ* [mm] written in each cell.
fn cell_labels(
    chart: &mut style::Chart,
    pts: &[Point],
    spans: &[f64],
    (lo, hi): (f64, f64),
) -> Result<(), String> {
    for &(l, v, s) in pts {
        let text = s.map_or("none".into(), |s| format!("{s:.1}"));
        // black on light cells, white on dark ones (luminance of the cell's colour)
        let light = s.is_none_or(|s| {
            let c = colour(s, lo, hi);
            0.3 * c.0 as f64 + 0.59 * c.1 as f64 + 0.11 * c.2 as f64 > 140.0
        });
        let ink = if light { BLACK } else { WHITE };
        // at the cell's left, clear of the v_max markers on the cell's centre line
        let (xa, xb) = cell(spans, l, 0.5);
        let at = (xa + 0.04 * (xb - xa), v);
        label(chart, text, at, (15, ink), (HPos::Left, VPos::Center))?;
    }
    Ok(())
}

/// A translucent grey over the spans whose static sag exceeds the limit, labelled at the top.
fn sag_hatch(
    chart: &mut style::Chart,
    r: &SpansReport,
    (y0, y1): (f64, f64),
    spans: &[f64],
) -> Result<(), String> {
    let grey = RGBColor(120, 120, 120);
    let mut done: Vec<f64> = Vec::new();
    for e in r
        .design_chart
        .iter()
        .filter(|e| !e.sag_ok && e.parameters.is_empty())
    {
        if done.contains(&e.span_m) {
            continue;
        }
        done.push(e.span_m);
        let (xa, xb) = cell(spans, e.span_m, 0.5);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xa, y0), (xb, y1)],
                grey.mix(0.35).filled(),
            )))
            .map_err(err)?;
        // short: a neighbouring column's label must not run into it
        let text = format!("sag {:.1} mm", e.static_sag_mm);
        label(
            chart,
            text,
            (e.span_m, y1),
            (13, BLACK),
            (HPos::Center, VPos::Top),
        )?;
    }
    Ok(())
}

/// Per achievable σ: the line through the v_max roots (in span order) and a marker at each.
fn contours(chart: &mut style::Chart, r: &SpansReport, y: (f64, f64)) -> Result<(), String> {
    let mut sigmas: Vec<f64> = r
        .design_chart
        .iter()
        .map(|e| e.achievable_sigma_mm)
        .collect();
    sigmas.dedup();
    for (i, &x) in sigmas.iter().enumerate() {
        let c = contour_colour(i);
        let mut line: Vec<(f64, f64)> = r
            .design_chart
            .iter()
            .filter(|e| e.achievable_sigma_mm == x && e.parameters.is_empty())
            .filter(|e| e.reach == Reach::Root)
            .filter_map(|e| Some((e.span_m, e.v_max_kmh?)))
            .collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        beyond(chart, r, (x, i), y)?;
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(3)))
            .map_err(err)?;
        chart
            .draw_series(line.iter().map(|&p| TriangleMarker::new(p, 7, c.filled())))
            .map_err(err)?;
    }
    Ok(())
}

/// For the spans whose v_max lies beyond the evaluated speeds: a marker at the highest (or
/// lowest) speed with "> v" (or "< v").
fn beyond(
    chart: &mut style::Chart,
    r: &SpansReport,
    (x, i): (f64, usize),
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    for e in r.design_chart.iter() {
        if e.achievable_sigma_mm != x || !e.parameters.is_empty() || e.reach == Reach::Root {
            continue;
        }
        // near the grid's edge on the side where v_max lies (one step further in per σ, so
        // two σ's markers do not hide each other), on the cell's centre line
        let inset = (0.08 + 0.05 * i as f64) * (y1 - y0);
        let v = match e.reach {
            Reach::EverySpeed => y1 - inset,
            _ => y0 + inset,
        };
        // grey as in the legend: a root is the contour's colour, a side is grey
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (e.span_m, v),
                7,
                BEYOND.filled(),
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// Text at `at` in data coordinates, of (size [px], colour), anchored at (horizontal, vertical).
fn label(
    chart: &mut style::Chart,
    text: String,
    at: (f64, f64),
    (size, ink): (u32, RGBColor),
    (h, v): (HPos, VPos),
) -> Result<(), String> {
    let font = ("sans-serif", size)
        .into_font()
        .color(&ink)
        .pos(Pos::new(h, v));
    chart
        .draw_series(std::iter::once(Text::new(text, at, font)))
        .map_err(err)?;
    Ok(())
}

/// The colour bar: σ* [mm] from `lo` (bottom) to `hi` (top).
fn colour_bar(area: &style::Area, (lo, hi): (f64, f64)) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(50)
        .y_label_area_size(0)
        .right_y_label_area_size(45)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    let n = 60;
    chart
        .draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0, lo, hi).filled())
        }))
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&style::tick_formatter((lo, hi), 6))
        .y_desc("σ* [mm]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    Ok(())
}
