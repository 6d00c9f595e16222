//! Study files: one TOML file describes a whole study. Every key has the docs/model.md default, so a
//! study file writes only what differs. Units are in the key names.

pub mod assembly_errors;
pub mod bounds;
pub mod budget;
pub mod error_structure;
pub mod errors;
pub mod offsets;
pub mod spans;
pub mod warnings;

use serde::{Deserialize, Serialize};

pub use assembly_errors::{MultiFidelitySettings, PositionErrors, StiffnessErrors};
pub use budget::{MAX_ELEMENTS, MAX_STEPS};
pub use error_structure::{
    AllocationSettings, ClassRule, ClassSettings, Correlation, FittedErrors, LongWaveSettings,
    Objective, SurveyFitSettings,
};
pub use errors::{Distribution, ErrorSettings, JudgedIndicators, LimitSettings};

use crate::model::{
    ContactSettings, DampingSettings, FlangeSettings, ModelError, PantographSettings, RailSettings,
    SectionSettings,
};
use crate::sim::{ModelSettings, RunSettings, WindowSettings};
use spans::SpansSettings;

/// Longest study name [characters]: the name becomes the results folder `reports/<name>/`
/// (and `.partial-…` folders beside its files), and file systems allow 255 bytes per name.
pub const MAX_NAME_LEN: usize = 100;

/// `name` quoted as a message echoes it: at most 40 characters, then the count.
fn short_name(name: &str) -> String {
    let n = name.chars().count();
    if n <= 40 {
        format!("{name:?}")
    } else {
        let head: String = name.chars().take(40).collect();
        format!("{head:?}… ({n} characters)")
    }
}

/// The study-file format this version reads.
pub const STUDY_FORMAT: u32 = 1;

/// A whole study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Study {
    /// Version of the study-file format: 1 (optional; another number is refused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub format: Option<u32>,
    /// Name of the study; results go to `reports/<name>/` by default. Letters, digits, `-`, `_`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// `[section]`: layout, supports, flanges, heights.
    pub section: SectionSettings,
    /// `[rail]`: cross-section, mesh, gravity.
    pub rail: RailSettings,
    /// `[flange]`.
    pub flange: FlangeSettings,
    /// `[damping]`: Rayleigh damping of the rail.
    pub damping: DampingSettings,
    /// `[pantograph]`.
    pub pantograph: PantographSettings,
    /// `[contact]`.
    pub contact: ContactSettings,
    /// `[run]`: speed, start, time step, integrator, solver.
    pub run: RunSettings,
    /// `[window]`: evaluation window and filter.
    pub window: WindowSettings,
    /// `[errors]`: installation errors for the Monte Carlo.
    pub errors: ErrorSettings,
    /// `[limits]`: acceptance limits (read by the tolerance search).
    pub limits: LimitSettings,
    /// `[spans]`: layouts and operating parameters of a span study (read by `ocrtol spans`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spans: Option<SpansSettings>,
    /// `[derived]`: the values ocrtol derived from the study, written into study.resolved.toml
    /// for reading (start position, window, modes, version, command line). Accepted and ignored
    /// when read back: they are derived afresh.
    #[serde(skip_serializing)]
    pub derived: Option<toml::Table>,
}

impl Default for Study {
    fn default() -> Self {
        Self {
            format: None,
            name: "study".into(),
            description: String::new(),
            section: Default::default(),
            rail: Default::default(),
            flange: Default::default(),
            damping: Default::default(),
            pantograph: Default::default(),
            contact: Default::default(),
            run: Default::default(),
            window: Default::default(),
            errors: Default::default(),
            limits: Default::default(),
            spans: None,
            derived: None,
        }
    }
}

/// Errors of the study layer.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The file is not valid TOML or does not match the schema (unknown key, wrong type).
    #[error("{0}")]
    Parse(String),
    /// A value is out of range.
    #[error(transparent)]
    Invalid(#[from] ModelError),
}

impl Study {
    /// Parses a study from TOML text (no validation of ranges).
    pub fn from_toml(text: &str) -> Result<Self, StudyError> {
        toml::from_str(text).map_err(|e| StudyError::Parse(e.to_string().trim_end().to_string()))
    }

    /// The fully resolved study as TOML (every default written out).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a study serialises")
    }

    /// Checks the ranges of every key that does not need the built model.
    pub fn validate(&self) -> Result<(), StudyError> {
        if let Some(f) = self.format
            && f != STUDY_FORMAT
        {
            return Err(ModelError::Invalid {
                key: "format".into(),
                value: f.to_string(),
                why: format!(
                    "this ocrtol reads study format {STUDY_FORMAT}; write format = {STUDY_FORMAT} \
                     or leave the key out"
                ),
            }
            .into());
        }
        if self.name.is_empty()
            || self.name.len() > MAX_NAME_LEN
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(ModelError::Invalid {
                key: "name".into(),
                value: short_name(&self.name),
                why: format!(
                    "must be 1 to {MAX_NAME_LEN} characters, only letters, digits, '-' and '_' \
                     (it names the results folder)"
                ),
            }
            .into());
        }
        budget::check_spans(&self.section)?;
        self.section.validate()?;
        self.rail.validate()?;
        self.flange.validate()?;
        self.damping.validate()?;
        self.pantograph.validate()?;
        self.contact.validate()?;
        self.run.validate()?;
        self.errors.validate()?;
        error_structure::check_class_supports(
            &self.errors.classes,
            self.section.span_lengths()?.len() + 1,
        )?;
        self.limits.validate()?;
        if let Some(s) = &self.spans {
            s.validate()?;
        }
        bounds::check(self)?;
        budget::check(&self.model())?;
        Ok(())
    }

    /// The tables a single simulation depends on.
    pub fn model(&self) -> ModelSettings {
        ModelSettings {
            section: self.section.clone(),
            rail: self.rail.clone(),
            flange: self.flange.clone(),
            damping: self.damping.clone(),
            pantograph: self.pantograph.clone(),
            contact: self.contact.clone(),
            run: self.run.clone(),
            window: self.window.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_is_the_paper_case() {
        let s = Study::from_toml("").unwrap();
        assert_eq!(s, Study::default());
        s.validate().unwrap();
        let back = Study::from_toml(&s.to_toml()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn derived_table_is_accepted_and_ignored() {
        let s = Study::from_toml("[derived]\nx_start_m = 3.0\nmodal_modes = 7\n").unwrap();
        assert!(s.derived.is_some());
        s.validate().unwrap();
        assert_eq!(s.model(), Study::default().model());
        assert!(!s.to_toml().contains("derived"));
    }

    #[test]
    fn unknown_key_is_named() {
        let e = Study::from_toml("[run]\nspeed_kmhh = 100\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("speed_kmhh"), "{e}");
    }

    #[test]
    fn wrong_type_shows_value() {
        let e = Study::from_toml("[run]\nspeed_kmh = \"fast\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("fast") && e.contains("line 2"), "{e}");
    }
}
