//! Classes of supports (`[[errors.classes]]`) resolved on a section: which interior supports each
//! class holds. A support matched by several classes belongs to the first of them; the interior
//! supports of no class form the implicit class "other" with ratio 1.

use serde::{Deserialize, Serialize};

use crate::model::{ModelError, Section, invalid};
use crate::study::{ClassRule, ClassSettings};

/// Name of the implicit class of the supports in no listed class.
pub const OTHER: &str = "other";

/// One resolved class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupportClass {
    /// Its name (`OTHER` for the implicit class).
    pub name: String,
    /// Its members: support numbers counted from 0 at the section start.
    pub supports: Vec<usize>,
    /// ρ: the class's std over σ.
    pub sigma_ratio: f64,
}

/// The classes of `settings` on `section`, then "other" when some interior support is in none;
/// empty when `settings` is. The error names the class key of a support outside the interior.
pub(crate) fn resolve(
    settings: &[ClassSettings],
    section: &Section,
) -> Result<Vec<SupportClass>, ModelError> {
    if settings.is_empty() {
        return Ok(Vec::new());
    }
    crate::study::error_structure::check_class_supports(settings, section.supports())?;
    let free = section.free_supports();
    let mut taken = vec![false; section.supports()];
    let mut out = Vec::new();
    for c in settings {
        let wanted = match (&c.supports, c.rule) {
            (Some(s), _) => s.clone(),
            (None, Some(rule)) => by_rule(rule, section),
            (None, None) => Vec::new(),
        };
        let mut members: Vec<usize> = wanted.into_iter().filter(|&k| !taken[k]).collect();
        members.sort_unstable();
        members.dedup();
        for &k in &members {
            taken[k] = true;
        }
        out.push(SupportClass {
            name: c.name.clone(),
            supports: members,
            sigma_ratio: c.sigma_ratio,
        });
    }
    if let Some(i) = out.iter().position(|c| c.supports.is_empty()) {
        return Err(invalid(
            &format!("errors.classes[{i}]"),
            &settings[i].name,
            "holds no support of this section: each of its supports is in an earlier class (a \
             support belongs to the first class that names it)",
        ));
    }
    let rest: Vec<usize> = free.filter(|&k| !taken[k]).collect();
    if !rest.is_empty() {
        out.push(SupportClass {
            name: OTHER.into(),
            supports: rest,
            sigma_ratio: 1.0,
        });
    }
    Ok(out)
}

/// The interior supports a rule picks on `section`.
fn by_rule(rule: ClassRule, section: &Section) -> Vec<usize> {
    let x = &section.support_x;
    let free = section.free_supports();
    match rule {
        ClassRule::EndSpans => {
            let longest = x.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            let short = |k: usize| x[k + 1] - x[k] < longest - 1e-9;
            free.filter(|&k| short(k - 1) || short(k)).collect()
        }
        ClassRule::FlangeAdjacent => {
            let mut v: Vec<usize> = section
                .flange_x
                .iter()
                .map(|&f| {
                    free.clone()
                        .min_by(|&a, &b| (x[a] - f).abs().total_cmp(&(x[b] - f).abs()))
                        .unwrap_or(free.start)
                })
                .collect();
            v.sort_unstable();
            v.dedup();
            v
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SectionSettings;

    fn paper() -> Section {
        Section::new(&SectionSettings::default()).unwrap()
    }

    // What: the rules on the paper section (spans 1, 3, 5, 43 × 8, 5, 3, 1 m; a flange 2 m into
    // every 8 m span). Goal: end-spans = supports 1, 2, 3 and 46, 47, 48; flange-adjacent = the
    // first support of every regular span, 3 … 45; the first class keeps support 3.
    #[test]
    fn paper_section_rules() {
        let s = paper();
        assert_eq!(by_rule(ClassRule::EndSpans, &s), vec![1, 2, 3, 46, 47, 48]);
        assert_eq!(
            by_rule(ClassRule::FlangeAdjacent, &s),
            (3..=45).collect::<Vec<_>>()
        );
        let classes = [
            ClassSettings {
                name: "ends".into(),
                supports: None,
                rule: Some(ClassRule::EndSpans),
                sigma_ratio: 0.5,
            },
            ClassSettings {
                name: "flanges".into(),
                supports: None,
                rule: Some(ClassRule::FlangeAdjacent),
                sigma_ratio: 2.0,
            },
        ];
        let r = resolve(&classes, &s).unwrap();
        assert_eq!(r[0].supports, vec![1, 2, 3, 46, 47, 48]);
        assert_eq!(r[1].supports, (4..=45).collect::<Vec<_>>());
        assert_eq!(
            r.len(),
            2,
            "every interior support is in a class: no 'other'"
        );
    }

    // What: a support number outside the interior. Goal: refused, naming the key and the range.
    #[test]
    fn end_support_is_refused() {
        let c = [ClassSettings {
            name: "x".into(),
            supports: Some(vec![0]),
            rule: None,
            sigma_ratio: 1.0,
        }];
        let e = resolve(&c, &paper()).unwrap_err().to_string();
        assert!(
            e.contains("errors.classes[0].supports") && e.contains("1 … 48"),
            "{e}"
        );
    }
}
