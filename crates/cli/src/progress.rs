//! Progress of a run on stderr: simulated time, particles exited / trapped / inside, steps (or
//! events) per second and an estimated time to completion. An indicatif bar on a terminal; one
//! plain line per interval of simulated time otherwise, so that a log file stays readable.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tamis_core::{ExitRecord, Observer, SampleClock, View};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ProgressMode {
    /// A bar when stderr is a terminal, plain lines otherwise.
    #[default]
    Auto,
    /// Plain lines, one per interval of simulated time.
    Lines,
    /// Nothing.
    Off,
}

/// Simulated time between two plain progress lines, s.
pub const LINE_INTERVAL: f64 = 0.1;

/// What a progress report says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tally {
    /// Simulated time, s.
    pub time: f64,
    /// Particles released.
    pub released: usize,
    /// Particles exited so far.
    pub exited: usize,
    /// Particles declared trapped so far.
    pub trapped: usize,
    /// Time steps (soft) or events (event engine) so far, this process.
    pub work: u64,
}

/// The progress display: an [`Observer`] that counts exits and samples the particles inside on
/// its own clock (so the event engine, which has no step loop the command can see, reports
/// too), and a [`Progress::update`] the soft engine's loop calls between chunks of steps.
pub struct Progress {
    mode: Shown,
    released: usize,
    exited: usize,
    trapped: usize,
    work: u64,
    work0: u64,
    work_unit: &'static str,
    time_cap: f64,
    t0_sim: f64,
    start: Instant,
    clock: SampleClock,
}

enum Shown {
    Bar(ProgressBar),
    Lines,
    Off,
}

impl Progress {
    /// A display for a run of `released` particles from simulated time `t0` to at most
    /// `time_cap`; `work_unit` names what [`Tally::work`] counts ("steps" or "events").
    pub fn new(
        mode: ProgressMode,
        released: usize,
        exited: usize,
        t0: f64,
        time_cap: f64,
        work_unit: &'static str,
    ) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let mode = match mode {
            ProgressMode::Off => Shown::Off,
            ProgressMode::Lines => Shown::Lines,
            ProgressMode::Auto if !terminal => Shown::Lines,
            ProgressMode::Auto => {
                let bar = ProgressBar::with_draw_target(
                    Some(released as u64),
                    ProgressDrawTarget::stderr_with_hz(4),
                );
                let style = ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} done  {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar());
                bar.set_style(style);
                bar.enable_steady_tick(Duration::from_millis(250));
                Shown::Bar(bar)
            }
        };
        // The grid starts at t0 so that a resumed run prints the lines the uninterrupted run
        // would have printed from there on.
        let clock = SampleClock::new(t0, LINE_INTERVAL);
        Self {
            mode,
            released,
            exited,
            trapped: 0,
            work: 0,
            work0: 0,
            work_unit,
            time_cap,
            t0_sim: t0,
            start: Instant::now(),
            clock,
        }
    }

    /// Starts the rate and line clocks at simulated time `t0` with `exited` particles out and
    /// `work` steps done already (a resumed run's checkpoint).
    pub fn restart(&mut self, t0: f64, exited: usize, work: u64) {
        self.exited = exited;
        self.work0 = work;
        self.work = work;
        self.t0_sim = t0;
        self.start = Instant::now();
        self.clock = SampleClock::new(t0, LINE_INTERVAL);
    }

    /// Records the work done so far in this process (steps or events) and the simulated time,
    /// and redraws the bar.
    pub fn update(&mut self, time: f64, work: u64, trapped: usize) {
        self.work = work;
        self.trapped = trapped;
        if let Shown::Bar(bar) = &self.mode {
            let t = self.tally(time);
            bar.set_position((t.exited + t.trapped) as u64);
            bar.set_message(self.message(&t));
        }
    }

    /// The counts at simulated time `time`.
    pub fn tally(&self, time: f64) -> Tally {
        Tally {
            time,
            released: self.released,
            exited: self.exited,
            trapped: self.trapped,
            work: self.work,
        }
    }

    /// One line of progress: counts, rate and the estimated time left.
    pub fn message(&self, t: &Tally) -> String {
        let wall = self.start.elapsed().as_secs_f64();
        let rate = if wall > 0.0 {
            t.work.saturating_sub(self.work0) as f64 / wall
        } else {
            0.0
        };
        let inside = t.released.saturating_sub(t.exited + t.trapped);
        format!(
            "t = {:.3} s, exited {}, trapped {}, inside {}, {:.0} {}/s, ETA {}",
            t.time,
            t.exited,
            t.trapped,
            inside,
            rate,
            self.work_unit,
            eta(wall, self.t0_sim, t.time, self.time_cap)
        )
    }

    /// Ends the display, leaving the bar's last state on screen.
    pub fn finish(&mut self, time: f64) {
        let msg = self.message(&self.tally(time));
        match &self.mode {
            Shown::Bar(bar) => bar.finish_with_message(msg),
            Shown::Lines => eprintln!("{msg}"),
            Shown::Off => {}
        }
    }
}

/// The wall time left if the run goes to its time cap at the simulated-time rate seen so far:
/// an upper bound, since a run ends earlier once every particle has exited or is trapped.
fn eta(wall: f64, t0: f64, t: f64, cap: f64) -> String {
    let done = t - t0;
    if done <= 0.0 || wall <= 0.0 || !cap.is_finite() {
        return "unknown".into();
    }
    let left = (cap - t).max(0.0) * wall / done;
    format!("≤ {}", human(left))
}

/// `1h02m`, `3m05s`, `12s`.
pub fn human(s: f64) -> String {
    let s = s.round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

impl Observer for Progress {
    fn next_sample(&self) -> f64 {
        match self.mode {
            Shown::Lines => self.clock.next(),
            _ => f64::INFINITY,
        }
    }

    fn sample(&mut self, view: &View<'_>) {
        if view.time >= self.clock.next() {
            self.clock.advance(view.time);
            let msg = self.message(&self.tally(view.time));
            eprintln!("{msg}");
        }
    }

    fn exit(&mut self, _: &ExitRecord) {
        self.exited += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_is_an_upper_bound_from_the_simulated_rate() {
        // 1 s of simulated time took 10 s: 4 s left to the cap take 40 s.
        assert_eq!(eta(10.0, 0.0, 1.0, 5.0), "≤ 40s");
        assert_eq!(eta(0.0, 0.0, 0.0, 5.0), "unknown");
        assert_eq!(human(3725.0), "1h02m");
        assert_eq!(human(185.0), "3m05s");
    }

    #[test]
    fn counts_exits_and_reports_inside() {
        let mut p = Progress::new(ProgressMode::Off, 10, 0, 0.0, 1.0, "steps");
        for id in 0..3 {
            p.exit(&ExitRecord {
                id,
                time: 0.5,
                x: 0.0,
                y: 0.0,
            });
        }
        p.update(0.5, 100, 2);
        let t = p.tally(0.5);
        assert_eq!((t.exited, t.trapped, t.work), (3, 2, 100));
        assert!(p.message(&t).contains("inside 5"), "{}", p.message(&t));
    }
}
