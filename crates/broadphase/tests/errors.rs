//! Bad input returns a clear error naming the value and the bound, for every method.

use tamis_broadphase::{BedIndex, BroadphaseError, Grid, Method, SearchConfig};
use tamis_core::{CoreError, DVec3, Domain};

fn domain() -> Domain {
    Domain::laterally_periodic(1.0, 1.0, 1.0).unwrap()
}

#[test]
fn nan_position_is_rejected_by_every_method() {
    let bed = [DVec3::new(0.5, 0.5, 0.1)];
    for &m in Method::ALL {
        let mut s = m
            .build(&domain(), &bed, &[0.1], SearchConfig::new(0.001, 0.01))
            .unwrap();
        let pos = [DVec3::new(0.2, 0.2, 0.2), DVec3::new(0.3, f64::NAN, 0.2)];
        let e = s.rebuild(&pos, &[0.01, 0.01]).unwrap_err();
        assert!(
            matches!(e, BroadphaseError::BadPosition { index: 1, .. }),
            "{m:?}: {e}"
        );
        assert!(e.to_string().contains("mobile sphere 1"), "{e}");
        // Also after a good build, on update.
        s.rebuild(&pos[..1], &[0.01]).unwrap();
        let e = s.update(&[DVec3::splat(f64::NAN)], &[0.01]).unwrap_err();
        assert!(
            matches!(e, BroadphaseError::BadPosition { index: 0, .. }),
            "{m:?}: {e}"
        );
    }
    // A NaN bed sphere fails at construction.
    let e = Method::DEFAULT
        .build(
            &domain(),
            &[DVec3::splat(f64::NAN)],
            &[0.1],
            SearchConfig::new(0.0, 0.01),
        )
        .unwrap_err();
    assert!(e.to_string().contains("bed sphere 0"), "{e}");
}

#[test]
fn bad_radii_and_skin_are_rejected() {
    let d = domain();
    for &m in Method::ALL {
        for skin in [-1e-3, f64::NAN] {
            let e = m
                .build(&d, &[], &[], SearchConfig::new(skin, 0.01))
                .unwrap_err();
            assert!(e.to_string().contains("skin"), "{e}");
        }
        for r in [0.0, -0.01] {
            let e = m
                .build(&d, &[], &[], SearchConfig::new(0.0, r))
                .unwrap_err();
            assert!(e.to_string().contains("max_mobile_radius (m) = "), "{e}");
        }
        let e = m
            .build(
                &d,
                &[DVec3::splat(0.5)],
                &[0.0],
                SearchConfig::new(0.0, 0.01),
            )
            .unwrap_err();
        assert!(e.to_string().contains("radius 0 m"), "{e}");
        let mut s = m.build(&d, &[], &[], SearchConfig::new(0.0, 0.01)).unwrap();
        let e = s.rebuild(&[DVec3::splat(0.5)], &[0.02]).unwrap_err();
        assert!(
            e.to_string().contains("0.02 m > max_mobile_radius = 0.01"),
            "{e}"
        );
        let e = s.rebuild(&[DVec3::splat(0.5)], &[-0.01]).unwrap_err();
        assert!(matches!(e, BroadphaseError::BadRadius { .. }), "{e}");
        let e = s.rebuild(&[DVec3::splat(0.5)], &[]).unwrap_err();
        assert!(matches!(e, BroadphaseError::LengthMismatch { .. }), "{e}");
    }
}

#[test]
fn scalar_parameters_fail_with_the_core_error_naming_value_and_bound() {
    let d = domain();
    let e = SearchConfig::new(-1e-3, 0.01).validate().unwrap_err();
    assert_eq!(
        e,
        BroadphaseError::Core(CoreError::Negative {
            what: "skin (m)",
            value: -1e-3
        })
    );
    assert_eq!(e.to_string(), "skin (m) = -0.001 must be >= 0");
    let e = Grid::new(&d, 0.0).unwrap_err();
    assert_eq!(e.to_string(), "minimum cell size (m) = 0 must be > 0");
    let e = BedIndex::new(&d, &[DVec3::splat(0.5)], &[0.1], f64::NAN, 0.1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bed index reach (m) = NaN is not finite: give a finite number"
    );
    // Transparent: shown as the core error, whose (empty) source is forwarded.
    assert!(std::error::Error::source(&e).is_none());
}

#[test]
fn periodic_box_smaller_than_twice_the_range_is_rejected() {
    // Bed radius 0.3 + mobile 0.01 + skin 0 = 0.31 > half of 0.6.
    let d = Domain::laterally_periodic(0.6, 1.0, 1.0).unwrap();
    for &m in Method::ALL {
        let e = m
            .build(
                &d,
                &[DVec3::splat(0.3)],
                &[0.3],
                SearchConfig::new(0.0, 0.01),
            )
            .unwrap_err();
        assert!(
            matches!(e, BroadphaseError::PeriodicBoxTooSmall { axis: 0, .. }),
            "{m:?}: {e}"
        );
        assert!(e.to_string().contains("axis 0 = 0.6 m"), "{e}");
    }
    // The same box is fine with the axis bounded.
    let d = Domain::new(DVec3::ZERO, DVec3::new(0.6, 1.0, 1.0), [false, true, false]).unwrap();
    for &m in Method::ALL {
        m.build(
            &d,
            &[DVec3::splat(0.3)],
            &[0.3],
            SearchConfig::new(0.0, 0.01),
        )
        .unwrap();
    }
}

#[test]
fn grid_and_bed_index_errors() {
    let d = Domain::laterally_periodic(0.05, 1.0, 1.0).unwrap();
    let e = Grid::new(&d, 0.1).unwrap_err();
    assert!(
        e.to_string().contains("smaller than one cell = 0.1 m"),
        "{e}"
    );
    let e = BedIndex::new(&domain(), &[DVec3::splat(0.5)], &[0.1], -1.0, 0.1).unwrap_err();
    assert!(e.to_string().contains("reach"), "{e}");
}

#[test]
fn registry_keys_round_trip_and_visitor_sees_the_concrete_type() {
    use tamis_broadphase::{NeighbourSearch, SearchVisitor};
    struct Name;
    impl SearchVisitor for Name {
        type Output = &'static str;
        fn visit<S: NeighbourSearch + Send + 'static>(self, search: S) -> &'static str {
            search.name()
        }
    }
    for &m in Method::ALL {
        assert_eq!(Method::from_key(m.key()), Some(m));
        let boxed = m
            .build(&domain(), &[], &[], SearchConfig::new(0.0, 0.01))
            .unwrap();
        let name = m
            .with_search(&domain(), &[], &[], SearchConfig::new(0.0, 0.01), Name)
            .unwrap();
        assert_eq!(boxed.name(), name);
    }
    assert_eq!(Method::from_key("nope"), None);
}

#[test]
fn generic_engines_can_build_their_search() {
    use tamis_broadphase::{BuildSearch, DefaultSearch, TwoMesh};
    fn pairs_of<S: BuildSearch>() -> usize {
        let mut s = S::build(
            &domain(),
            &[DVec3::splat(0.5)],
            &[0.1],
            SearchConfig::new(0.0, 0.01),
        )
        .unwrap();
        s.rebuild(
            &[DVec3::new(0.5, 0.5, 0.605), DVec3::new(0.5, 0.5, 0.62)],
            &[0.01, 0.01],
        )
        .unwrap();
        s.pairs().mobile.len() + s.pairs().fixed.len()
    }
    assert_eq!(pairs_of::<DefaultSearch>(), 2);
    assert_eq!(pairs_of::<TwoMesh>(), 2);
}
