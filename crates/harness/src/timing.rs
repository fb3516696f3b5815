//! Costs that rank: thread CPU time per step, measured in interleaved timed batches until every
//! variant's confidence interval of the mean is narrow enough, and the orderings those
//! intervals support. Used by `cargo xtask accuracy`; the criterion bench in
//! `crates/harness/benches/` measures the same contact loop in wall time.
//!
//! Why this shape: wall time on a shared machine counts other jobs' time slices, so it is
//! replaced by the thread's CPU time ([`thread_cpu_time`]); slow drifts of the machine (clock
//! frequency, a neighbour's cache pressure) still remain, so the variants being compared run
//! one batch each per round in an order shuffled every round ([`interleaved`]), so that a drift
//! hits all of them alike instead of whichever ran at that moment.

use std::hint::black_box;
use std::time::Duration;

use glam::DVec3;
use statrs::distribution::{ContinuousCDF, StudentsT};
use tamis_integrate::Integrator;

use crate::{Body, ContactModel, Geometry, HarnessError, Impact, TwoBody};

/// CPU time consumed so far by the calling thread (`CLOCK_THREAD_CPUTIME_ID`).
///
/// Unlike wall time it does not advance while the thread waits for a core, so it measures the
/// work done by this thread, not the load of the machine. Only differences of two readings on
/// the same thread mean anything.
///
/// # Panics
/// If the system refuses the per-thread CPU clock, which Linux does not do for the calling
/// thread.
pub fn thread_cpu_time() -> Duration {
    nix::time::clock_gettime(nix::time::ClockId::CLOCK_THREAD_CPUTIME_ID)
        .map(Duration::from)
        .expect("CLOCK_THREAD_CPUTIME_ID is available for the calling thread")
}

/// Builds the system of `impact` at the contact onset (zero overlap, approaching).
///
/// # Errors
/// As [`TwoBody::new`].
pub fn onset_system<I: Integrator, M: ContactModel>(
    impact: &Impact,
    integ: I,
    model: M,
) -> Result<TwoBody<I, M>, HarnessError> {
    let sum = impact.body.radius
        + if impact.geometry == Geometry::SpherePlane {
            0.0
        } else {
            impact.partner.radius
        };
    TwoBody::new(
        impact.geometry,
        impact.body,
        impact.partner,
        model,
        integ,
        impact.gravity,
        (
            DVec3::new(0.0, 0.0, sum),
            DVec3::new(impact.tangential_speed, 0.0, -impact.normal_speed),
            impact.spin,
        ),
        (DVec3::ZERO, impact.partner_spin),
    )
}

/// One variant of an interleaved measurement: a batch of fixed work and the number of steps
/// it does.
pub struct Variant<'a> {
    /// Name used in reports.
    pub name: String,
    /// Steps done by one batch (contact-steps, particle-steps…).
    pub steps_per_batch: u64,
    batch: Box<dyn FnMut() + 'a>,
}

impl std::fmt::Debug for Variant<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Variant")
            .field("name", &self.name)
            .field("steps_per_batch", &self.steps_per_batch)
            .finish_non_exhaustive()
    }
}

impl<'a> Variant<'a> {
    /// A variant whose `batch` does `steps_per_batch` steps each time it is called.
    pub fn new(name: impl Into<String>, steps_per_batch: u64, batch: impl FnMut() + 'a) -> Self {
        Self {
            name: name.into(),
            steps_per_batch: steps_per_batch.max(1),
            batch: Box::new(batch),
        }
    }

    /// Runs one batch; returns the thread CPU time it took.
    pub fn time_batch(&mut self) -> Duration {
        let start = thread_cpu_time();
        (self.batch)();
        thread_cpu_time().saturating_sub(start)
    }
}

/// Repetitions of `run(reps)` that take about `target` of CPU time: doubles until a run takes a
/// quarter of it, then scales (a quarter, not all, keeps the calibration itself short).
fn calibrate(target: Duration, mut run: impl FnMut(u64)) -> u64 {
    let mut reps = 1u64;
    loop {
        let start = thread_cpu_time();
        run(reps);
        let t = thread_cpu_time().saturating_sub(start);
        if t >= target / 4 || reps > 1 << 30 {
            let scale = (target.as_secs_f64() / t.as_secs_f64().max(1e-9)).max(1.0);
            return ((reps as f64) * scale).ceil() as u64;
        }
        reps *= 2;
    }
}

/// Runs `proto` `reps` times from a fresh clone, `steps` steps of `dt` each.
fn replay<I: Integrator, M: ContactModel + Clone>(
    proto: &TwoBody<I, M>,
    steps: u64,
    dt: f64,
    reps: u64,
) {
    for _ in 0..reps {
        let mut s = proto.clone();
        for _ in 0..steps {
            black_box(s.step(black_box(dt)));
        }
        black_box(&s.pos);
    }
}

/// A variant timing ns per **contact-step** for `impact` (its `dt` and speeds) with `integ` and
/// `model`: every step of a contact (predict, contact force, correct) from onset to
/// separation, replayed whole, as many contacts per batch as take about `batch_cpu`.
///
/// # Errors
/// As [`TwoBody::new`].
pub fn contact_variant<'a, I: Integrator + 'a, M: ContactModel + Clone + 'a>(
    name: impl Into<String>,
    impact: &Impact,
    integ: I,
    model: M,
    batch_cpu: Duration,
) -> Result<Variant<'a>, HarnessError> {
    let proto = onset_system(impact, integ, model)?;
    let dt = impact.dt;
    // Count the steps of one contact.
    let mut s = proto.clone();
    let mut steps = 0u64;
    loop {
        s.step(dt);
        steps += 1;
        if s.overlap() <= 0.0 || steps >= impact.max_steps as u64 {
            break;
        }
    }
    let reps = calibrate(batch_cpu, |r| replay(&proto, steps, dt, r));
    Ok(Variant::new(name, steps * reps, move || {
        replay(&proto, steps, dt, reps)
    }))
}

/// Steps of one free flight in [`free_flight_variant`]: long enough that the clone at its start
/// is a small part of the cost, short enough that the particle stays far above the plane.
pub const FLIGHT_STEPS: u64 = 1000;

/// A variant timing ns per **particle-step in free flight**: a sphere of `body` under gravity
/// (−9.81 m/s² along z) released at rest 1 m above a plane, [`FLIGHT_STEPS`] steps of `dt`
/// (predict, the overlap test that finds no contact, correct), as many flights per batch as
/// take about `batch_cpu`. `model` is never evaluated; it only completes the system.
///
/// # Errors
/// As [`TwoBody::new`].
pub fn free_flight_variant<'a, I: Integrator + 'a, M: ContactModel + Clone + 'a>(
    name: impl Into<String>,
    body: Body,
    dt: f64,
    integ: I,
    model: M,
    batch_cpu: Duration,
) -> Result<Variant<'a>, HarnessError> {
    let proto = TwoBody::new(
        Geometry::SpherePlane,
        body,
        body,
        model,
        integ,
        DVec3::new(0.0, 0.0, -9.81),
        (DVec3::new(0.0, 0.0, 1.0), DVec3::ZERO, DVec3::ZERO),
        (DVec3::ZERO, DVec3::ZERO),
    )?;
    let reps = calibrate(batch_cpu, |r| replay(&proto, FLIGHT_STEPS, dt, r));
    Ok(Variant::new(name, FLIGHT_STEPS * reps, move || {
        replay(&proto, FLIGHT_STEPS, dt, reps)
    }))
}

/// When an interleaved measurement stops.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Budget {
    /// Target: confidence-interval half-width at most this fraction of the mean (0.03 = ±3 %).
    pub rel_half_width: f64,
    /// Two-sided confidence level of the interval (0.95).
    pub confidence: f64,
    /// Rounds always run before the target is checked, so that a few lucky batches cannot
    /// stop the measurement.
    pub min_rounds: usize,
    /// Stop after this many rounds, reached or not.
    pub max_rounds: usize,
    /// Stop once the batches have used this much CPU time in total, reached or not.
    pub max_cpu: Duration,
}

impl Default for Budget {
    /// ±3 % at 95 %, 10 to 2000 rounds, 120 s of CPU.
    fn default() -> Self {
        Self {
            rel_half_width: 0.03,
            confidence: 0.95,
            min_rounds: 10,
            max_rounds: 2000,
            max_cpu: Duration::from_secs(120),
        }
    }
}

/// Mean cost of one variant with its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// Mean over batches of ns per step.
    pub mean_ns: f64,
    /// Half-width of the confidence interval of the mean (Student t), ns.
    pub half_width_ns: f64,
    /// Number of timed batches.
    pub batches: usize,
    /// Whether the half-width met the target of the [`Budget`].
    pub reached: bool,
}

impl Estimate {
    /// Mean and Student-t confidence interval (two-sided, level `confidence`) of `samples`;
    /// `reached` when the half-width is at most `rel_target` × |mean|. Fewer than two samples
    /// give an infinite half-width (no interval can be claimed from one batch).
    pub fn from_samples(samples: &[f64], confidence: f64, rel_target: f64) -> Self {
        let n = samples.len();
        let mean = if n == 0 {
            f64::NAN
        } else {
            samples.iter().sum::<f64>() / n as f64
        };
        let half = if n < 2 {
            f64::INFINITY
        } else {
            let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
                .map_or(f64::INFINITY, |d| d.inverse_cdf(0.5 + confidence / 2.0));
            t * (var / n as f64).sqrt()
        };
        Self {
            mean_ns: mean,
            half_width_ns: half,
            batches: n,
            reached: half <= rel_target * mean.abs(),
        }
    }

    /// Lower end of the interval, ns.
    pub fn lo(&self) -> f64 {
        self.mean_ns - self.half_width_ns
    }

    /// Upper end of the interval, ns.
    pub fn hi(&self) -> f64 {
        self.mean_ns + self.half_width_ns
    }

    /// Half-width as a fraction of the mean.
    pub fn rel_half_width(&self) -> f64 {
        self.half_width_ns / self.mean_ns.abs()
    }
}

/// How two estimates compare: a difference is claimed only where the intervals are disjoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Order {
    /// The first is cheaper: its whole interval lies below the second's.
    Faster,
    /// The first is dearer: its whole interval lies above the second's.
    Slower,
    /// The intervals overlap (or touch): no difference is claimed.
    Indistinguishable,
}

/// Compares the cost of `a` with that of `b` ([`Order`]).
pub fn compare(a: &Estimate, b: &Estimate) -> Order {
    if a.hi() < b.lo() {
        Order::Faster
    } else if b.hi() < a.lo() {
        Order::Slower
    } else {
        Order::Indistinguishable
    }
}

/// Result of an interleaved measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// One estimate per variant, in the order given.
    pub estimates: Vec<Estimate>,
    /// Rounds run.
    pub rounds: usize,
    /// CPU time used by the timed batches.
    pub cpu: Duration,
}

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed-seed generator for the round orders, so that
/// a run is reproducible without a dependency.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The interleaving loop over `n` variants, with the timing abstracted: `sample(i)` runs one
/// batch of variant `i` and returns (ns per step, CPU time used). Every round samples every
/// variant once, in an order shuffled (Fisher–Yates, seed `seed`) each round; it stops after
/// [`Budget::min_rounds`] once every estimate has reached the target, or when the round or
/// CPU budget is spent, whichever comes first.
pub fn interleave_with(
    n: usize,
    budget: &Budget,
    seed: u64,
    mut sample: impl FnMut(usize) -> (f64, Duration),
) -> Measurement {
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = seed;
    let mut cpu = Duration::ZERO;
    let mut rounds = 0;
    let estimates = |samples: &[Vec<f64>]| -> Vec<Estimate> {
        samples
            .iter()
            .map(|s| Estimate::from_samples(s, budget.confidence, budget.rel_half_width))
            .collect()
    };
    if n == 0 {
        return Measurement {
            estimates: Vec::new(),
            rounds: 0,
            cpu: Duration::ZERO,
        };
    }
    loop {
        for k in (1..n).rev() {
            let j = (splitmix(&mut rng) % (k as u64 + 1)) as usize;
            order.swap(k, j);
        }
        for &i in &order {
            let (ns, t) = sample(i);
            samples[i].push(ns);
            cpu += t;
        }
        rounds += 1;
        if rounds >= budget.max_rounds || cpu >= budget.max_cpu {
            break;
        }
        if rounds >= budget.min_rounds && estimates(&samples).iter().all(|e| e.reached) {
            break;
        }
    }
    Measurement {
        estimates: estimates(&samples),
        rounds,
        cpu,
    }
}

/// Measures every variant in interleaved rounds ([`interleave_with`]) in CPU time per step.
pub fn interleaved(variants: &mut [Variant<'_>], budget: &Budget, seed: u64) -> Measurement {
    let n = variants.len();
    interleave_with(n, budget, seed, |i| {
        let v = &mut variants[i];
        let t = v.time_batch();
        (t.as_secs_f64() * 1e9 / v.steps_per_batch as f64, t)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(mean: f64, half: f64) -> Estimate {
        Estimate {
            mean_ns: mean,
            half_width_ns: half,
            batches: 10,
            reached: true,
        }
    }

    #[test]
    fn half_width_on_known_data() {
        // 1..5: mean 3, s = √2.5, t(0.975, 4) = 2.776445 → 2.776445 · √2.5 / √5 = 1.963243.
        let e = Estimate::from_samples(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.95, 0.03);
        assert!((e.mean_ns - 3.0).abs() < 1e-12);
        assert!((e.half_width_ns - 1.963_243).abs() < 1e-5, "{e:?}");
        assert_eq!(e.batches, 5);
        assert!(!e.reached);
        // ±1 % around 100 with 4 samples: s = 1.1547, t(0.975, 3) = 3.182446 → 1.837384.
        let e = Estimate::from_samples(&[99.0, 101.0, 99.0, 101.0], 0.95, 0.03);
        assert!((e.half_width_ns - 1.837_384).abs() < 1e-5, "{e:?}");
        assert!(e.reached);
        assert!(
            Estimate::from_samples(&[1.0], 0.95, 0.03)
                .half_width_ns
                .is_infinite()
        );
    }

    #[test]
    fn orderings_only_from_disjoint_intervals() {
        // Overlapping, touching, nested: nothing is claimed, in either direction.
        assert_eq!(
            compare(&est(10.0, 1.0), &est(11.5, 1.0)),
            Order::Indistinguishable
        );
        assert_eq!(
            compare(&est(10.0, 1.0), &est(12.0, 1.0)),
            Order::Indistinguishable
        );
        assert_eq!(
            compare(&est(10.0, 5.0), &est(11.0, 0.1)),
            Order::Indistinguishable
        );
        // Disjoint: the cheaper one is faster, whichever comes first.
        assert_eq!(compare(&est(10.0, 1.0), &est(12.1, 1.0)), Order::Faster);
        assert_eq!(compare(&est(12.1, 1.0), &est(10.0, 1.0)), Order::Slower);
    }

    #[test]
    fn stops_when_reached() {
        let budget = Budget {
            min_rounds: 5,
            max_rounds: 1000,
            ..Budget::default()
        };
        // Two variants at ±1 % noise: the target is met as soon as it is checked.
        let mut k = 0u64;
        let m = interleave_with(2, &budget, 1, |i| {
            k += 1;
            let noise = if k.is_multiple_of(2) { 0.01 } else { -0.01 };
            (
                (i as f64 + 1.0) * 10.0 * (1.0 + noise),
                Duration::from_millis(1),
            )
        });
        assert_eq!(m.rounds, 5);
        assert!(m.estimates.iter().all(|e| e.reached && e.batches == 5));
        assert!((m.estimates[1].mean_ns - 20.0).abs() < 0.5);
    }

    #[test]
    fn reports_not_reached_when_the_budget_ends_first() {
        // ±50 % noise on variant 1 cannot reach ±3 % in 20 rounds; variant 0 is exact.
        let budget = Budget {
            min_rounds: 5,
            max_rounds: 20,
            ..Budget::default()
        };
        let mut k = 0u64;
        let m = interleave_with(2, &budget, 7, |i| {
            let x = if i == 0 {
                10.0
            } else {
                k += 1;
                if k.is_multiple_of(2) { 15.0 } else { 5.0 }
            };
            (x, Duration::from_millis(1))
        });
        assert_eq!(m.rounds, 20);
        assert!(m.estimates[0].reached);
        assert!(!m.estimates[1].reached);
        assert_eq!(m.estimates[1].batches, 20);
        // The CPU budget stops it too: 1 ms per batch, 2 batches per round, 30 ms in all.
        let budget = Budget {
            max_cpu: Duration::from_millis(30),
            ..budget
        };
        let mut j = 0u64;
        let m = interleave_with(2, &budget, 7, |i| {
            let x = if i == 0 {
                10.0
            } else {
                j += 1;
                5.0 + 10.0 * (j % 2) as f64
            };
            (x, Duration::from_millis(1))
        });
        assert_eq!(m.rounds, 15);
        assert!(m.estimates[0].reached);
        assert!(!m.estimates[1].reached);
    }

    #[test]
    fn every_round_visits_every_variant_in_a_changing_order() {
        let budget = Budget {
            min_rounds: 3,
            max_rounds: 3,
            ..Budget::default()
        };
        let mut seen = Vec::new();
        interleave_with(5, &budget, 3, |i| {
            seen.push(i);
            (1.0, Duration::ZERO)
        });
        let rounds: Vec<&[usize]> = seen.chunks(5).collect();
        assert_eq!(rounds.len(), 3);
        for r in &rounds {
            let mut s = r.to_vec();
            s.sort_unstable();
            assert_eq!(s, vec![0, 1, 2, 3, 4]);
        }
        assert!(rounds[0] != rounds[1] || rounds[1] != rounds[2]);
    }

    #[test]
    fn cpu_clock_advances_with_work_only() {
        let t0 = thread_cpu_time();
        let mut x = 0u64;
        for i in 0..5_000_000u64 {
            x = black_box(x.wrapping_add(i * i));
        }
        black_box(x);
        let busy = thread_cpu_time() - t0;
        assert!(busy > Duration::ZERO);
        let t1 = thread_cpu_time();
        std::thread::sleep(Duration::from_millis(50));
        let idle = thread_cpu_time() - t1;
        assert!(idle < Duration::from_millis(10), "{idle:?}");
    }
}
