//! The Rose index on fully segregated and well-shuffled pairs of species.

mod common;

use common::TwoDiscs;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use tamis_analysis::mixing::{MixingOptions, Sampling, Species, concentration_profile, rose_index};

#[test]
fn segregated_species_give_m_near_zero() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    // Two blobs side by side along x, as released (Fig 5.1).
    let d = TwoDiscs::new(&mut rng, 0.01, (5000, -0.012), (5000, 0.012));
    let (a, b) = d.species(1.0, 1.0);
    let s = rose_index(a, b, &MixingOptions::default()).unwrap();
    assert!((s.sigma0_2 - 0.25).abs() < 1e-15 && (s.f_a - 0.5).abs() < 1e-15);
    assert!(s.index.abs() < 0.02, "{s:?}");
    assert!(s.sigma_m2 <= s.sigma0_2 + 1e-15);
}

#[test]
fn shuffled_species_give_m_near_one_and_the_binomial_variance() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(6);
    let d = TwoDiscs::new(&mut rng, 0.05, (20_000, 0.0), (20_000, 0.0));
    let (a, b) = d.species(1.0, 1.0);
    let s = rose_index(a, b, &MixingOptions::default()).unwrap();
    assert!(s.index > 0.99, "{s:?}");
    // A random mixture sits at Lacey's σ_R² (5.7): (5.8) σ_R² ≲ σ_m² ≪ σ₀².
    let ratio = s.sigma_m2 / s.sigma_r2;
    assert!(ratio > 0.7 && ratio < 1.3, "{s:?}");
    // Fewer, larger samples (m0 inside (5.11)) do not change the verdict.
    let s = rose_index(
        a,
        b,
        &MixingOptions {
            sampling: Sampling::SampleMass(1000.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.samples, 40);
    assert!(s.index > 0.99);
}

#[test]
fn unequal_sizes_with_equal_total_mass() {
    // d/d2 = 2 with N2 = 8 N (Table 5.1 rule): equal masses, f_A = 1/2.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let d = TwoDiscs::new(&mut rng, 0.03, (1000, 0.0), (8000, 0.0));
    let (a, b) = d.species(8.0, 1.0);
    let s = rose_index(a, b, &MixingOptions::default()).unwrap();
    assert!((s.f_a - 0.5).abs() < 1e-15);
    assert!(s.index > 0.9, "{s:?}");
    let prof = concentration_profile(a, b, &MixingOptions::default(), 10).unwrap();
    assert!(prof.iter().all(|(_, c)| (0.0..=1.0).contains(c)));
    let mean = prof.iter().map(|p| p.1).sum::<f64>() / prof.len() as f64;
    assert!((mean - 0.5).abs() < 0.1, "{prof:?}");
    // Segregated by side: c_a is 1 on one side and 0 on the other.
    let d = TwoDiscs::new(&mut rng, 0.01, (1000, -0.012), (8000, 0.012));
    let (a, b) = d.species(8.0, 1.0);
    let prof = concentration_profile(a, b, &MixingOptions::default(), 8).unwrap();
    assert_eq!(prof.first().unwrap().1, 1.0);
    assert_eq!(prof.last().unwrap().1, 0.0);
}

#[test]
fn invalid_mixing_input_is_rejected() {
    let x = [0.0, 1.0];
    let ok = Species::new(&x, &x, 1.0);
    let empty = Species::new(&[], &[], 1.0);
    assert!(rose_index(ok, empty, &MixingOptions::default()).is_err());
    let nan = [f64::NAN, 0.0];
    let bad = Species::new(&nan, &x, 1.0);
    let e = rose_index(bad, ok, &MixingOptions::default()).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    let opts = MixingOptions {
        sampling: Sampling::SampleMass(0.5),
        ..Default::default()
    };
    let e = rose_index(ok, ok, &opts).unwrap_err();
    assert!(e.to_string().contains("m0"), "{e}");
}
