//! Source: issue 8, "Layouts" (the layout rule) and "Verification" (first two items).
//! Setup: the bundled paper study `studies/support-height-errors.toml` with a `[spans]` table of
//! one span, 8 m; the layout rule at 7.5 m (N − W odd: the window shifts towards the start) and
//! 6.5 m (even), against the same sections written out by hand with `section.spans_m`.
//! Goal: the generated 8 m layout is the paper section (same resolved study; same supports,
//! heights, flanges, mesh, window, start and run-in in the built model) and its σ* equals what
//! the tolerance engine computes (as `ocrtol tolerance` runs it) on the paper study with the same seed and samples, bit for bit
//! (1 000 samples instead of the study's 10 000 to keep the test short: the code path is the
//! same, only the sample count differs); a generated layout builds the same model as its
//! hand-written `spans_m` twin, with the counts and window the rule states.

use ocrtol::layout::{Case, evaluate, layout_study};
use ocrtol::sim::Simulator;
use ocrtol::study::Study;
use ocrtol::study::spans::{SpansSettings, Values};

fn paper() -> Study {
    let text = std::fs::read_to_string("studies/support-height-errors.toml").unwrap();
    let s = Study::from_toml(&text).unwrap();
    s.validate().unwrap();
    s
}

fn case(l: f64, speed: f64) -> Case {
    let spans = SpansSettings {
        span_m: Some(Values::One(l)),
        speed_kmh: Some(Values::One(speed)),
        ..Default::default()
    };
    ocrtol::layout::cases(&paper(), &spans).unwrap().remove(0)
}

/// Every quantity of the built model that the layout decides.
fn same_model(a: &Simulator, b: &Simulator, what: &str) {
    let (sa, sb) = (&a.rail.section, &b.rail.section);
    assert_eq!(sa.support_x, sb.support_x, "{what}: supports");
    assert_eq!(sa.support_height, sb.support_height, "{what}: heights");
    assert_eq!(sa.flange_x, sb.flange_x, "{what}: flanges");
    assert_eq!(a.rail.mesh, b.rail.mesh, "{what}: mesh");
    assert_eq!(a.window, b.window, "{what}: window");
    assert_eq!(a.x_start, b.x_start, "{what}: start");
    assert_eq!(a.run_in, b.run_in, "{what}: run-in");
    assert_eq!(a.steps, b.steps, "{what}: steps");
}

#[test]
fn generated_8m_layout_is_the_paper_section_with_its_sigma_star() {
    let base = paper();
    let spans = SpansSettings::default();
    let (gen_study, layout) = layout_study(&base, &spans, &case(8.0, 130.0)).unwrap();
    // the generated study is the paper study itself (the rule writes the paper's own values)
    assert_eq!(gen_study, base);
    assert_eq!(layout.n_supports, 50);
    assert_eq!(layout.regular_spans, 43);
    assert_eq!(layout.window_spans, 25);
    assert_eq!(layout.n_flanges, 43);
    assert_eq!(layout.section_m, 362.0);
    assert_eq!(layout.window_m, (81.0, 281.0));
    assert_eq!(layout.x_start_m, 9.0);
    let a = Simulator::new(&gen_study.model()).unwrap();
    let b = Simulator::new(&base.model()).unwrap();
    same_model(&a, &b, "8 m");
    assert_eq!(a.rail.section.flange_x[0], 11.0);
    assert_eq!(a.rail.section.support_height[0], 0.02);
    assert_eq!(a.rail.section.support_height[49], 0.02);

    // σ*: the tolerance engine as `ocrtol tolerance` runs it on the paper study vs the span
    // study's evaluation
    let n = 1000;
    let mut b = base.clone();
    b.errors.samples = n;
    let tol = crate::common::design_of(&b);
    let mut s = gen_study.clone();
    s.errors.samples = n;
    let o = evaluate(&s).unwrap();
    eprintln!(
        "8 m, {n} samples: σ* = {:?} mm (tolerance: {} mm), active {:?}",
        o.sigma_star_mm,
        tol.sigma_star * 1e3,
        o.active_limit
    );
    assert_eq!(o.sigma_star_mm, Some(tol.sigma_star * 1e3));
    assert_eq!(o.tolerance_mm, Some(tol.tolerance * 1e3));
    assert_eq!(o.active_limit.as_deref(), Some(tol.active_limit.as_str()));
    assert_eq!(o.nominal.std, tol.nominal.std);
    // spans resolves directly only up to the overall optimistic bound (the tolerance command up
    // to each limit's own): never more samples, the same σ*
    assert!(o.direct_samples <= tol.direct_samples);
}

#[test]
fn generated_layouts_equal_their_hand_written_spans() {
    let base = paper();
    let spans = SpansSettings::default();
    // (L, N = round(344/L), W = round(200/L), window start by hand)
    for (l, n, w, x0) in [
        // 46 regular spans, 27 in the window, N − W = 19 odd: 9 spans before, 10 after
        (7.5, 46usize, 27usize, 9.0 + 9.0 * 7.5),
        // 53 and 31, N − W = 22: 11 on each side
        (6.5, 53, 31, 9.0 + 11.0 * 6.5),
    ] {
        let (gen_study, layout) = layout_study(&base, &spans, &case(l, 110.0)).unwrap();
        assert_eq!((layout.regular_spans, layout.window_spans), (n, w), "{l} m");
        assert_eq!(layout.n_supports, n + 7, "{l} m");
        assert_eq!(layout.n_flanges, n, "{l} m: one flange per regular span");
        assert_eq!(layout.window_m.0, x0, "{l} m");
        assert_eq!(layout.window_m.1, x0 + w as f64 * l, "{l} m");
        assert_eq!(layout.section_m, 18.0 + n as f64 * l, "{l} m");
        let mut hand = base.clone();
        let mut sp = vec![1.0, 3.0, 5.0];
        sp.extend(std::iter::repeat_n(l, n));
        sp.extend([5.0, 3.0, 1.0]);
        hand.section.spans_m = Some(sp);
        hand.section.flange_min_span_m = l;
        hand.window.spans = w;
        hand.run.speed_kmh = 110.0;
        hand.validate().unwrap();
        let a = Simulator::new(&gen_study.model()).unwrap();
        let b = Simulator::new(&hand.model()).unwrap();
        same_model(&a, &b, &format!("{l} m"));
        // the flanges sit flange_offset_m = 2 m after the first support of each regular span
        let sec = &a.rail.section;
        for (k, &f) in sec.flange_x.iter().enumerate() {
            assert_eq!(f, sec.support_x[3 + k] + 2.0, "{l} m: flange {k}");
        }
        assert_eq!(
            a.x_start, sec.support_x[3],
            "{l} m: start at the first regular support"
        );
        // and the nominal run is the same run
        let fa = a.simulate_offsets(&vec![0.0; a.supports()]).force;
        let fb = b.simulate_offsets(&vec![0.0; b.supports()]).force;
        assert_eq!(fa, fb, "{l} m: nominal contact force");
    }
}
