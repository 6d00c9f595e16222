//! multifidelity.svg: the window std at σ* of the directly simulated samples beside the
//! low-fidelity ones (as densities over common bins, so that n and N compare), the evidence the
//! multi-fidelity estimate rests on.

use plotters::prelude::*;

use super::style::{Key, NOMINAL_RED, axes, canvas, err, legend_strip};
use crate::tolerance::multifidelity::Histogram;

/// Fill of the low-fidelity bars.
const LOW: RGBColor = RGBColor(158, 202, 225);

/// The figure of histogram `h` at σ* [mm]; None when no sample keeps contact there.
pub fn histogram(h: &Histogram, sigma_mm: f64, title: &str) -> Result<Option<String>, String> {
    let (nl, nd) = (h.low.iter().sum::<u64>(), h.direct.iter().sum::<u64>());
    if nl == 0 || h.edges_n.len() < 2 {
        return Ok(None);
    }
    let width = h.edges_n[1] - h.edges_n[0];
    let density = |c: &[u64], n: u64| -> Vec<f64> {
        c.iter()
            .map(|&k| {
                if n > 0 {
                    k as f64 / n as f64 / width
                } else {
                    0.0
                }
            })
            .collect()
    };
    let (dl, dd) = (density(&h.low, nl), density(&h.direct, nd));
    let top = dl.iter().chain(&dd).copied().fold(0.0, f64::max) * 1.15;
    let (x0, x1) = (h.edges_n[0], *h.edges_n.last().expect("edges"));
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, 520);
        root.fill(&WHITE).map_err(err)?;
        let (title_area, rest) = root.split_vertically(36);
        title_area.titled(title, ("sans-serif", 22)).map_err(err)?;
        let keys = vec![
            (
                format!("low-fidelity model, {nl} samples (affine map + tangents)"),
                Key::Box(LOW),
            ),
            (
                format!("simulated directly, {nd} of them"),
                Key::Line(NOMINAL_RED, 2),
            ),
        ];
        let area = legend_strip(&rest, &keys)?;
        let mut chart = axes(
            &area,
            None,
            (x0, x1),
            (0.0, top.max(1e-12)),
            &format!("window std of the contact force at σ* = {sigma_mm:.3} mm [N]"),
            "density [1/N]",
        )?;
        chart
            .draw_series(dl.iter().enumerate().map(|(k, &d)| {
                let a = x0 + width * k as f64;
                Rectangle::new([(a, 0.0), (a + width, d)], LOW.filled())
            }))
            .map_err(err)?;
        let steps: Vec<(f64, f64)> = dd
            .iter()
            .enumerate()
            .flat_map(|(k, &d)| {
                let a = x0 + width * k as f64;
                [(a, d), (a + width, d)]
            })
            .collect();
        chart
            .draw_series(LineSeries::new(steps, NOMINAL_RED.stroke_width(2)))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(Some(svg))
}
