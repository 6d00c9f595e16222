//! Study-file settings of the rail, flanges, damping, pantograph and contact, with the
//! reference values of docs/model.md as defaults.

use serde::{Deserialize, Serialize};

use super::{ModelError, check_non_negative, check_positive, invalid};

/// Rail cross-section and mesh (study-file table `[rail]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RailSettings {
    /// Cross-section area A [m²], > 0. Default 2.365e-3.
    pub area_m2: f64,
    /// Density ρ [kg/m³], > 0. Default 3012.7.
    pub density_kg_m3: f64,
    /// Young's modulus E [Pa], > 0. Default 6.9e10.
    pub youngs_modulus_pa: f64,
    /// Second moment of area I [m⁴], > 0. Default 4.2468e-6.
    pub second_moment_m4: f64,
    /// Poisson's ratio ν, in (−1, 0.5), for G = E / 2(1+ν). Default 0.33.
    pub poisson_ratio: f64,
    /// Shear correction factor κ, > 0. Default 0.5.
    pub shear_factor: f64,
    /// Largest element length [m], in (0, 10]. Default 0.2.
    pub element_length_m: f64,
    /// Gravity acting on the rail and the flanges [m/s²], ≥ 0. Default 9.81.
    pub gravity_m_s2: f64,
}

impl Default for RailSettings {
    fn default() -> Self {
        Self {
            area_m2: 2.365e-3,
            density_kg_m3: 3012.7,
            youngs_modulus_pa: 6.9e10,
            second_moment_m4: 4.2468e-6,
            poisson_ratio: 0.33,
            shear_factor: 0.5,
            element_length_m: 0.2,
            gravity_m_s2: 9.81,
        }
    }
}

impl RailSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_positive("rail.area_m2", self.area_m2)?;
        check_positive("rail.density_kg_m3", self.density_kg_m3)?;
        check_positive("rail.youngs_modulus_pa", self.youngs_modulus_pa)?;
        check_positive("rail.second_moment_m4", self.second_moment_m4)?;
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(invalid(
                "rail.poisson_ratio",
                self.poisson_ratio,
                "must be in (-1, 0.5)",
            ));
        }
        check_positive("rail.shear_factor", self.shear_factor)?;
        check_positive("rail.element_length_m", self.element_length_m)?;
        if self.element_length_m > 10.0 {
            return Err(invalid(
                "rail.element_length_m",
                self.element_length_m,
                "must be ≤ 10 m",
            ));
        }
        check_non_negative("rail.gravity_m_s2", self.gravity_m_s2)
    }

    /// Beam section properties in SI units.
    pub fn beam_props(&self) -> super::beam::BeamProps {
        let g = self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio));
        super::beam::BeamProps {
            ei: self.youngs_modulus_pa * self.second_moment_m4,
            kga: self.shear_factor * g * self.area_m2,
            rho_a: self.density_kg_m3 * self.area_m2,
            rho_i: self.density_kg_m3 * self.second_moment_m4,
        }
    }
}

/// Flange (bolted rail joint) properties (study-file table `[flange]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlangeSettings {
    /// Point mass on w [kg], ≥ 0. Default 3.
    pub mass_kg: f64,
    /// Rotary inertia on θ [kg m²], ≥ 0. Default 2.35e-3.
    pub rotary_inertia_kg_m2: f64,
}

impl Default for FlangeSettings {
    fn default() -> Self {
        Self {
            mass_kg: 3.0,
            rotary_inertia_kg_m2: 2.35e-3,
        }
    }
}

impl FlangeSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_non_negative("flange.mass_kg", self.mass_kg)?;
        check_non_negative("flange.rotary_inertia_kg_m2", self.rotary_inertia_kg_m2)
    }
}

/// Rayleigh damping of the rail, C = αM + βK (study-file table `[damping]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DampingSettings {
    /// Mass-proportional coefficient α [1/s], ≥ 0. Default 1.0.
    pub alpha_per_s: f64,
    /// Stiffness-proportional coefficient β [s], ≥ 0. Default 2.0e-4.
    pub beta_s: f64,
}

impl Default for DampingSettings {
    fn default() -> Self {
        Self {
            alpha_per_s: 1.0,
            beta_s: 2.0e-4,
        }
    }
}

impl DampingSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_non_negative("damping.alpha_per_s", self.alpha_per_s)?;
        check_non_negative("damping.beta_s", self.beta_s)
    }
}

/// Three-mass pantograph (study-file table `[pantograph]`); index 0 is the head.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PantographSettings {
    /// Masses from the top: head, middle, frame [kg], each > 0. Default [8.5, 4.63, 4.8].
    pub masses_kg: [f64; 3],
    /// Stage stiffnesses: head–middle, middle–frame, frame–ground [N/m], each > 0. Default [6045, 5400, 1].
    pub stiffness_n_per_m: [f64; 3],
    /// Stage dampers, same stages [N s/m], each ≥ 0. Default [10, 5, 32].
    pub damping_ns_per_m: [f64; 3],
    /// Static uplift force on the frame [N], > 0. Default 105.
    pub uplift_n: f64,
}

impl Default for PantographSettings {
    fn default() -> Self {
        Self {
            masses_kg: [8.5, 4.63, 4.8],
            stiffness_n_per_m: [6045.0, 5400.0, 1.0],
            damping_ns_per_m: [10.0, 5.0, 32.0],
            uplift_n: 105.0,
        }
    }
}

impl PantographSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        for i in 0..3 {
            check_positive(&format!("pantograph.masses_kg[{i}]"), self.masses_kg[i])?;
            check_positive(
                &format!("pantograph.stiffness_n_per_m[{i}]"),
                self.stiffness_n_per_m[i],
            )?;
            check_non_negative(
                &format!("pantograph.damping_ns_per_m[{i}]"),
                self.damping_ns_per_m[i],
            )?;
        }
        check_positive("pantograph.uplift_n", self.uplift_n)
    }
}

/// Penalty contact (study-file table `[contact]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSettings {
    /// Penalty stiffness k_p [N/m], > 0. Default 50e3.
    pub stiffness_n_per_m: f64,
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self {
            stiffness_n_per_m: 50e3,
        }
    }
}

impl ContactSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_positive("contact.stiffness_n_per_m", self.stiffness_n_per_m)
    }
}
