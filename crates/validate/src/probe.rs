//! What a validation run measures beyond the standard records ([`tamis_core::Observations`]):
//! per-species moments (chapter 5), position snapshots (the altitude and lateral pdfs of Figs
//! 4.24–4.26, the species distributions of Figs 5.2–5.3) and the Rose mixing index M(t) at
//! several sample counts K (Figs 5.7–5.11). All through the observer seam: the engine is the
//! same whether a probe is on or not, and a probe the figure does not ask for is absent.

use serde::{Deserialize, Serialize};
use tamis::observers::mixing::MixingIndex;
use tamis::scene::BuiltScene;
use tamis_analysis::mixing::{MixingOptions, Sampling};
use tamis_core::{ExitRecord, Observer, SampleClock, View};

/// Which extra observables a run records (part of the run's key).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Probes {
    /// Per-blob moments every this many seconds (`None`: off).
    pub species_moments: Option<f64>,
    /// Position snapshots at these times, s from release.
    pub snapshots_at: Vec<f64>,
    /// Position snapshots every this many seconds (`None`: off).
    pub snapshot_interval: Option<f64>,
    /// Mixing index of a two-blob scene: sample interval, s, and the sample counts K. The
    /// run stops at the first exit (M is defined while every particle is in the bed).
    pub mixing: Option<MixingProbe>,
}

/// The mixing probe's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixingProbe {
    /// Sample interval, s.
    pub interval: f64,
    /// Sample counts K (the thesis gives no m₀; Fig 5.9 is judged at K = 20, with 10 and 40
    /// beside it).
    pub samples: Vec<usize>,
}

/// Moments of one species at one time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeciesMoment {
    /// Time, s.
    pub time: f64,
    /// Particles of the species in the box.
    pub count: usize,
    /// Mean position (unwrapped), m.
    pub mean: [f64; 3],
    /// Variances of x, y and z, m².
    pub var: [f64; 3],
}

/// Positions of the particles in the box at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Time, s.
    pub time: f64,
    /// Particle ids.
    pub id: Vec<u32>,
    /// Unwrapped positions, m.
    pub pos: Vec<[f64; 3]>,
}

/// M(t) at one sample count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixingSeries {
    /// Sample count K.
    pub samples: usize,
    /// Times, s.
    pub time: Vec<f64>,
    /// M at each time.
    pub index: Vec<f64>,
    /// Why sampling stopped early, if it did.
    pub failure: Option<String>,
}

/// What the probes recorded.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ProbeData {
    /// Per blob (in the scene's blob order), its moment series.
    pub species: Vec<Vec<SpeciesMoment>>,
    /// Position snapshots, in time order.
    pub snapshots: Vec<Snapshot>,
    /// M(t) per requested K.
    pub mixing: Vec<MixingSeries>,
    /// Time of the first exit, s (mixing runs).
    pub first_exit: Option<f64>,
}

/// The observer behind [`Probes`].
pub struct ProbeObserver {
    blobs: Vec<std::ops::Range<u32>>,
    species_clock: Option<SampleClock>,
    snap_times: Vec<f64>,
    snap_next: usize,
    snap_clock: Option<SampleClock>,
    mixers: Vec<(usize, MixingIndex)>,
    data: ProbeData,
}

impl ProbeObserver {
    /// The observer of `probes` on a built scene. Mixing needs exactly two blobs.
    ///
    /// # Errors
    /// A message when mixing is asked of a scene without two blobs.
    pub fn new(probes: &Probes, built: &BuiltScene) -> Result<Self, String> {
        let t0 = built.system.time;
        let mut snap_times: Vec<f64> = probes.snapshots_at.iter().map(|t| t0 + t).collect();
        snap_times.sort_by(f64::total_cmp);
        let mut mixers = Vec::new();
        if let Some(m) = &probes.mixing {
            for &k in &m.samples {
                let [a, b] = &built.blob_ids[..] else {
                    return Err("the mixing probe needs a scene of exactly two blobs".into());
                };
                let p = &built.system.particles;
                let mass_of = |id: u32| p.id.iter().position(|&i| i == id).map(|k| p.mass[k]);
                let (Some(ma), Some(mb)) = (mass_of(a.start), mass_of(b.start)) else {
                    return Err("a blob of the mixing scene is empty".into());
                };
                let options = MixingOptions {
                    axis: (built.receptacle_centre[0], built.receptacle_centre[1]),
                    direction: 0.0,
                    sampling: Sampling::Samples(k),
                };
                mixers.push((
                    k,
                    MixingIndex::new(options, b.start, ma, mb, t0, m.interval),
                ));
            }
        }
        Ok(Self {
            blobs: built.blob_ids.clone(),
            species_clock: probes.species_moments.map(|dt| SampleClock::new(t0, dt)),
            snap_times,
            snap_next: 0,
            snap_clock: probes.snapshot_interval.map(|dt| SampleClock::new(t0, dt)),
            mixers,
            data: ProbeData {
                species: vec![Vec::new(); built.blob_ids.len()],
                ..ProbeData::default()
            },
        })
    }

    /// The recorded data.
    pub fn finish(mut self) -> ProbeData {
        for (k, m) in &self.mixers {
            self.data.mixing.push(MixingSeries {
                samples: *k,
                time: m.times().to_vec(),
                index: m.index().to_vec(),
                failure: m.failure().map(|(t, e)| format!("at t = {t} s: {e}")),
            });
            if self.data.first_exit.is_none() {
                self.data.first_exit = m.first_exit();
            }
        }
        self.data
    }

    fn species_sample(&mut self, view: &View<'_>) {
        for (b, range) in self.blobs.iter().enumerate() {
            let mut n = 0usize;
            let mut s = [0.0f64; 3];
            let mut s2 = [0.0f64; 3];
            for k in 0..view.len() {
                if range.contains(&view.id[k]) {
                    n += 1;
                    let p = view.pos[k].to_array();
                    for a in 0..3 {
                        s[a] += p[a];
                        s2[a] += p[a] * p[a];
                    }
                }
            }
            let nf = n.max(1) as f64;
            let mean = [s[0] / nf, s[1] / nf, s[2] / nf];
            let var = [0, 1, 2].map(|a| (s2[a] / nf - mean[a] * mean[a]).max(0.0));
            self.data.species[b].push(SpeciesMoment {
                time: view.time,
                count: n,
                mean,
                var,
            });
        }
    }

    fn snapshot(&mut self, view: &View<'_>) {
        self.data.snapshots.push(Snapshot {
            time: view.time,
            id: view.id.to_vec(),
            pos: view.pos.iter().map(|p| p.to_array()).collect(),
        });
    }
}

impl Observer for ProbeObserver {
    fn next_sample(&self) -> f64 {
        let mut t = f64::INFINITY;
        if let Some(c) = &self.species_clock {
            t = t.min(c.next());
        }
        if let Some(&s) = self.snap_times.get(self.snap_next) {
            t = t.min(s);
        }
        if let Some(c) = &self.snap_clock {
            t = t.min(c.next());
        }
        for (_, m) in &self.mixers {
            t = t.min(m.next_sample());
        }
        t
    }

    fn sample(&mut self, view: &View<'_>) {
        if let Some(c) = &self.species_clock
            && view.time >= c.next()
        {
            self.species_sample(view);
            if let Some(c) = &mut self.species_clock {
                c.advance(view.time);
            }
        }
        let mut snap = false;
        while self
            .snap_times
            .get(self.snap_next)
            .is_some_and(|&s| view.time >= s)
        {
            self.snap_next += 1;
            snap = true;
        }
        if let Some(c) = &mut self.snap_clock
            && view.time >= c.next()
        {
            c.advance(view.time);
            snap = true;
        }
        if snap {
            self.snapshot(view);
        }
        for (_, m) in &mut self.mixers {
            if view.time >= m.next_sample() {
                m.sample(view);
            }
        }
    }

    fn exit(&mut self, record: &ExitRecord) {
        for (_, m) in &mut self.mixers {
            m.exit(record);
        }
    }

    fn stop_requested(&self) -> bool {
        self.mixers.iter().any(|(_, m)| m.stop_requested())
    }
}
