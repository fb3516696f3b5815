//! `tamis run` and `tamis resume`: a scene run to its stop rule, writing the output folder as
//! it goes.
//!
//! The soft engine runs in chunks of steps between the moments an output is due (an energy
//! row, a snapshot, a checkpoint, a progress update); chunking does not change the physics, so
//! a run resumed from a checkpoint repeats the uninterrupted run bit for bit. The streaming
//! records (exits, passages) go through the observer seam; the moments are the engine's own
//! samples; energy, snapshots and checkpoints need the engine itself and are taken between
//! chunks. The event engine has no step loop: it runs to its end with the records, progress
//! and snapshots as observers, and has no checkpoints.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use tamis::percolation::{Summary, Work, analyse};
use tamis::scene::{BuiltScene, EngineKind, Outputs, Scene};
use tamis_contact::{NormalLaw, TangentialLaw};
use tamis_core::{Observer, View};
use tamis_integrate::Integrator;
use tamis_soft::{Engine, EngineVisitor, SoftError, SoftOutcome, StopReason};

use crate::CliError;
use crate::info::RunInfo;
use crate::output::{EnergyRow, OutputSet, RunPlan, Snapshot, checkpoint};
use crate::progress::Progress;
pub use crate::progress::ProgressMode;
use crate::scene_cmd;

/// Longest chunk of steps between two looks at the clock (wall-time checkpoints, progress,
/// an interrupt), s of simulated time.
const CHUNK_SIM_S: f64 = 0.01;

/// A request to run a scene.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// Scene file; `None` = the thesis default.
    pub scene: Option<PathBuf>,
    /// `key=value` overrides.
    pub set: Vec<String>,
    /// Output folder.
    pub out: PathBuf,
    /// Force-loop threads (overrides the scene).
    pub threads: Option<usize>,
    /// Replace a run already in `out`.
    pub force: bool,
    /// Progress display.
    pub progress: ProgressMode,
    /// Set by SIGINT/SIGTERM: the run stops at the next step, writes a checkpoint and its
    /// outputs so far.
    pub interrupt: Interrupt,
}

/// A flag an interrupt handler sets; as an [`Observer`] it asks the engine to stop.
#[derive(Debug, Clone, Default)]
pub struct Interrupt(Arc<AtomicBool>);

impl Interrupt {
    /// Whether an interrupt arrived.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Raises the flag (the signal handler; tests).
    pub fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl Observer for Interrupt {
    fn stop_requested(&self) -> bool {
        self.is_set()
    }
}

/// Installs the SIGINT/SIGTERM handler (once per process) and returns its flag.
///
/// # Errors
/// [`CliError::Refused`] if the handler cannot be installed.
pub fn install_interrupt() -> Result<Interrupt, CliError> {
    static FLAG: std::sync::OnceLock<Interrupt> = std::sync::OnceLock::new();
    if let Some(f) = FLAG.get() {
        return Ok(f.clone());
    }
    let flag = Interrupt::default();
    let h = flag.clone();
    ctrlc::set_handler(move || {
        if h.is_set() {
            // A second interrupt: the user does not want to wait for the checkpoint.
            std::process::exit(130);
        }
        eprintln!("\ninterrupt: stopping at the next step, writing a checkpoint and the outputs");
        h.set();
    })
    .map_err(|e| CliError::Refused(format!("cannot install the interrupt handler: {e}")))?;
    Ok(FLAG.get_or_init(|| flag).clone())
}

/// What a finished (or interrupted) run left.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The output folder.
    pub dir: PathBuf,
    /// The summary written to `summary.json`.
    pub summary: Summary,
    /// The run stopped on an interrupt (resume it with `tamis resume DIR`).
    pub interrupted: bool,
}

/// Prints a report: the summary as one JSON line on stdout, where the outputs are on stderr;
/// exit status 130 after an interrupt.
///
/// # Errors
/// [`CliError::Refused`] if the summary cannot be serialised (a bug).
pub fn report(r: RunReport) -> Result<ExitCode, CliError> {
    let json = serde_json::to_string(&r.summary)
        .map_err(|e| CliError::Refused(format!("summary: {e}")))?;
    println!("{json}");
    if r.interrupted {
        eprintln!(
            "interrupted: outputs so far and a checkpoint are in {0}; continue with `tamis resume {0}`",
            r.dir.display()
        );
        Ok(ExitCode::from(130))
    } else {
        eprintln!("outputs in {}", r.dir.display());
        Ok(ExitCode::SUCCESS)
    }
}

/// Runs a scene: `tamis run`.
///
/// # Errors
/// [`CliError`] for a refused scene, an unwritable folder, or an engine failure.
pub fn run(req: RunRequest) -> Result<RunReport, CliError> {
    let mut set = req.set.clone();
    if req.threads == Some(0) {
        return Err(CliError::Usage(
            "--threads 0: the force loop needs at least one thread (--threads 1 or more)".into(),
        ));
    }
    if let Some(t) = req.threads {
        set.push(format!("threads={t}"));
    }
    let file = scene_cmd::load(req.scene.as_deref(), &set)?;
    let scene = file.scene.clone();
    announce_large(&scene);
    // An unwritable folder or one holding a run is refused before the bed is generated.
    crate::output::prepare_folder(&req.out, req.force)?;
    if req.force {
        // The run loop's own files from the run replaced (the writers clear theirs): a
        // stale summary would make a killed new run look complete to `resume`.
        for f in ["summary.json", "final.data"] {
            let p = req.out.join(f);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| CliError::io(&p, e))?;
            }
        }
    }
    let mut built = scene_cmd::build(&file)?;
    // energy.csv's dissipated columns need the engine's ledger, which costs ~7 % of a step:
    // on only when the file is asked for.
    built.config.track_dissipation = scene.outputs.energy_interval > 0.0;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    let info = run_info(&built);
    let outputs_spec = engine_outputs(&scene.outputs, built.engine);
    let plan = RunPlan {
        start_time: built.system.time,
        time_cap: built.config.stop.time_cap,
        particles: built.system.particles.len(),
        bed_spheres: built.system.bed.len(),
        sample_interval: built.config.observers.sample_interval,
        checkpoint_bytes: checkpoint_estimate(&built),
    };
    let mut outputs = OutputSet::open_new(&req.out, &outputs_spec, &plan, req.force)?;
    outputs.write_bed(&built.system.bed)?;
    let mut ctx = Ctx::new(
        &req.out,
        &scene,
        &built,
        outputs,
        req.progress,
        req.interrupt,
    );
    // Written once the engine exists: a scene its engine refuses leaves no run in the folder.
    ctx.provenance = Some(info);
    match built.engine {
        EngineKind::Soft => {
            let end = tamis_soft::with_engine(
                built.system.clone(),
                &built.choice,
                built.config,
                SoftLoop { ctx },
            )??;
            end.finish(&req.out)
        }
        EngineKind::Event => run_event(ctx),
    }
}

/// Particles or bed spheres from which generating the scene alone takes noticeable time.
const LARGE: f64 = 1e6;

/// Says, before the bed and blobs are generated, that a large scene will take a while to build
/// and what it will hold (the full estimate of its run comes with `tamis scene check`).
fn announce_large(scene: &Scene) {
    let particles: f64 = scene.blobs.iter().map(|b| b.count.max(0) as f64).sum();
    let bed = scene.estimated_bed_spheres().unwrap_or(0.0);
    if particles >= LARGE || bed >= LARGE {
        let memory = tamis::scene::FIXED_BYTES
            + tamis::scene::BYTES_PER_PARTICLE * particles
            + tamis::scene::BYTES_PER_BED_SPHERE * bed;
        eprintln!(
            "note: generating {particles:.0} particles and about {bed:.0} bed spheres (about \
             {:.1} GB of memory) before the run starts; `tamis scene check` estimates its \
             steps and wall time",
            memory / 1e9
        );
    }
}

/// The outputs the engine can write: the event engine has no energy ledger and no
/// checkpoints (the scene check warns that they are dropped).
fn engine_outputs(o: &Outputs, engine: EngineKind) -> Outputs {
    let mut o = *o;
    if engine == EngineKind::Event {
        o.energy_interval = 0.0;
        o.checkpoint_interval = 0.0;
        o.checkpoint_wall_interval = 0.0;
    }
    o
}

/// Bytes of one soft-engine checkpoint, for the free-space check: the particle columns and
/// their contact lists (a generous 40 contacts a particle) and the bed.
fn checkpoint_estimate(built: &BuiltScene) -> u64 {
    let n = built.system.particles.len() as u64;
    let bed = built.system.bed.len() as u64;
    n * (30 * 8 + 40 * 64) + bed * 40 + 4096
}

/// Continues a run from the newest checkpoint in `dir`: `tamis resume`.
///
/// # Errors
/// [`CliError`] when the folder has no usable checkpoint, its scene no longer builds, or the
/// checkpoint does not fit the scene.
pub fn resume(
    dir: &Path,
    progress: ProgressMode,
    interrupt: Interrupt,
) -> Result<RunReport, CliError> {
    let scene_path = dir.join("scene.toml");
    if !scene_path.is_file() {
        return Err(CliError::Refused(format!(
            "{}: not a run folder (it has no scene.toml); `tamis resume` continues a folder \
             written by `tamis run --out DIR`",
            dir.display()
        )));
    }
    let file = scene_cmd::load(Some(&scene_path), &[])?;
    let scene = file.scene.clone();
    if scene.engine == EngineKind::Event {
        return Err(CliError::Refused(format!(
            "{}: event-engine runs have no checkpoints; rerun it with `tamis run {}`",
            dir.display(),
            scene_path.display()
        )));
    }
    let built = scene_cmd::build(&file)?;
    if let Some(stop) = finished(dir) {
        return Err(CliError::Refused(format!(
            "{}: the run is complete (it stopped: {stop}); `tamis run --force --out {0}` \
             starts it again",
            dir.display()
        )));
    }
    let latest = checkpoint::find_latest(dir)?;
    for (_, why) in &latest.skipped {
        // The reason names the file.
        eprintln!("warning: skipped a checkpoint: {why}");
    }
    let ckpt = latest.checkpoint.ok_or_else(|| {
        CliError::Refused(format!(
            "{}: no checkpoint to resume from (a run writes one every \
             outputs.checkpoint_interval s of simulated time, every \
             outputs.checkpoint_wall_interval s of wall time, and on an interrupt)",
            dir.display()
        ))
    })?;
    let outputs = OutputSet::reopen(dir, &scene.outputs, &ckpt.outputs)?;
    let ctx = Ctx::new(dir, &scene, &built, outputs, progress, interrupt);
    let end = tamis_soft::with_restored(&ckpt.engine, &built.choice, SoftLoop { ctx })??;
    end.finish(dir)
}

/// The stop reason of a run folder's `summary.json`, if the run ended by itself (not on an
/// interrupt).
fn finished(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let stop = v.get("stop")?.as_str()?.to_string();
    (stop != INTERRUPTED).then_some(stop)
}

/// The `stop` of a run's summary after an interrupt.
pub const INTERRUPTED: &str = "Interrupted";

/// The resolved geometry and provenance of a run (`run.json`), for `tamis plot` and readers
/// of the folder that do not rebuild the scene.
pub fn run_info(built: &BuiltScene) -> RunInfo {
    let (version, commit) = crate::provenance();
    let soft = built.engine == EngineKind::Soft;
    RunInfo {
        tamis_version: version.into(),
        git_commit: commit.into(),
        engine: built.engine,
        released: built.system.particles.len(),
        bed_diameter_m: built.bed_diameter,
        particle_diameter_m: built.particle_diameter,
        bed_top_m: built.bed_top,
        h_init_m: built.h_init(),
        exit_floor_z_m: built.config.observers.exit_floor_z,
        box_m: built.system.domain.lengths().to_array(),
        receptacle_centre_m: built.receptacle_centre,
        receptacle_cell_m: built.receptacle_cell,
        receptacle_cells: built.receptacle_cells,
        dt_s: soft.then_some(built.config.dt),
        t_c_s: soft.then_some(built.t_c),
    }
}

/// `scene.toml` (fully resolved, with the version and commit) and `run.json`.
fn write_provenance(dir: &Path, scene: &Scene, info: &RunInfo) -> Result<(), CliError> {
    let body = scene
        .to_toml_resolved()
        .map_err(|e| CliError::Scene(e.to_string()))?;
    let text = format!(
        "# written by tamis {} (commit {}); `tamis resume` reads it back\n{body}",
        info.tamis_version, info.git_commit
    );
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).map_err(|e| CliError::io(&p, e))?;
    info.write(dir)?;
    Ok(())
}

/// Everything the loop carries between chunks.
struct Ctx<'a> {
    dir: PathBuf,
    scene: &'a Scene,
    built: &'a BuiltScene,
    outputs: OutputSet,
    progress: Progress,
    interrupt: Interrupt,
    last_checkpoint: Instant,
    /// `run.json` of a new run, written by [`Ctx::provenance`] when the engine is built.
    provenance: Option<RunInfo>,
}

impl<'a> Ctx<'a> {
    fn new(
        dir: &Path,
        scene: &'a Scene,
        built: &'a BuiltScene,
        outputs: OutputSet,
        mode: ProgressMode,
        interrupt: Interrupt,
    ) -> Self {
        let unit = match built.engine {
            EngineKind::Soft => "steps",
            EngineKind::Event => "events",
        };
        let progress = Progress::new(
            mode,
            built.system.particles.len(),
            0,
            built.system.time,
            built.config.stop.time_cap,
            unit,
        );
        Self {
            dir: dir.to_path_buf(),
            scene,
            built,
            outputs,
            progress,
            interrupt,
            last_checkpoint: Instant::now(),
            provenance: None,
        }
    }

    /// Marks the folder as a run (`scene.toml`, `run.json`), once, for a new run.
    fn provenance(&mut self) -> Result<(), CliError> {
        match self.provenance.take() {
            Some(info) => write_provenance(&self.dir, self.scene, &info),
            None => Ok(()),
        }
    }

    /// The simulated time the next chunk must reach.
    fn next_due(&self, t: f64) -> f64 {
        [
            self.outputs.energy_due(),
            self.outputs.snapshot_due(),
            self.outputs.checkpoint_due(),
            t + CHUNK_SIM_S,
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min)
    }

    fn checkpoint_due(&self, t: f64) -> bool {
        let wall = self.scene.outputs.checkpoint_wall_interval;
        self.outputs.checkpoints_on()
            && (t >= self.outputs.checkpoint_due()
                || (wall > 0.0 && self.last_checkpoint.elapsed().as_secs_f64() >= wall))
    }

    /// The outputs due at the engine's current time.
    fn after_chunk<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        &mut self,
        eng: &Engine<N, T, I, PP>,
    ) -> Result<(), CliError> {
        if let Some(e) = self.outputs.error() {
            // A record that could not be written (a full disk): stop before more is lost.
            return Err(CliError::Refused(e.to_string()));
        }
        let t = eng.time();
        self.outputs.sync_moments(&eng.observations().samples)?;
        if t >= self.outputs.energy_due() {
            self.outputs.push_energy(&energy_row(t, eng))?;
        }
        if t >= self.outputs.snapshot_due() {
            let domain = &self.built.system.domain;
            // Every particle: the stepped ones, then those in free flight (multi-rate stepping),
            // which touch nothing.
            let all = eng.snapshot();
            let pos: Vec<_> = all.pos.iter().map(|&p| domain.wrap(p)).collect();
            let mut contacts = eng.contact_counts();
            contacts.resize(all.len(), 0);
            self.outputs.write_snapshot(&Snapshot {
                time: t,
                ids: &all.id,
                pos: &pos,
                vel: &all.vel,
                omega: all.omega.as_deref().unwrap_or(&[]),
                radius: &all.radius,
                contacts: &contacts,
            })?;
        }
        self.progress
            .update(t, eng.steps(), eng.observations().trapped.len());
        Ok(())
    }

    fn checkpoint<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        &mut self,
        eng: &Engine<N, T, I, PP>,
    ) -> Result<(), CliError> {
        self.outputs.sync_moments(&eng.observations().samples)?;
        self.outputs
            .write_checkpoint(eng.time(), &eng.checkpoint()?)?;
        self.last_checkpoint = Instant::now();
        Ok(())
    }

    /// The summary of the records so far, written to `summary.json`.
    fn summarise(
        &self,
        obs: &tamis_core::Observations,
        inside: usize,
        stop: String,
        work: Work<'_>,
        t: f64,
    ) -> Result<Summary, CliError> {
        let engine = self.built.engine.key();
        let s = analyse(engine, self.built, obs, inside, stop, work, t);
        let p = self.dir.join("summary.json");
        let json = serde_json::to_string_pretty(&s)
            .map_err(|e| CliError::Refused(format!("summary: {e}")))?;
        std::fs::write(&p, json + "\n").map_err(|e| CliError::io(&p, e))?;
        Ok(s)
    }
}

/// The energy row at the engine's current state.
fn energy_row<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    t: f64,
    eng: &Engine<N, T, I, PP>,
) -> EnergyRow {
    let e = eng.energy();
    EnergyRow {
        time: t,
        kinetic: e.kinetic,
        potential: e.potential,
        elastic_normal: e.elastic,
        elastic_tangential: e.elastic_tangential,
        dissipated_normal: e.dissipated_normal,
        dissipated_tangential: e.dissipated_tangential,
        exited: e.exited,
    }
}

/// Steps from `t` until the clock reaches `target` (at least one).
fn steps_to(t: f64, target: f64, dt: f64) -> u64 {
    let n = ((target - t) / dt).ceil();
    if n.is_finite() && n >= 1.0 {
        n.min(u64::MAX as f64) as u64
    } else {
        1
    }
}

/// The soft engine's loop, as a registry visitor (so it runs on the concrete engine type).
struct SoftLoop<'a> {
    ctx: Ctx<'a>,
}

/// How a soft run ended.
struct SoftEnd<'a> {
    ctx: Ctx<'a>,
    summary: Summary,
    interrupted: bool,
    outcome: Option<SoftOutcome>,
}

impl SoftEnd<'_> {
    fn finish(self, dir: &Path) -> Result<RunReport, CliError> {
        if let Some(out) = &self.outcome
            && self.ctx.scene.outputs.final_data
        {
            let data = tamis::io::lammps::LammpsData::from_system(&out.system, 2);
            data.write(dir.join("final.data"))?;
        }
        self.ctx.outputs.finish()?;
        Ok(RunReport {
            dir: dir.to_path_buf(),
            summary: self.summary,
            interrupted: self.interrupted,
        })
    }
}

impl<'a> EngineVisitor for SoftLoop<'a> {
    // The folder's errors are the command's, not the engine's: they come out as the inner
    // result, the engine's as the registry's.
    type Output = Result<SoftEnd<'a>, CliError>;

    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        mut eng: Engine<N, T, I, PP>,
    ) -> Result<Self::Output, SoftError> {
        let mut ctx = self.ctx;
        let (stop, interrupted) = match drive(&mut ctx, &mut eng) {
            Ok(r) => r,
            Err(CliError::Soft(e)) => {
                // What was recorded up to the failure stays readable.
                let _ = ctx.outputs.flush();
                return Err(e);
            }
            Err(e) => return Ok(Err(e)),
        };
        Ok(conclude(ctx, eng, stop, interrupted))
    }
}

/// Ends a soft run: on an interrupt, the summary of the records so far (the engine is kept
/// for the checkpoint already written); else the engine's own end (trapped particles
/// recorded) and its summary.
fn conclude<'a, N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    mut ctx: Ctx<'a>,
    eng: Engine<N, T, I, PP>,
    stop: StopReason,
    interrupted: bool,
) -> Result<SoftEnd<'a>, CliError> {
    let dt = eng.config().dt;
    if interrupted {
        let inside = eng.len() - eng.observations().trapped.len();
        let work = Work::Steps {
            stats: eng.stats(),
            dt,
        };
        let summary = ctx.summarise(
            eng.observations(),
            inside,
            INTERRUPTED.into(),
            work,
            eng.time(),
        )?;
        ctx.progress.finish(eng.time());
        return Ok(SoftEnd {
            ctx,
            summary,
            interrupted: true,
            outcome: None,
        });
    }
    let out = eng.finish_with(stop, &mut ctx.outputs)?;
    ctx.progress.finish(out.system.time);
    let inside = out.system.particles.len() - out.observations.trapped.len();
    let work = Work::Steps {
        stats: &out.stats,
        dt,
    };
    let summary = ctx.summarise(
        &out.observations,
        inside,
        format!("{:?}", out.stop),
        work,
        out.system.time,
    )?;
    Ok(SoftEnd {
        ctx,
        summary,
        interrupted: false,
        outcome: Some(out),
    })
}

/// Runs chunks until the stop rule or an interrupt; returns the stop reason and whether it was
/// an interrupt (then a checkpoint has been written).
fn drive<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    ctx: &mut Ctx<'_>,
    eng: &mut Engine<N, T, I, PP>,
) -> Result<(StopReason, bool), CliError> {
    ctx.provenance()?;
    let dt = eng.config().dt;
    ctx.progress
        .restart(eng.time(), eng.observations().exits.len(), eng.steps());
    // Outputs due at the start (t0; after a restore their cadences are already past it).
    ctx.after_chunk(eng)?;
    loop {
        let t = eng.time();
        let n = steps_to(t, ctx.next_due(t), dt);
        let stop = {
            let mut obs = (&mut ctx.outputs, (&mut ctx.progress, ctx.interrupt.clone()));
            eng.run_steps_with(n, &mut obs)?
        };
        ctx.after_chunk(eng)?;
        match stop {
            StopReason::StepBudget => {
                if ctx.checkpoint_due(eng.time()) {
                    ctx.checkpoint(eng)?;
                }
            }
            StopReason::ObserverDone if ctx.interrupt.is_set() => {
                if ctx.outputs.checkpoints_on() {
                    ctx.checkpoint(eng)?;
                }
                return Ok((stop, true));
            }
            other => return Ok((other, false)),
        }
    }
}

/// The event engine: records, progress, snapshots and the interrupt as observers.
fn run_event(mut ctx: Ctx<'_>) -> Result<RunReport, CliError> {
    let mut engine =
        tamis::percolation::event_engine(ctx.built).map_err(tamis::percolation::RunError::from)?;
    ctx.provenance()?;
    let out = {
        let mut files = EventOutputs {
            outputs: &mut ctx.outputs,
            domain: &ctx.built.system.domain,
            error: None,
        };
        let mut obs = (&mut files, (&mut ctx.progress, ctx.interrupt.clone()));
        let out = engine
            .run_with(&mut obs)
            .map_err(tamis::percolation::RunError::from)?;
        if let Some(e) = files.error {
            return Err(e.into());
        }
        out
    };
    ctx.progress.finish(out.sim_time);
    ctx.outputs.sync_moments(&out.observations.samples)?;
    let interrupted = out.stop == tamis_event::EventStop::Observer && ctx.interrupt.is_set();
    let stop = if interrupted {
        INTERRUPTED.to_string()
    } else {
        format!("{:?}", out.stop)
    };
    let summary = ctx.summarise(
        &out.observations,
        out.still_inside,
        stop,
        Work::Events {
            events: out.events,
            wall_s: out.wall_s,
        },
        out.sim_time,
    )?;
    let dir = ctx.dir.clone();
    ctx.outputs.finish()?;
    Ok(RunReport {
        dir,
        summary,
        interrupted,
    })
}

/// The event engine's view of the folder: the records as they come, and the snapshots on
/// their cadence from the observer's view (no spin and no contact counts: its hard spheres
/// have neither).
struct EventOutputs<'o> {
    outputs: &'o mut OutputSet,
    domain: &'o tamis_core::Domain,
    error: Option<crate::output::OutputError>,
}

impl Observer for EventOutputs<'_> {
    fn next_sample(&self) -> f64 {
        self.outputs.snapshot_due()
    }

    fn sample(&mut self, view: &View<'_>) {
        if view.time < self.outputs.snapshot_due() || self.error.is_some() {
            return;
        }
        let pos: Vec<_> = view.pos.iter().map(|&p| self.domain.wrap(p)).collect();
        let snap = Snapshot {
            pos: &pos,
            ..Snapshot::from_view(view)
        };
        if let Err(e) = self.outputs.write_snapshot(&snap) {
            self.error = Some(e);
        }
    }

    fn passage(&mut self, r: &tamis_core::PassageRecord) {
        self.outputs.passage(r);
    }

    fn exit(&mut self, r: &tamis_core::ExitRecord) {
        self.outputs.exit(r);
    }

    fn trapped(&mut self, r: &tamis_core::TrappedRecord) {
        self.outputs.trapped(r);
    }

    fn stop_requested(&self) -> bool {
        // A file that cannot be written ends the run rather than losing the rest silently.
        self.error.is_some() || self.outputs.error().is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_reach_the_target_and_never_stall() {
        assert_eq!(steps_to(0.0, 1.0, 0.25), 4);
        assert_eq!(steps_to(0.0, 1.0, 0.3), 4);
        // Already due, or never due: one step, then the caller looks again.
        assert_eq!(steps_to(1.0, 1.0, 0.1), 1);
        assert_eq!(steps_to(0.0, f64::INFINITY, 0.1), 1);
    }
}
