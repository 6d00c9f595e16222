//! The command line's [`Observe`] implementation: one progress bar per phase on stderr (hidden
//! when not shown) and the wall time of every phase, shown or not.

use std::sync::Mutex;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::progress::Observe;
use crate::results::Phase;

/// Progress bars and phase times.
pub(crate) struct Bars {
    show: bool,
    bar: Mutex<ProgressBar>,
    started: Mutex<Option<(String, Instant)>>,
    phases: Mutex<Vec<Phase>>,
}

/// What a phase counts, for its bar.
fn unit(phase: &str) -> &'static str {
    match phase {
        "layouts" => "layouts",
        "refinement" => "evaluations (at most)",
        "time steps" => "steps",
        "search" => "Monte Carlo runs",
        _ => "samples",
    }
}

/// A progress bar on stderr counting `unit` (hidden when `show` is false).
fn progress_bar(total: u64, unit: &str, show: bool) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(total);
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg:>14}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ~{{eta}} left"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    b
}

impl Bars {
    /// Bars shown on stderr when `show`.
    pub(crate) fn new(show: bool) -> Self {
        Bars {
            show,
            bar: Mutex::new(ProgressBar::hidden()),
            started: Mutex::new(None),
            phases: Mutex::new(Vec::new()),
        }
    }

    /// The phases finished so far with their wall times, in the order they ran.
    pub(crate) fn phases(&self) -> Vec<Phase> {
        self.phases.lock().expect("phases").clone()
    }

    /// Total wall time of the finished phases named `phase` [s].
    pub(crate) fn seconds(&self, phase: &str) -> f64 {
        // a fold from +0.0: an empty f64 `sum()` is -0.0, which spans.json would record
        self.phases()
            .iter()
            .filter(|p| p.phase == phase)
            .fold(0.0, |a, p| a + p.seconds)
    }
}

impl Observe for Bars {
    fn start(&self, phase: &str, total: usize) {
        let b = progress_bar(total as u64, unit(phase), self.show);
        b.set_message(phase.to_string());
        *self.bar.lock().expect("progress bar") = b;
        *self.started.lock().expect("phase") = Some((phase.into(), Instant::now()));
    }
    fn inc(&self, k: usize) {
        self.bar.lock().expect("progress bar").inc(k as u64);
    }
    fn finish(&self) {
        self.bar.lock().expect("progress bar").finish_and_clear();
        if let Some((phase, t)) = self.started.lock().expect("phase").take() {
            let seconds = t.elapsed().as_secs_f64();
            self.phases
                .lock()
                .expect("phases")
                .push(Phase { phase, seconds });
        }
    }
}
