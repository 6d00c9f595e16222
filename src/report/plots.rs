//! SVG figures made with plotters.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// White 1200×500 canvas with title, axes and their descriptions.
fn frame<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, 'b>, String> {
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Draws the legend box.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .draw()
        .map_err(err)
}

/// Contact force along x: raw and filtered, with the window marked. Returns the SVG text.
pub fn contact_force_svg(
    x: &[f64],
    raw: &[f64],
    filtered: &[f64],
    window: (f64, f64),
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 500)).into_drawing_area();
        let (ylo, yhi) = range(raw.iter().chain(filtered).copied().chain([0.0]));
        let mut chart = frame(
            &root,
            title,
            (x[0], *x.last().unwrap()),
            (ylo, yhi),
            "position of the contact point x [m]",
            "contact force [N]",
        )?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(window.0, ylo), (window.1, yhi)],
                RGBColor(230, 240, 255).filled(),
            )))
            .map_err(err)?
            .label(format!("window {:.0}–{:.0} m", window.0, window.1))
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + 20, y + 5)],
                    RGBColor(230, 240, 255).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                x.iter().copied().zip(raw.iter().copied()),
                RGBColor(120, 120, 120),
            ))
            .map_err(err)?
            .label("raw")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120)));
        chart
            .draw_series(LineSeries::new(
                x.iter().copied().zip(filtered.iter().copied()),
                RED.stroke_width(2),
            ))
            .map_err(err)?
            .label("filtered")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        legend(&mut chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Static equilibrium profile of the rail [mm] with the installed support heights.
pub fn static_profile_svg(
    node_x: &[f64],
    w_mm: &[f64],
    support_x: &[f64],
    support_mm: &[f64],
    title: &str,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 500)).into_drawing_area();
        let mut chart = frame(
            &root,
            title,
            (node_x[0], *node_x.last().unwrap()),
            range(w_mm.iter().chain(support_mm).copied()),
            "x [m]",
            "height above nominal contact height [mm]",
        )?;
        chart
            .draw_series(LineSeries::new(
                node_x.iter().copied().zip(w_mm.iter().copied()),
                BLUE.stroke_width(2),
            ))
            .map_err(err)?
            .label("rail, static equilibrium")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .draw_series(
                support_x
                    .iter()
                    .zip(support_mm)
                    .map(|(&x, &h)| TriangleMarker::new((x, h), 6, BLACK.filled())),
            )
            .map_err(err)?
            .label("support (installed height)")
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, BLACK.filled()));
        legend(&mut chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_contain_their_labels() {
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let f: Vec<f64> = x.iter().map(|v| 100.0 + v.sin()).collect();
        let s = contact_force_svg(&x, &f, &f, (20.0, 80.0), "test").unwrap();
        assert!(s.starts_with("<svg") && s.contains("contact force [N]"));
        let p = static_profile_svg(&x, &f, &[0.0, 50.0], &[0.0, 1.0], "p").unwrap();
        assert!(p.contains("support (installed height)"));
    }
}
