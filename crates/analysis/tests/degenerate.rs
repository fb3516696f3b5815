//! Degenerate input returns an error that says what is wrong; arbitrary input never panics or
//! loops.

mod common;

use common::{X, exact_curve, fit_default};
use proptest::prelude::*;
use tamis_analysis::AnalysisError;
use tamis_analysis::elution::{
    ElutionFitOptions, ElutionLaw, LawParams, Param, Weighting, fit_elution,
};
use tamis_analysis::mixing::{MixingOptions, Species, mixing_plateau, rose_index};
use tamis_analysis::receptacle::Receptacle;
use tamis_analysis::transit::{fit_velocity_relaxation, stationary_velocity, transit_summary};
use tamis_analysis::window::{WindowOptions, find_linear_window};

fn fit(t: &[f64], c: &[f64]) -> Result<tamis_analysis::elution::ElutionFit, AnalysisError> {
    fit_default(ElutionLaw::Advection, t, c)
}

fn message(r: Result<impl std::fmt::Debug, AnalysisError>) -> String {
    r.unwrap_err().to_string()
}

#[test]
fn elution_fit_errors_say_what_is_wrong() {
    let good_t: Vec<f64> = (1..50).map(|i| i as f64 * 0.2).collect();
    let good_c = exact_curve(ElutionLaw::Advection, &LawParams::new(0.04, 2e-4), &good_t);
    assert!(fit(&good_t, &good_c).is_ok());

    let m = message(fit(&[], &[]));
    assert!(m.contains("no points"), "{m}");
    let m = message(fit(&[1.0], &[0.5]));
    assert!(m.contains("1 points given, at least 3"), "{m}");
    let m = message(fit(&[2.0; 10], &good_c[..10]));
    assert!(m.contains("all 10 times are equal"), "{m}");
    let mut t = good_t.clone();
    t[3] = f64::NAN;
    let m = message(fit(&t, &good_c));
    assert!(m.contains("times t[3] = NaN is not finite"), "{m}");
    let mut c = good_c.clone();
    c[7] = f64::INFINITY;
    let m = message(fit(&good_t, &c));
    assert!(m.contains("C[7]") || m.contains("values C[7]"), "{m}");
    let mut t = good_t.clone();
    t[0] = -0.5;
    let m = message(fit(&t, &good_c));
    assert!(m.contains("t[0] = -0.5 is negative"), "{m}");
    let m = message(fit(&good_t, &vec![0.3; good_t.len()]));
    assert!(m.contains("never rises"), "{m}");
    let falling: Vec<f64> = good_c.iter().map(|c| 1.0 - c).collect();
    let m = message(fit(&good_t, &falling));
    assert!(m.contains("never rises"), "{m}");
    let m = message(fit(&good_t[..5], &good_c[..4]));
    assert!(m.contains("lengths differ (5 vs 4)"), "{m}");
    let m = message(fit_elution(
        ElutionLaw::Advection,
        -1.0,
        &good_t,
        &good_c,
        &ElutionFitOptions::default(),
    ));
    assert!(m.contains("depth x (m) = -1"), "{m}");
    let m = message(fit_elution(
        ElutionLaw::Advection,
        X,
        &good_t,
        &good_c,
        &ElutionFitOptions::default().fix(Param::K, 0.1),
    ));
    assert!(m.contains("K is not a parameter"), "{m}");
    let m = message(fit_elution(
        ElutionLaw::Advection,
        X,
        &good_t,
        &good_c,
        &ElutionFitOptions::default().fix(Param::V, -2.0),
    ));
    assert!(m.contains("V = -2"), "{m}");
    let m = message(fit_elution(
        ElutionLaw::Advection,
        X,
        &good_t,
        &good_c,
        &ElutionFitOptions::default().weighting(Weighting::PerPoint(vec![0.0; good_t.len()])),
    ));
    assert!(m.contains("0 points given"), "{m}");
}

#[test]
fn other_estimators_reject_degenerate_input() {
    let m = message(transit_summary(&[]));
    assert!(m.contains("no points"), "{m}");
    let m = message(transit_summary(&[1.0, f64::NAN]));
    assert!(m.contains("[1] = NaN"), "{m}");
    let m = message(fit_velocity_relaxation(
        &[1.0; 6],
        &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
    ));
    assert!(m.contains("all 6 times are equal"), "{m}");
    let t: Vec<f64> = (0..20).map(f64::from).collect();
    let m = message(stationary_velocity(
        &t,
        &t,
        Some(3.0),
        &WindowOptions::default(),
    ));
    assert!(m.contains("3 points given, at least 8"), "{m}");
    let m = message(find_linear_window(
        "x",
        &[0.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        &[0.0; 8],
        8,
        &WindowOptions::default(),
    ));
    assert!(m.contains("times must increase"), "{m}");
    let m = message(mixing_plateau(&t[..3], &t[..3], 4, 0.01));
    assert!(m.contains("3 points given, at least 4"), "{m}");
    let big = [1e300; 3];
    let heavy = Species::new(&big, &big, 1e308);
    let m = message(rose_index(heavy, heavy, &MixingOptions::default()));
    assert!(m.contains("total mass"), "{m}");
    let m = message(Receptacle::from_positions(
        &[0.0],
        &[0.0],
        (0.0, 0.0),
        0.0,
        20,
    ));
    assert!(m.contains("cell size (m) = 0"), "{m}");
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.0e3..1.0e3f64,
        2 => 0.0..20.0f64,
        1 => any::<f64>(),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e308),
        1 => Just(0.0),
        1 => Just(f64::MIN_POSITIVE),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn elution_fits_never_panic(
        t in prop::collection::vec(any_f64(), 0..40),
        c in prop::collection::vec(any_f64(), 0..40),
        depth in any_f64(),
        start in any_f64(),
        law in 0usize..4,
        weight in any_f64(),
    ) {
        let n = t.len().min(c.len());
        let law = ElutionLaw::ALL[law];
        let opts = ElutionFitOptions {
            max_iterations: 100,
            ..ElutionFitOptions::default()
        }
        .start(Param::V, start)
        .weighting(Weighting::ShortTimes { until: weight, factor: 3.0 });
        let r = fit_elution(law, depth, &t[..n], &c[..n], &opts);
        if let Ok(f) = r {
            prop_assert!(f.iterations <= 100);
            prop_assert!(f.velocity().value > 0.0 && f.d_par().value > 0.0);
        }
        let _ = fit_elution(law, X, &t[..n], &c[..n], &ElutionFitOptions::default());
    }

    #[test]
    fn sorted_noisy_curves_fit_or_fail_cleanly(
        mut t in prop::collection::vec(0.0..50.0f64, 3..60),
        noise in prop::collection::vec(-0.5..0.5f64, 60),
        v in 1e-4..10.0f64,
        d in 1e-9..1.0f64,
    ) {
        t.sort_by(f64::total_cmp);
        let p = LawParams::new(v, d);
        let c: Vec<f64> = t.iter().zip(&noise).map(|(&t, e)| {
            ElutionLaw::Advection.cumulative(X, &p, t) + e
        }).collect();
        for law in ElutionLaw::ALL {
            if let Ok(f) = fit_elution(law, X, &t, &c, &ElutionFitOptions::default()) {
                prop_assert!(f.quality.rmse.is_finite());
                prop_assert!(f.params.iter().all(|q| q.estimate.value.is_finite()));
            }
        }
    }

    #[test]
    fn other_estimators_never_panic(
        t in prop::collection::vec(any_f64(), 0..40),
        y in prop::collection::vec(any_f64(), 0..40),
        tol in any_f64(),
    ) {
        let n = t.len().min(y.len());
        let (t, y) = (&t[..n], &y[..n]);
        let _ = transit_summary(t);
        let _ = fit_velocity_relaxation(t, y);
        let _ = stationary_velocity(t, y, None, &WindowOptions::default());
        let _ = find_linear_window("p", t, y, n, &WindowOptions { tolerance: tol, ..Default::default() });
        let _ = mixing_plateau(t, y, 4, tol);
        let a = Species { x: t, y, particle_mass: 1.0 };
        let b = Species::new(y, t, tol.abs());
        let _ = rose_index(a, b, &MixingOptions::default());
        if let Ok(r) = Receptacle::from_positions(t, y, (0.0, 0.0), 0.01, 20) {
            let _ = r.fit_gaussian();
        }
        let _ = tamis_analysis::dispersion::d_perp_bridgwater(t, y, None, tol);
        let _ = tamis_analysis::geometry::crowding_number(tol, 1e-3, 1e-2);
    }

    #[test]
    fn sizes_from_input_never_exhaust_memory(
        n in 0usize..50,
        bins in any::<usize>(),
        k in any::<usize>(),
        m0 in any_f64(),
        ma in any_f64(),
        mb in any_f64(),
    ) {
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let _ = tamis_analysis::transit::time_distribution(&x, bins);
        let _ = Receptacle::from_positions(&x, &x, (0.0, 0.0), 0.01, bins % 100_000);
        let a = Species::new(&x, &x, ma);
        let b = Species::new(&x, &x, mb);
        for sampling in [
            tamis_analysis::mixing::Sampling::Samples(k),
            tamis_analysis::mixing::Sampling::SampleMass(m0),
            tamis_analysis::mixing::Sampling::Auto,
        ] {
            let opts = MixingOptions { sampling, ..MixingOptions::default() };
            if let Ok(s) = rose_index(a, b, &opts) {
                prop_assert!(s.samples <= 2 * n.max(1));
            }
        }
        let _ = tamis_analysis::mixing::concentration_profile(a, b, &MixingOptions::default(), bins);
    }
}
