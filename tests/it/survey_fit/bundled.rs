//! Source: issue 22, "a folder of example surveys".
//! Setup: the generator (`ocrtol::errors::fit::synthetic_surveys`, seed 22, stream 0) drawing 8
//! surveys of the paper section from the parameters in studies/surveys/README.md.
//! Goal: the bundled files are exactly its output (a survey edited by hand, or a changed
//! generator, fails here). `OCRTOL_WRITE_SURVEYS=1 cargo test --release
//! survey_fit::bundled` writes them afresh.

use std::fmt::Write as _;
use std::path::PathBuf;

use ocrtol::errors::fit::synthetic_surveys;

use super::{RESOLUTION_M, TRUTH, paper_interior_x};

/// Seed of the bundled surveys.
pub const SEED: u64 = 22;
/// Surveys bundled.
pub const COUNT: usize = 8;

/// The folder of the bundled surveys.
pub fn dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/surveys"))
}

/// File name of survey `k` (from 1).
pub fn name(k: usize) -> String {
    format!("section-{k:02}.txt")
}

/// The text of every bundled survey: one offset [mm] per support, end supports 0.
fn texts() -> Vec<String> {
    let d = synthetic_surveys(&paper_interior_x(), &TRUTH, RESOLUTION_M, SEED, 0, COUNT);
    d.iter()
        .enumerate()
        .map(|(k, s)| {
            let mut t = format!(
                "# Synthetic survey {} of {COUNT} of the paper section (studies/surveys/README.md):\n\
                 # offset of each support from its design height [mm], support 0 first.\n0\n",
                k + 1
            );
            for v in s {
                let _ = writeln!(t, "{}", (v * 1e3).round() + 0.0);
            }
            t.push_str("0\n");
            t
        })
        .collect()
}

#[test]
fn bundled_surveys_are_the_generators_output() {
    for (k, t) in texts().iter().enumerate() {
        let p = dir().join(name(k + 1));
        if std::env::var_os("OCRTOL_WRITE_SURVEYS").is_some() {
            std::fs::write(&p, t).unwrap();
        }
        let there = std::fs::read_to_string(&p).unwrap_or_default();
        assert_eq!(
            &there,
            t,
            "{} differs from the generator's output",
            p.display()
        );
    }
}
