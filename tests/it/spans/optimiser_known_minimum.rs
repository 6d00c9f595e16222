//! Source: issue 8, "Optimum" and "Verification" (the optimiser finds the known optimum of a test
//! objective with a known minimum inside a bracket, and respects the range).
//! Setup: `ocrtol::layout::minimise` (argmin Brent and golden-section search) on
//! f(x) = (x − 7.3)² + 0.2 (x − 7.3)⁴ + 1 over [6.5, 9], minimum 1 at x = 7.3; on the monotone
//! f(x) = −x over [6, 7] (the optimum lies on the bracket's end); and `bracket` on a grid whose
//! best point lies inside, at an end, and outside a range.
//! Goal: the minimum is found to the requested tolerance (0.005; argmin's stopping rules
//! guarantee about that: Brent within 3·(√ε·|x| + tol/3), golden section when the bracket is
//! narrower than tol), the cost there is the minimum within 1e-4 (f − 1 ≈ (x − 7.3)² ≤ 2.5e-5 at
//! that accuracy), every evaluation lies inside the bracket, the evaluation budget is kept, and
//! the bracket never leaves the range.

use ocrtol::layout::{bracket, minimise};
use ocrtol::study::spans::OptMethod;

fn f(x: f64) -> f64 {
    let d = x - 7.3;
    d * d + 0.2 * d.powi(4) + 1.0
}

#[test]
fn known_minimum_inside_the_bracket() {
    for method in [OptMethod::Brent, OptMethod::GoldenSection] {
        let m = minimise(&f, 6.5, 9.0, method, 0.005, 40).unwrap();
        eprintln!(
            "{method:?}: x = {:.6}, f = {:.8}, {} evaluations, {}",
            m.x,
            m.cost,
            m.evaluations.len(),
            m.termination
        );
        assert!((m.x - 7.3).abs() < 0.005, "{method:?}: x = {}", m.x);
        assert!((m.cost - 1.0).abs() < 1e-4, "{method:?}: f = {}", m.cost);
        assert!(m.evaluations.len() <= 40);
        for &(x, _) in &m.evaluations {
            assert!((6.5..=9.0).contains(&x), "{method:?}: evaluated {x}");
        }
        assert!(
            m.termination.contains("converged") || m.termination.contains("tolerance"),
            "{method:?}: {}",
            m.termination
        );
    }
}

#[test]
fn budget_and_range_are_respected() {
    for method in [OptMethod::Brent, OptMethod::GoldenSection] {
        // the optimum of −x on [6, 7] is the end 7: never evaluated beyond it
        let m = minimise(&|x: f64| -x, 6.0, 7.0, method, 1e-4, 12).unwrap();
        assert!(
            m.evaluations.len() <= 12,
            "{method:?}: {}",
            m.evaluations.len()
        );
        for &(x, _) in &m.evaluations {
            assert!((6.0..=7.0).contains(&x), "{method:?}: evaluated {x}");
        }
        assert!(m.x > 6.9, "{method:?}: x = {}", m.x);
    }
    assert!(minimise(&f, 7.0, 7.0, OptMethod::Brent, 0.01, 8).is_err());
}

#[test]
fn bracket_around_the_best_grid_point() {
    // (x, cost) on a grid: the best inside is 7.5
    let grid = [
        (6.0, 5.0),
        (6.5, 4.0),
        (7.0, 2.0),
        (7.5, 1.0),
        (8.0, 3.0),
        (8.5, 0.5),
    ];
    assert_eq!(bracket(&grid, (6.0, 8.2)), Some((3, 7.0, 8.0)));
    // the range cuts the bracket
    assert_eq!(bracket(&grid, (7.2, 7.8)), Some((3, 7.2, 7.8)));
    // the best of the whole grid at its end: the bracket ends there
    assert_eq!(bracket(&grid, (6.0, 8.5)), Some((5, 8.0, 8.5)));
    // no grid point in the range
    assert_eq!(bracket(&grid, (8.6, 9.0)), None);
    // then the minimiser on a test objective with its minimum in that bracket
    let (_, lo, hi) = bracket(&grid, (6.0, 8.2)).unwrap();
    let m = minimise(&f, lo, hi, OptMethod::Brent, 0.005, 20).unwrap();
    assert!(
        (m.x - 7.3).abs() < 0.005 && m.x >= lo && m.x <= hi,
        "x = {}",
        m.x
    );
}
