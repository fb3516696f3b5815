//! The vertical concentration profile of the small grains over time (Lominé 2007 §4.4.2,
//! Fig. 4.24: the cloud's z-profile at t = 0, 1.8, 3.8, … s, with its upward tail while the
//! grains queue through the same pores). An [`Observer`]: it runs inside either engine.

use tamis_core::{CoreError, Observer, SampleClock, View};

/// One profile: particle counts in horizontal slabs at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Time, s.
    pub time: f64,
    /// Particles whose centre lies in each slab, bottom slab first.
    pub counts: Vec<u32>,
    /// Particles below the lowest slab.
    pub below: u32,
    /// Particles above the highest slab.
    pub above: u32,
    /// Mean centre height of every particle of the sample, m (NaN when empty).
    pub mean_z: f64,
}

impl Profile {
    /// Particles in the sample, in the slabs or not.
    pub fn total(&self) -> u64 {
        self.counts.iter().map(|&c| u64::from(c)).sum::<u64>()
            + u64::from(self.below)
            + u64::from(self.above)
    }

    /// Fraction of the sample in each slab (all zero for an empty sample).
    pub fn fractions(&self) -> Vec<f64> {
        let n = self.total().max(1) as f64;
        self.counts.iter().map(|&c| f64::from(c) / n).collect()
    }
}

/// Samples the profile every `interval` s over `bins` slabs between `z_lo` and `z_hi`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConcentrationProfile {
    clock: SampleClock,
    z_lo: f64,
    slab: f64,
    bins: usize,
    profiles: Vec<Profile>,
}

impl ConcentrationProfile {
    /// A profile sampled from `t0` every `interval` s (s), over `bins` equal slabs between
    /// `z_lo` and `z_hi` (m).
    ///
    /// # Errors
    /// [`CoreError`] naming `interval`, `z_lo`, `z_hi − z_lo` or `bins` when one is not finite
    /// or not positive.
    pub fn new(
        t0: f64,
        interval: f64,
        z_lo: f64,
        z_hi: f64,
        bins: usize,
    ) -> Result<Self, CoreError> {
        tamis_core::check_finite("profile t0 (s)", t0)?;
        tamis_core::check_positive("profile interval (s)", interval)?;
        tamis_core::check_finite("profile z_lo (m)", z_lo)?;
        tamis_core::check_positive("profile height z_hi - z_lo (m)", z_hi - z_lo)?;
        tamis_core::check_positive("profile bins", bins as f64)?;
        Ok(Self {
            clock: SampleClock::new(t0, interval),
            z_lo,
            slab: (z_hi - z_lo) / bins as f64,
            bins,
            profiles: Vec::new(),
        })
    }

    /// The profiles sampled so far, in time order.
    pub fn profiles(&self) -> &[Profile] {
        &self.profiles
    }

    /// Centre height of slab `k`, m.
    pub fn slab_centre(&self, k: usize) -> f64 {
        self.z_lo + (k as f64 + 0.5) * self.slab
    }
}

impl Observer for ConcentrationProfile {
    fn next_sample(&self) -> f64 {
        self.clock.next()
    }

    fn sample(&mut self, view: &View<'_>) {
        let mut p = Profile {
            time: view.time,
            counts: vec![0; self.bins],
            below: 0,
            above: 0,
            mean_z: f64::NAN,
        };
        let mut sum = 0.0;
        for x in view.pos {
            sum += x.z;
            let f = ((x.z - self.z_lo) / self.slab).floor();
            if f < 0.0 {
                p.below += 1;
            } else if f >= self.bins as f64 {
                p.above += 1;
            } else {
                p.counts[f as usize] += 1;
            }
        }
        if !view.is_empty() {
            p.mean_z = sum / view.len() as f64;
        }
        self.profiles.push(p);
        self.clock.advance(view.time);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tamis_core::DVec3;

    #[test]
    fn slabs_count_every_particle_once() {
        let mut c = ConcentrationProfile::new(0.0, 0.5, 0.0, 1.0, 4).unwrap();
        let pos: Vec<DVec3> = [-0.1, 0.0, 0.24, 0.26, 0.99, 1.0, 3.0]
            .iter()
            .map(|&z| DVec3::new(0.0, 0.0, z))
            .collect();
        let n = pos.len();
        let view = View {
            time: 0.0,
            id: &[0; 7],
            pos: &pos,
            vel: &[DVec3::ZERO; 7],
            radius: &[0.01; 7],
            resting: &[],
        };
        assert_eq!(c.next_sample(), 0.0);
        c.sample(&view);
        let p = &c.profiles()[0];
        assert_eq!(p.counts, vec![2, 1, 0, 1]);
        assert_eq!((p.below, p.above), (1, 2));
        assert_eq!(p.total(), n as u64);
        assert!((p.mean_z - pos.iter().map(|x| x.z).sum::<f64>() / n as f64).abs() < 1e-15);
        assert_eq!(c.next_sample(), 0.5);
        assert_eq!(c.slab_centre(1), 0.375);
        let e = ConcentrationProfile::new(0.0, 0.5, 1.0, 1.0, 4).unwrap_err();
        assert!(e.to_string().contains("z_hi - z_lo"), "{e}");
        assert!(ConcentrationProfile::new(0.0, 0.5, 0.0, 1.0, 0).is_err());
    }

    /// Runs a small percolation scene with the profile and checks it against the engine's own
    /// moment samples of the same instants: the same particle count and mean height, and a cloud
    /// that moves down.
    #[test]
    fn the_profile_of_a_soft_run_matches_its_moment_samples() {
        use tamis_contact::{NormalLaw, TangentialLaw};
        use tamis_integrate::Integrator;
        use tamis_soft::{Engine, EngineVisitor, SoftError, SoftOutcome};

        let mut s = crate::scene::Scene::small(3.0, 5.0, 60);
        s.observers.sample_interval = 0.01;
        s.stop.time_cap = 0.12;
        let built = s.build().unwrap();
        let top = built.bed_top + 2.0 * built.bed_diameter;
        let profile = ConcentrationProfile::new(0.0, 0.01, 0.0, top, 12).unwrap();

        struct WithProfile(ConcentrationProfile);
        impl EngineVisitor for WithProfile {
            type Output = (SoftOutcome, ConcentrationProfile);
            fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
                mut self,
                engine: Engine<N, T, I, PP>,
            ) -> Result<Self::Output, SoftError> {
                let out = engine.run_with(&mut self.0)?;
                Ok((out, self.0))
            }
        }
        let (out, profile) = tamis_soft::with_engine(
            built.system.clone(),
            &built.choice,
            built.config,
            WithProfile(profile),
        )
        .unwrap();
        let samples = &out.observations.samples;
        assert!(samples.len() >= 10, "{}", samples.len());
        assert_eq!(profile.profiles().len(), samples.len());
        for (p, m) in profile.profiles().iter().zip(samples) {
            assert_eq!(p.time, m.time);
            assert_eq!(p.total(), m.count as u64);
            assert!(
                (p.mean_z - m.mean.z).abs() < 1e-12,
                "{} vs {}",
                p.mean_z,
                m.mean.z
            );
        }
        let first = &profile.profiles()[0];
        let last = profile.profiles().last().unwrap();
        assert!(
            last.mean_z < first.mean_z - 0.01,
            "{} {}",
            first.mean_z,
            last.mean_z
        );
    }
}
