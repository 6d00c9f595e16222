//! Lumped three-mass pantograph. z₁ = head, z₂ = middle, z₃ = frame [m], positive up, measured
//! from the nominal contact height. Stage i joins mass i to mass i+1; stage 3 joins the frame to
//! the car body and is at rest at z₃ = 0. The uplift acts on the frame.

use super::settings::PantographSettings;

/// Pantograph matrices (3×3, row-major) and uplift, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Pantograph {
    /// Mass matrix (diagonal) [kg].
    pub m: [f64; 9],
    /// Stiffness matrix [N/m].
    pub k: [f64; 9],
    /// Damping matrix [N s/m].
    pub c: [f64; 9],
    /// Static uplift on the frame [N].
    pub uplift: f64,
}

fn chain(v: [f64; 3]) -> [f64; 9] {
    [
        v[0],
        -v[0],
        0.0,
        -v[0],
        v[0] + v[1],
        -v[1],
        0.0,
        -v[1],
        v[1] + v[2],
    ]
}

impl Pantograph {
    /// Builds the matrices from (validated) settings.
    pub fn new(p: &PantographSettings) -> Self {
        let mut m = [0.0; 9];
        for i in 0..3 {
            m[i * 4] = p.masses_kg[i];
        }
        Self {
            m,
            k: chain(p.stiffness_n_per_m),
            c: chain(p.damping_ns_per_m),
            uplift: p.uplift_n,
        }
    }
}

/// Inverse of a 3×3 matrix (row-major); `None` if singular.
pub fn inv3(a: &[f64; 9]) -> Option<[f64; 9]> {
    let c00 = a[4] * a[8] - a[5] * a[7];
    let c01 = a[5] * a[6] - a[3] * a[8];
    let c02 = a[3] * a[7] - a[4] * a[6];
    let det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let d = 1.0 / det;
    Some([
        c00 * d,
        (a[2] * a[7] - a[1] * a[8]) * d,
        (a[1] * a[5] - a[2] * a[4]) * d,
        c01 * d,
        (a[0] * a[8] - a[2] * a[6]) * d,
        (a[2] * a[3] - a[0] * a[5]) * d,
        c02 * d,
        (a[1] * a[6] - a[0] * a[7]) * d,
        (a[0] * a[4] - a[1] * a[3]) * d,
    ])
}

/// y = A x for 3×3 row-major A.
pub fn mul3(a: &[f64; 9], x: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[3 * i] * x[0] + a[3 * i + 1] * x[1] + a[3 * i + 2] * x[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_stiffness() {
        let p = Pantograph::new(&PantographSettings::default());
        let inv = inv3(&p.k).unwrap();
        // Static head displacement under a unit head force = sum of stage flexibilities.
        let z = mul3(&inv, &[1.0, 0.0, 0.0]);
        let expect = 1.0 / 6045.0 + 1.0 / 5400.0 + 1.0;
        assert!((z[0] - expect).abs() < 1e-12, "{} vs {expect}", z[0]);
        assert!((z[2] - 1.0).abs() < 1e-12);
    }
}
