//! Source: issue 18, point 5 ("a test that keeps docs true").
//! Setup: the study keys are read from what `ocrtol check` prints as the resolved study of each
//! bundled study (every default written out, `[spans]` included); the commands and long options
//! from the clap command tree (`ocrtol::cli::Cli::command()`), not from a hand-written list.
//! Goal: every key appears in docs/reference/study-file.md as `key` (in backticks) in the section
//! of its table (so `contact.stiffness_n_per_m` is not covered by the pantograph's key of that
//! name), every table as `[table]`; every subcommand has a heading of its own in
//! docs/reference/commands.md and every long option appears as `--option` (not as the prefix of
//! a longer option).

use crate::common::run;
use clap::CommandFactory;
use ocrtol::cli::Cli;
use std::collections::BTreeSet;

fn doc(page: &str) -> String {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference/").to_string() + page;
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// Table names and (table, key) pairs of a TOML value, recursively (array-of-tables entries
/// included; "" is the top level).
fn collect(
    v: &toml::Value,
    table: &str,
    tables: &mut BTreeSet<String>,
    keys: &mut BTreeSet<(String, String)>,
) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let path = if table.is_empty() {
                    k.clone()
                } else {
                    format!("{table}.{k}")
                };
                match x {
                    toml::Value::Table(_) => {
                        tables.insert(path.clone());
                        collect(x, &path, tables, keys);
                    }
                    toml::Value::Array(a) if a.iter().all(|e| e.is_table()) && !a.is_empty() => {
                        tables.insert(path.clone());
                        a.iter().for_each(|e| collect(e, &path, tables, keys));
                    }
                    _ => {
                        keys.insert((table.to_string(), k.clone()));
                    }
                }
            }
        }
        _ => unreachable!("a study is a table"),
    }
}

#[test]
fn every_resolved_study_key_is_in_the_study_file_reference() {
    let page = doc("study-file.md");
    let (mut tables, mut keys) = (BTreeSet::new(), BTreeSet::new());
    for study in ["support-height-errors.toml", "span-whatif.toml"] {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/").to_string() + study;
        let (code, out, err) = run(&["check", &path]);
        assert_eq!(code, 0, "{study}: {err}");
        let toml_text: String = out
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| format!("{l}\n"))
            .collect();
        let v: toml::Value = toml::from_str(&toml_text).unwrap_or_else(|e| panic!("{study}: {e}"));
        collect(&v, "", &mut tables, &mut keys);
    }
    assert!(
        keys.len() > 60 && tables.contains("spans.optimise"),
        "{keys:?} {tables:?}"
    );
    let missing: Vec<String> = keys
        .iter()
        .filter(|(t, k)| !section(&page, t).contains(&format!("`{k}`")))
        .map(|(t, k)| format!("{t}.{k}"))
        .chain(
            tables
                .iter()
                .filter(|t| !page.contains(&format!("[{t}]")))
                .cloned(),
        )
        .collect();
    assert!(
        missing.is_empty(),
        "docs/reference/study-file.md lacks {missing:?} (each key in its table's section)"
    );
}

/// The section of study-file.md that documents `table`: from the heading `## `[first part]``
/// (`## Top level` for "") to the next `## ` heading, its `###` subsections included.
fn section<'a>(page: &'a str, table: &str) -> &'a str {
    let head = match table.split('.').next() {
        Some("") | None => "## Top level".to_string(),
        Some(t) => format!("## `[{t}]`"),
    };
    let start = page
        .find(&format!("\n{head}"))
        .unwrap_or_else(|| panic!("study-file.md has no heading {head:?}"));
    let rest = &page[start + 1..];
    let end = rest[1..].find("\n## ").map_or(rest.len(), |e| e + 1);
    &rest[..end]
}

/// Whether `page` holds `--name` not followed by a letter, digit or '-' (so `--out` is not
/// found inside `--out-dir`).
fn has_option(page: &str, name: &str) -> bool {
    let pat = format!("--{name}");
    page.match_indices(&pat).any(|(i, _)| {
        page[i + pat.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '-'))
    })
}

#[test]
fn every_command_and_long_option_is_in_the_commands_reference() {
    let page = doc("commands.md");
    let headings: Vec<&str> = page.lines().filter(|l| l.starts_with('#')).collect();
    let root = Cli::command();
    let mut missing = Vec::new();
    let mut options = BTreeSet::new();
    options.extend(
        root.get_arguments()
            .filter_map(|a| a.get_long())
            .map(String::from),
    );
    let mut commands = 0;
    for sub in root.get_subcommands() {
        commands += 1;
        let name = sub.get_name();
        let in_heading = headings
            .iter()
            .any(|h| h.trim_start_matches('#').trim().trim_matches('`') == name);
        if !in_heading {
            missing.push(format!("command {name} (in a heading)"));
        }
        options.extend(
            sub.get_arguments()
                .filter_map(|a| a.get_long())
                .map(String::from),
        );
    }
    // the tree as of issue 18: 8 commands, 19 long options (fewer means it was not read)
    assert!(
        commands >= 8 && options.len() >= 19,
        "{commands} {options:?}"
    );
    assert!(has_option("`--out` DIR", "out") && !has_option("`--out-dir`", "out"));
    missing.extend(
        options
            .iter()
            .filter(|o| !has_option(&page, o))
            .map(|o| format!("--{o}")),
    );
    assert!(
        missing.is_empty(),
        "docs/reference/commands.md lacks {missing:?}"
    );
}

// Source: issue 20, item 4 ("physical plausibility bounds … documented in the study-file
// reference"). Setup: every bound of `ocrtol::study::bounds::BOUNDS`; the row of its key in its
// table's section of docs/reference/study-file.md. Goal: the row's range column holds
// "lo … hi" with the bound's very numbers, so the page cannot drift from the code.
#[test]
fn every_plausibility_bound_is_in_the_study_file_reference() {
    let page = doc("study-file.md");
    let num = |t: &str| -> f64 {
        let t = t.trim_end_matches([',', ';', ')']);
        t.parse()
            .unwrap_or_else(|_| panic!("{t:?} is not a number"))
    };
    let mut checked = 0;
    for b in ocrtol::study::bounds::BOUNDS {
        if b.key == "spans.cases.span_m" {
            continue; // a case's span_m is documented with spans.span_m
        }
        let (table, key) = b.key.rsplit_once('.').unwrap();
        let row = section(&page, table)
            .lines()
            .find(|l| l.starts_with(&format!("| `{key}` |")))
            .unwrap_or_else(|| panic!("no row for {}", b.key));
        let range = row.split(" | ").nth(3).unwrap();
        let words: Vec<&str> = range.split_whitespace().collect();
        let at = words
            .iter()
            .position(|w| *w == "…")
            .unwrap_or_else(|| panic!("{}: no range in {range:?}", b.key));
        assert_eq!(num(words[at - 1]), b.lo, "{}: {range}", b.key);
        assert_eq!(num(words[at + 1]), b.hi, "{}: {range}", b.key);
        checked += 1;
    }
    assert!(checked > 25, "only {checked} bounds");
}
