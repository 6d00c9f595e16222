//! As-built check and adjustment plan on the exact affine map: the verdict of a surveyed section
//! against the section-level limits, each support's share of its deviation, and the fewest
//! support corrections that make it pass, as a second-order cone programme solved by clarabel.
//! Pure: no files, no terminal.

pub mod limits;
pub mod settings;
pub mod socp;
pub mod verdict;

pub use limits::{LimitCheck, Margins, SectionLimits, StdLimit};
pub use settings::{PlanError, PlanSettings};
pub use socp::{Plan, PlanOutcome, SolverReport, plan};
pub use verdict::{Contribution, Verdict, contributions, verdict};

/// The predicted and direct indicators of a plan must agree to this [N] (in contact the map is
/// exact; the direct run differs only by round-off, ~1e-9 N).
pub const AGREE_N: f64 = 1e-6;
