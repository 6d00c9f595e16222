use super::likelihood::{covariance, log_likelihood};
use super::optimise::{free, params};
use super::*;

/// Uneven interior positions [m] of a short section.
const X: [f64; 7] = [1.0, 4.0, 9.0, 17.0, 25.0, 33.0, 38.0];

// What: the log-likelihood (faer Cholesky, forward substitution) against the dense formula
// −½ Σ_s (dᵀΣ⁻¹d + log det Σ + n log 2π) with nalgebra's inverse and determinant. Goal: equal
// to 1e-10 relative (both are backward-stable on this well-conditioned Σ, cond < 1e4), for a
// short and a long ℓ.
#[test]
fn log_likelihood_matches_the_dense_formula() {
    let d = synthetic_surveys(
        &X,
        &Params {
            sigma_m: 4e-3,
            long_wave_sigma_m: 12e-3,
            correlation_length_m: 50.0,
        },
        1e-3,
        7,
        0,
        3,
    );
    let n = X.len();
    for ell in [3.0, 400.0] {
        let p = Params {
            sigma_m: 3e-3,
            long_wave_sigma_m: 10e-3,
            correlation_length_m: ell,
        };
        let noise = 1e-6 / 12.0;
        let c = covariance(&X, &p, noise);
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| c[(i, j)]);
        let inv = m.clone().try_inverse().expect("SPD");
        let dense: f64 = d
            .iter()
            .map(|s| {
                let v = nalgebra::DVector::from_column_slice(s);
                let quad = (v.transpose() * &inv * &v)[(0, 0)];
                -0.5 * (quad + m.determinant().ln() + n as f64 * (2.0 * std::f64::consts::PI).ln())
            })
            .sum();
        let got = log_likelihood(&X, &d, &p, noise);
        assert!(
            ((got - dense) / dense).abs() < 1e-10,
            "ℓ {ell}: {got} against {dense}"
        );
    }
}

// What: free parameters and back. Goal: the same parameters to round-off inside the guard
// range, and ℓ held inside [MIN_LENGTH_M, MAX_LENGTH_M] for any free value.
#[test]
fn free_parameters_round_trip_and_guard_the_length() {
    let p = Params {
        sigma_m: 4e-3,
        long_wave_sigma_m: 12e-3,
        correlation_length_m: 50.0,
    };
    let q = params(&free(&p));
    assert!((q.sigma_m / p.sigma_m - 1.0).abs() < 1e-12);
    assert!((q.long_wave_sigma_m / p.long_wave_sigma_m - 1.0).abs() < 1e-12);
    assert!((q.correlation_length_m / 50.0 - 1.0).abs() < 1e-9);
    for v in [-1e3, -40.0, 0.0, 40.0, 1e3] {
        let l = params(&[0.0, 0.0, v]).correlation_length_m;
        assert!((MIN_LENGTH_M..=MAX_LENGTH_M).contains(&l), "v {v}: ℓ {l}");
    }
}

// What: the checks of the inputs. Goal: each bad input gives its own error.
#[test]
fn bad_inputs_are_named() {
    let s = FitSettings {
        resolution_m: 1e-3,
        bootstrap: 20,
        resampled: 5,
        seed: 1,
    };
    let d = vec![vec![0.0; X.len()]];
    assert_eq!(fit_surveys(&X, &[], &s), Err(FitError::NoSurveys));
    assert_eq!(
        fit_surveys(&X, &[vec![0.0; 3]], &s),
        Err(FitError::SurveyLength {
            survey: 0,
            got: 3,
            want: 7
        })
    );
    let bad = FitSettings {
        resolution_m: 0.0,
        ..s
    };
    assert_eq!(
        fit_surveys(&X, &d, &bad),
        Err(FitError::Resolution { value: 0.0 })
    );
    let few = FitSettings { bootstrap: 19, ..s };
    assert!(matches!(
        fit_surveys(&X, &d, &few),
        Err(FitError::Bootstrap { .. })
    ));
}
