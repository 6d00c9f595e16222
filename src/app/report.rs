//! `ocrtol report DIR`: figures (SVG) and `report.html` from the result files in DIR. It reads
//! what `montecarlo`, `tolerance` and `spans` wrote and computes no physics. Everything is
//! rendered in memory first and then written file by file (each atomically), so a bad input
//! leaves the folder as it was.

use std::fmt::Write as _;
use std::path::Path;

use super::{AppError, io_fail};
use crate::report::figures::{self, Profile};
use crate::report::files::write_atomic;
use crate::report::html::{Figure, Page, esc, exact_cell, num_cell, today};
use crate::report::inputs::{InputError, Json, Results, Table};

/// What `report` wrote.
#[derive(Debug, Clone)]
pub struct ReportOutcome {
    /// The page.
    pub page: std::path::PathBuf,
    /// The SVG files.
    pub figures: Vec<String>,
}

fn bad(e: InputError) -> AppError {
    AppError::BadInput(format!("results folder: {e}"))
}

fn fig_err(name: &str) -> impl Fn(String) -> AppError + '_ {
    move |e| AppError::Failed(format!("figure {name}: {e}"))
}

/// One σ case of samples.csv: σ [mm], and max, min, std [N] per sample.
type McCase = (f64, Vec<f64>, Vec<f64>, Vec<f64>);

/// The σ cases of samples.csv.
struct McSamples {
    cases: Vec<McCase>,
}

fn mc_samples(t: &Table) -> Result<McSamples, InputError> {
    let sigma = t.numbers(&["sigma_mm"])?;
    let max = t.numbers(&["max_n", "max"])?;
    let min = t.numbers(&["min_n", "min"])?;
    let std = t.numbers(&["std_n", "std"])?;
    let mut cases: Vec<McCase> = Vec::new();
    for i in 0..sigma.len() {
        if cases.last().is_none_or(|c| c.0 != sigma[i]) {
            cases.push((sigma[i], Vec::new(), Vec::new(), Vec::new()));
        }
        let c = cases.last_mut().expect("a case");
        c.1.push(max[i]);
        c.2.push(min[i]);
        c.3.push(std[i]);
    }
    Ok(McSamples { cases })
}

fn mc_section(j: &Json) -> Result<String, InputError> {
    let src = "summary.json";
    let mut h = String::from(
        "<h2>Monte Carlo: window indicators per σ</h2>\n<p>Window indicators of the raw contact \
         force over the study's samples per σ (distribution over the samples: median p50 and \
         95th percentile p95; the minimum's 5th percentile p05). p_loss: fraction of sections \
         with contact loss in the window, with its 95 % Clopper–Pearson interval; p_loss_any: \
         contact loss anywhere from the start to the window end.</p>\n<table>\n<tr><th>σ [mm]</th>\
         <th>samples</th><th>direct</th><th>std p50 [N]</th><th>std p95 [N]</th><th>max p50 [N]</th>\
         <th>max p95 [N]</th><th>min p05 [N]</th><th>p_loss [-]</th><th>95 % interval [-]</th>\
         <th>p_loss_any [-]</th></tr>\n",
    );
    for (i, _) in j.arr("cases")?.iter().enumerate() {
        let k = |f: &str| format!("cases/{i}/{f}");
        let n = |f: &str| j.num(&k(f));
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}{}{}{}{}<td class=\"num\">[{}, {}]</td>{}</tr>",
            exact_cell(src, &format!("/{}", k("sigma_mm")), n("sigma_mm")?),
            num_cell(src, &format!("/{}", k("samples")), n("samples")?, Some(0)),
            num_cell(
                src,
                &format!("/{}", k("direct_samples")),
                n("direct_samples")?,
                Some(0)
            ),
            num_cell(src, &format!("/{}", k("std/p50")), n("std/p50")?, Some(3)),
            num_cell(src, &format!("/{}", k("std/p95")), n("std/p95")?, Some(3)),
            num_cell(src, &format!("/{}", k("max/p50")), n("max/p50")?, Some(2)),
            num_cell(src, &format!("/{}", k("max/p95")), n("max/p95")?, Some(2)),
            num_cell(src, &format!("/{}", k("min/p05")), n("min/p05")?, Some(2)),
            num_cell(src, &format!("/{}", k("p_loss")), n("p_loss")?, Some(4)),
            span(src, &format!("/{}", k("p_loss_ci/0")), n("p_loss_ci/0")?, 4),
            span(src, &format!("/{}", k("p_loss_ci/1")), n("p_loss_ci/1")?, 4),
            num_cell(
                src,
                &format!("/{}", k("p_loss_any")),
                n("p_loss_any")?,
                Some(4)
            ),
        );
    }
    h.push_str("</table>\n");
    Ok(h)
}

/// A number inside a cell, with its source.
fn span(src: &str, key: &str, v: f64, d: usize) -> String {
    format!(
        "<span data-src=\"{}\" data-key=\"{}\">{v:.d$}</span>",
        esc(src),
        esc(key)
    )
}

fn tol_section(j: &Json) -> Result<String, InputError> {
    let src = "tolerance.json";
    let mut h = String::from("<h2>Tolerance</h2>\n");
    let _ = writeln!(
        h,
        "<p class=\"answer\">Largest admissible σ* = {} mm; specify <b>± {} mm</b> (k = {} × σ*); \
         active limit <code>{}</code>. A support installed with σ* falls outside ±T with probability \
         {}.</p>",
        span(src, "/sigma_star_mm", j.num("sigma_star_mm")?, 3),
        span(src, "/tolerance_mm", j.num("tolerance_mm")?, 1),
        span(src, "/k_tolerance", j.num("k_tolerance")?, 1),
        esc(j.str("active_limit")?),
        sci_span(
            src,
            "/p_support_outside_tolerance",
            j.num("p_support_outside_tolerance")?
        ),
    );
    let _ = writeln!(
        h,
        "<p>{} samples (seed {}), method {}; limits judged on the {} indicators; one-sided \
         Clopper–Pearson upper bounds at {} % confidence. Each criterion just below σ*:</p>",
        j.num("samples")?,
        j.num("seed")?,
        esc(j.str("method")?),
        esc(j.str("indicators")?),
        j.num("confidence")? * 100.0
    );
    h.push_str(
        "<table>\n<tr><th>criterion</th><th>key</th><th>admissible probability [-]</th>\
         <th>failing [samples]</th><th>estimate [-]</th><th>upper bound [-]</th>\
         <th>σ* of this limit alone [mm]</th></tr>\n",
    );
    for (i, c) in j.arr("criteria")?.iter().enumerate() {
        let k = |f: &str| format!("/criteria/{i}/{f}");
        let n = |f: &str| j.num(&format!("criteria/{i}/{f}"));
        let alone = match c.get("sigma_star_mm").and_then(|v| v.as_f64()) {
            Some(v) => num_cell(src, &k("sigma_star_mm"), v, Some(3)),
            None => "<td>–</td>".into(),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td><code>{}</code></td>{}{}{}{}{}</tr>",
            esc(c.get("description").and_then(|v| v.as_str()).unwrap_or("")),
            esc(c.get("key").and_then(|v| v.as_str()).unwrap_or("")),
            num_cell(src, &k("limit"), n("limit")?, Some(4)),
            num_cell(src, &k("failing"), n("failing")?, Some(0)),
            num_cell(src, &k("estimate"), n("estimate")?, Some(4)),
            num_cell(src, &k("upper_bound"), n("upper_bound")?, Some(4)),
            alone
        );
    }
    h.push_str("</table>\n");
    let _ = writeln!(
        h,
        "<p>Confirmation: an independent Monte Carlo at σ* with seed {} and {} samples ({} \
         simulated directly):</p>\n<table>\n<tr><th>criterion</th><th>failing [samples]</th>\
         <th>estimate [-]</th><th>upper bound [-]</th><th>admissible [-]</th></tr>",
        j.num("confirmation/seed")?,
        j.num("confirmation/samples")?,
        j.num("confirmation/direct_samples")?
    );
    for (i, c) in j.arr("confirmation/criteria")?.iter().enumerate() {
        let k = |f: &str| format!("/confirmation/criteria/{i}/{f}");
        let n = |f: &str| j.num(&format!("confirmation/criteria/{i}/{f}"));
        let _ = writeln!(
            h,
            "<tr><td>{}</td>{}{}{}{}</tr>",
            esc(c.get("name").and_then(|v| v.as_str()).unwrap_or("")),
            num_cell(src, &k("failing"), n("failing")?, Some(0)),
            num_cell(src, &k("estimate"), n("estimate")?, Some(4)),
            num_cell(src, &k("upper_bound"), n("upper_bound")?, Some(4)),
            num_cell(src, &k("limit"), n("limit")?, Some(4)),
        );
    }
    h.push_str("</table>\n");
    let _ = writeln!(
        h,
        "<p>Samples whose thresholds needed direct simulation: {} ({}).</p>",
        j.num("direct_samples")?,
        super::count(j.num("direct_runs")? as u64, "run")
    );
    Ok(h)
}

fn sci_span(src: &str, key: &str, v: f64) -> String {
    format!(
        "<span data-src=\"{}\" data-key=\"{}\">{v:.2e}</span>",
        esc(src),
        esc(key)
    )
}

/// Figures of the tolerance results.
fn tol_figures(
    j: &Json,
    curves: &Table,
    thr: Option<&Table>,
    out: &mut Vec<Figure>,
) -> Result<(), AppError> {
    let star = j.num("sigma_star_mm").map_err(bad)?;
    let confidence = j.num("confidence").map_err(bad)?;
    let sigma = curves.numbers(&["sigma_mm"]).map_err(bad)?;
    let criteria = j.arr("criteria").map_err(bad)?;
    // the exactly resolved range ends at the direct-resolution cap (null: nothing cut)
    let resolved_to = j.get("direct_cap_mm").ok().and_then(|v| v.as_f64());
    let beyond_text = resolved_to.map_or(String::new(), |c| {
        format!(
            " Beyond {c:.2} mm (grey) some samples' thresholds were not resolved, so the curves \
             there are lower bounds."
        )
    });
    for c in criteria {
        let name = c
            .get("name")
            .and_then(|v| v.as_str())
            .unwrap_or("?")
            .to_string();
        let desc = c
            .get("description")
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string();
        let limit = c.get("limit").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
        let est = curves
            .numbers(&[&format!("{name}_estimate")])
            .map_err(bad)?;
        let up = curves
            .numbers(&[&format!("{name}_upper_bound")])
            .map_err(bad)?;
        let fit = curves.numbers(&[&format!("{name}_fit")]).map_err(bad)?;
        let file = format!("exceedance_{name}.svg");
        let svg = figures::exceedance(
            &sigma,
            &est,
            &up,
            &fit,
            limit,
            star,
            c.get("sigma_star_mm").and_then(|v| v.as_f64()),
            resolved_to,
            confidence,
            &format!("Exceedance of the limit \"{desc}\""),
        )
        .map_err(fig_err(&file))?;
        out.push(Figure {
            file,
            svg,
            caption: format!(
                "Fraction of sections failing \"{desc}\" over σ (blue) with its one-sided upper \
                 confidence bound (shaded up to it); σ is admissible for this limit while the bound \
                 stays below the dashed red line; the solid vertical line is σ* = {star:.3} mm of \
                 all limits, the dashed one this limit's own.{beyond_text}"
            ),
        });
    }
    if let Some(t) = thr {
        let x_max = sigma.iter().copied().fold(0.0, f64::max);
        let mut per = Vec::new();
        for c in criteria {
            let name = c
                .get("name")
                .and_then(|v| v.as_str())
                .unwrap_or("?")
                .to_string();
            per.push((
                name.clone(),
                t.numbers(&[&format!("{name}_mm")]).map_err(bad)?,
            ));
        }
        let svg = figures::threshold_cdf(
            &per,
            star,
            x_max,
            resolved_to,
            "Per-sample thresholds: empirical CDF",
        )
        .map_err(fig_err("thresholds_cdf.svg"))?;
        out.push(Figure {
            file: "thresholds_cdf.svg".into(),
            svg,
            caption: format!(
                "Each sample fails a limit from its own threshold σᵢ on; the curve is the \
                 fraction of samples with σᵢ ≤ σ, the failing fraction at every σ at once.{}",
                if beyond_text.is_empty() {
                    " All thresholds are resolved over the whole axis.".to_string()
                } else {
                    beyond_text.clone()
                }
            ),
        });
    }
    let p50 = curves.numbers(&["std_p50_n"]).map_err(bad)?;
    let p95 = curves.numbers(&["std_p95_n"]).map_err(bad)?;
    let f50 = curves.numbers(&["std_p50_fit_n"]).map_err(bad)?;
    let f95 = curves.numbers(&["std_p95_fit_n"]).map_err(bad)?;
    let limit = std_limit_n(j);
    let svg = figures::std_quantiles(
        &sigma,
        &p50,
        &p95,
        (&f50, &f95),
        limit,
        "Window std of the contact force over σ: median and 95th percentile",
    )
    .map_err(fig_err("std_quantiles.svg"))?;
    out.push(Figure {
        file: "std_quantiles.svg".into(),
        svg,
        caption: "Half the sections have a window std below the p50 curve and 95 % below the \
                  p95 curve; dashed grey: the clarabel fits (non-decreasing, through the nominal \
                  std); dashed red: the std limit (for a ratio limit, its value at the nominal \
                  mean force: each section is judged against its own mean)."
            .into(),
    });
    Ok(())
}

/// The std limit in N for the std-quantile figure, from the study written beside the results.
fn std_limit_n(j: &Json) -> Option<(f64, String)> {
    let nominal_mean = j.num("nominal/mean").ok()?;
    let c = j
        .arr("criteria")
        .ok()?
        .iter()
        .find(|c| c.get("name").and_then(|v| v.as_str()) == Some("std"))?;
    let desc = c.get("description")?.as_str()?.to_string();
    let key = c.get("key")?.as_str()?;
    if key.ends_with("std_max_ratio") {
        let r: f64 = desc.split("≤ ").nth(1)?.split(' ').next()?.parse().ok()?;
        Some((
            r * nominal_mean,
            format!("≈ limit: {r} × nominal mean = {:.1} N", r * nominal_mean),
        ))
    } else {
        let v: f64 = desc.split("≤ ").nth(1)?.split(' ').next()?.parse().ok()?;
        Some((v, format!("limit {v} N")))
    }
}

fn spans_section(j: &Json) -> Result<String, InputError> {
    let src = "spans.json";
    let mut h = String::from(
        "<h2>Span layouts and speeds</h2>\n<p>One row per layout of the study's <code>[spans]</code> \
         table: the nominal window std and the exact σ* with its tolerance and active limit.</p>\n\
         <table>\n<tr><th>span [m]</th><th>speed [km/h]</th><th>supports</th><th>section [m]</th>\
         <th>nominal std [N]</th><th>nominal max [N]</th><th>σ* [mm]</th><th>± T [mm]</th>\
         <th>active limit</th></tr>\n",
    );
    for (i, l) in j.arr("layouts")?.iter().enumerate() {
        let k = |f: &str| format!("/layouts/{i}/{f}");
        let n = |f: &str| j.num(&format!("layouts/{i}/{f}"));
        let star = match l.get("sigma_star_mm").and_then(|v| v.as_f64()) {
            Some(v) => num_cell(src, &k("sigma_star_mm"), v, Some(3)),
            None => "<td>–</td>".into(),
        };
        let t = match l.get("tolerance_mm").and_then(|v| v.as_f64()) {
            Some(v) => num_cell(src, &k("tolerance_mm"), v, Some(1)),
            None => "<td>–</td>".into(),
        };
        let active = l
            .get("active_limit")
            .and_then(|v| v.as_str())
            .map(|a| format!("<code>{}</code>", esc(a)))
            .or_else(|| l.get("no_answer").and_then(|v| v.as_str()).map(esc))
            .unwrap_or_default();
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}{}{star}{t}<td>{active}</td></tr>",
            exact_cell(src, &k("span_m"), n("span_m")?),
            exact_cell(src, &k("speed_kmh"), n("speed_kmh")?),
            num_cell(src, &k("n_supports"), n("n_supports")?, Some(0)),
            exact_cell(src, &k("section_m"), n("section_m")?),
            num_cell(src, &k("nominal/std"), n("nominal/std")?, Some(3)),
            num_cell(src, &k("nominal/max"), n("nominal/max")?, Some(2)),
        );
    }
    h.push_str("</table>\n");
    let any_answer = j
        .arr("layouts")?
        .iter()
        .any(|l| l.get("sigma_star_mm").and_then(|v| v.as_f64()).is_some());
    if let Ok(b) = j.get("best")
        && !b.is_null()
    {
        if !any_answer {
            h.push_str(
                "<p>No layout has an admissible σ at this sample count (see the reasons in the \
                 table), so there is no optimum.</p>\n",
            );
        } else {
            let edge = if b.get("at_grid_edge").and_then(|v| v.as_bool()) == Some(true) {
                " The best grid point lies at an end of the searched range: the objective still \
                 improves towards it, so the optimum may lie beyond; widen the range."
            } else {
                ""
            };
            let _ = writeln!(
                h,
                "<p>Optimum of {} over {}: {} = {} with σ* = {} mm.{edge} {}</p>",
                esc(b.get("objective").and_then(|v| v.as_str()).unwrap_or("")),
                esc(b.get("parameter").and_then(|v| v.as_str()).unwrap_or("")),
                esc(b.get("parameter").and_then(|v| v.as_str()).unwrap_or("")),
                span(src, "/best/value", j.num("best/value")?, 3),
                j.num("best/layout/sigma_star_mm")
                    .map(|v| span(src, "/best/layout/sigma_star_mm", v, 3))
                    .unwrap_or_else(|_| "–".into()),
                esc(b.get("note").and_then(|v| v.as_str()).unwrap_or(""))
            );
        }
    }
    Ok(h)
}

/// σ* and nominal std against span length (at the most common speed) and against speed (at
/// the most common span length).
fn spans_figures(j: &Json, out: &mut Vec<Figure>) -> Result<(), InputError> {
    let bad_file = |f: &str, e: String| InputError {
        path: f.into(),
        why: format!("figure could not be drawn: {e}"),
    };
    let layouts = j.arr("layouts")?;
    let get = |l: &serde_json::Value, k: &str| l.pointer(k).and_then(|v| v.as_f64());
    // (span [m], speed [km/h]), σ* [mm], nominal std [N]
    let rows: Vec<([f64; 2], Option<f64>, f64)> = layouts
        .iter()
        .filter_map(|l| {
            Some((
                [get(l, "/span_m")?, get(l, "/speed_kmh")?],
                get(l, "/sigma_star_mm"),
                get(l, "/nominal/std")?,
            ))
        })
        .collect();
    let best = j.get("best").ok().filter(|b| !b.is_null()).and_then(|b| {
        Some((
            [get(b, "/layout/span_m")?, get(b, "/layout/speed_kmh")?],
            get(b, "/layout/sigma_star_mm")?,
        ))
    });
    let param = j.str("best/parameter").unwrap_or("");
    let mode = |v: Vec<f64>| -> Option<f64> {
        let mut best: Option<(f64, usize)> = None;
        for &x in &v {
            let c = v.iter().filter(|&&y| y == x).count();
            if best.is_none_or(|b| c > b.1) {
                best = Some((x, c));
            }
        }
        best.map(|b| b.0)
    };
    // one figure per varied quantity (0: span, 1: speed), the other held at its most common value
    let lines = [
        (
            0usize,
            "span",
            "spans_length.svg",
            "regular span length L [m]",
            "σ* and nominal window std against span length at {} km/h",
            "Top: the largest admissible σ of the support errors for each regular span length \
             (higher is more tolerant), with the argmin optimum in red; bottom: the nominal \
             section's window std.",
        ),
        (
            1,
            "speed",
            "spans_speed.svg",
            "speed [km/h]",
            "σ* and nominal window std against speed with {} m spans",
            "Top: the largest admissible σ at each speed; bottom: the nominal window std: how \
             much installation tolerance a slower or faster service gives or costs.",
        ),
    ];
    for (vary, keyword, file, x_desc, title, caption) in lines {
        let fixed = 1 - vary;
        let Some(at) = mode(rows.iter().map(|r| r.0[fixed]).collect()) else {
            continue;
        };
        let mut pts: Vec<(f64, Option<f64>, f64)> = rows
            .iter()
            .filter(|r| r.0[fixed] == at)
            .map(|r| (r.0[vary], r.1, r.2))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.dedup_by(|a, b| a.0 == b.0);
        if pts.len() < 2 {
            continue;
        }
        let b = best
            .filter(|b| b.0[fixed] == at && param.contains(keyword))
            .map(|b| (b.0[vary], b.1));
        let svg = figures::span_study(x_desc, &pts, b, &title.replace("{}", &at.to_string()))
            .map_err(|e| bad_file(file, e))?;
        out.push(Figure {
            file: file.into(),
            svg,
            caption: caption.into(),
        });
    }
    Ok(())
}

/// Runs the report on `dir`.
pub fn report(dir: &Path) -> Result<ReportOutcome, AppError> {
    let r = Results::read(dir).map_err(bad)?;
    let mut figs: Vec<Figure> = Vec::new();
    let mut sections = Vec::new();
    let study =
        r.mc.as_ref()
            .map(|m| m.0.str("study").map(str::to_string))
            .or_else(|| r.tol.as_ref().map(|t| t.0.str("study").map(str::to_string)))
            .or_else(|| r.spans.as_ref().map(|s| s.str("study").map(str::to_string)))
            .expect("at least one result")
            .map_err(bad)?;
    let mut seeds = Vec::new();
    let mut version = String::new();
    if let Some((j, _, _)) = &r.tol {
        seeds.push(format!("seed {}", j.num("seed").map_err(bad)?));
        version = j.str("tool_version").map_err(bad)?.to_string();
        sections.push(tol_section(j).map_err(bad)?);
    }
    if let Some((j, _)) = &r.mc {
        if seeds.is_empty() {
            seeds.push(format!("seed {}", j.num("seed").map_err(bad)?));
        }
        version = j.str("tool_version").map_err(bad)?.to_string();
        sections.push(mc_section(j).map_err(bad)?);
    }
    let mut window_m = None;
    if let Some(nf) = &r.nominal_force {
        let x = nf.numbers(&["x_m"]).map_err(bad)?;
        let raw = nf.numbers(&["force_n"]).map_err(bad)?;
        let filt = nf.numbers(&["filtered_force_n"]).map_err(bad)?;
        let inw = nf.numbers(&["in_window"]).map_err(bad)?;
        let win: Vec<f64> = x
            .iter()
            .zip(&inw)
            .filter(|(_, w)| **w > 0.5)
            .map(|(x, _)| *x)
            .collect();
        let window = (
            win.first().copied().unwrap_or(x[0]),
            win.last().copied().unwrap_or(x[0]),
        );
        window_m = Some(window);
        let svg = figures::nominal_force(
            &x,
            &raw,
            &filt,
            window,
            &[],
            &format!("{study}: contact force of the nominal section (no installation errors)"),
        )
        .map_err(fig_err("nominal_force.svg"))?;
        figs.push(Figure {
            file: "nominal_force.svg".into(),
            svg,
            caption: format!(
                "Contact force of the nominal section along the contact point's path: raw (thin, \
                 dark) and 20 Hz zero-phase filtered (wide, orange); the indicators are taken over \
                 the shaded window; {}",
                match raw.iter().filter(|f| **f <= 0.0).count() {
                    0 => "it keeps contact everywhere.".to_string(),
                    k => format!(
                        "red triangles at 0 N mark the {k} records without contact (none in the \
                         window counts unless it lies in the shaded range)."
                    ),
                }
            ),
        });
    }
    if let Some((prof, ex)) = &r.profiles {
        let x = prof.numbers(&["x_m"]).map_err(bad)?;
        let nominal = prof.numbers(&["nominal_rail_mm"]).map_err(bad)?;
        let sx = ex.numbers(&["x_m"]).map_err(bad)?;
        let h0 = ex.numbers(&["nominal_height_mm"]).map_err(bad)?;
        let mut shapes = vec![Profile {
            label: "nominal".into(),
            colour: 0,
            rail_mm: nominal,
            supports_mm: h0.clone(),
        }];
        let cols: Vec<&String> = prof
            .header
            .iter()
            .filter(|h| h.starts_with("rail_sigma_"))
            .collect();
        for (i, col) in cols.into_iter().enumerate() {
            let s: f64 = col
                .trim_start_matches("rail_sigma_")
                .trim_end_matches("mm_mm")
                .parse()
                .map_err(|_| AppError::BadInput(format!("profiles.csv: bad column {col}")))?;
            if s == 0.0 {
                continue; // the nominal section itself
            }
            let off = ex
                .numbers(&[&col.replace("rail_", "offset_")])
                .map_err(bad)?;
            shapes.push(Profile {
                label: format!("σ = {s} mm"),
                colour: crate::report::style::sigma_colour_index(i, s),
                rail_mm: prof.numbers(&[col]).map_err(bad)?,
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
        figs.push(Figure {
            file: "profiles.svg".into(),
            svg,
            caption: "The rail hanging under its own weight on the supports (triangles: installed \
                      heights, end supports raised) for the nominal section and for sample 0 of \
                      each σ; heights are in mm and metres along, so the vertical scale is stretched."
                .into(),
        });
    }
    if let Some((j, samples)) = &r.mc {
        let s = mc_samples(samples).map_err(bad)?;
        let nominal = |k: &str| j.num(&format!("nominal/{k}")).map_err(bad);
        for (q, title, idx) in [
            ("max", "Window maximum of the raw contact force", 0usize),
            ("min", "Window minimum of the raw contact force", 1),
            (
                "std",
                "Window standard deviation of the raw contact force",
                2,
            ),
        ] {
            let cases: Vec<(f64, Vec<f64>)> = s
                .cases
                .iter()
                .map(|c| (c.0, [&c.1, &c.2, &c.3][idx].clone()))
                .collect();
            let file = format!("histogram_{q}.svg");
            let svg = figures::histograms(q, "N", &cases, nominal(q)?, &format!("{title} per σ"))
                .map_err(fig_err(&file))?;
            figs.push(Figure {
                file,
                svg,
                caption: format!(
                    "Distribution of the window {q} over the samples, one panel per σ on a shared \
                     axis; the dashed red line is the nominal section's value."
                ),
            });
        }
        if let Some(f) = rare_figure(j)? {
            figs.push(f);
        }
    }
    if let Some((j, Some(curves), thr)) =
        r.tol.as_ref().map(|(j, t, c)| (j, c.as_ref(), t.as_ref()))
    {
        tol_figures(j, curves, thr, &mut figs)?;
    }
    if let Some(j) = &r.spans {
        if version.is_empty() {
            version = j.str("tool_version").map_err(bad)?.to_string();
        }
        if seeds.is_empty() {
            seeds.push(format!("seed {}", j.num("seed").map_err(bad)?));
        }
        sections.push(spans_section(j).map_err(bad)?);
        spans_figures(j, &mut figs).map_err(bad)?;
    }
    if let Some(sens) = &r.sensitivity {
        let x = sens.numbers(&["x_m"]).map_err(bad)?;
        let rms = sens.numbers(&["sensitivity_rms_n_per_mm"]).map_err(bad)?;
        let svg = figures::sensitivity(
            &x,
            &rms,
            "Sensitivity of the window contact force to each support's height",
        )
        .map_err(fig_err("sensitivity.svg"))?;
        figs.push(Figure {
            file: "sensitivity.svg".into(),
            svg,
            caption: "Root mean square over the window of how much the contact force moves per \
                      millimetre of one support's offset (its column of the affine map): the taller \
                      the bar, the more that support's installation matters."
                .into(),
        });
    }
    let page = Page {
        study: study.clone(),
        provenance: format!(
            "ocrtol {} · {} · report written {} · folder {}",
            esc(&version),
            seeds.join(", "),
            today(),
            esc(&dir.display().to_string())
        ),
        sections,
        figures: figs,
        study_toml: r.study_toml.clone(),
    };
    let html = page.render();
    let mut written = Vec::new();
    for f in &page.figures {
        let p = dir.join(&f.file);
        write_atomic(&p, f.svg.as_bytes()).map_err(io_fail(&p))?;
        written.push(f.file.clone());
    }
    let p = dir.join("report.html");
    write_atomic(&p, html.as_bytes()).map_err(io_fail(&p))?;
    Ok(ReportOutcome {
        page: p,
        figures: written,
    })
}

/// P(loss) against σ when summary.json holds the rare-event estimates (`montecarlo
/// --rare-events`).
fn rare_figure(j: &Json) -> Result<Option<Figure>, AppError> {
    let mut pts = Vec::new();
    for (i, c) in j.arr("cases").map_err(bad)?.iter().enumerate() {
        if c.get("p_loss_is").is_none() {
            continue;
        }
        let n = |f: &str| j.num(&format!("cases/{i}/{f}")).map_err(bad);
        let p = n("p_loss")?;
        pts.push(crate::report::rare_figure::RarePoint {
            sigma_mm: n("sigma_mm")?,
            is: (
                n("p_loss_is/estimate")?,
                n("p_loss_is/ci/0")?,
                n("p_loss_is/ci/1")?,
            ),
            bounds: (n("p_loss_bounds/0")?, n("p_loss_bounds/1")?),
            mc: (p > 0.0).then_some((p, n("p_loss_ci/0")?, n("p_loss_ci/1")?)),
        });
    }
    if pts.iter().all(|p| p.is.0 <= 0.0) {
        return Ok(None);
    }
    let svg = crate::report::rare_figure::rare_events(
        &pts,
        "Contact loss in the window: importance sampling on the affine map",
    )
    .map_err(fig_err("p_loss_rare.svg"))?;
    Ok(Some(Figure {
        file: "p_loss_rare.svg".into(),
        svg,
        caption: "Probability that a section loses contact in the window against σ, on a log \
                  scale: the importance-sampling estimate on the exact affine map with its 95 % \
                  interval (blue), the bounds max P_t ≤ P ≤ ΣP_t of the union of half-spaces (band), \
                  and the plain Monte Carlo fraction with its Clopper–Pearson interval where a \
                  sample lost contact (red)."
            .into(),
    }))
}

/// `ocrtol report`: writes the report of `dir`, says where, and opens it when asked.
pub fn command(dir: &Path, open: bool, quiet: bool) -> Result<(), AppError> {
    let rep = report(dir)?;
    if !quiet {
        println!(
            "wrote {} and {} figures in {}",
            rep.page.display(),
            rep.figures.len(),
            dir.display()
        );
    }
    if open {
        let status = std::process::Command::new("xdg-open")
            .arg(&rep.page)
            .status();
        if !status.is_ok_and(|s| s.success()) {
            eprintln!(
                "could not open a browser (xdg-open); open {} by hand",
                rep.page.display()
            );
        }
    }
    Ok(())
}
