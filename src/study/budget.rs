//! Size budgets of a study: the rail elements and the time steps of one simulation, counted
//! arithmetically from the settings before anything large is built, so a study whose model or
//! run would not fit (e.g. `run.speed_kmh = 0.001`, `rail.element_length_m = 1e-5`) is refused
//! up front with its key, its value and what it would take, instead of exhausting the memory or
//! running for hours.

use crate::model::{Mesh, ModelError, Section, SectionSettings, invalid};
use crate::sim::{ModelSettings, run_extent};
use crate::units::short;

/// Most rail elements of a study's mesh: 50 000, about 28× the paper section's 1 810 (0.2 m
/// elements on 362 m). Building the modal model takes about 18 kB per element (measured: 0.31 GB
/// at 18 100 elements, 0.85 GB and 7.2 s at 48 270), so about 0.9 GB at the budget.
pub const MAX_ELEMENTS: usize = 50_000;

/// Most time steps of one simulation: 600 000, about 31× the paper case's 19 551 (0.5 ms at
/// 130 km/h over 353 m), so that the paper's 50 supports at the budget (29.4 million
/// lane-steps) stay within [`MAX_LANE_STEPS`]. The affine surrogate of `montecarlo`,
/// `tolerance` and `spans` holds about 68 bytes per time step and lane (measured: 0.68 GB at
/// 195 508 steps and 49 lanes), so about 2.0 GB at the budget on the paper's 50 supports.
pub const MAX_STEPS: usize = 600_000;

/// Most time steps × surrogate lanes of a study: 30 million, 31× the paper case's 0.96 million
/// (19 551 steps × 49 lanes). A whole run takes about 107 bytes per lane-step (surrogate, modal
/// basis and the run's copies; measured in the review of issue 20: 4.8 GB RSS for `montecarlo
/// --samples 100` of 900 supports at 1 m spans, 49 957 steps × 899 lanes = 44.9 million), so
/// about 3.2 GB at the budget, under the 4 GiB memory budget of a run. `montecarlo`,
/// `tolerance`, `asbuilt` and `spans` build the surrogate; a study is held to it for every
/// command, so `check` judges it once. Before (issue 20), 2 000 supports at 1 m spans (110 880
/// steps × 1 999 lanes, 15 GB) passed `check` and aborted on allocation in the run, and at 49
/// million 900 supports passed and took 4.8 GB.
pub const MAX_LANE_STEPS: usize = 30_000_000;

/// Memory of the affine surrogate per time step and lane [bytes] (measured, modal solver).
const SURROGATE_BYTES_PER_STEP_LANE: f64 = 68.0;

/// Memory of a whole surrogate run per lane and time step [bytes] (measured: see
/// [`MAX_LANE_STEPS`]).
const RUN_BYTES_PER_LANE_STEP: f64 = 107.0;

/// Memory of the model build per rail element [bytes] (measured, modal solver).
const BUILD_BYTES_PER_ELEMENT: f64 = 18e3;

/// Counts a study's budgets judge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Rail elements of the mesh.
    pub elements: usize,
    /// Time steps of one simulation.
    pub steps: usize,
}

fn gib(bytes: f64) -> String {
    let g = bytes / f64::from(1u32 << 30);
    if g < 1e4 {
        format!("{g:.1} GiB")
    } else {
        format!("{g:.1e} GiB")
    }
}

/// A count in plain digits below 1e9, in scientific notation beyond.
fn count(n: f64) -> String {
    if n < 1e9 {
        format!("{n:.0}")
    } else {
        format!("{n:.2e}")
    }
}

/// `x` > 0 rounded up to three significant digits, written with just those digits.
fn up3(x: f64) -> String {
    let mag = x.log10().floor() as i32;
    let e = 10f64.powi(mag - 2);
    let v = (x / e).ceil() * e;
    let decimals = (2 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Refuses a section with more spans than the element budget allows (each span takes at least
/// one element) before its span list is built: `section.supports = 1e12` would otherwise try to
/// allocate the list. Checked first of the `[section]` table.
pub fn check_spans(s: &SectionSettings) -> Result<(), ModelError> {
    let spans = match &s.spans_m {
        Some(l) => l.len(),
        None => s.supports.saturating_sub(1),
    };
    if spans > MAX_ELEMENTS {
        let key = if s.spans_m.is_some() {
            "section.spans_m"
        } else {
            "section.supports"
        };
        let value = match &s.spans_m {
            Some(l) => format!("{} spans", l.len()),
            None => s.supports.to_string(),
        };
        return Err(invalid(
            key,
            value,
            &format!(
                "{spans} spans of at least one rail element each exceed the budget of \
                 {MAX_ELEMENTS} elements per study (docs/reference/study-file.md, size budgets)"
            ),
        ));
    }
    Ok(())
}

/// Counts the rail elements and time steps of `s` without building the model and refuses a
/// study beyond [`MAX_ELEMENTS`] or [`MAX_STEPS`], naming the key, its value, the count, the
/// memory it would take and the value that would fit. Also checks what the counts need: the
/// section, the window and the start position (the model build would refuse them the same way).
pub fn check(s: &ModelSettings) -> Result<Size, ModelError> {
    check_spans(&s.section)?;
    let section = Section::new(&s.section)?;
    let len = section.length();
    let el = s.rail.element_length_m;
    let elements = Mesh::count(&section, el);
    if elements > MAX_ELEMENTS as f64 {
        // stretches between key points (supports, flanges) each add at most one element to
        // length / element_length
        let stretches = Mesh::count(&section, f64::INFINITY);
        let fit = up3(len / (MAX_ELEMENTS as f64 - stretches).max(1.0));
        return Err(invalid(
            "rail.element_length_m",
            format!("{} m", short(el)),
            &format!(
                "{} rail elements on the {len} m section exceed the budget of {MAX_ELEMENTS} \
                 elements per study (the model build would take about {}, {} kB per element); \
                 use element_length_m ≥ {fit} m (docs/reference/study-file.md, size budgets)",
                count(elements),
                gib(elements * BUILD_BYTES_PER_ELEMENT),
                BUILD_BYTES_PER_ELEMENT / 1e3,
            ),
        ));
    }
    let ext = run_extent(s, &section)?;
    if ext.steps > MAX_STEPS as f64 {
        let run = &s.run;
        let d = crate::sim::RunSettings::default();
        let distance = ext.x_end - ext.x_start;
        let lanes = section.supports().saturating_sub(1).max(1) as f64;
        let memory = gib(ext.steps * lanes * SURROGATE_BYTES_PER_STEP_LANE);
        // name the key further below its default: the one that made the steps many
        let (key, value, fit) = if run.speed_kmh / d.speed_kmh <= run.dt_ms / d.dt_ms {
            let v = up3(distance / (MAX_STEPS as f64 * run.dt()) * 3.6);
            (
                "run.speed_kmh",
                format!("{} km/h", short(run.speed_kmh)),
                format!(
                    "use speed_kmh ≥ {v} km/h at dt_ms = {} ms, or a larger dt_ms",
                    short(run.dt_ms)
                ),
            )
        } else {
            let v = up3(distance / (MAX_STEPS as f64 * run.speed()) * 1e3);
            (
                "run.dt_ms",
                format!("{} ms", short(run.dt_ms)),
                format!(
                    "use dt_ms ≥ {v} ms at speed_kmh = {} km/h, or a higher speed",
                    short(run.speed_kmh)
                ),
            )
        };
        return Err(invalid(
            key,
            value,
            &format!(
                "{} time steps of {} ms at {} km/h over {:.3} m (x = {:.3} to {:.3} m) exceed \
                 the budget of {MAX_STEPS} steps per simulation (the surrogate of montecarlo, \
                 tolerance and spans would hold about {memory}, {SURROGATE_BYTES_PER_STEP_LANE} \
                 bytes per step and each of its {lanes} lanes); {fit} (docs/reference/study-file.md, \
                 size budgets)",
                count(ext.steps),
                short(run.dt_ms),
                short(run.speed_kmh),
                distance,
                ext.x_start,
                ext.x_end,
            ),
        ));
    }
    check_lanes(s, &section, ext.steps)?;
    Ok(Size {
        elements: elements as usize,
        steps: ext.steps as usize,
    })
}

/// Refuses a study whose surrogate (one lane per support but one, `steps` records each) is
/// beyond [`MAX_LANE_STEPS`], naming the key that sets the supports.
fn check_lanes(s: &ModelSettings, section: &Section, steps: f64) -> Result<(), ModelError> {
    let lanes = section.supports().saturating_sub(1).max(1) as f64;
    if lanes * steps <= MAX_LANE_STEPS as f64 {
        return Ok(());
    }
    let (key, value) = match &s.section.spans_m {
        Some(l) => ("section.spans_m", format!("{} spans", l.len())),
        None => ("section.supports", s.section.supports.to_string()),
    };
    Err(invalid(
        key,
        value,
        &format!(
            "{lanes} surrogate lanes × {} time steps = {} exceed the budget of {MAX_LANE_STEPS} \
             lane-steps per study (a run of montecarlo, tolerance, asbuilt or spans would take \
             about {}, {RUN_BYTES_PER_LANE_STEP} bytes per lane-step); use fewer supports, a \
             larger run.dt_ms or a higher run.speed_kmh (docs/reference/study-file.md, size \
             budgets)",
            count(steps),
            count(lanes * steps),
            gib(lanes * steps * RUN_BYTES_PER_LANE_STEP),
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    // What: the suggested values of the budget messages. Setup: numbers across magnitudes.
    // Goal: rounded up (never below what fits) to three significant digits, no float noise
    // such as 2.5500000000000003.
    #[test]
    fn suggestions_round_up_to_three_digits() {
        assert_eq!(up3(2.5416), "2.55");
        assert_eq!(up3(0.0072513), "0.00726");
        assert_eq!(up3(0.00978), "0.00978");
        assert_eq!(up3(1234.5), "1240");
    }

    // What: the budgets against the paper study and studies just beyond them. Setup: the
    // default model (19 551 steps, 1 810 elements); dt_ms and element_length_m scaled to give
    // about 1.02 × each budget; then the suggested values. Goal: the paper study passes with
    // its counts; each study beyond is refused naming its key, and the suggested value fits.
    #[test]
    fn paper_passes_and_just_beyond_is_refused() {
        let m = ModelSettings::default();
        assert_eq!(
            check(&m).unwrap(),
            Size {
                elements: 1810,
                steps: 19_551
            }
        );
        let mut d = m.clone();
        d.run.dt_ms = 0.5 * 19_551.0 / (1.02 * MAX_STEPS as f64);
        let e = check(&d).unwrap_err().to_string();
        assert!(
            e.starts_with("run.dt_ms = ") && e.contains("time steps"),
            "{e}"
        );
        let fit: f64 = e
            .split("dt_ms ≥ ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        d.run.dt_ms = fit;
        assert!(check(&d).unwrap().steps <= MAX_STEPS);
        let mut r = m.clone();
        r.rail.element_length_m = 0.2 * 1810.0 / (1.02 * MAX_ELEMENTS as f64);
        let e = check(&r).unwrap_err().to_string();
        assert!(
            e.starts_with("rail.element_length_m = ") && e.contains("elements"),
            "{e}"
        );
        let fit: f64 = e
            .split("element_length_m ≥ ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        r.rail.element_length_m = fit;
        assert!(check(&r).unwrap().elements <= MAX_ELEMENTS);
    }
}
