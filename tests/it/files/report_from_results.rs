//! Source: issue 9, "Verification".
//! Setup: the `ocrtol` binary runs `montecarlo` (400 samples per σ of the paper study) and
//! `tolerance` (400 samples) into one folder; each ends by writing the report.
//! Goal: (a) every SVG parses as XML and contains its title and its axis labels, and the
//! histograms contain the nominal value as a dashed red line; (b) every number of report.html's
//! tables, found by its `data-src` file and `data-key` JSON pointer, equals the value in that
//! file at the printed precision (half a unit of the last printed digit); (c) a folder with a
//! missing or corrupt file → exit code 2 naming the file, and nothing written; (d) issue 21's
//! front matter: the Study box, with the values of the paper study's three limits, comes before
//! the first figure, the "Assumptions and limitations" section prints every item of
//! docs/limitations.md, the std histogram draws the std limit in each panel with its label, and
//! the ticks along the section (a whole step) do not end in ".0".

use std::path::Path;

use ocrtol::results::montecarlo::McSummary;
use ocrtol::results::spans::SpansReport;
use ocrtol::results::tolerance::ToleranceFile;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::common::{PAPER_STUDY, paper_study_with, run, tmpdir};

/// Title and axis descriptions every figure must show.
const EXPECTED: &[(&str, &[&str])] = &[
    (
        "nominal_force.svg",
        &[
            "contact force of the nominal section",
            "position of the contact point x [m]",
            "contact force [N]",
        ],
    ),
    (
        "profiles.svg",
        &[
            "Static equilibrium",
            "vertical scale exaggerated",
            "x [m]",
            "[mm]",
        ],
    ),
    (
        "histogram_max.svg",
        &["Window maximum", "window max [N]", "fraction [-]"],
    ),
    (
        "histogram_min.svg",
        &["Window minimum", "window min [N]", "fraction [-]"],
    ),
    (
        "histogram_std.svg",
        &[
            "Window standard deviation",
            "window std [N]",
            "fraction [-]",
        ],
    ),
    (
        "exceedance_loss.svg",
        &[
            "Exceedance of the limit",
            "σ [mm]",
            "probability of exceeding [-]",
        ],
    ),
    (
        "exceedance_std.svg",
        &[
            "Exceedance of the limit",
            "σ [mm]",
            "probability of exceeding [-]",
        ],
    ),
    (
        "thresholds_cdf.svg",
        &["Per-sample thresholds", "σ [mm]", "fraction of samples"],
    ),
    (
        "std_quantiles.svg",
        &[
            "median and 95th percentile",
            "σ [mm]",
            "window std of the contact force [N]",
        ],
    ),
    (
        "sensitivity.svg",
        &["Sensitivity", "support position x [m]", "[N/mm]"],
    ),
];

fn texts(doc: &roxmltree::Document) -> String {
    doc.descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(" | ")
}

#[test]
fn report_figures_numbers_and_bad_folders() {
    let d = tmpdir("report");
    let out = d.join("results");
    let o = out.to_str().unwrap();
    let study = "studies/support-height-errors.toml";
    let (c, _, e) = run(&["montecarlo", study, "--samples", "400", "--out", o]);
    assert_eq!(c, 0, "{e}");
    let (c, s, e) = run(&["tolerance", study, "--samples", "400", "--out", o]);
    assert_eq!(c, 0, "{e}");
    assert!(s.contains("report: "), "{s}");

    // (a) figures
    for (file, must) in EXPECTED {
        let text =
            std::fs::read_to_string(out.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg", "{file}");
        let t = texts(&doc);
        for m in *must {
            assert!(t.contains(m), "{file}: {m:?} not among its texts: {t}");
        }
        if file.starts_with("histogram") {
            // the nominal line: dashed red segments in every one of the 4 panels (σ = 0, 1,
            // 3.5, 10 mm), which split the plot below the title and legend strips (70 px)
            let height: f64 = doc
                .root_element()
                .attribute("height")
                .unwrap()
                .parse()
                .unwrap();
            let band = (height - 70.0) / 4.0;
            let mut seen = [false; 4];
            for n in doc
                .descendants()
                .filter(|n| n.attribute("stroke") == Some("#D62728"))
            {
                let y: f64 = n
                    .attribute("points")
                    .and_then(|p| p.split_whitespace().next())
                    .and_then(|p| p.split(',').nth(1))
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0.0);
                if y > 70.0 {
                    seen[(((y - 70.0) / band) as usize).min(3)] = true;
                }
            }
            assert!(
                seen.iter().all(|&b| b),
                "{file}: nominal line in panels {seen:?}"
            );
            assert!(t.contains("nominal "), "{file}: no nominal in the legend");
        }
    }

    // (b) numbers of the page against the files
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let mut checked = 0;
    for piece in html.split("data-src=\"").skip(1) {
        let src = &piece[..piece.find('"').unwrap()];
        let rest = &piece[piece.find("data-key=\"").unwrap() + 10..];
        let key = &rest[..rest.find('"').unwrap()];
        let printed = &rest[rest.find('>').unwrap() + 1..rest.find('<').unwrap()];
        let json = read_as_json(&out.join(src));
        let want = json
            .pointer(key)
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| panic!("{src}{key} is not a number"));
        let got: f64 = printed
            .parse()
            .unwrap_or_else(|_| panic!("{src}{key}: {printed:?}"));
        // half a unit of the last printed digit (scientific: of the mantissa's last digit)
        let half_unit = match printed.split_once('e') {
            Some((m, ex)) => {
                let dec = m.split_once('.').map_or(0, |(_, f)| f.len());
                0.5 * 10f64.powi(ex.parse::<i32>().unwrap() - dec as i32)
            }
            None => 0.5 * 10f64.powi(-(printed.split_once('.').map_or(0, |(_, f)| f.len()) as i32)),
        };
        assert!(
            (got - want).abs() <= half_unit * (1.0 + 1e-9),
            "{src}{key}: page {printed}, file {want}"
        );
        checked += 1;
    }
    eprintln!("numbers on the page checked against the files: {checked}");
    // 4 σ × 11 Monte Carlo cells + the tolerance answer, criteria and confirmation
    assert!(checked >= 60, "{checked}");
    // self-contained: no script, and nothing loaded from elsewhere (the SVG namespace URI is a
    // name, not a fetch)
    for f in [
        "<script",
        " src=\"",
        "<img",
        "href=\"http",
        "url(",
        "@import",
        "<link",
    ] {
        assert!(!html.contains(f), "report.html contains {f:?}");
    }

    front_matter(&out, &html);

    // (c) bad folders: a missing partner file, a corrupt JSON, an empty folder
    let bad = |name: &str, prepare: &dyn Fn(&std::path::Path), must: &str| {
        let b = d.join(name);
        std::fs::create_dir_all(&b).unwrap();
        for f in [
            "summary.json",
            "samples.csv",
            "tolerance.json",
            "curves.csv",
            "thresholds.csv",
        ] {
            std::fs::copy(out.join(f), b.join(f)).unwrap();
        }
        prepare(&b);
        let before: Vec<_> = std::fs::read_dir(&b)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        let (c, _, e) = run(&["report", b.to_str().unwrap()]);
        assert_eq!(c, 2, "{name}: exit {c}, {e}");
        assert!(e.contains(must), "{name}: {must:?} not in {e:?}");
        let after: Vec<_> = std::fs::read_dir(&b)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            before.len(),
            after.len(),
            "{name}: files written: {after:?}"
        );
    };
    bad(
        "missing",
        &|b| std::fs::remove_file(b.join("samples.csv")).unwrap(),
        "samples.csv",
    );
    bad(
        "corrupt",
        &|b| std::fs::write(b.join("tolerance.json"), "{\"sigma_star_mm\": ").unwrap(),
        "tolerance.json",
    );
    bad(
        "cut",
        &|b| {
            let t = std::fs::read_to_string(b.join("curves.csv")).unwrap();
            std::fs::write(b.join("curves.csv"), &t[..t.len() - 20]).unwrap();
        },
        "curves.csv",
    );
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (c, _, e) = run(&["report", empty.to_str().unwrap()]);
    assert_eq!(c, 2, "{e}");
    assert!(
        e.contains("summary.json") && e.contains("tolerance.json"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// (d) of [`report_figures_numbers_and_bad_folders`]: the front matter of the paper study's
/// report in `out`, whose page is `html`.
fn front_matter(out: &Path, html: &str) {
    let study = html.find("<section class=\"study\"").expect("no Study box");
    let first_figure = html.find("<figure").expect("no figure");
    let end = study + html[study..].find("</section>").unwrap();
    assert!(
        end < first_figure,
        "the Study box ends after the first figure"
    );
    let what = &html[study..end];
    for (key, value) in [
        ("std_max_ratio", "0.3"),
        ("std_exceed_prob", "0.05"),
        ("p_loss_max", "0.01"),
    ] {
        let cell = format!("data-key=\"/limits/{key}\">{value}<");
        assert!(
            what.contains(&cell),
            "the Study box lacks limits.{key} = {value}"
        );
    }
    let assumptions = html
        .find("<h2 id=\"assumptions\">Assumptions and limitations</h2>")
        .expect("no Assumptions section");
    assert!(assumptions < first_figure);
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/limitations.md"))
        .unwrap();
    let heads: Vec<&str> = docs
        .lines()
        .filter_map(|l| l.strip_prefix("- **")?.split("**").next())
        .collect();
    assert!(heads.len() >= 6, "{heads:?}");
    for h in heads {
        assert!(
            html.contains(&format!("<li><strong>{h}</strong>")),
            "{h:?} of docs/limitations.md is not on the page"
        );
    }
    // the std limit: a solid dark grey line in each of the 4 panels, labelled in each title
    let svg = std::fs::read_to_string(out.join("histogram_std.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let t = texts(&doc);
    assert_eq!(t.matches("std limit 0.3 × mean").count(), 4, "{t}");
    assert!(t.contains("std limit (limits.std_max_ratio)"), "{t}");
    // below the title and legend strips (70 px), as the nominal lines above
    let lines = grey_marks_below_strips(&doc);
    assert_eq!(lines, 4, "std limit lines");
    // ticks of a whole step (x along the section: 0, 50, 100, … m) have no ".0"
    for file in ["nominal_force.svg", "profiles.svg", "sensitivity.svg"] {
        let svg = std::fs::read_to_string(out.join(file)).unwrap();
        let t = texts(&roxmltree::Document::parse(&svg).unwrap());
        assert!(t.contains("| 100 |") && !t.contains("100.0"), "{file}: {t}");
    }
}

/// Source: issue 9, "Verification" (spans results).
/// Setup: `ocrtol spans` on a two-layout study (7.5 and 8 m spans at 130 km/h, 400 samples, no
/// optimisation) writes spans.json and calls the report.
/// Goal: the span table's numbers equal spans.json's at the printed precision, the span
/// figure parses with its title and axis labels, and spans.json read as `SpansReport` (what
/// the report reads) and written again is the same JSON.
#[test]
fn span_report_numbers_and_figure() {
    let d = tmpdir("report-spans");
    let study = d.join("spans.toml");
    std::fs::write(
        &study,
        "name = \"two-spans\"\n[errors]\nsamples = 400\n[limits]\nstd_max_ratio = 0.3\n\
         [spans]\nspan_m = [7.5, 8.0]\nspeed_kmh = 130.0\n",
    )
    .unwrap();
    let out = d.join("out");
    let (c, _, e) = run(&[
        "spans",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{e}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("spans.json")).unwrap()).unwrap();
    let mut checked = 0;
    for piece in html.split("data-src=\"spans.json\" data-key=\"").skip(1) {
        let key = &piece[..piece.find('"').unwrap()];
        let printed = &piece[piece.find('>').unwrap() + 1..piece.find('<').unwrap()];
        let want = json.pointer(key).and_then(|v| v.as_f64()).unwrap();
        let dec = printed.split_once('.').map_or(0, |(_, f)| f.len());
        let got: f64 = printed.parse().unwrap();
        assert!(
            (got - want).abs() <= 0.5 * 10f64.powi(-(dec as i32)) * (1.0 + 1e-9),
            "{key}: page {printed}, spans.json {want}"
        );
        checked += 1;
    }
    // 2 layouts × (span, speed, supports, section, std, max, σ*, T)
    assert!(checked >= 16, "{checked}");
    read_back_as_written::<SpansReport>(&out.join("spans.json"));
    let svg = std::fs::read_to_string(out.join("spans_length.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let t = texts(&doc);
    for m in [
        "against span length",
        "regular span length L [m]",
        "σ* [mm]",
        "nominal std [N]",
    ] {
        assert!(t.contains(m), "{m:?} not in {t}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// A result file as JSON: a .json file as it is, study.resolved.toml read as TOML (its keys as
/// JSON pointers, e.g. `/limits/p_loss_max`).
fn read_as_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap();
    if path.extension().is_some_and(|e| e == "toml") {
        toml::from_str(&text).unwrap()
    } else {
        serde_json::from_str(&text).unwrap()
    }
}

/// Source: issue 21, "Report front matter" (`p_loss_max` on the rare-event figure).
/// Setup: `montecarlo --rare-events` of the paper study (100 samples at σ = 8 and 12 mm).
/// Goal: p_loss_rare.svg names `p_loss_max = 0.01` in its legend and draws it as a dashed dark
/// grey line across the plot.
#[test]
fn rare_figure_draws_p_loss_max() {
    let d = tmpdir("report-rare");
    let out = d.join("out");
    let args = [
        "-q",
        "montecarlo",
        PAPER_STUDY,
        "--samples",
        "100",
        "--sigma-mm",
        "8,12",
        "--rare-events",
        "--out",
        out.to_str().unwrap(),
    ];
    let (c, _, e) = run(&args);
    assert_eq!(c, 0, "{e}");
    let svg = std::fs::read_to_string(out.join("p_loss_rare.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(texts(&doc).contains("p_loss_max = 0.01"), "{}", texts(&doc));
    // the legend key (3 dashes) and the line across the plot (more dashes, below the legend)
    let dashes = grey_marks_below_strips(&doc);
    assert!(dashes > 10, "{dashes} dashes of the p_loss_max line");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Source: issue 21, "Report front matter" (the std limit on the std histograms).
/// Setup: `montecarlo` (50 samples at σ = 0 and 3.5 mm) of the paper study with its ratio limit
/// replaced by `std_max_n = 12.0`, once on the raw and once on the filtered indicators.
/// Goal: on the raw indicators each panel draws the absolute limit and says "std limit 12 N";
/// on the filtered ones the raw std histogram draws no limit and its caption says why.
#[test]
fn std_histogram_draws_an_absolute_limit_only_on_the_raw_force() {
    let d = tmpdir("report-std-limit");
    for (tag, extra, drawn) in [
        ("raw", "", true),
        ("filtered", "\nindicators = \"filtered\"", false),
    ] {
        let to = format!("std_max_n = 12.0{extra}");
        let study = paper_study_with(&d, &format!("{tag}.toml"), "std_max_ratio = 0.3", &to);
        let out = d.join(tag);
        let args = [
            "-q",
            "montecarlo",
            study.to_str().unwrap(),
            "--samples",
            "50",
            "--sigma-mm",
            "0,3.5",
            "--out",
            out.to_str().unwrap(),
        ];
        let (c, _, e) = run(&args);
        assert_eq!(c, 0, "{tag}: {e}");
        let svg = std::fs::read_to_string(out.join("histogram_std.svg")).unwrap();
        let t = texts(&roxmltree::Document::parse(&svg).unwrap());
        assert_eq!(
            t.matches("samples; std limit 12 N").count(),
            if drawn { 2 } else { 0 },
            "{tag}: {t}"
        );
        assert_eq!(svg.contains("#404040"), drawn, "{tag}");
        let html = std::fs::read_to_string(out.join("report.html")).unwrap();
        assert_eq!(
            html.contains("judges the filtered force's std"),
            !drawn,
            "{tag}: caption"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// The first JSON pointer where `a` and `b` differ, with both values.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, at: &str) -> Option<String> {
    use serde_json::Value::{Array, Object};
    match (a, b) {
        (Object(x), Object(y)) => {
            x.keys()
                .chain(y.keys())
                .find_map(|k| match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => first_difference(u, v, &format!("{at}/{k}")),
                    (u, v) => Some(format!("{at}/{k}: {u:?} vs {v:?}")),
                })
        }
        (Array(x), Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &format!("{at}/{i}"))),
        _ => (a != b).then(|| format!("{at}: {a} vs {b}")),
    }
}

/// `path` read as `T` and written again is the JSON the file holds: every field of the file is
/// a field of `T`, with the same value.
fn read_back_as_written<T: Serialize + DeserializeOwned>(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    let file: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    let typed: T =
        serde_json::from_slice(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let again = serde_json::to_value(&typed).unwrap();
    assert!(
        again == file,
        "{}: read typed and written again differs at {}",
        path.display(),
        first_difference(&file, &again, "").unwrap_or_default()
    );
}

/// Source: issue 19, item 4 (the report reads the result files typed, so a renamed field is a
/// compile error, not a missing number).
/// Setup: `tolerance` and `montecarlo --rare-events` (300 samples of the paper study: one
/// study, as a shared folder requires) into one folder; each ends by writing the report.
/// Goal: tolerance.json read as `ToleranceFile` and summary.json as `McSummary` (the types the
/// report reads), written again, are the same JSON: the types and the files agree field by
/// field, lengths in mm read as metres and written back included; the report of the folder is
/// written.
#[test]
fn typed_results_read_back_as_written() {
    let d = tmpdir("report-typed");
    let o = d.to_str().unwrap();
    let (c, _, e) = run(&["tolerance", PAPER_STUDY, "--samples", "300", "--out", o]);
    assert_eq!(c, 0, "{e}");
    let (c, _, e) = run(&[
        "montecarlo",
        PAPER_STUDY,
        "--samples",
        "300",
        "--rare-events",
        "--out",
        o,
    ]);
    assert_eq!(c, 0, "{e}");
    read_back_as_written::<ToleranceFile>(&d.join("tolerance.json"));
    read_back_as_written::<McSummary>(&d.join("summary.json"));
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    assert!(html.contains("data-key=\"/sigma_star_mm\""));
    assert!(html.contains("data-key=\"/cases/0/p_loss\""));
    std::fs::remove_dir_all(&d).unwrap();
}

/// Marks drawn in the limit's dark grey (#404040) below the title and legend strips (70 px):
/// the std limit's lines, the p_loss_max line's dashes.
fn grey_marks_below_strips(doc: &roxmltree::Document) -> usize {
    doc.descendants()
        .filter(|n| n.attribute("stroke") == Some("#404040"))
        .filter_map(|n| {
            n.attribute("points")?
                .split([',', ' '])
                .nth(1)?
                .parse()
                .ok()
        })
        .filter(|&y: &f64| y > 70.0)
        .count()
}
