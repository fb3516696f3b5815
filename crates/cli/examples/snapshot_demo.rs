//! Writes a small ParaView series: a small Powell bed, 300 particles released above it on the
//! event-driven engine, a snapshot every 0.04 s of simulated time, and the bed once. The
//! picture of `docs/outputs.md` is rendered from it by `docs/img/render_snapshot.py`.
//!
//! ```text
//! cargo run -p tamis-cli --example snapshot_demo -- target/snapshot-demo
//! ```

use std::path::PathBuf;

use tamis::scene::{EngineKind, Outputs, Scene};
use tamis_cli::output::{OutputSet, RunPlan, Snapshot};
use tamis_core::{Observer, View};

/// Writes a snapshot at each of the engine's samples (the event engine samples at exactly the
/// times asked for).
struct Snapshots<'a> {
    set: &'a mut OutputSet,
    error: Option<String>,
}

impl Observer for Snapshots<'_> {
    fn next_sample(&self) -> f64 {
        self.set.snapshot_due()
    }
    fn sample(&mut self, view: &View<'_>) {
        if let Err(e) = self.set.write_snapshot(&Snapshot::from_view(view)) {
            self.error.get_or_insert(e.to_string());
        }
    }
    fn exit(&mut self, r: &tamis_core::ExitRecord) {
        self.set.exit(r);
    }
    fn passage(&mut self, r: &tamis_core::PassageRecord) {
        self.set.passage(r);
    }
    fn trapped(&mut self, r: &tamis_core::TrappedRecord) {
        self.set.trapped(r);
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir: PathBuf = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("target/snapshot-demo"), PathBuf::from);
    let mut scene = Scene::small(3.0, 5.0, 300);
    scene.engine = EngineKind::Event;
    scene.stop.time_cap = 0.2;
    let built = scene.build()?;
    let outputs = Outputs {
        vtk_interval: 0.04,
        energy_interval: 0.0,
        checkpoint_interval: 0.0,
        checkpoint_wall_interval: 0.0,
        ..Outputs::default()
    };
    let plan = RunPlan {
        start_time: built.system.time,
        time_cap: built.config.stop.time_cap,
        particles: built.system.particles.len(),
        bed_spheres: built.system.bed.len(),
        sample_interval: built.config.observers.sample_interval,
        checkpoint_bytes: 0,
    };
    let mut set = OutputSet::open_new(&dir, &outputs, &plan, true)?;
    set.write_bed(&built.system.bed)?;
    let mut obs = Snapshots {
        set: &mut set,
        error: None,
    };
    let (out, summary) = tamis::percolation::run_event_with(&built, &mut obs)?;
    if let Some(e) = obs.error {
        return Err(e.into());
    }
    set.sync_moments(&out.observations.samples)?;
    set.finish()?;
    let (lo, hi) = (built.system.domain.lo(), built.system.domain.hi());
    println!(
        "{}: {} snapshots to t = {} s ({} exited, {} inside); lateral box x [{}, {}] y [{}, {}] m",
        dir.display(),
        tamis_cli::output::read_pvd(&dir.join("particles.pvd"))?.len(),
        summary.simulated_s,
        summary.exited,
        summary.inside,
        lo.x,
        hi.x,
        lo.y,
        hi.y
    );
    Ok(())
}
