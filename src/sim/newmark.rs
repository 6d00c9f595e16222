//! Newmark / HHT-α coefficients for M a + C v + K u = f, written as
//! A u₁ = history(u₀, v₀, a₀) + (1+α) f₁ − α f₀ with A = a₀M + (1+α)(a₁C + K).

use super::settings::Integrator;

/// Integration constants of one time step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coeffs {
    /// HHT α (0 for Newmark).
    pub alpha: f64,
    /// 1/(βΔt²) [1/s²].
    pub a0: f64,
    /// γ/(βΔt) [1/s].
    pub a1: f64,
    /// 1/(βΔt) [1/s].
    pub a2: f64,
    /// 1/(2β) − 1.
    pub a3: f64,
    /// γ/β − 1.
    pub a4: f64,
    /// Δt (γ/(2β) − 1) [s].
    pub a5: f64,
}

impl Coeffs {
    /// Constants for `integrator` at step `dt` [s]; `hht_alpha` is used by HHT only.
    pub fn new(integrator: Integrator, dt: f64, hht_alpha: f64) -> Self {
        let alpha = match integrator {
            Integrator::Newmark => 0.0,
            Integrator::Hht => hht_alpha,
        };
        let beta = 0.25 * (1.0 - alpha) * (1.0 - alpha);
        let gamma = 0.5 - alpha;
        Self {
            alpha,
            a0: 1.0 / (beta * dt * dt),
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 0.5 / beta - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt * (0.5 * gamma / beta - 1.0),
        }
    }

    /// (a₁, v₁) from the new displacement: returns (acceleration, velocity).
    #[inline(always)]
    pub fn update(&self, du: f64, v: f64, a: f64) -> (f64, f64) {
        (
            self.a0 * du - self.a2 * v - self.a3 * a,
            self.a1 * du - self.a4 * v - self.a5 * a,
        )
    }

    /// Coefficients (h_u, h_v, h_a) of the history term for a scalar equation m ü + c u̇ + k u:
    /// history = m(a₀u + a₂v + a₃a) + c((1+α)(a₁u + a₄v + a₅a) + αv) + αk u.
    pub fn history(&self, m: f64, c: f64, k: f64) -> (f64, f64, f64) {
        let op = 1.0 + self.alpha;
        (
            m * self.a0 + c * op * self.a1 + self.alpha * k,
            m * self.a2 + c * (op * self.a4 + self.alpha),
            m * self.a3 + c * op * self.a5,
        )
    }

    /// Effective stiffness a₀m + (1+α)(a₁c + k).
    pub fn effective(&self, m: f64, c: f64, k: f64) -> f64 {
        self.a0 * m + (1.0 + self.alpha) * (self.a1 * c + k)
    }
}
