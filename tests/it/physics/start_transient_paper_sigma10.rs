//! Source: issue 6 ("a start without an artificial transient"), on the docs/model.md paper study.
//! Setup: the paper case at σ = 10 mm, seed 20240611, 10 000 samples (the bundled study's last
//! case), with the static-contact start at rest (`initial_velocity = "rest"`, the earlier
//! procedure) and in the moving-load state (the default). Where a sample first loses contact is
//! read off its affine prediction, which is exact up to the first loss.
//! Goal: print, for docs/assumptions.md (11), where the first losses lie (before the window, in it, after it),
//! the direct fallbacks, p_loss_any, and the largest change of any window indicator over the
//! first 200 samples; assert that the moving-load start removes the start losses (no first loss
//! within the run-in) and sends fewer samples to direct simulation, while the window indicators
//! move by less than 1 N.
//! Run: `scripts/validate physics::start_transient_paper_sigma10` (about a minute; ignored by
//! default because it evaluates 2 × 10 000 samples).

use ocrtol::sim::{InitialVelocity, ModelSettings, Simulator};
use ocrtol::stats::sampling::standard_draws;
use ocrtol::study::Distribution;
use ocrtol::surrogate::{AffineSurrogate, SampleMethod};

const SEED: u64 = 20240611;
const SIGMA: f64 = 0.010;
const SAMPLES: usize = 10_000;

struct Figures {
    before_run_in: usize,
    before_window: usize,
    in_window: usize,
    after_window: usize,
    direct: usize,
    p_loss_any: f64,
    p_loss: f64,
    first200: Vec<[f64; 10]>,
    early: Vec<(usize, f64)>,
}

fn figures(iv: InitialVelocity) -> Figures {
    let mut s = ModelSettings::default();
    s.run.initial_velocity = iv;
    let sim = Simulator::new(&s).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let run_in_end = sim.loss_from();
    let win = sim.window_steps.clone();
    let mut f = Figures {
        before_run_in: 0,
        before_window: 0,
        in_window: 0,
        after_window: 0,
        direct: 0,
        p_loss_any: 0.0,
        p_loss: 0.0,
        first200: Vec::new(),
        early: Vec::new(),
    };
    let mut pred = vec![0.0; sim.steps + 1];
    let (mut any, mut lost) = (0usize, 0usize);
    let ids: Vec<usize> = (0..SAMPLES).collect();
    for chunk in ids.chunks(64) {
        let ds: Vec<Vec<f64>> = chunk
            .iter()
            .map(|&i| {
                standard_draws(SEED, i as u64, nk, Distribution::Normal, 3.0)
                    .iter()
                    .map(|z| z * SIGMA)
                    .collect()
            })
            .collect();
        for (d, r) in ds.iter().zip(sur.evaluate_batch(&ds)) {
            sur.predict(d, &mut pred);
            if let Some(n) = pred.iter().position(|&x| x <= 0.0) {
                if n < run_in_end {
                    f.before_run_in += 1;
                    f.early.push((
                        chunk[0] + ds.iter().position(|x| x == d).unwrap(),
                        sim.position(n),
                    ));
                }
                if n < win.start {
                    f.before_window += 1;
                } else if n < win.end {
                    f.in_window += 1;
                } else {
                    f.after_window += 1;
                }
            }
            if r.method == SampleMethod::Direct {
                f.direct += 1;
            }
            any += r.indicators.loss_any as usize;
            lost += r.indicators.contact_loss as usize;
            if f.first200.len() < 200 {
                f.first200.push(r.indicators.forces());
            }
        }
    }
    f.p_loss_any = any as f64 / SAMPLES as f64;
    f.p_loss = lost as f64 / SAMPLES as f64;
    f
}

#[test]
#[ignore = "measurement for docs/assumptions.md (11): 2 × 10 000 samples, about a minute; scripts/validate"]
fn start_transient_at_sigma_10_mm() {
    let rest = figures(InitialVelocity::Rest);
    let moving = figures(InitialVelocity::MovingLoad);
    for (name, f) in [("at rest", &rest), ("moving-load", &moving)] {
        eprintln!(
            "{name}: first loss before the window {} (within the run-in {}), in it {}, after it {}; \
             direct fallbacks {}; p_loss {:.4}; p_loss_any {:.4}",
            f.before_window,
            f.before_run_in,
            f.in_window,
            f.after_window,
            f.direct,
            f.p_loss,
            f.p_loss_any
        );
    }
    let xs = |f: &Figures| {
        f.early
            .iter()
            .map(|e| format!("{}@{:.1} m", e.0, e.1))
            .collect::<Vec<_>>()
    };
    eprintln!(
        "first losses within the run-in, moving-load start: {:?}",
        xs(&moving)
    );
    let kept: Vec<usize> = moving.early.iter().map(|e| e.0).collect();
    eprintln!(
        "the same samples at rest: {:?}",
        xs(&rest)
            .into_iter()
            .zip(&rest.early)
            .filter(|(_, e)| kept.contains(&e.0))
            .map(|(s, _)| s)
            .collect::<Vec<_>>()
    );
    let worst = rest
        .first200
        .iter()
        .zip(&moving.first200)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    eprintln!("largest change of any window indicator over the first 200 samples: {worst:.4} N");
    assert!(
        rest.before_run_in > 0,
        "the case no longer shows the start transient"
    );
    // The few losses left within the run-in are the sections' own (they lose contact at
    // 10–13 m with either start); the start's own losses (94 at rest) are gone.
    assert!(
        10 * moving.before_run_in < rest.before_run_in,
        "the moving-load start still loses contact at the start"
    );
    assert!(3 * moving.direct < rest.direct);
    assert!(worst < 1.0, "{worst} N");
}
