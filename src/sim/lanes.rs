//! Rail subsystems advanced in lock-step over several "lanes": independent load cases that
//! share the contact point (nominal run, sensitivity runs, or one direct sample).
//! State layout everywhere: `x[k * lanes + lane]`.

use crate::model::ContactShape;

/// A linear rail model stepped by Newmark/HHT, driven only by the contact force at the
/// moving contact point (its static equilibrium is handled outside).
pub(crate) trait RailLanes: Send {
    /// Number of lanes.
    fn lanes(&self) -> usize;
    /// Length of the per-lane state (displacement, velocity, acceleration).
    fn state_len(&self) -> usize;
    /// Appends the state in layout `[k][lane]`.
    fn save(&self, out: &mut Vec<f64>);
    /// Loads a state in layout `[k][lane]`.
    fn load(&mut self, src: &[f64]);
    /// Sets the state at rest, undeformed.
    fn set_rest(&mut self);
    /// Static compliance bᵀK⁻¹b at the contact point [m/N] (with residual flexibility).
    fn static_compliance(&self, cs: &ContactShape) -> f64;
    /// Sets the static deflection under forces `f` [N] (one per lane) at `cs`, at rest.
    fn set_static(&mut self, cs: &ContactShape, f: &[f64]);
    /// Sets the velocity of the moving-load state, keeping the displacement: the static
    /// deflection under forces `f_hi` at `hi` minus that under `f_lo` at `lo`, divided by the
    /// time `dt` [s] the contact point takes from `lo` to `hi`; and the consistent acceleration
    /// M a = −C v (the static part of the equation of motion is in balance).
    fn set_moving(
        &mut self,
        lo: &ContactShape,
        f_lo: &[f64],
        hi: &ContactShape,
        f_hi: &[f64],
        dt: f64,
    );
    /// Remembers the contact shape of the current (already computed) step.
    fn begin(&mut self, cs: &ContactShape);
    /// Free prediction of the next step with the previous step's forces `f_prev`; writes the
    /// free rail displacement at the contact point per lane into `d0` and returns the compliance
    /// of the new contact force (1+α) bᵀA⁻¹b [m/N].
    fn predict(&mut self, cs: &ContactShape, f_prev: &[f64], d0: &mut [f64]) -> f64;
    /// Completes the step with the new contact forces `f` [N].
    fn correct(&mut self, cs: &ContactShape, f: &[f64]);
    /// Quasi-static residual flexibility at the contact point [m/N] (0 for the full model).
    fn residual(&self, cs: &ContactShape) -> f64;
}
