//! Two-node Timoshenko beam element with interdependent interpolation (IIE).
//!
//! DOFs per element: (w₁, θ₁, w₂, θ₂): vertical displacement [m] (positive up) and cross-section
//! rotation [rad] (positive counter-clockwise, i.e. θ = dw/dx in the Euler–Bernoulli limit).
//! The interpolation of w and θ depends on φ = 12 EI / (κGA L²); the element is free of shear
//! locking and its static solution is exact for nodal loads. Euler–Bernoulli is the limit
//! κGA → ∞ (φ → 0). Reference: Reddy (1997), "On locking-free shear deformable beam finite
//! elements", CMAME 149; Friedman & Kosmatka (1993), Computers & Structures 47.

/// Section properties of a beam, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamProps {
    /// Bending stiffness EI [N m²], > 0.
    pub ei: f64,
    /// Shear stiffness κGA [N], > 0 (use a very large value for Euler–Bernoulli).
    pub kga: f64,
    /// Mass per length ρA [kg/m], > 0.
    pub rho_a: f64,
    /// Rotary inertia per length ρI [kg m], ≥ 0.
    pub rho_i: f64,
}

/// Gauss–Legendre 4-point rule on [0, 1]: exact for polynomials up to degree 7.
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// Shear parameter φ = 12 EI / (κGA L²) of an element of length `l` [m].
pub fn phi(p: &BeamProps, l: f64) -> f64 {
    12.0 * p.ei / (p.kga * l * l)
}

/// Shape functions of the displacement w at ξ = x/L ∈ [0, 1].
pub fn shape_w(xi: f64, l: f64, ph: f64) -> [f64; 4] {
    let c = 1.0 / (1.0 + ph);
    let (x2, x3) = (xi * xi, xi * xi * xi);
    [
        c * (2.0 * x3 - 3.0 * x2 - ph * xi + 1.0 + ph),
        c * l * (x3 - (2.0 + 0.5 * ph) * x2 + (1.0 + 0.5 * ph) * xi),
        -c * (2.0 * x3 - 3.0 * x2 - ph * xi),
        c * l * (x3 - (1.0 - 0.5 * ph) * x2 - 0.5 * ph * xi),
    ]
}

/// Shape functions of the rotation θ at ξ.
pub fn shape_theta(xi: f64, l: f64, ph: f64) -> [f64; 4] {
    let c = 1.0 / (1.0 + ph);
    let x2 = xi * xi;
    [
        6.0 * c / l * (x2 - xi),
        c * (3.0 * x2 - (4.0 + ph) * xi + 1.0 + ph),
        -6.0 * c / l * (x2 - xi),
        c * (3.0 * x2 - (2.0 - ph) * xi),
    ]
}

/// d/dx of the rotation shape functions (curvature), per metre.
fn shape_theta_dx(xi: f64, l: f64, ph: f64) -> [f64; 4] {
    let c = 1.0 / (1.0 + ph);
    [
        6.0 * c / (l * l) * (2.0 * xi - 1.0),
        c / l * (6.0 * xi - (4.0 + ph)),
        -6.0 * c / (l * l) * (2.0 * xi - 1.0),
        c / l * (6.0 * xi - (2.0 - ph)),
    ]
}

/// d/dx of the displacement shape functions.
fn shape_w_dx(xi: f64, l: f64, ph: f64) -> [f64; 4] {
    let c = 1.0 / (1.0 + ph);
    let x2 = xi * xi;
    [
        c / l * (6.0 * x2 - 6.0 * xi - ph),
        c * (3.0 * x2 - (4.0 + ph) * xi + 1.0 + 0.5 * ph),
        -c / l * (6.0 * x2 - 6.0 * xi - ph),
        c * (3.0 * x2 - (2.0 - ph) * xi - 0.5 * ph),
    ]
}

/// Closed-form element stiffness matrix (row-major 4×4) [N/m, N, N m].
pub fn stiffness(p: &BeamProps, l: f64) -> [f64; 16] {
    let ph = phi(p, l);
    let c = p.ei / (l * l * l * (1.0 + ph));
    let (a, b) = ((4.0 + ph) * l * l, (2.0 - ph) * l * l);
    let m = [
        12.0,
        6.0 * l,
        -12.0,
        6.0 * l,
        6.0 * l,
        a,
        -6.0 * l,
        b,
        -12.0,
        -6.0 * l,
        12.0,
        -6.0 * l,
        6.0 * l,
        b,
        -6.0 * l,
        a,
    ];
    m.map(|v| v * c)
}

/// Element stiffness by quadrature of bending and shear energy: ∫ EI θ'ᵀθ' + κGA γᵀγ dx.
/// Equal to [`stiffness`]; kept to verify it.
pub fn stiffness_by_quadrature(p: &BeamProps, l: f64) -> [f64; 16] {
    let ph = phi(p, l);
    let mut k = [0.0; 16];
    for (xi, wq) in GAUSS4 {
        let b = shape_theta_dx(xi, l, ph);
        let wd = shape_w_dx(xi, l, ph);
        let th = shape_theta(xi, l, ph);
        let g: [f64; 4] = std::array::from_fn(|i| wd[i] - th[i]);
        for r in 0..4 {
            for c in 0..4 {
                k[r * 4 + c] += wq * l * (p.ei * b[r] * b[c] + p.kga * g[r] * g[c]);
            }
        }
    }
    k
}

/// Consistent mass matrix with rotary inertia: ∫ ρA N_wᵀN_w + ρI N_θᵀN_θ dx [kg, kg m, kg m²].
pub fn mass(p: &BeamProps, l: f64) -> [f64; 16] {
    let ph = phi(p, l);
    let mut m = [0.0; 16];
    for (xi, wq) in GAUSS4 {
        let nw = shape_w(xi, l, ph);
        let nt = shape_theta(xi, l, ph);
        for r in 0..4 {
            for c in 0..4 {
                m[r * 4 + c] += wq * l * (p.rho_a * nw[r] * nw[c] + p.rho_i * nt[r] * nt[c]);
            }
        }
    }
    m
}

/// Consistent load vector of a uniform load `q` [N/m] (positive up): ∫ q N_w dx.
pub fn uniform_load(p: &BeamProps, l: f64, q: f64) -> [f64; 4] {
    let ph = phi(p, l);
    let mut f = [0.0; 4];
    for (xi, wq) in GAUSS4 {
        let nw = shape_w(xi, l, ph);
        for r in 0..4 {
            f[r] += wq * l * q * nw[r];
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rail() -> BeamProps {
        let e = 6.9e10;
        let g = e / (2.0 * 1.33);
        BeamProps {
            ei: e * 4.2468e-6,
            kga: 0.5 * g * 2.365e-3,
            rho_a: 3012.7 * 2.365e-3,
            rho_i: 3012.7 * 4.2468e-6,
        }
    }

    #[test]
    fn stiffness_closed_form_equals_quadrature() {
        // Same polynomial integrand integrated exactly: only rounding, 1e-12 relative.
        for l in [0.05, 0.2, 1.0] {
            let a = stiffness(&rail(), l);
            let b = stiffness_by_quadrature(&rail(), l);
            let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-12 * scale, "{x} vs {y} at L = {l}");
            }
        }
    }

    #[test]
    fn stiffness_symmetric_and_rigid_modes_strain_free() {
        let l = 0.2;
        let k = stiffness(&rail(), l);
        let scale = k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for r in 0..4 {
            for c in 0..4 {
                assert!((k[r * 4 + c] - k[c * 4 + r]).abs() <= 1e-15 * scale);
            }
        }
        // translation (1,0,1,0) and rotation about node 1 (0,1,L,1)
        for mode in [[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, l, 1.0]] {
            let mut energy = 0.0;
            for r in 0..4 {
                for c in 0..4 {
                    energy += mode[r] * k[r * 4 + c] * mode[c];
                }
            }
            assert!(energy.abs() < 1e-9 * scale, "rigid mode energy {energy}");
        }
    }

    proptest::proptest! {
        /// Over random sections and lengths (φ from ~3e-7 to ~3e6, shear-dominated elements
        /// included): K symmetric, positive semi-definite on a strain mode, rigid modes
        /// strain-free, closed form = quadrature, M symmetric with the right total mass.
        /// Tolerances: rounding of sums of 16 terms, 1e-12 of the largest entry (1e-9 for the
        /// rigid-mode energy, whose terms cancel by up to L² · max|K|).
        #[test]
        fn element_matrices_hold_for_any_section(
            ei in 1e2f64..1e7,
            kga in 1e5f64..1e9,
            rho_a in 1.0f64..50.0,
            rho_i in 0.0f64..1e-2,
            l in 0.02f64..2.0,
        ) {
            let p = BeamProps { ei, kga, rho_a, rho_i };
            let k = stiffness(&p, l);
            let kq = stiffness_by_quadrature(&p, l);
            let m = mass(&p, l);
            let ks = k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let ms = m.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for r in 0..4 {
                for c in 0..4 {
                    proptest::prop_assert!((k[r * 4 + c] - k[c * 4 + r]).abs() <= 1e-12 * ks);
                    proptest::prop_assert!((m[r * 4 + c] - m[c * 4 + r]).abs() <= 1e-12 * ms);
                    proptest::prop_assert!((k[r * 4 + c] - kq[r * 4 + c]).abs() <= 1e-10 * ks);
                }
            }
            let quad = |a: &[f64; 16], v: [f64; 4]| -> f64 {
                (0..16).map(|i| v[i / 4] * a[i] * v[i % 4]).sum()
            };
            for mode in [[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, l, 1.0]] {
                proptest::prop_assert!(quad(&k, mode).abs() <= 1e-9 * ks * (1.0 + l * l));
            }
            // a bending mode (equal and opposite end rotations) stores energy
            proptest::prop_assert!(quad(&k, [0.0, 1.0, 0.0, -1.0]) > 0.0);
            // translation: kinetic energy ½ v·M·v with v = 1 is ½ ρA L
            approx::assert_relative_eq!(quad(&m, [1.0, 0.0, 1.0, 0.0]), rho_a * l, max_relative = 1e-12);
        }
    }

    #[test]
    fn euler_bernoulli_mass_limit() {
        // φ → 0 and ρI = 0: the classical consistent mass ρAL/420 [156 22L 54 −13L; …].
        let p = BeamProps {
            ei: 1.0,
            kga: 1e30,
            rho_a: 2.0,
            rho_i: 0.0,
        };
        let l = 0.5;
        let m = mass(&p, l);
        let c = p.rho_a * l / 420.0;
        let hand = [
            156.0,
            22.0 * l,
            54.0,
            -13.0 * l,
            22.0 * l,
            4.0 * l * l,
            13.0 * l,
            -3.0 * l * l,
            54.0,
            13.0 * l,
            156.0,
            -22.0 * l,
            -13.0 * l,
            -3.0 * l * l,
            -22.0 * l,
            4.0 * l * l,
        ];
        for (a, b) in m.iter().zip(hand.iter()) {
            assert!((a - b * c).abs() < 1e-13, "{a} vs {}", b * c);
        }
    }

    #[test]
    fn timoshenko_mass_matches_friedman_kosmatka() {
        // Closed form of the IIE translational mass, Friedman & Kosmatka (1993), entries 11 and 12.
        let p = rail();
        let l = 0.2;
        let ph = phi(&p, l);
        let m = mass(&BeamProps { rho_i: 0.0, ..p }, l);
        let c = p.rho_a * l / ((1.0 + ph) * (1.0 + ph));
        let m11 = c * (13.0 / 35.0 + 7.0 * ph / 10.0 + ph * ph / 3.0);
        let m12 = c * (11.0 / 210.0 + 11.0 * ph / 120.0 + ph * ph / 24.0) * l;
        let m13 = c * (9.0 / 70.0 + 3.0 * ph / 10.0 + ph * ph / 6.0);
        assert!((m[0] - m11).abs() < 1e-13 * m11);
        assert!((m[1] - m12).abs() < 1e-13 * m12);
        assert!((m[2] - m13).abs() < 1e-13 * m13);
        // rotary part, entry 11: 6/5 ρI / ((1+φ)² L)
        let mr = mass(&BeamProps { rho_a: 0.0, ..p }, l);
        let r11 = 1.2 * p.rho_i / ((1.0 + ph) * (1.0 + ph) * l);
        assert!((mr[0] - r11).abs() < 1e-13 * r11);
    }

    #[test]
    fn total_mass_and_load() {
        // Rigid translation carries the whole element mass; a uniform load sums to qL.
        let p = rail();
        let l = 0.2;
        let m = mass(&p, l);
        let t = [1.0, 0.0, 1.0, 0.0];
        let mut tot = 0.0;
        for r in 0..4 {
            for c in 0..4 {
                tot += t[r] * m[r * 4 + c] * t[c];
            }
        }
        assert!((tot - p.rho_a * l).abs() < 1e-13);
        let f = uniform_load(&p, l, -10.0);
        assert!((f[0] + f[2] + 10.0 * l).abs() < 1e-14);
        assert!((f[1] - (-10.0 * l * l / 12.0)).abs() < 1e-14);
    }

    #[test]
    fn shape_functions_interpolate_nodes() {
        let (l, ph) = (0.2, 2.8);
        let n0 = shape_w(0.0, l, ph);
        let n1 = shape_w(1.0, l, ph);
        assert!((n0[0] - 1.0).abs() < 1e-15 && n0[1].abs() < 1e-15 && n0[2].abs() < 1e-15);
        assert!((n1[2] - 1.0).abs() < 1e-15 && n1[3].abs() < 1e-15 && n1[0].abs() < 1e-15);
        let t0 = shape_theta(0.0, l, ph);
        assert!((t0[1] - 1.0).abs() < 1e-15 && t0[0].abs() < 1e-12);
    }
}
