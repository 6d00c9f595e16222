//! Assembly of the rail model: banded K (beam + support springs), M (beam + flanges), gravity.

use super::ModelError;
use super::band::SymBand;
use super::beam::{self, BeamProps};
use super::library::ElementLibrary;
use super::section::{Mesh, Section};
use super::settings::{DampingSettings, FlangeSettings, RailSettings};

/// Half-bandwidth of the rail matrices (two nodes × two DOFs per element).
pub const KD: usize = 3;

/// The assembled rail: mesh, banded matrices and load vectors, SI units.
#[derive(Debug, Clone)]
pub struct RailModel {
    /// Supports, flanges and nominal heights.
    pub section: Section,
    /// Nodes and where supports and flanges sit.
    pub mesh: Mesh,
    /// Beam section properties.
    pub props: BeamProps,
    /// Stiffness of beam and support springs [N/m, N, N m].
    pub k: SymBand,
    /// Mass of beam and flanges [kg, kg m, kg m²].
    pub m: SymBand,
    /// Rayleigh coefficients (α [1/s], β [s]) of C = αM + βK.
    pub rayleigh: (f64, f64),
    /// Gravity load of rail and flanges [N, N m].
    pub f_gravity: Vec<f64>,
    /// Shear parameter φ of each element.
    elem_phi: Vec<f64>,
}

/// Where the contact point is: element, first DOF, and the element's w shape functions there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactShape {
    /// Element index.
    pub element: usize,
    /// Index of the element's first DOF (w of its left node).
    pub dof: usize,
    /// w-shape functions (N₁..N₄) at the contact point.
    pub n: [f64; 4],
}

impl ContactShape {
    /// Nᵀ u on the element's DOFs.
    pub fn interpolate(&self, u: &[f64]) -> f64 {
        (0..4).map(|k| self.n[k] * u[self.dof + k]).sum()
    }
}

impl RailModel {
    /// Assembles the rail of `section`.
    pub fn new(
        section: &Section,
        rail: &RailSettings,
        flange: &FlangeSettings,
        damping: &DampingSettings,
    ) -> Result<Self, ModelError> {
        Self::with_library(section, rail, flange, damping, &ElementLibrary::new())
    }

    /// [`RailModel::new`] taking the element matrices from `lib` (computed there once per
    /// distinct element): the same model bit for bit.
    pub fn with_library(
        section: &Section,
        rail: &RailSettings,
        flange: &FlangeSettings,
        damping: &DampingSettings,
        lib: &ElementLibrary,
    ) -> Result<Self, ModelError> {
        rail.validate()?;
        flange.validate()?;
        damping.validate()?;
        let mesh = Mesh::new(section, rail.element_length_m);
        Self::on_mesh(section, mesh, rail, flange, damping, lib)
    }

    /// [`RailModel::with_library`] on a given mesh of `section` (e.g. one that follows moved
    /// supports, [`Mesh::follow`]); settings already validated.
    pub fn on_mesh(
        section: &Section,
        mesh: Mesh,
        rail: &RailSettings,
        flange: &FlangeSettings,
        damping: &DampingSettings,
        lib: &ElementLibrary,
    ) -> Result<Self, ModelError> {
        let props = rail.beam_props();
        let n = 2 * mesh.node_x.len();
        let mut k = SymBand::zeros(n, KD);
        let mut m = SymBand::zeros(n, KD);
        let mut f_gravity = vec![0.0; n];
        let q = -props.rho_a * rail.gravity_m_s2;
        let mut elem_phi = Vec::with_capacity(mesh.elements());
        for e in 0..mesh.elements() {
            let l = mesh.node_x[e + 1] - mesh.node_x[e];
            let el = lib.get(&props, l, q);
            elem_phi.push(el.phi);
            k.add_block(2 * e, 4, &el.k);
            m.add_block(2 * e, 4, &el.m);
            for r in 0..4 {
                f_gravity[2 * e + r] += el.load[r];
            }
        }
        for (s, &node) in mesh.support_node.iter().enumerate() {
            k.add(2 * node, 2 * node, section.stiffness_of(s));
        }
        for &node in &mesh.flange_node {
            m.add(2 * node, 2 * node, flange.mass_kg);
            m.add(2 * node + 1, 2 * node + 1, flange.rotary_inertia_kg_m2);
            f_gravity[2 * node] -= flange.mass_kg * rail.gravity_m_s2;
        }
        Ok(Self {
            section: section.clone(),
            mesh,
            props,
            k,
            m,
            rayleigh: (damping.alpha_per_s, damping.beta_s),
            f_gravity,
            elem_phi,
        })
    }

    /// Number of DOFs.
    pub fn ndof(&self) -> usize {
        self.k.n()
    }

    /// Damping matrix C = αM + βK.
    pub fn c(&self) -> SymBand {
        self.m.combine(self.rayleigh.0, &self.k, self.rayleigh.1)
    }

    /// Load of the support springs standing at `heights` [m] (one per support): k h on w.
    pub fn support_load(&self, heights: &[f64]) -> Vec<f64> {
        let mut f = vec![0.0; self.ndof()];
        for (s, &node) in self.mesh.support_node.iter().enumerate() {
            f[2 * node] += self.section.stiffness_of(s) * heights[s];
        }
        f
    }

    /// Unit load of support `s` raised by 1 m: the derivative of the static load w.r.t. its offset.
    pub fn support_unit_load(&self, s: usize) -> (usize, f64) {
        (2 * self.mesh.support_node[s], self.section.stiffness_of(s))
    }

    /// Contact shape at position `x` [m], searching from element `hint`.
    pub fn contact_shape(&self, x: f64, hint: usize) -> ContactShape {
        let e = self.mesh.locate(x, hint);
        let (x0, x1) = (self.mesh.node_x[e], self.mesh.node_x[e + 1]);
        let l = x1 - x0;
        let xi = ((x - x0) / l).clamp(0.0, 1.0);
        ContactShape {
            element: e,
            dof: 2 * e,
            n: beam::shape_w(xi, l, self.elem_phi[e]),
        }
    }

    /// Vertical displacement at nodes (every other DOF) of a DOF vector.
    pub fn node_w(&self, u: &[f64]) -> Vec<f64> {
        u.iter().step_by(2).copied().collect()
    }
}
