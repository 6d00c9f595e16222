//! What every figure shares: canvas, title, axes with quantity and unit, a light major grid, a
//! legend in its own strip above the plot area (so it never covers data), one colour per σ
//! across figures, and min/max decimation of long series per pixel column.

use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Figure width [px].
pub const WIDTH: u32 = 1000;
/// At most this many ticks on an x axis and on a y axis.
pub(crate) const X_TICKS: usize = 10;
const Y_TICKS: usize = 6;
/// Height of the legend strip [px].
const LEGEND_H: u32 = 34;

pub(crate) type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The colours of the σ cases, in the order of the study's σ list, the same in every figure.
const SIGMA_COLOURS: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
];

/// Colour of the i-th σ of the study (index into the palette; 0 is the nominal's black).
pub(crate) fn sigma_colour(i: usize) -> RGBColor {
    SIGMA_COLOURS[i % SIGMA_COLOURS.len()]
}

/// Colour index of the σ `s` at position `i` of the study's σ list: black only for σ = 0 (the
/// nominal section), the palette from blue on for every other σ, in list order.
pub fn sigma_colour_index(i: usize, s: f64) -> usize {
    if s == 0.0 {
        0
    } else {
        1 + i % (SIGMA_COLOURS.len() - 1)
    }
}

/// Grey of the range beyond what the samples resolve exactly.
pub(crate) const BEYOND_FILL: RGBColor = RGBColor(235, 235, 235);

/// Red of nominal values and limits.
pub(crate) const NOMINAL_RED: RGBColor = RGBColor(214, 39, 40);
/// Dark grey of an acceptance limit drawn on a figure (`[limits]`).
pub(crate) const LIMIT_GREY: RGBColor = RGBColor(64, 64, 64);
/// Grey-blue of the shaded window.
pub(crate) const WINDOW_FILL: RGBColor = RGBColor(228, 236, 250);

/// One legend entry: a label and how its key is drawn.
#[derive(Clone)]
pub(crate) enum Key {
    /// A line of this colour and width.
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled box.
    Box(RGBColor),
    /// A marker (triangle).
    Marker(RGBColor),
}

/// Range of finite values with 5 % padding (0..1 when there is none).
pub(crate) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// Draws the legend strip at the top of `area` and returns the area below it: the entries side
/// by side from the left, in a smaller font where they would not fit in one row, and in as many
/// rows as they need where they do not fit in the smaller font either.
pub(crate) fn legend_strip<'b>(
    area: &Area<'b>,
    entries: &[(String, Key)],
) -> Result<Area<'b>, String> {
    let chars: usize = entries.iter().map(|(l, _)| l.chars().count()).sum();
    let (font, per_char, gap) = if 80 + chars * 9 + entries.len() * 56 <= WIDTH as usize {
        (17, 9, 56)
    } else {
        (14, 7, 46)
    };
    // (x, row) of each entry
    let mut at = Vec::with_capacity(entries.len());
    let (mut x, mut row) = (80i32, 0i32);
    for (label, _) in entries {
        let w = (per_char * label.chars().count() + 34) as i32;
        if x > 80 && x + w > WIDTH as i32 - 8 {
            (x, row) = (80, row + 1);
        }
        at.push((x, row));
        x += w - 34 + gap;
    }
    let rows = at.last().map_or(1, |a| a.1 + 1) as u32;
    let (top, rest) = area.split_vertically(LEGEND_H * rows);
    for ((label, key), &(x, row)) in entries.iter().zip(&at) {
        let y = (LEGEND_H / 2) as i32 + row * LEGEND_H as i32;
        legend_key(&top, key, x, y)?;
        top.draw(&Text::new(
            label.clone(),
            (x + 34, y - font / 2),
            ("sans-serif", font).into_font().color(&BLACK),
        ))
        .map_err(err)?;
    }
    Ok(rest)
}

/// The key of one legend entry, 28 px wide from `x`, centred on `y`.
fn legend_key(top: &Area, key: &Key, x: i32, y: i32) -> Result<(), String> {
    match key {
        Key::Line(c, w) => top
            .draw(&PathElement::new(
                vec![(x, y), (x + 28, y)],
                c.stroke_width(*w),
            ))
            .map_err(err),
        Key::Dashed(c) => {
            for k in 0..3 {
                top.draw(&PathElement::new(
                    vec![(x + 11 * k, y), (x + 11 * k + 6, y)],
                    c.stroke_width(2),
                ))
                .map_err(err)?;
            }
            Ok(())
        }
        Key::Box(c) => top
            .draw(&Rectangle::new([(x, y - 7), (x + 28, y + 7)], c.filled()))
            .map_err(err),
        Key::Marker(c) => top
            .draw(&TriangleMarker::new((x + 14, y), 6, c.filled()))
            .map_err(err),
    }
}

/// Labels on an axis of at most `n` ticks over `range`: as many decimals as plotters' tick
/// step needs and no more, the same for every tick of the axis (100, not 100.0, for a whole
/// step; 0.5 and 1.0 for a step of 0.5).
pub(crate) fn tick_formatter(range: (f64, f64), n: usize) -> impl Fn(&f64) -> String {
    let ticks = RangedCoordf64::from(range.0..range.1).key_points(n);
    let step = ticks
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::NAN, f64::min);
    let decimals = step_decimals(step);
    move |v: &f64| {
        let t = format!("{v:.decimals$}");
        // no "-0" for a tick at zero that round-off put just below it
        if t.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            t.trim_start_matches('-').to_string()
        } else {
            t
        }
    }
}

/// The fewest decimals (at most 9) that write `step` exactly: 0 for a whole step.
pub(crate) fn step_decimals(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 1;
    }
    (0..9)
        .find(|&d| {
            let scaled = step * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled
        })
        .unwrap_or(9)
}

/// Title, axes with descriptions and a light major grid on `area`.
pub(crate) fn axes<'a, 'b>(
    area: &'a Area<'b>,
    title: Option<&str>,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, 'b>, String> {
    axes_with_y_ticks(area, title, x, y, (x_desc, y_desc), Y_TICKS)
}

/// [`axes`] with at most `y_ticks` ticks on the y axis (fewer for a short panel, so that its
/// labels do not run into each other).
pub(crate) fn axes_with_y_ticks<'a, 'b>(
    area: &'a Area<'b>,
    title: Option<&str>,
    x: (f64, f64),
    y: (f64, f64),
    (x_desc, y_desc): (&str, &str),
    y_ticks: usize,
) -> Result<Chart<'a, 'b>, String> {
    let mut b = ChartBuilder::on(area);
    if let Some(t) = title {
        b.caption(t, ("sans-serif", 22));
    }
    let mut chart = b
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    let (x_tick, y_tick) = (tick_formatter(x, X_TICKS), tick_formatter(y, y_ticks));
    // a light major grid only: no minor lines
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(230, 230, 230))
        .x_labels(X_TICKS)
        .y_labels(y_ticks)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Shades the band x ∈ [x.0, x.1] over y ∈ [y.0, y.1] (the window, an unresolved range).
pub(crate) fn shade_x(
    chart: &mut Chart,
    x: (f64, f64),
    y: (f64, f64),
    c: RGBColor,
) -> Result<(), String> {
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x.0, y.0), (x.1, y.1)],
            c.filled(),
        )))
        .map_err(err)?;
    Ok(())
}

/// A thin black vertical line at x over y ∈ [y.0, y.1] (σ*).
pub(crate) fn vline(chart: &mut Chart, x: f64, y: (f64, f64)) -> Result<(), String> {
    chart
        .draw_series(LineSeries::new([(x, y.0), (x, y.1)], BLACK.stroke_width(1)))
        .map_err(err)?;
    Ok(())
}

/// A white canvas of `WIDTH` × `height` writing into `svg`, with a title strip.
pub(crate) fn canvas(svg: &mut String, height: u32) -> Area<'_> {
    SVGBackend::with_string(svg, (WIDTH, height)).into_drawing_area()
}

/// The points of (x, y) min/max-decimated to at most two per pixel column of a plot `px`
/// columns wide over [x0, x1]: within a column, its smallest and largest y in their order, so
/// peaks survive. Series with fewer points than 2·px come back unchanged.
pub(crate) fn decimate(x: &[f64], y: &[f64], x0: f64, x1: f64, px: usize) -> Vec<(f64, f64)> {
    if x.len() <= 2 * px || px == 0 {
        return x.iter().copied().zip(y.iter().copied()).collect();
    }
    let col = |v: f64| {
        (((v - x0) / (x1 - x0)) * px as f64)
            .floor()
            .clamp(0.0, px as f64 - 1.0) as usize
    };
    let mut out = Vec::with_capacity(2 * px + 2);
    let mut i = 0;
    while i < x.len() {
        let c = col(x[i]);
        let (mut lo, mut hi) = (i, i);
        let mut j = i;
        while j < x.len() && col(x[j]) == c {
            if y[j] < y[lo] {
                lo = j;
            }
            if y[j] > y[hi] {
                hi = j;
            }
            j += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((x[a], y[a]));
        if b != a {
            out.push((x[b], y[b]));
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_of_a_whole_step_have_no_decimals() {
        let f = tick_formatter((0.0, 362.0), 10);
        assert_eq!(
            (f(&100.0), f(&0.0), f(&-0.0)),
            ("100".into(), "0".into(), "0".into())
        );
        // a step of 0.5 keeps one decimal on every tick
        let f = tick_formatter((0.0, 4.2), 10);
        assert_eq!((f(&0.5), f(&1.0)), ("0.5".into(), "1.0".into()));
        let f = tick_formatter((0.0, 1.1), 6);
        assert_eq!(f(&0.2), "0.2");
        assert_eq!(step_decimals(0.25), 2);
        assert_eq!(step_decimals(50.0), 0);
        assert_eq!(step_decimals(2e-4), 4);
    }

    #[test]
    fn decimation_keeps_peaks_and_bounds_the_count() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|v| (v * 0.01).sin()).collect();
        y[54_321] = 180.0;
        y[12_345] = -50.0;
        let d = decimate(&x, &y, 0.0, (n - 1) as f64, 900);
        assert!(d.len() <= 1800, "{}", d.len());
        assert!(d.contains(&(54_321.0, 180.0)) && d.contains(&(12_345.0, -50.0)));
        // order along x is kept
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        // short series untouched
        assert_eq!(decimate(&x[..10], &y[..10], 0.0, 9.0, 900).len(), 10);
    }
}
