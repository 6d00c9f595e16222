//! The one observer of long computations (the shape of argmin's `Observe`): a computation in
//! phases reports when a phase of `total` items starts, as items finish, and when it ends. The
//! command line shows it as progress bars (`app`); [`Silent`] ignores it; [`Recorder`] keeps
//! what it saw (tests). Observers are called from worker threads, so they are `Sync`.

use std::sync::Mutex;

/// Observer of a computation in phases.
pub trait Observe: Sync {
    /// A phase of `total` items begins.
    fn start(&self, _phase: &str, _total: usize) {}
    /// `k` more items of the phase are done.
    fn inc(&self, _k: usize) {}
    /// The phase is over.
    fn finish(&self) {}
}

/// An observer that ignores everything.
pub struct Silent;

impl Observe for Silent {}

/// One call an observer received.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// `start(phase, total)`.
    Start(String, usize),
    /// `inc(k)`.
    Inc(usize),
    /// `finish()`.
    Finish,
}

/// An observer that records every call, in order.
#[derive(Debug, Default)]
pub struct Recorder {
    events: Mutex<Vec<Event>>,
}

impl Recorder {
    /// The calls received so far.
    pub fn events(&self) -> Vec<Event> {
        self.events.lock().expect("recorder").clone()
    }

    /// The phases started, in order, with their totals.
    pub fn phases(&self) -> Vec<(String, usize)> {
        self.events()
            .into_iter()
            .filter_map(|e| match e {
                Event::Start(p, n) => Some((p, n)),
                _ => None,
            })
            .collect()
    }

    fn push(&self, e: Event) {
        self.events.lock().expect("recorder").push(e);
    }
}

impl Observe for Recorder {
    fn start(&self, phase: &str, total: usize) {
        self.push(Event::Start(phase.into(), total));
    }
    fn inc(&self, k: usize) {
        self.push(Event::Inc(k));
    }
    fn finish(&self) {
        self.push(Event::Finish);
    }
}
