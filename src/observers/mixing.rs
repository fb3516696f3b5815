//! The Rose mixing index M(t) of two blobs (Lominé 2007 chapter 5, eq. (5.15)) as an
//! [`Observer`]: on its own [`SampleClock`] it takes the horizontal positions of both species
//! from the engine's [`View`], computes `tamis_analysis::mixing::rose_index` over equal-mass
//! half-circle samples (eqs. (5.11)–(5.14)), and keeps the series (t, M). It records the
//! first exit and then asks the engine to stop: the thesis computes M while every particle is
//! still in the bed.
//!
//! Species are told apart by particle id, as [`crate::scene::Scene::build`] numbers them: the
//! first blob's particles have ids `0..n_a`, the second blob's follow. Particles the engine has
//! put to rest count: they are still in the bed and part of the mixture.

use tamis_analysis::AnalysisError;
use tamis_analysis::mixing::{MixingOptions, MixingState, Sampling, Species, rose_index};
use tamis_core::{ExitRecord, Observer, SampleClock, View};

use crate::scene::BuiltScene;

/// M(t) of two species, sampled on a regular clock until the first exit.
#[derive(Debug, Clone)]
pub struct MixingIndex {
    clock: SampleClock,
    options: MixingOptions,
    first_b: u32,
    mass_a: f64,
    mass_b: f64,
    t: Vec<f64>,
    m: Vec<f64>,
    last: Option<MixingState>,
    first_exit: Option<f64>,
    failed: Option<(f64, AnalysisError)>,
    // Scratch columns, reused between samples: [species][x, y].
    xy: [[Vec<f64>; 2]; 2],
}

impl MixingIndex {
    /// An observer for two monodisperse species: ids below `first_b` are species a (particle
    /// mass `mass_a`, kg), the others species b (`mass_b`); M is sampled from `t0` every
    /// `interval` s with `options` (bed axis, direction of the half-planes, sample size).
    pub fn new(
        options: MixingOptions,
        first_b: u32,
        mass_a: f64,
        mass_b: f64,
        t0: f64,
        interval: f64,
    ) -> Self {
        Self {
            clock: SampleClock::new(t0, interval),
            options,
            first_b,
            mass_a,
            mass_b,
            t: Vec::new(),
            m: Vec::new(),
            last: None,
            first_exit: None,
            failed: None,
            xy: Default::default(),
        }
    }

    /// The observer of a built two-blob scene (chapter 5): species a is the first blob,
    /// species b the second ([`BuiltScene::blob_ids`]); the bed axis is the receptacle centre,
    /// the half-planes are split along x (the line joining the blobs), K = √N samples
    /// (`Sampling::Auto`: the thesis does not give m₀); M every `interval` s from the scene's
    /// start. `None` unless the scene has exactly two blobs.
    pub fn two_blobs(built: &BuiltScene, interval: f64) -> Option<Self> {
        let [a, b] = &built.blob_ids[..] else {
            return None;
        };
        let p = &built.system.particles;
        let mass_of = |id: u32| Some(p.mass[p.id.iter().position(|&i| i == id)?]);
        let options = MixingOptions {
            axis: (built.receptacle_centre[0], built.receptacle_centre[1]),
            direction: 0.0,
            sampling: Sampling::Auto,
        };
        Some(Self::new(
            options,
            b.start,
            mass_of(a.start)?,
            mass_of(b.start)?,
            built.system.time,
            interval,
        ))
    }

    /// Sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// M at each sample time.
    pub fn index(&self) -> &[f64] {
        &self.m
    }

    /// The full state of the latest sample (σ_m², σ₀², samples K, particles per sample…).
    pub fn last_state(&self) -> Option<&MixingState> {
        self.last.as_ref()
    }

    /// Time of the first exit, s (`None`: none yet).
    pub fn first_exit(&self) -> Option<f64> {
        self.first_exit
    }

    /// The first sample whose index could not be computed, and why (sampling stops there).
    pub fn failure(&self) -> Option<&(f64, AnalysisError)> {
        self.failed.as_ref()
    }
}

impl Observer for MixingIndex {
    fn next_sample(&self) -> f64 {
        if self.stop_requested() {
            f64::INFINITY
        } else {
            self.clock.next()
        }
    }

    fn sample(&mut self, view: &View<'_>) {
        self.clock.advance(view.time);
        if self.stop_requested() {
            return;
        }
        self.xy.iter_mut().flatten().for_each(Vec::clear);
        for (id, p) in view.id.iter().zip(view.pos) {
            let s = &mut self.xy[usize::from(*id >= self.first_b)];
            s[0].push(p.x);
            s[1].push(p.y);
        }
        let [a, b] = &self.xy;
        match rose_index(
            Species::new(&a[0], &a[1], self.mass_a),
            Species::new(&b[0], &b[1], self.mass_b),
            &self.options,
        ) {
            Ok(st) => {
                self.t.push(view.time);
                self.m.push(st.index);
                self.last = Some(st);
            }
            Err(e) => self.failed = Some((view.time, e)),
        }
    }

    fn exit(&mut self, record: &ExitRecord) {
        self.first_exit.get_or_insert(record.time);
    }

    fn stop_requested(&self) -> bool {
        self.first_exit.is_some() || self.failed.is_some()
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;
    use tamis_core::DVec3;

    use super::*;

    const AXIS: (f64, f64) = (0.08, 0.08);
    const N: u32 = 200;

    fn options() -> MixingOptions {
        MixingOptions {
            axis: AXIS,
            direction: 0.0,
            sampling: Sampling::Auto,
        }
    }

    /// Positions of `N` particles per species: a within `a_x` and b within `b_x` (offsets from
    /// the axis along x, m), y within ±4 cm of it, at random.
    fn positions(seed: u64, a_x: (f64, f64), b_x: (f64, f64)) -> Vec<DVec3> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut at = |x: (f64, f64)| {
            DVec3::new(
                AXIS.0 + rng.random_range(x.0..x.1),
                AXIS.1 + rng.random_range(-0.04..0.04),
                0.1,
            )
        };
        let mut pos: Vec<DVec3> = (0..N).map(|_| at(a_x)).collect();
        pos.extend((0..N).map(|_| at(b_x)));
        pos
    }

    struct Columns {
        id: Vec<u32>,
        vel: Vec<DVec3>,
        radius: Vec<f64>,
    }

    impl Columns {
        fn new() -> Self {
            Self {
                id: (0..2 * N).collect(),
                vel: vec![DVec3::ZERO; 2 * N as usize],
                radius: vec![8e-4; 2 * N as usize],
            }
        }

        fn view<'a>(&'a self, time: f64, pos: &'a [DVec3]) -> View<'a> {
            View {
                time,
                id: &self.id,
                pos,
                vel: &self.vel,
                radius: &self.radius,
                resting: &[],
            }
        }
    }

    /// `rose_index` called directly on the species of `pos`.
    fn direct(pos: &[DVec3], mass_a: f64, mass_b: f64) -> f64 {
        let (a, b) = pos.split_at(N as usize);
        let xs = |s: &[DVec3]| s.iter().map(|p| p.x).collect::<Vec<_>>();
        let ys = |s: &[DVec3]| s.iter().map(|p| p.y).collect::<Vec<_>>();
        let (ax, ay, bx, by) = (xs(a), ys(a), xs(b), ys(b));
        rose_index(
            Species::new(&ax, &ay, mass_a),
            Species::new(&bx, &by, mass_b),
            &options(),
        )
        .unwrap()
        .index
    }

    #[test]
    fn segregated_species_give_m_near_0_and_mixed_ones_near_1_as_rose_index_does() {
        let cols = Columns::new();
        let segregated = positions(1, (-0.05, -0.005), (0.005, 0.05));
        let mixed = positions(2, (-0.05, 0.05), (-0.05, 0.05));
        let mut obs = MixingIndex::new(options(), N, 2e-5, 2e-5, 0.0, 0.01);
        obs.sample(&cols.view(0.0, &segregated));
        obs.sample(&cols.view(0.01, &mixed));
        let m = obs.index();
        assert_eq!(obs.times(), &[0.0, 0.01]);
        assert!(m[0] < 0.1, "segregated: M = {}", m[0]);
        assert!(m[1] > 0.8, "mixed: M = {}", m[1]);
        // The very numbers of the analysis, bit for bit.
        assert_eq!(m[0], direct(&segregated, 2e-5, 2e-5));
        assert_eq!(m[1], direct(&mixed, 2e-5, 2e-5));
        // Unequal particle masses (d/d₂ = 1.5, equal volumes of the chapter-5 blobs) too.
        let mut obs = MixingIndex::new(options(), N, 2e-5, 2e-5 / 3.375, 0.0, 0.01);
        obs.sample(&cols.view(0.0, &mixed));
        assert_eq!(obs.index()[0], direct(&mixed, 2e-5, 2e-5 / 3.375));
        let st = obs.last_state().unwrap();
        assert!(st.samples >= 2 && st.particles_per_sample > 1.0);
    }

    #[test]
    fn it_samples_on_its_own_clock_and_stops_after_the_first_exit() {
        let cols = Columns::new();
        let pos = positions(3, (-0.05, 0.05), (-0.05, 0.05));
        let mut obs = MixingIndex::new(options(), N, 1.0, 1.0, 0.5, 0.25);
        assert_eq!(obs.next_sample(), 0.5);
        obs.sample(&cols.view(0.5, &pos));
        assert_eq!(obs.next_sample(), 0.75);
        // A late sample (the soft engine samples at the end of the first step past the
        // time) keeps the grid.
        obs.sample(&cols.view(0.8, &pos));
        assert_eq!(obs.next_sample(), 1.0);
        assert!(!obs.stop_requested() && obs.first_exit().is_none());
        let exit = |time| ExitRecord {
            id: 3,
            time,
            x: 0.0,
            y: 0.0,
        };
        obs.exit(&exit(0.9));
        obs.exit(&exit(0.95));
        assert_eq!(obs.first_exit(), Some(0.9));
        assert!(obs.stop_requested());
        assert_eq!(obs.next_sample(), f64::INFINITY);
        obs.sample(&cols.view(1.0, &pos));
        assert_eq!(obs.times(), &[0.5, 0.8]);
    }

    #[test]
    fn a_sample_the_analysis_refuses_stops_the_observer_with_the_reason() {
        let cols = Columns::new();
        let mut pos = positions(4, (-0.05, 0.05), (-0.05, 0.05));
        pos[7].x = f64::NAN;
        let mut obs = MixingIndex::new(options(), N, 1.0, 1.0, 0.0, 0.1);
        obs.sample(&cols.view(0.0, &pos));
        let (t, e) = obs.failure().unwrap();
        assert_eq!(*t, 0.0);
        assert!(e.to_string().contains("species a"), "{e}");
        assert!(obs.stop_requested() && obs.index().is_empty());
    }

    #[test]
    fn a_two_blob_scene_gives_the_species_and_masses_of_its_blobs() {
        let mut s = crate::scene::Scene::small(3.0, 5.0, 30);
        let mut b = s.blobs[0].clone();
        b.count = 101;
        b.diameter = 0.0016 / 1.5;
        s.blobs.push(b);
        s.blob_separation = Some(0.008);
        let built = s.build().unwrap();
        let obs = MixingIndex::two_blobs(&built, 0.01).unwrap();
        let steel = tamis_core::Material::steel();
        assert_eq!(obs.first_b, 30);
        assert_eq!(obs.mass_a, steel.sphere_mass(0.0008));
        assert_eq!(obs.mass_b, steel.sphere_mass(0.0008 / 1.5));
        assert_eq!(obs.options.axis, (0.04, 0.04));
        assert_eq!(obs.next_sample(), 0.0);
        s.blobs.truncate(1);
        assert!(MixingIndex::two_blobs(&s.build().unwrap(), 0.01).is_none());
    }
}
