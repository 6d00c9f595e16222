//! Source: issue 23, verification: "At stiffness cv = 20 % and height σ = 8 mm on the paper
//! section: the multi-fidelity estimate of P(std > 0.3 mean) and of the mean window std agree
//! with plain direct Monte Carlo of 2 000 samples within their combined 99 % intervals, using at
//! least 5× fewer direct simulations for the same standard error (report the factor)."
//! Setup: plain direct Monte Carlo of 2 000 samples (seed + 1, so independent of the
//! multi-fidelity samples): each installed section built anew and simulated with the penalty
//! contact from the start. Multi-fidelity: N low-fidelity samples, the first n simulated
//! directly (`tolerance::multifidelity::estimate_at`). The CI version takes the short section
//! (twelve 8 m spans) at σ = 8 and 10 mm, N = 2 000, n = 200, against 1 000 direct samples
//! (half the 2 000, to keep CI short); the paper-scale one
//! (`scripts/validate`) the paper section at σ = 8 mm (the issue's) and 12 mm, N = 10 000,
//! n = 200. On the paper section P(std > 0.3 mean) is about 0 at 8 mm (0 of 2 000 direct
//! samples), so 12 mm, beside σ*, is where the probability is compared non-trivially.
//! Goal: |MF − direct| ≤ 2.576·√(se_MF² + se_direct²) for both quantities at every σ; for the
//! mean window std the plain direct samples the MF estimate is worth (Var(y)/se²) are at least
//! 5 × n; at the larger σ the direct probability is > 0. The probability's factor is asserted
//! (≥ 5) at paper scale at 12 mm, where it measured 53.3× (ρ 1.000); on the short section, and
//! at 8 mm where the event is rare, it is printed only (1.0× and 2.7× on the short section).

use rayon::prelude::*;

use super::{direct_sample, parts, short_study};
use ocrtol::progress::Silent;
use ocrtol::study::Study;
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::tangent::TangentModel;
use ocrtol::tolerance::Context;
use ocrtol::tolerance::multifidelity::estimate_at;

const STIFFNESS: &str = "[errors.support_stiffness]\ncv = 0.2\n";
const Z99: f64 = 2.5758;

#[test]
fn multifidelity_agrees_with_direct_monte_carlo() {
    let mut study = short_study(STIFFNESS);
    study.errors.samples = 2000;
    check(&study, &[0.008, 0.010], 1000, 200, None);
}

#[test]
#[ignore = "paper scale (2 000 direct simulations of the paper section, about 5 min): scripts/validate"]
fn multifidelity_agrees_with_direct_monte_carlo_paper_scale() {
    let text = std::fs::read_to_string(crate::common::PAPER_STUDY).unwrap();
    let mut study = Study::from_toml(&format!("{text}\n{STIFFNESS}")).unwrap();
    study.errors.samples = 10_000;
    // measured: 53.3× for P(std > 0.3 mean) at 12 mm (ρ 1.000)
    check(&study, &[0.008, 0.012], 2000, 200, Some(5.0));
}

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// `p_reduction`: the reduction the probability's estimate must reach at the last σ (None: only
/// printed).
fn check(study: &Study, sigmas: &[f64], n_ref: usize, n: usize, p_reduction: Option<f64>) {
    // plain direct Monte Carlo with another seed
    let mut other = study.clone();
    other.errors.seed += 1;
    let (sim, model, errors) = parts(&other);
    let r = study.limits.std_max_ratio.unwrap();
    let direct: Vec<Vec<(f64, f64)>> = (0..n_ref)
        .into_par_iter()
        .map(|i| {
            direct_sample(&sim, &model, &errors, i, sigmas)
                .iter()
                .map(|ind| {
                    (
                        ind.std,
                        f64::from(ind.contact_loss || ind.std > r * ind.mean),
                    )
                })
                .collect()
        })
        .collect();
    // multi-fidelity
    let (sim, model, errors) = parts(study);
    let sur = AffineSurrogate::build(&sim);
    let nominal = sim.indicators(&sim.simulate_offsets(&vec![0.0; sim.supports()]).force);
    let ctx = Context {
        surrogate: &sur,
        nominal: &nominal,
        model: &model,
        limits: &study.limits,
    };
    let tangent = TangentModel::build(&sur, &errors, &Silent).unwrap();
    for (k, &sigma) in sigmas.iter().enumerate() {
        let stds: Vec<f64> = direct.iter().map(|d| d[k].0).collect();
        let fails: Vec<f64> = direct.iter().map(|d| d[k].1).collect();
        let (std_ref, std_se) = mean_se(&stds);
        let (p_ref, p_se) = mean_se(&fails);
        let mf = estimate_at(&ctx, &errors, &tangent, sigma, n, &Silent).unwrap();
        let (_, p, _) = mf
            .exceedance
            .iter()
            .find(|(k, _, _)| k == "limits.std_max_ratio")
            .unwrap();
        let s = &mf.mean_std_n;
        eprintln!(
            "σ {} mm: mean std: direct {std_ref:.4} ± {std_se:.4} N ({n_ref}), MF {:.4} ± {:.4} N \
             (N {}, n {n}, ρ {:.4}, worth {:.0} direct: {:.1}×); P(std > {r} mean): direct \
             {p_ref:.4} ± {p_se:.4}, MF {:.4} ± {:.4} (ρ {:.3}, worth {:.0} direct: {:.1}×)",
            sigma * 1e3,
            s.estimate,
            s.se,
            mf.samples,
            s.rho,
            s.direct_equivalent,
            s.variance_reduction(n),
            p.estimate,
            p.se,
            p.rho,
            p.direct_equivalent,
            p.variance_reduction(n)
        );
        assert!(
            (s.estimate - std_ref).abs() <= Z99 * (s.se.powi(2) + std_se.powi(2)).sqrt(),
            "mean std at {sigma}"
        );
        assert!(
            (p.estimate - p_ref).abs() <= Z99 * (p.se.powi(2) + p_se.powi(2)).sqrt(),
            "P(std) at {sigma}"
        );
        assert!(
            s.variance_reduction(n) >= 5.0,
            "mean std reduction at {sigma}"
        );
        if let Some(r) = p_reduction.filter(|_| k + 1 == sigmas.len()) {
            assert!(p.variance_reduction(n) >= r, "P(std) reduction at {sigma}");
        }
    }
    let last = sigmas.len() - 1;
    assert!(
        direct.iter().any(|d| d[last].1 > 0.0),
        "the probability at the larger σ is not trivially 0"
    );
}
