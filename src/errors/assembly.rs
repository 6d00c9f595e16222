//! Errors that change the system matrices (issue 23): each interior support's stiffness
//! kᵢ = k·(1 + cv·uᵢ), its position xᵢ + σ_s·u′ᵢ along the track (the section ends fixed), and
//! each flange's position f_j + σ_f·u″_j. Every u is a standard normal clamped to ±4
//! ([`TRUNCATE_AT`]) and comes from the sample's own stream, independent of the height draws;
//! sample i draws every u of every type, whatever types are switched on, so a study's table of
//! levels compares the same installations scaled (common random numbers). The parameters θ of
//! a sample are these scaled draws of the types switched on, in the order stiffness, support
//! position, flange position. Pure: no files, no terminal.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};

use crate::model::{ModelError, Section, invalid};
use crate::study::ErrorSettings;
use crate::study::assembly_errors::TRUNCATE_AT;

/// Mixed into the study seed for the streams of these draws (the bytes of "ASSEMBLY"), so
/// they are independent of the height draws of the same sample.
const SEED_SALT: u64 = 0x4153_5345_4D42_4C59;

/// A move of a key point (support or flange) may take at most this share of the shorter
/// stretch beside it: two neighbours moving towards each other keep half of it.
pub const MAX_MOVE_SHARE: f64 = 0.25;

/// What one parameter of θ is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Relative stiffness error ε of support `.0` (its number from the section start) [-].
    Stiffness(usize),
    /// Position error of support `.0` along the track [m].
    SupportPosition(usize),
    /// Position error of flange `.0` (counted from the section start) [m].
    FlangePosition(usize),
}

/// The levels of the three error types: stiffness cv [-], support and flange position σ [m].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Levels {
    /// Stiffness coefficient of variation [-].
    pub cv: f64,
    /// Support position std [m].
    pub support_sigma: f64,
    /// Flange position std [m].
    pub flange_sigma: f64,
}

impl Levels {
    /// The levels a study's `[errors]` sets (0 where absent).
    pub fn of(e: &ErrorSettings) -> Self {
        Self {
            cv: e.support_stiffness.as_ref().map_or(0.0, |s| s.cv),
            support_sigma: e
                .support_position
                .as_ref()
                .map_or(0.0, |p| p.sigma_mm * 1e-3),
            flange_sigma: e
                .flange_position
                .as_ref()
                .map_or(0.0, |p| p.sigma_mm * 1e-3),
        }
    }

    /// Whether every level is 0.
    pub fn is_zero(&self) -> bool {
        self.cv == 0.0 && self.support_sigma == 0.0 && self.flange_sigma == 0.0
    }
}

/// The assembly errors of one section.
#[derive(Debug, Clone)]
pub struct AssemblyErrors {
    seed: u64,
    nominal: Section,
    free: Vec<usize>,
    levels: Levels,
    params: Vec<Param>,
}

impl AssemblyErrors {
    /// The errors of `settings` on `section`; refuses a position σ for which a clamped draw
    /// could move a support or flange by more than [`MAX_MOVE_SHARE`] of a stretch beside it,
    /// naming the key.
    pub fn new(settings: &ErrorSettings, section: &Section) -> Result<Self, ModelError> {
        let e = Self {
            seed: settings.seed,
            nominal: section.clone(),
            free: section.free_supports().collect(),
            levels: Levels::of(settings),
            params: Vec::new(),
        };
        e.check(
            "errors.support_position.sigma_mm",
            e.levels.support_sigma,
            e.support_room(),
        )?;
        e.check(
            "errors.flange_position.sigma_mm",
            e.levels.flange_sigma,
            e.flange_room(),
        )?;
        Ok(e.at(e.levels))
    }

    /// The same installations at other levels (the draws u unchanged) over the same
    /// parameters (a type switched off at the study's level stays off; one at level 0 keeps
    /// its parameters at θ = 0); the levels must pass [`check_levels`](Self::check_levels).
    pub fn with_levels(&self, levels: Levels) -> Self {
        Self {
            levels,
            ..self.clone()
        }
    }

    fn at(&self, levels: Levels) -> Self {
        let mut params = Vec::new();
        if levels.cv > 0.0 {
            params.extend(self.free.iter().map(|&s| Param::Stiffness(s)));
        }
        if levels.support_sigma > 0.0 {
            params.extend(self.free.iter().map(|&s| Param::SupportPosition(s)));
        }
        if levels.flange_sigma > 0.0 {
            params.extend((0..self.nominal.flange_x.len()).map(Param::FlangePosition));
        }
        Self {
            levels,
            params,
            ..self.clone()
        }
    }

    /// Checks levels against the section (as [`new`](Self::new) does), naming the key.
    pub fn check_levels(&self, levels: Levels) -> Result<(), ModelError> {
        self.check(
            "errors.support_position.sigma_mm",
            levels.support_sigma,
            self.support_room(),
        )?;
        self.check(
            "errors.flange_position.sigma_mm",
            levels.flange_sigma,
            self.flange_room(),
        )
    }

    fn check(&self, key: &str, sigma: f64, room: f64) -> Result<(), ModelError> {
        if TRUNCATE_AT * sigma > MAX_MOVE_SHARE * room {
            return Err(invalid(
                key,
                sigma * 1e3,
                &format!(
                    "must be at most {} mm on this section: a draw of {TRUNCATE_AT} std may move \
                     a support or flange by at most {} % of the shortest stretch beside it \
                     ({} m), so that no span collapses and nothing changes order",
                    crate::units::short(MAX_MOVE_SHARE * room / TRUNCATE_AT * 1e3),
                    MAX_MOVE_SHARE * 100.0,
                    crate::units::short(room)
                ),
            ));
        }
        Ok(())
    }

    /// The shortest stretch between key points (supports, flanges) beside an interior support [m].
    fn support_room(&self) -> f64 {
        let keys = self.keys();
        self.free
            .iter()
            .map(|&s| stretch_beside(&keys, self.nominal.support_x[s]))
            .fold(f64::INFINITY, f64::min)
    }

    /// The shortest stretch beside a flange [m] (∞ without flanges).
    fn flange_room(&self) -> f64 {
        let keys = self.keys();
        self.nominal
            .flange_x
            .iter()
            .map(|&x| stretch_beside(&keys, x))
            .fold(f64::INFINITY, f64::min)
    }

    fn keys(&self) -> Vec<f64> {
        let mut k: Vec<f64> = self
            .nominal
            .support_x
            .iter()
            .chain(&self.nominal.flange_x)
            .copied()
            .collect();
        k.sort_by(f64::total_cmp);
        k
    }

    /// The levels.
    pub fn levels(&self) -> Levels {
        self.levels
    }

    /// Whether no error type is switched on (θ is empty).
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// The parameters θ, in order.
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// The clamped standard draws u of sample `i`: stiffness, then support position (one per
    /// interior support each), then flange position (one per flange).
    fn unit_draws(&self, i: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ SEED_SALT);
        rng.set_stream(i);
        let n = 2 * self.free.len() + self.nominal.flange_x.len();
        (0..n)
            .map(|_| {
                let u: f64 = StandardNormal.sample(&mut rng);
                u.clamp(-TRUNCATE_AT, TRUNCATE_AT)
            })
            .collect()
    }

    /// θ of sample `i` (in the order of [`params`](Self::params)) [-, m].
    pub fn theta(&self, i: u64) -> Vec<f64> {
        let u = self.unit_draws(i);
        let nf = self.free.len();
        let slot = |s: usize| {
            self.free
                .iter()
                .position(|&f| f == s)
                .expect("free support")
        };
        self.params
            .iter()
            .map(|p| match *p {
                Param::Stiffness(s) => self.levels.cv * u[slot(s)],
                Param::SupportPosition(s) => self.levels.support_sigma * u[nf + slot(s)],
                Param::FlangePosition(f) => self.levels.flange_sigma * u[2 * nf + f],
            })
            .collect()
    }

    /// The installed section of parameters `theta` (any values, e.g. a finite-difference step):
    /// the nominal section with the stiffness factors and moves applied. Every parameter 0
    /// gives the nominal section's positions bit for bit.
    pub fn section(&self, theta: &[f64]) -> Section {
        let mut s = self.nominal.clone();
        for (p, &v) in self.params.iter().zip(theta) {
            match *p {
                Param::Stiffness(k) => {
                    let n = s.supports();
                    s.stiffness_factor.get_or_insert_with(|| vec![1.0; n])[k] = 1.0 + v;
                }
                Param::SupportPosition(k) => s.support_x[k] += v,
                Param::FlangePosition(f) => s.flange_x[f] += v,
            }
        }
        s
    }
}

/// The shorter of the two stretches between key points beside `x` [m].
fn stretch_beside(keys: &[f64], x: f64) -> f64 {
    let i = keys.iter().position(|&k| k == x).expect("a key point");
    let left = if i > 0 {
        x - keys[i - 1]
    } else {
        f64::INFINITY
    };
    let right = keys.get(i + 1).map_or(f64::INFINITY, |&k| k - x);
    left.min(right)
}
