//! Contact-force indicators over the window (EN 50317 / EN 50318 practice).

use serde::{Deserialize, Serialize};

use super::filter::{FiltFiltWorkspace, Iir};

/// Indicators of one simulation over the window. Forces in N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indicators {
    /// Largest raw contact force [N].
    pub max: f64,
    /// Smallest raw contact force [N].
    pub min: f64,
    /// Mean raw contact force [N].
    pub mean: f64,
    /// Population standard deviation of the raw contact force [N].
    pub std: f64,
    /// Largest filtered contact force [N].
    pub filtered_max: f64,
    /// Smallest filtered contact force [N].
    pub filtered_min: f64,
    /// Mean filtered contact force [N].
    pub filtered_mean: f64,
    /// Standard deviation of the filtered contact force [N].
    pub filtered_std: f64,
    /// Statistical maximum mean + 3 std of the raw force [N].
    pub stat_max: f64,
    /// Statistical minimum mean − 3 std of the raw force [N].
    pub stat_min: f64,
    /// Whether the contact force is zero at any record of the window.
    pub contact_loss: bool,
    /// Fraction of window records without contact, in [0, 1].
    pub loss_time_fraction: f64,
    /// Whether contact is lost at any record from the start to the end of the window.
    pub loss_any: bool,
    /// Position of the contact point at the first record without contact among those that
    /// `loss_any` judges [m]; None when `loss_any` is false.
    #[serde(default)]
    pub first_loss_x_m: Option<f64>,
}

/// max, min, mean, population std of a slice.
pub fn moments(x: &[f64]) -> (f64, f64, f64, f64) {
    let n = x.len() as f64;
    let mut mx = f64::NEG_INFINITY;
    let mut mn = f64::INFINITY;
    let mut s = 0.0;
    for &v in x {
        mx = mx.max(v);
        mn = mn.min(v);
        s += v;
    }
    let mean = s / n;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mx, mn, mean, var.sqrt())
}

impl Indicators {
    /// (mean, std, max, min) [N] of the raw window force, or of the filtered one.
    pub fn judged(&self, filtered: bool) -> (f64, f64, f64, f64) {
        if filtered {
            (
                self.filtered_mean,
                self.filtered_std,
                self.filtered_max,
                self.filtered_min,
            )
        } else {
            (self.mean, self.std, self.max, self.min)
        }
    }

    /// Assembles the indicators from the window moments (max, min, mean, std) of the raw and the
    /// filtered force, the fraction of window records without contact, and whether contact is lost
    /// anywhere before the window end.
    pub fn from_moments(
        raw: (f64, f64, f64, f64),
        filtered: (f64, f64, f64, f64),
        lost_fraction: f64,
        loss_any: bool,
    ) -> Self {
        let (max, min, mean, std) = raw;
        let (fmax, fmin, fmean, fstd) = filtered;
        Indicators {
            max,
            min,
            mean,
            std,
            filtered_max: fmax,
            filtered_min: fmin,
            filtered_mean: fmean,
            filtered_std: fstd,
            stat_max: mean + 3.0 * std,
            stat_min: mean - 3.0 * std,
            contact_loss: lost_fraction > 0.0,
            loss_time_fraction: lost_fraction,
            loss_any,
            first_loss_x_m: None,
        }
    }

    /// The ten force indicators [N] in a fixed order: max, min, mean, std, filtered max, min,
    /// mean, std, statistical max, min.
    pub fn forces(&self) -> [f64; 10] {
        [
            self.max,
            self.min,
            self.mean,
            self.std,
            self.filtered_max,
            self.filtered_min,
            self.filtered_mean,
            self.filtered_std,
            self.stat_max,
            self.stat_min,
        ]
    }
}

/// Which records can count as contact loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LossScope {
    /// First record whose force comes out of the contact law (1 for the ramp start, whose
    /// record 0 is set to zero force by construction): earlier records never count.
    pub law_from: usize,
    /// First record that counts for `loss_any`; the window start where that is earlier, so a
    /// loss in the window is always also a loss anywhere.
    pub any_from: usize,
}

/// Records that `loss_any` judges: from `scope.any_from` (or the window start, whichever is
/// first, but never before `scope.law_from`) to the window end.
fn any_range(window: &std::ops::Range<usize>, scope: LossScope) -> std::ops::Range<usize> {
    scope
        .any_from
        .min(window.start)
        .max(scope.law_from)
        .min(window.end)..window.end
}

/// First record without contact (force ≤ 0) among those `loss_any` judges, if any.
pub fn first_loss_record(
    force: &[f64],
    window: std::ops::Range<usize>,
    scope: LossScope,
) -> Option<usize> {
    let any = any_range(&window, scope);
    force[any.clone()]
        .iter()
        .position(|&f| f <= 0.0)
        .map(|p| any.start + p)
}

/// Indicators from the raw force of records 0..=last (`force`) and its filtered version.
/// `first_loss_x_m` stays None here (it needs the positions of the records: see
/// [`Simulator::indicators`](crate::sim::Simulator::indicators)).
pub fn from_series(
    force: &[f64],
    filtered: &[f64],
    window: std::ops::Range<usize>,
    scope: LossScope,
) -> Indicators {
    let w = &force[window.clone()];
    let counted = window.start.max(scope.law_from).min(window.end)..window.end;
    let lost = force[counted].iter().filter(|&&f| f <= 0.0).count();
    let any = any_range(&window, scope);
    Indicators::from_moments(
        moments(w),
        moments(&filtered[window.clone()]),
        lost as f64 / w.len() as f64,
        force[any].iter().any(|&f| f <= 0.0),
    )
}

/// Indicators of a raw force series (records 0..=last), filtering it with `filter`.
pub fn compute(
    force: &[f64],
    window: std::ops::Range<usize>,
    scope: LossScope,
    filter: &Iir,
) -> Indicators {
    let mut out = vec![0.0; force.len()];
    FiltFiltWorkspace::new(filter, force.len()).apply(force, &mut out);
    from_series(force, &out, window, scope)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_by_hand() {
        let (mx, mn, mean, std) = moments(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!((mx, mn, mean), (4.0, 1.0, 2.5));
        assert!((std - 1.25f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn loss_counted_in_window_only() {
        let f = [0.0, 5.0, 0.0, 6.0, 7.0, 0.0];
        let all = LossScope {
            law_from: 0,
            any_from: 0,
        };
        let i = from_series(&f, &f, 1..5, all);
        assert!(i.contact_loss);
        assert!((i.loss_time_fraction - 0.25).abs() < 1e-15);
        assert!(i.loss_any);
        let j = from_series(&f, &f, 3..5, all);
        assert!(!j.contact_loss && j.loss_any);
        // a ramp start touches at zero force at record 0: not a loss
        let ramp = LossScope {
            law_from: 1,
            any_from: 2,
        };
        let g = [0.0, 5.0, 6.0];
        let k = from_series(&g, &g, 1..3, ramp);
        assert!(!k.loss_any);
        // a window that starts at record 0 of a ramp start: record 0 is not a loss either
        let k = from_series(&g, &g, 0..3, ramp);
        assert!(!k.contact_loss && k.loss_time_fraction == 0.0 && !k.loss_any);
        // a loss in the window counts for loss_any even before any_from
        let h = [0.0, 0.0, 6.0];
        let k = from_series(&h, &h, 0..3, ramp);
        assert!(k.contact_loss && k.loss_any);
        // the first loss is the first record loss_any judges, and exists exactly with loss_any
        assert_eq!(first_loss_record(&h, 0..3, ramp), Some(1));
        assert_eq!(first_loss_record(&g, 1..3, ramp), None);
        assert_eq!(first_loss_record(&f, 1..5, all), Some(0));
        assert_eq!(first_loss_record(&f, 3..5, all), Some(0));
        let late = LossScope {
            law_from: 0,
            any_from: 3,
        };
        assert_eq!(first_loss_record(&f, 4..5, late), None);
        assert!(!from_series(&f, &f, 4..5, late).loss_any);
    }
}
