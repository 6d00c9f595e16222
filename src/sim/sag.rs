//! The static sag of the rail under its own weight: how far the rail hangs below the chord of
//! two adjacent supports, from the static equilibrium of the rail alone (no pantograph) under
//! gravity with every support at one height (the raised end supports are a set geometry, not
//! sag: with them the short end spans would show the bend of the ramp).

use super::Simulator;

impl Simulator {
    /// The largest static sag of the rail between two adjacent supports, measured from their
    /// chord at the mesh nodes [m] (positive: the rail hangs below the chord). The chord takes
    /// out the supports' elastic settlement, so the value is what the span itself adds.
    pub fn static_sag(&self) -> f64 {
        self.span_sags().into_iter().fold(0.0, f64::max)
    }

    /// The static sag of every span from the chord of its two supports [m], in order.
    pub fn span_sags(&self) -> Vec<f64> {
        let mut u = self.rail.f_gravity.clone();
        self.k_factor.solve_in_place(&mut u);
        let mesh = &self.rail.mesh;
        let w = |node: usize| u[2 * node];
        mesh.support_node
            .windows(2)
            .map(|pair| {
                let (a, b) = (pair[0], pair[1]);
                let (xa, xb) = (mesh.node_x[a], mesh.node_x[b]);
                (a + 1..b)
                    .map(|node| {
                        let t = (mesh.node_x[node] - xa) / (xb - xa);
                        w(a) + t * (w(b) - w(a)) - w(node)
                    })
                    .fold(0.0, f64::max)
            })
            .collect()
    }
}
