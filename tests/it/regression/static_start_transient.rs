//! Regression (issue 6, "a start without an artificial transient"): the static-contact start
//! put the whole system at rest in its static equilibrium while the contact point at once slid
//! along a rail whose slope under it is set by the random offsets. The head then bounced: on the
//! nominal paper section the force over the first 0.1 s ranged 87.9–126.3 N, and sample 269 of the
//! paper study at σ = 10 mm (seed 20240611) lost contact at x = 16.8 m, 7.8 m after the start.
//! Source: issue 6 and docs/assumptions.md, 11 (every DOF starts with the velocity of the
//! moving-load state v·∂u_s/∂x_c, with the consistent acceleration; docs/model.md, "One
//! simulation").
//! Setup: the paper case, nominal and sample 269 at σ = 10 mm, with `initial_velocity = "rest"`
//! (the old start, kept for comparison) and the default `moving-load`.
//! Goal: (a) at rest the force over the first 0.1 s (3.6 m) spans more than 1.5 × the range of
//! the steady window force, and sample 269 loses contact between 16 and 17.5 m; (b) moving-load:
//! the range of the first 0.1 s is below the range of the window force (the start varies no
//! more than the steady passage; its level differs a little because the end spans and the raised
//! end support lie close), sample 269 keeps contact up to the window end; (c) the surrogate (exact affine map) still
//! equals direct simulation from the moving-load start within 1e-6 N, with the same loss flags.

use ocrtol::sim::{InitialVelocity, ModelSettings, Simulator};
use ocrtol::stats::sampling::{offsets, standard_draws};
use ocrtol::study::Distribution;
use ocrtol::surrogate::AffineSurrogate;

fn sim(iv: InitialVelocity) -> Simulator {
    let mut s = ModelSettings::default();
    s.run.initial_velocity = iv;
    Simulator::new(&s).unwrap()
}

fn range(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        })
}

#[test]
fn regression_static_start_transient() {
    let rest = sim(InitialVelocity::Rest);
    let moving = sim(InitialVelocity::MovingLoad);
    let n = rest.supports();
    let z = standard_draws(20240611, 269, n - 2, Distribution::Normal, 3.0);
    let early = (0.1 / rest.dt).round() as usize;
    for (name, off) in [
        ("nominal", vec![0.0; n]),
        ("sample 269", offsets(&z, 0.010)),
    ] {
        let fr = rest.simulate_offsets(&off).force;
        let fm = moving.simulate_offsets(&off).force;
        let win = moving.window_steps.clone();
        let (wlo, whi) = range(&fm[win.clone()]);
        let (rlo, rhi) = range(&fr[..=early]);
        let (mlo, mhi) = range(&fm[..=early]);
        let first_loss = |f: &[f64]| f.iter().position(|&v| v <= 0.0).map(|k| rest.position(k));
        eprintln!(
            "{name}: first 0.1 s at rest {rlo:.1}–{rhi:.1} N, moving-load {mlo:.1}–{mhi:.1} N; \
             window {wlo:.1}–{whi:.1} N; first loss at rest {:?} m, moving {:?} m",
            first_loss(&fr[..win.end]),
            first_loss(&fm[..win.end]),
        );
        assert!(
            rhi - rlo > 1.5 * (whi - wlo),
            "{name}: the case no longer shows the transient"
        );
        assert!(
            mhi - mlo < whi - wlo,
            "{name}: the moving-load start varies more than the steady window force"
        );
        assert_eq!(
            first_loss(&fm[..win.end]),
            None,
            "{name}: moving-load start loses contact"
        );
        if name == "sample 269" {
            let x = first_loss(&fr[..win.end]).expect("at rest sample 269 lost contact");
            assert!((16.0..17.5).contains(&x), "first loss at rest at {x} m");
        }
        // the surrogate stays exact with the moving-load start
        let sur = AffineSurrogate::build(&moving);
        let d = &off[1..n - 1];
        let a = sur.evaluate(d).indicators;
        let b = sur.direct(d);
        let worst = a
            .forces()
            .iter()
            .zip(b.forces())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "{name}: surrogate vs direct {worst} N");
        assert_eq!((a.contact_loss, a.loss_any), (b.contact_loss, b.loss_any));
    }
}
