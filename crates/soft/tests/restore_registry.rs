//! Restoring through the registry ([`tamis_soft::with_restored`]): a run restored from its
//! checkpoint by runtime choice continues bit for bit; a checkpoint restored with another
//! choice is a `CheckpointMismatch`; arbitrary, truncated or bit-flipped bytes are errors (or,
//! for a flipped value bit, an engine), never a panic.

use proptest::prelude::*;
use tamis_contact::{NormalLaw, TangentialLaw};
use tamis_core::{DVec3, Observations};
use tamis_integrate::{Integrator, Scheme};
use tamis_soft::{
    Energy, Engine, EngineVisitor, LawChoice, NormalChoice, PairParams, RunChoice, SoftConfig,
    SoftError, TangentialChoice, with_engine, with_restored,
};

mod common;
use common::{Lattice, R, lattice_scene, mass};

/// The choices of `common::friction_laws` (LSD without attraction + Cundall–Strack).
fn choice() -> RunChoice {
    let m = mass();
    let class = |k_n: f64, e_n: f64, m_ij: f64| PairParams {
        k_n,
        e_n,
        k_t: Some(2.0 / 7.0 * k_n),
        mu: 0.3,
        m_ij,
    };
    RunChoice {
        laws: LawChoice {
            normal: NormalChoice::LsdNoAttraction,
            tangential: TangentialChoice::CundallStrack,
        },
        scheme: Scheme::VelocityVerletHalf,
        rotation: None,
        particle_contacts: true,
        search: "cell-verlet-strict".into(),
        pg: class(2e5, 0.84, m),
        pp: class(5e5, 0.99, 0.5 * m),
        conventions: Default::default(),
    }
}

fn system(n: usize) -> tamis_core::System {
    let lat = Lattice {
        spacing_over_r: 2.4,
        clearance: 0.2e-3,
        velocity: |k| DVec3::new(0.1 * (k % 5) as f64 - 0.2, 0.0, -1.0),
        spin: |_| DVec3::ZERO,
    };
    lattice_scene(n, true, &lat)
}

fn cfg() -> SoftConfig {
    let mut c = SoftConfig::new(1.5e-7, 0.25 * 2.0 * R);
    c.observers.sample_interval = 1e-4;
    c.track_dissipation = true;
    c
}

/// What a run leaves, whatever the engine type, as bits.
#[derive(Debug, PartialEq)]
struct Summary {
    ids: Vec<u32>,
    pos: Vec<u64>,
    vel: Vec<u64>,
    omega: Vec<u64>,
    energy: [u64; 7],
    observations: Observations,
    steps: u64,
}

fn summary<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    e: &Engine<N, T, I, PP>,
) -> Summary {
    let bits = |v: &[DVec3]| {
        v.iter()
            .flat_map(|p| p.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    let en: Energy = e.energy();
    Summary {
        ids: e.ids().to_vec(),
        pos: bits(e.positions()),
        vel: bits(e.velocities()),
        omega: bits(e.omegas()),
        energy: [
            en.kinetic,
            en.potential,
            en.elastic,
            en.elastic_tangential,
            en.dissipated_normal,
            en.dissipated_tangential,
            en.exited,
        ]
        .map(f64::to_bits),
        observations: e.observations().clone(),
        steps: e.steps(),
    }
}

/// Runs `first` steps, checkpoints, runs `then` more; returns the checkpoint and the end.
struct RunAndCheckpoint {
    first: u64,
    then: u64,
}

impl EngineVisitor for RunAndCheckpoint {
    type Output = (Vec<u8>, Summary);
    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        mut engine: Engine<N, T, I, PP>,
    ) -> Result<Self::Output, SoftError> {
        engine.run_steps(self.first)?;
        let bytes = engine.checkpoint()?;
        engine.run_steps(self.then)?;
        Ok((bytes, summary(&engine)))
    }
}

/// Runs `steps` steps.
struct Run(u64);

impl EngineVisitor for Run {
    type Output = Summary;
    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        mut engine: Engine<N, T, I, PP>,
    ) -> Result<Summary, SoftError> {
        engine.run_steps(self.0)?;
        Ok(summary(&engine))
    }
}

/// Touches nothing: whether the bytes restore at all.
struct Nothing;

impl EngineVisitor for Nothing {
    type Output = usize;
    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        engine: Engine<N, T, I, PP>,
    ) -> Result<usize, SoftError> {
        Ok(engine.len())
    }
}

#[test]
fn a_run_restored_through_the_registry_continues_bit_for_bit() {
    let c = choice();
    let (bytes, uninterrupted) = with_engine(
        system(80),
        &c,
        cfg(),
        RunAndCheckpoint {
            first: 15_000,
            then: 25_000,
        },
    )
    .unwrap();
    let resumed = with_restored(&bytes, &c, Run(25_000)).unwrap();
    // The run has contacts with springs and dissipation on both sides of the checkpoint.
    assert!(f64::from_bits(uninterrupted.energy[5]) > 0.0);
    assert_eq!(uninterrupted.steps, 40_000);
    assert_eq!(resumed, uninterrupted);
    // The check can fail: one step fewer is another state.
    let short = with_restored(&bytes, &c, Run(24_999)).unwrap();
    assert_ne!(short, uninterrupted);
}

#[test]
fn a_checkpoint_restored_with_another_choice_is_a_mismatch() {
    let c = choice();
    let (bytes, _) = with_engine(
        system(10),
        &c,
        cfg(),
        RunAndCheckpoint {
            first: 100,
            then: 0,
        },
    )
    .unwrap();
    let mut gear = c.clone();
    gear.scheme = Scheme::Gear4;
    let mut smooth = c.clone();
    smooth.laws.tangential = TangentialChoice::Frictionless;
    let mut printed = c.clone();
    printed.laws.normal = NormalChoice::Lsd;
    let mut tracer = c.clone();
    tracer.particle_contacts = false;
    let mut no_spin = c.clone();
    no_spin.rotation = Some(false);
    for (what, other) in [
        ("gear4", gear),
        ("frictionless", smooth),
        ("lsd", printed),
        ("particle contacts true", tracer),
        ("rotation true", no_spin),
    ] {
        match with_restored(&bytes, &other, Nothing) {
            Err(SoftError::CheckpointMismatch { written, expected }) => {
                assert!(
                    written.contains(what) || expected.contains(what),
                    "{what}: {written} / {expected}"
                );
                assert_ne!(written, expected);
            }
            r => panic!("{what}: {r:?}"),
        }
    }
    // The same choice restores; another search method is not part of the state.
    assert_eq!(with_restored(&bytes, &c, Nothing).unwrap(), 10);
    let mut brute = c.clone();
    brute.search = tamis_broadphase::Method::ALL
        .iter()
        .find(|m| m.key() != c.search)
        .unwrap()
        .key()
        .to_string();
    assert_eq!(with_restored(&bytes, &brute, Nothing).unwrap(), 10);
}

#[test]
fn a_checkpoint_of_another_version_is_named_as_such() {
    let c = choice();
    let (mut bytes, _) = with_engine(
        system(5),
        &c,
        cfg(),
        RunAndCheckpoint { first: 10, then: 0 },
    )
    .unwrap();
    // The version leads the checkpoint (a varint: one byte below 251).
    assert_eq!(u32::from(bytes[0]), tamis_soft::checkpoint::VERSION);
    bytes[0] = 5;
    match with_restored(&bytes, &c, Nothing) {
        Err(SoftError::CheckpointMismatch { written, .. }) => {
            assert!(written.contains("version 5"), "{written}")
        }
        r => panic!("{r:?}"),
    }
}

fn valid_checkpoint() -> &'static [u8] {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(|| {
        with_engine(
            system(12),
            &choice(),
            cfg(),
            RunAndCheckpoint {
                first: 3_000,
                then: 0,
            },
        )
        .unwrap()
        .0
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn random_bytes_never_restore(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        prop_assert!(with_restored(&bytes, &choice(), Nothing).is_err());
    }

    #[test]
    fn random_bytes_after_a_valid_kind_never_panic(
        tail in proptest::collection::vec(any::<u8>(), 0..4096),
        keep in 0usize..200,
    ) {
        // A valid version and kind, then garbage: the body's decoder and the shape checks.
        let good = valid_checkpoint();
        let mut bytes = good[..keep.min(good.len())].to_vec();
        bytes.extend_from_slice(&tail);
        let _ = with_restored(&bytes, &choice(), Nothing);
    }

    #[test]
    fn truncated_checkpoints_are_errors(cut in 0.0f64..1.0) {
        let good = valid_checkpoint();
        let len = ((good.len() as f64) * cut) as usize;
        prop_assert!(with_restored(&good[..len], &choice(), Nothing).is_err());
    }

    #[test]
    fn bit_flipped_checkpoints_never_panic(at in 0.0f64..1.0, bit in 0u32..8) {
        let mut bytes = valid_checkpoint().to_vec();
        let k = ((bytes.len() as f64) * at) as usize;
        bytes[k] ^= 1 << bit;
        // A flipped bit of a value may restore; a flipped length or index must not panic,
        // then or at the next steps.
        if let Ok(_n) = with_restored(&bytes, &choice(), Nothing) {
            let _ = with_restored(&bytes, &choice(), Run(20));
        }
    }
}
