//! Progress reporting as an [`Observer`]: one line every `interval` s of simulated time, to any
//! writer (stderr for the main job), with the particles in the box, the exits so far and the
//! wall time.

use std::io::Write;
use std::time::Instant;

use tamis_core::{ExitRecord, Observer, SampleClock, TrappedRecord, View};

/// Writes `t = … s: N inside, E exited, T trapped, W s wall` at each sample time.
pub struct Progress<W: Write> {
    clock: SampleClock,
    out: W,
    start: Instant,
    exited: usize,
    trapped: usize,
}

impl<W: Write> Progress<W> {
    /// Reports from `t0` every `interval` s of simulated time to `out` (a non-finite or
    /// non-positive interval: never).
    pub fn new(t0: f64, interval: f64, out: W) -> Self {
        Self {
            clock: SampleClock::new(t0, interval),
            out,
            start: Instant::now(),
            exited: 0,
            trapped: 0,
        }
    }

    /// The writer, ending the reporter.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> Observer for Progress<W> {
    fn next_sample(&self) -> f64 {
        self.clock.next()
    }

    fn sample(&mut self, view: &View<'_>) {
        // A failed write (a closed pipe) must not end a run: progress is advisory.
        let _ = writeln!(
            self.out,
            "t = {:.3} s: {} inside, {} exited, {} trapped, {:.1} s wall",
            view.time,
            view.len(),
            self.exited,
            self.trapped,
            self.start.elapsed().as_secs_f64()
        );
        self.clock.advance(view.time);
    }

    fn exit(&mut self, _: &ExitRecord) {
        self.exited += 1;
    }

    fn trapped(&mut self, _: &TrappedRecord) {
        self.trapped += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tamis_core::DVec3;

    #[test]
    fn one_line_per_interval_with_the_counts_so_far() {
        let mut p = Progress::new(0.0, 0.1, Vec::new());
        let pos = [DVec3::ZERO; 2];
        let view = |time| View {
            time,
            id: &[0, 1],
            pos: &pos,
            vel: &pos,
            radius: &[1e-3; 2],
            resting: &[],
        };
        p.sample(&view(0.0));
        p.exit(&ExitRecord {
            id: 2,
            time: 0.05,
            x: 0.0,
            y: 0.0,
        });
        assert_eq!(p.next_sample(), 0.1);
        p.sample(&view(0.1));
        let text = String::from_utf8(p.into_inner()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert!(
            lines[0].starts_with("t = 0.000 s: 2 inside, 0 exited"),
            "{text}"
        );
        assert!(
            lines[1].starts_with("t = 0.100 s: 2 inside, 1 exited"),
            "{text}"
        );
    }
}
