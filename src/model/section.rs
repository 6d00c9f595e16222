//! The section: support positions and heights, flange positions, and the finite-element mesh.

use serde::{Deserialize, Serialize};

use super::{ModelError, check_positive as positive, invalid as bad};

/// Layout of one section of rigid rail (study-file table `[section]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SectionSettings {
    /// Explicit span lengths from the first support [m], each > 0. When given, it replaces
    /// `regular_span_m`, `end_spans_m` and `supports`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spans_m: Option<Vec<f64>>,
    /// Length of the regular spans [m], > 0. Default 8.
    pub regular_span_m: f64,
    /// Spans at the start of the section, mirrored at its end [m]. Default [1, 3, 5].
    pub end_spans_m: Vec<f64>,
    /// Number of supports, including both end supports, ≥ 2. Default 50.
    pub supports: usize,
    /// Distance of the flange from the first support of a span that carries one [m], ≥ 0 and
    /// less than the span. Default 2.
    pub flange_offset_m: f64,
    /// Spans at least this long carry one flange [m]. Default 8 (the end spans carry none).
    pub flange_min_span_m: f64,
    /// Vertical stiffness of each support [N/m], > 0. Default 400e3.
    pub support_stiffness_n_per_m: f64,
    /// Nominal height of the intermediate supports above the nominal contact height [mm]. Default 0.
    pub nominal_height_mm: f64,
    /// Height of the two end supports above the nominal height [mm]. Default 20.
    pub end_height_offset_mm: f64,
    /// Stagger (lateral zig-zag) amplitude [mm], ≥ 0. Geometry only: it does not enter the 2D
    /// vertical dynamics. Default 200.
    pub stagger_mm: f64,
}

impl Default for SectionSettings {
    fn default() -> Self {
        Self {
            spans_m: None,
            regular_span_m: 8.0,
            end_spans_m: vec![1.0, 3.0, 5.0],
            supports: 50,
            flange_offset_m: 2.0,
            flange_min_span_m: 8.0,
            support_stiffness_n_per_m: 400e3,
            nominal_height_mm: 0.0,
            end_height_offset_mm: 20.0,
            stagger_mm: 200.0,
        }
    }
}

impl SectionSettings {
    /// Span lengths [m] implied by the settings.
    pub fn span_lengths(&self) -> Result<Vec<f64>, ModelError> {
        if let Some(s) = &self.spans_m {
            return Ok(s.clone());
        }
        let ends = self.end_spans_m.len();
        let n_spans = self.supports.saturating_sub(1);
        if self.supports < 2 || n_spans < 2 * ends {
            return Err(bad(
                "section.supports",
                self.supports,
                &format!("needs at least {} supports for the end spans", 2 * ends + 1),
            ));
        }
        let mut spans = self.end_spans_m.clone();
        spans.extend(std::iter::repeat_n(self.regular_span_m, n_spans - 2 * ends));
        spans.extend(self.end_spans_m.iter().rev());
        Ok(spans)
    }

    /// Checks every field; the error names the first offending key and value.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.spans_m.is_none() {
            positive("section.regular_span_m", self.regular_span_m)?;
            for (i, &s) in self.end_spans_m.iter().enumerate() {
                positive(&format!("section.end_spans_m[{i}]"), s)?;
            }
        }
        let spans = self.span_lengths()?;
        if spans.is_empty() {
            return Err(bad("section.spans_m", "[]", "needs at least one span"));
        }
        for (i, &s) in spans.iter().enumerate() {
            positive(&format!("section.spans_m[{i}]"), s)?;
        }
        if !(self.flange_offset_m.is_finite() && self.flange_offset_m >= 0.0) {
            return Err(bad(
                "section.flange_offset_m",
                self.flange_offset_m,
                "must be ≥ 0",
            ));
        }
        positive("section.flange_min_span_m", self.flange_min_span_m)?;
        if self.flange_offset_m >= self.flange_min_span_m {
            return Err(bad(
                "section.flange_offset_m",
                self.flange_offset_m,
                "must be shorter than section.flange_min_span_m",
            ));
        }
        positive(
            "section.support_stiffness_n_per_m",
            self.support_stiffness_n_per_m,
        )?;
        for (key, v) in [
            ("section.nominal_height_mm", self.nominal_height_mm),
            ("section.end_height_offset_mm", self.end_height_offset_mm),
        ] {
            if !v.is_finite() || v.abs() > 1000.0 {
                return Err(bad(key, v, "must be finite and within ±1000 mm"));
            }
        }
        if !(self.stagger_mm.is_finite() && self.stagger_mm >= 0.0) {
            return Err(bad("section.stagger_mm", self.stagger_mm, "must be ≥ 0"));
        }
        Ok(())
    }
}

/// A section in SI units: where the supports and flanges are and how high the supports stand.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Support positions [m], increasing, the first at 0.
    pub support_x: Vec<f64>,
    /// Nominal installed support heights [m] (offsets excluded).
    pub support_height: Vec<f64>,
    /// Support stiffness [N/m].
    pub support_stiffness: f64,
    /// Per-support factor on `support_stiffness` (an installed section's stiffness errors,
    /// kᵢ = k·factorᵢ); None: every support has `support_stiffness` exactly.
    pub stiffness_factor: Option<Vec<f64>>,
    /// Flange positions [m].
    pub flange_x: Vec<f64>,
}

impl Section {
    /// Builds the section from validated settings.
    pub fn new(s: &SectionSettings) -> Result<Self, ModelError> {
        s.validate()?;
        let spans = s.span_lengths()?;
        let mut support_x = vec![0.0];
        let mut flange_x = Vec::new();
        for &l in &spans {
            let x0 = *support_x.last().unwrap();
            if l >= s.flange_min_span_m - 1e-9 {
                flange_x.push(x0 + s.flange_offset_m);
            }
            support_x.push(x0 + l);
        }
        let n = support_x.len();
        let h = s.nominal_height_mm * 1e-3;
        let mut support_height = vec![h; n];
        support_height[0] = h + s.end_height_offset_mm * 1e-3;
        support_height[n - 1] = h + s.end_height_offset_mm * 1e-3;
        Ok(Self {
            support_x,
            support_height,
            support_stiffness: s.support_stiffness_n_per_m,
            stiffness_factor: None,
            flange_x,
        })
    }

    /// Number of supports.
    pub fn supports(&self) -> usize {
        self.support_x.len()
    }

    /// Total length [m].
    pub fn length(&self) -> f64 {
        *self.support_x.last().unwrap()
    }

    /// Stiffness of support `s` [N/m]: `support_stiffness`, times its factor when one is set.
    pub fn stiffness_of(&self, s: usize) -> f64 {
        match &self.stiffness_factor {
            Some(f) => self.support_stiffness * f[s],
            None => self.support_stiffness,
        }
    }

    /// Indices of the supports that receive installation errors (all but the two end supports).
    pub fn free_supports(&self) -> std::ops::Range<usize> {
        1..self.supports().saturating_sub(1)
    }
}

/// Finite-element mesh of a section: nodes at every support and flange, elements no longer
/// than the requested length, equal within each stretch between two such points.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Node positions [m], increasing.
    pub node_x: Vec<f64>,
    /// Node index of each support.
    pub support_node: Vec<usize>,
    /// Node index of each flange.
    pub flange_node: Vec<usize>,
}

/// The mesh's key points: every support and flange position, sorted, duplicates merged.
fn key_points(section: &Section) -> Vec<f64> {
    let mut keys: Vec<f64> = section
        .support_x
        .iter()
        .chain(&section.flange_x)
        .copied()
        .collect();
    keys.sort_by(f64::total_cmp);
    keys.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    keys
}

/// Elements of the stretch of length `len` between two key points.
fn stretch_elements(len: f64, element_length: f64) -> f64 {
    ((len / element_length) - 1e-9).ceil().max(1.0)
}

impl Mesh {
    /// The number of elements [`Mesh::new`] would make, counted without building the mesh (as
    /// a float: it may be far beyond any `usize` a mesh could hold).
    pub fn count(section: &Section, element_length: f64) -> f64 {
        key_points(section)
            .windows(2)
            .map(|w| stretch_elements(w[1] - w[0], element_length))
            .sum()
    }

    /// Meshes `section` with elements of at most `element_length` [m].
    pub fn new(section: &Section, element_length: f64) -> Self {
        let keys = key_points(section);
        let mut node_x = vec![keys[0]];
        for w in keys.windows(2) {
            let len = w[1] - w[0];
            let ne = stretch_elements(len, element_length) as usize;
            for k in 1..=ne {
                node_x.push(if k == ne {
                    w[1]
                } else {
                    w[0] + len * k as f64 / ne as f64
                });
            }
        }
        let find = |x: f64| {
            node_x
                .iter()
                .position(|&nx| (nx - x).abs() < 1e-9)
                .expect("key point is a node")
        };
        Self {
            support_node: section.support_x.iter().map(|&x| find(x)).collect(),
            flange_node: section.flange_x.iter().map(|&x| find(x)).collect(),
            node_x,
        }
    }

    /// The mesh of `moved`, a section whose supports and flanges are those of `section` (this
    /// mesh's section) moved along the track without changing their order: every stretch
    /// between two key points keeps its number of elements, its nodes spaced evenly over the
    /// moved stretch, so node and element indices are unchanged and a stretch whose ends did
    /// not move keeps its nodes bit for bit. None when the key points' order or count changes.
    pub fn follow(&self, section: &Section, moved: &Section) -> Option<Self> {
        let (old, new) = (key_points(section), key_points(moved));
        if old.len() != new.len() || new.windows(2).any(|w| w[1] <= w[0]) {
            return None;
        }
        let node_of = |x: f64| self.node_x.iter().position(|&nx| (nx - x).abs() < 1e-9);
        let key_nodes: Vec<usize> = old.iter().map(|&x| node_of(x)).collect::<Option<_>>()?;
        let mut node_x = vec![new[0]];
        for (w, n) in new.windows(2).zip(key_nodes.windows(2)) {
            let (len, ne) = (w[1] - w[0], n[1] - n[0]);
            for k in 1..=ne {
                node_x.push(if k == ne {
                    w[1]
                } else {
                    w[0] + len * k as f64 / ne as f64
                });
            }
        }
        let position = |x: &f64| new.iter().position(|k| k == x).map(|i| key_nodes[i]);
        Some(Self {
            support_node: moved
                .support_x
                .iter()
                .map(position)
                .collect::<Option<_>>()?,
            flange_node: moved.flange_x.iter().map(position).collect::<Option<_>>()?,
            node_x,
        })
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.node_x.len() - 1
    }

    /// Element containing `x`, searching forward from `hint` (the contact point only moves forward).
    pub fn locate(&self, x: f64, hint: usize) -> usize {
        let ne = self.elements();
        let mut e = hint.min(ne - 1);
        while e + 1 < ne && x >= self.node_x[e + 1] {
            e += 1;
        }
        while e > 0 && x < self.node_x[e] {
            e -= 1;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_section_geometry() {
        let s = Section::new(&SectionSettings::default()).unwrap();
        assert_eq!(s.supports(), 50);
        assert!((s.length() - 362.0).abs() < 1e-9);
        assert_eq!(&s.support_x[..5], &[0.0, 1.0, 4.0, 9.0, 17.0]);
        assert!((s.support_x[48] - 361.0).abs() < 1e-9);
        assert_eq!(s.flange_x.len(), 43);
        assert!((s.flange_x[0] - 11.0).abs() < 1e-12);
        assert_eq!(s.support_height[0], 0.02);
        assert_eq!(s.support_height[1], 0.0);
        let m = Mesh::new(&s, 0.2);
        assert_eq!(m.elements(), 1810);
        assert_eq!(Mesh::count(&s, 0.2), 1810.0);
        assert_eq!(m.support_node[3], 45);
        assert_eq!(m.locate(9.05, 0), 45);
        assert_eq!(m.locate(362.0, 10), 1809);
    }

    // What: `Mesh::count` against the mesh it counts. Setup: the paper section and one with
    // explicit, uneven spans and a flange at a support (offset 0), at element lengths from
    // 0.07 to 3 m. Goal: the count equals `Mesh::new(..).elements()` exactly, so the study's
    // element budget judges the mesh the model would build.
    #[test]
    fn count_equals_the_built_mesh() {
        let uneven = SectionSettings {
            spans_m: Some(vec![1.0, 3.3, 7.9, 12.25, 8.0, 0.4, 9.0]),
            flange_offset_m: 0.0,
            ..Default::default()
        };
        for settings in [SectionSettings::default(), uneven] {
            let s = Section::new(&settings).unwrap();
            for el in [0.07, 0.2, 0.33, 1.0, 3.0] {
                let m = Mesh::new(&s, el);
                assert_eq!(
                    Mesh::count(&s, el),
                    m.elements() as f64,
                    "element length {el}"
                );
            }
        }
    }

    #[test]
    fn too_few_supports_is_named() {
        let s = SectionSettings {
            supports: 5,
            ..Default::default()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("section.supports") && e.contains('5'), "{e}");
    }
}
