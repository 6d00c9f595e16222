//! The terminal's text of each result: tables a command prints, made from the typed result
//! (printing kept apart from the data it prints).

pub mod asbuilt;
pub mod design_chart;
pub mod montecarlo;
pub mod simulate;
pub mod spans;
pub mod tolerance;

/// `n` and the noun, singular for 1: `count(1, "sample")` is "1 sample", else "n samples".
pub(crate) fn count(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
