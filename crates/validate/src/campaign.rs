//! The campaign layer: every validation run is a pure function of its scene (which holds the
//! seeds) and its probes, named by a content hash of both ([`RunSpec::key`]); its result is
//! written to disk atomically (a temporary name, then a rename), so a campaign interrupted at
//! any moment loses at most the runs in flight, and a resumed one skips every run already
//! on disk. A run shared by several figures runs once.
//!
//! Runs are independent and each is deterministic, so the results do not depend on the number
//! of workers ([`Campaign::jobs`]).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use tamis::scene::{EngineKind, Scene};
use tamis_analysis::RunSummary;
use tamis_core::Observations;

use crate::probe::{ProbeData, ProbeObserver, Probes};

/// Version of the stored record layout and of what a run computes; part of every key, so a
/// change of either never reads an old record as a new one.
pub const RECORD_FORMAT: u32 = 2;

/// One run: a scene (seeds included) and the probes it records.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// The scene, built through [`Scene::build`].
    pub scene: Scene,
    /// Extra observables.
    pub probes: Probes,
}

/// A run's content key: the hex SHA-256 of the record format, the tamis version, the resolved
/// scene and the probes.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RunKey(pub String);

impl std::fmt::Display for RunKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl RunSpec {
    /// A run of `scene` with no extra probes.
    pub fn new(scene: Scene) -> Self {
        Self {
            scene,
            probes: Probes::default(),
        }
    }

    /// The same run with `probes`.
    pub fn with_probes(mut self, probes: Probes) -> Self {
        self.probes = probes;
        self
    }

    /// Content key (see [`RunKey`]). A scene that cannot be written out is keyed by its
    /// debug form, so that it still runs (and fails with the scene's own error).
    pub fn key(&self) -> RunKey {
        let scene = self
            .scene
            .to_toml_resolved()
            .unwrap_or_else(|e| format!("{:?} {e}", self.scene));
        let probes = serde_json::to_string(&self.probes).unwrap_or_default();
        let mut h = Sha256::new();
        h.update(format!("tamis-validate record {RECORD_FORMAT}\n"));
        h.update(format!("tamis {}\n", env!("CARGO_PKG_VERSION")));
        h.update(scene.as_bytes());
        h.update(b"\nprobes ");
        h.update(probes.as_bytes());
        let d = h.finalize();
        RunKey(d.iter().take(12).map(|b| format!("{b:02x}")).collect())
    }

    /// The run as a self-contained text (JSON: the resolved scene TOML and the probes), for a
    /// task that runs it elsewhere (a cluster job, `tamis sweep`); [`RunSpec::from_text`]
    /// reads it back with the same key.
    ///
    /// # Errors
    /// A message when the scene cannot be written out.
    pub fn to_text(&self) -> Result<String, String> {
        let file = SpecFile {
            key: self.key(),
            scene_toml: self.scene.to_toml_resolved().map_err(|e| e.to_string())?,
            probes: self.probes.clone(),
        };
        serde_json::to_string_pretty(&file).map_err(|e| e.to_string())
    }

    /// Reads [`RunSpec::to_text`]'s output back, checking that the key it names is the key of
    /// what it holds (the same tamis version and record format).
    ///
    /// # Errors
    /// A message when the text is not a run, its scene is invalid, or its key differs.
    pub fn from_text(text: &str) -> Result<Self, String> {
        let file: SpecFile = serde_json::from_str(text).map_err(|e| format!("run spec: {e}"))?;
        let scene =
            Scene::from_toml(&file.scene_toml).map_err(|e| format!("run spec scene: {e}"))?;
        let spec = Self {
            scene,
            probes: file.probes,
        };
        let key = spec.key();
        if key != file.key {
            return Err(format!(
                "run spec names key {} but holds run {key} (written by another tamis version or record format)",
                file.key
            ));
        }
        Ok(spec)
    }

    /// Rough relative cost, to start the longest runs first: particles × simulated-time cap
    /// (÷ dt divisor's inverse for the soft engine).
    fn cost(&self) -> f64 {
        let n: f64 = self.scene.blobs.iter().map(|b| b.count.max(0) as f64).sum();
        let per = match self.scene.engine {
            EngineKind::Soft => self.scene.dt_divisor,
            EngineKind::Event => 1.0,
        };
        n * per
    }
}

/// The file form of a [`RunSpec`].
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SpecFile {
    key: RunKey,
    scene_toml: String,
    probes: Probes,
}

/// A finished (or failed) run, as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's key.
    pub key: RunKey,
    /// The resolved scene it ran (TOML).
    pub scene_toml: String,
    /// Commit of the code that ran it (as given to the campaign).
    pub commit: String,
    /// Engine key ("soft" or "event").
    pub engine: String,
    /// Why the run failed (`None`: it finished).
    pub error: Option<String>,
    /// Wall time of the engine, s (until the failure for a run that failed in the engine; 0
    /// for one whose scene or probes could not be built).
    pub wall_s: f64,
    /// Time steps (soft) or events (event engine).
    pub work: u64,
    /// Simulated time at the end, s (from release).
    pub simulated_s: f64,
    /// Particles neither exited nor trapped at the end.
    pub still_inside: usize,
    /// Why the run ended.
    pub stop: String,
    /// H_init, m.
    pub h_init: f64,
    /// Bed top max(z + R), m.
    pub bed_top: f64,
    /// Mean bed diameter D, m.
    pub bed_diameter: f64,
    /// Particle diameter d (first blob), m.
    pub particle_diameter: f64,
    /// Particle ids per blob.
    pub blob_ids: Vec<(u32, u32)>,
    /// The standard records.
    pub obs: Observations,
    /// The headline numbers of `obs`.
    pub summary: RunSummary,
    /// The probes' data.
    pub probes: ProbeData,
}

/// [`RunRecord::stop`] of an event-driven run that spent its event budget.
pub const STOP_EVENT_BUDGET: &str = "EventBudget";

impl RunRecord {
    /// The record, or why it cannot stand for its scene: the run's error, or an event budget
    /// spent before the run's end. A spent budget leaves the slowest particles inside, so a
    /// mean over the exited ones would be biased fast; the record keeps the account (exited,
    /// trapped, still inside at the last event) and the message gives it.
    pub fn ok(&self) -> Result<&Self, String> {
        match &self.error {
            Some(e) => Err(e.clone()),
            None if self.stop == STOP_EVENT_BUDGET => Err(format!(
                "event budget spent after {} events at t = {:.3} s: {} of {} particles exited, {} trapped, {} still inside",
                self.work,
                self.simulated_s,
                self.summary.exited,
                self.summary.released,
                self.summary.trapped,
                self.still_inside
            )),
            None => Ok(self),
        }
    }
}

/// Runs one spec (no store): builds its scene, runs it with its probes, analyses it.
pub fn execute(spec: &RunSpec, commit: &str) -> RunRecord {
    let key = spec.key();
    let scene_toml = spec.scene.to_toml_resolved().unwrap_or_default();
    // A run that fails in the engine (a stall, a non-finite state) has burnt
    // its time: the record keeps it so that the campaign's engine time is not undercounted.
    let fail_after = |e: String, wall_s: f64| RunRecord {
        key: key.clone(),
        scene_toml: scene_toml.clone(),
        commit: commit.to_string(),
        engine: spec.scene.engine.key().to_string(),
        error: Some(e),
        wall_s,
        work: 0,
        simulated_s: 0.0,
        still_inside: 0,
        stop: String::new(),
        h_init: f64::NAN,
        bed_top: f64::NAN,
        bed_diameter: f64::NAN,
        particle_diameter: f64::NAN,
        blob_ids: Vec::new(),
        obs: Observations::default(),
        summary: RunSummary::from_observations(&Observations::default(), 1.0),
        probes: ProbeData::default(),
    };
    let fail = |e: String| fail_after(e, 0.0);
    let built = match spec.scene.build() {
        Ok(b) => b,
        Err(e) => return fail(format!("scene: {e}")),
    };
    let Some(h_init) = built.h_init() else {
        return fail("the scene has no first-passage plane".into());
    };
    let mut probe = match ProbeObserver::new(&spec.probes, &built) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let t = Instant::now();
    let (out, summary) = match tamis::percolation::run_with(&built, &mut probe) {
        Ok(r) => r,
        Err(e) => return fail_after(format!("engine: {e}"), t.elapsed().as_secs_f64()),
    };
    let wall_s = t.elapsed().as_secs_f64();
    let obs = out.into_observations();
    RunRecord {
        key: key.clone(),
        scene_toml: scene_toml.clone(),
        commit: commit.to_string(),
        engine: spec.scene.engine.key().to_string(),
        error: None,
        wall_s,
        work: summary.steps.or(summary.events).unwrap_or(0),
        simulated_s: summary.simulated_s,
        still_inside: summary.inside,
        stop: summary.stop.clone(),
        h_init,
        bed_top: built.bed_top,
        bed_diameter: built.bed_diameter,
        particle_diameter: built.particle_diameter,
        blob_ids: built.blob_ids.iter().map(|r| (r.start, r.end)).collect(),
        summary: RunSummary::from_observations(&obs, h_init),
        obs,
        probes: probe.finish(),
    }
}

/// Errors of the run store.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The store folder cannot be created or written.
    #[error("run store {path}: {source} (check the folder is writable, or pass another --store)")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A record cannot be encoded.
    #[error("run store: cannot encode run {key}: {why}")]
    Encode {
        /// The run key.
        key: RunKey,
        /// The cause.
        why: String,
    },
}

/// Finished runs on disk: one file `<key>.bin` (bincode) per run.
#[derive(Debug, Clone)]
pub struct Store {
    dir: PathBuf,
}

impl Store {
    /// A store in `dir` (created).
    ///
    /// # Errors
    /// [`StoreError::Io`] if the folder cannot be created.
    pub fn open(dir: impl Into<PathBuf>) -> Result<Self, StoreError> {
        let dir = dir.into();
        std::fs::create_dir_all(&dir).map_err(|source| StoreError::Io {
            path: dir.clone(),
            source,
        })?;
        Ok(Self { dir })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path(&self, key: &RunKey) -> PathBuf {
        self.dir.join(format!("{key}.bin"))
    }

    /// The stored record of `key`, if one is there and reads back whole (a damaged or
    /// foreign file counts as absent: the run is done again).
    pub fn load(&self, key: &RunKey) -> Option<RunRecord> {
        let bytes = std::fs::read(self.path(key)).ok()?;
        let (r, _): (RunRecord, usize) =
            bincode::serde::decode_from_slice(&bytes, bincode::config::standard()).ok()?;
        (r.key == *key).then_some(r)
    }

    /// Writes `record` atomically: to a temporary file in the same folder, synced, then
    /// renamed over `<key>.bin`. A reader sees the old state or the whole new record.
    ///
    /// # Errors
    /// [`StoreError`] if it cannot be encoded or written.
    pub fn save(&self, record: &RunRecord) -> Result<(), StoreError> {
        use std::io::Write;
        let bytes =
            bincode::serde::encode_to_vec(record, bincode::config::standard()).map_err(|e| {
                StoreError::Encode {
                    key: record.key.clone(),
                    why: e.to_string(),
                }
            })?;
        let path = self.path(&record.key);
        let tmp = self
            .dir
            .join(format!(".{}.{}.tmp", record.key, std::process::id()));
        let io = |source| StoreError::Io {
            path: tmp.clone(),
            source,
        };
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
        drop(f);
        std::fs::rename(&tmp, &path).map_err(|source| StoreError::Io { path, source })
    }

    /// Keys of every record in the store.
    pub fn keys(&self) -> Vec<RunKey> {
        let mut v: Vec<RunKey> = std::fs::read_dir(&self.dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| {
                let n = e.file_name().into_string().ok()?;
                n.strip_suffix(".bin").map(|k| RunKey(k.to_string()))
            })
            .collect();
        v.sort();
        v
    }
}

/// Results of a campaign by run key.
#[derive(Debug, Clone, Default)]
pub struct Results {
    map: HashMap<RunKey, Arc<RunRecord>>,
}

impl Results {
    /// The record of `spec`, or why there is none (its run failed, or it was never run).
    pub fn get(&self, spec: &RunSpec) -> Result<&RunRecord, String> {
        match self.map.get(&spec.key()) {
            Some(r) => r.ok(),
            None => Err("not run".into()),
        }
    }

    /// Every record.
    pub fn records(&self) -> impl Iterator<Item = &RunRecord> {
        self.map.values().map(|r| r.as_ref())
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// Adds (or replaces) a record.
    pub fn insert(&mut self, r: RunRecord) {
        self.map.insert(r.key.clone(), Arc::new(r));
    }
}

/// One line of campaign progress.
#[derive(Debug, Clone)]
pub struct RunEvent {
    /// Runs finished in this call (done or failed), out of `total`.
    pub finished: usize,
    /// Runs to do in this call.
    pub total: usize,
    /// The run that finished.
    pub key: RunKey,
    /// Its one-line description.
    pub what: String,
    /// Why it cannot stand for its scene ([`RunRecord::ok`]), if it cannot.
    pub error: Option<String>,
    /// Its engine wall time, s.
    pub wall_s: f64,
}

/// The progress callback of a [`Campaign`].
pub type OnRun = Box<dyn Fn(&RunEvent) + Sync>;

/// How runs are executed: the store (resume), workers, the commit recorded in each run.
pub struct Campaign {
    /// Where results live (`None`: in memory only).
    pub store: Option<Store>,
    /// Runs at once (each run single-threaded).
    pub jobs: usize,
    /// Commit recorded in each new record.
    pub commit: String,
    /// Called after each finished run.
    pub on_run: Option<OnRun>,
    /// Reuse only stored records made at this commit (`None`: any record of the same key,
    /// i.e. resume across commits).
    pub reuse_commit: Option<String>,
    /// Run nothing: judge from the store only (a run not there is "not run").
    pub store_only: bool,
}

impl Campaign {
    /// A campaign in memory with `jobs` workers.
    pub fn in_memory(jobs: usize) -> Self {
        Self {
            store: None,
            jobs,
            commit: "unknown".into(),
            on_run: None,
            reuse_commit: None,
            store_only: false,
        }
    }

    /// Runs every spec not yet in `results` or in the store, `jobs` at a time (longest
    /// first), adding each to `results` (and writing it to the store as it finishes).
    ///
    /// # Errors
    /// [`StoreError`] if a finished run cannot be written (the run is still in `results`).
    pub fn run(&self, specs: &[RunSpec], results: &mut Results) -> Result<(), StoreError> {
        let mut todo: BTreeMap<RunKey, &RunSpec> = BTreeMap::new();
        for s in specs {
            let k = s.key();
            if results.map.contains_key(&k) || todo.contains_key(&k) {
                continue;
            }
            if let Some(r) = self
                .store
                .as_ref()
                .and_then(|st| st.load(&k))
                .filter(|r| self.reuse_commit.as_ref().is_none_or(|c| *c == r.commit))
            {
                results.insert(r);
                continue;
            }
            if !self.store_only {
                todo.insert(k, s);
            }
        }
        let mut todo: Vec<(RunKey, &RunSpec)> = todo.into_iter().collect();
        todo.sort_by(|a, b| b.1.cost().total_cmp(&a.1.cost()).then(a.0.cmp(&b.0)));
        let next = AtomicUsize::new(0);
        let finished = AtomicUsize::new(0);
        let done: Mutex<Vec<RunRecord>> = Mutex::new(Vec::new());
        let store_err: Mutex<Option<StoreError>> = Mutex::new(None);
        let total = todo.len();
        std::thread::scope(|scope| {
            for _ in 0..self.jobs.max(1).min(total) {
                scope.spawn(|| {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some((_, spec)) = todo.get(i) else { break };
                        let r = execute(spec, &self.commit);
                        if let Some(st) = &self.store
                            && let Err(e) = st.save(&r)
                            && let Ok(mut g) = store_err.lock()
                        {
                            g.get_or_insert(e);
                        }
                        let f = finished.fetch_add(1, Ordering::Relaxed) + 1;
                        if let Some(cb) = &self.on_run {
                            cb(&RunEvent {
                                finished: f,
                                total,
                                key: r.key.clone(),
                                what: describe(&spec.scene),
                                error: r.ok().err(),
                                wall_s: r.wall_s,
                            });
                        }
                        if let Ok(mut g) = done.lock() {
                            g.push(r);
                        }
                    }
                });
            }
        });
        for r in done.into_inner().unwrap_or_default() {
            results.insert(r);
        }
        match store_err.into_inner().ok().flatten() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// One line naming a scene's engine, particle count and first blob's D/d.
pub fn describe(s: &Scene) -> String {
    let n: i64 = s.blobs.iter().map(|b| b.count).sum();
    let ratio = match (&s.bed, s.blobs.first()) {
        (tamis::scene::BedSpec::Powell { diameter, .. }, Some(b)) if b.diameter > 0.0 => {
            format!(", D/d = {:.3}", diameter / b.diameter)
        }
        _ => String::new(),
    };
    format!(
        "{} N = {n}{ratio}, e_pg = {}, e_pp = {}",
        s.engine.key(),
        s.contact.e_pg,
        s.contact.e_pp
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny(n: i64, seed: u64) -> RunSpec {
        let mut s = Scene::small(2.0, 5.0, n);
        s.engine = EngineKind::Event;
        s.reseed(seed);
        s.stop.time_cap = 2.0;
        RunSpec::new(s)
    }

    #[test]
    fn keys_follow_content_not_identity() {
        let (a, b) = (tiny(5, 1), tiny(5, 1));
        assert_eq!(a.key(), b.key());
        assert_ne!(a.key(), tiny(5, 2).key(), "the seed is part of the key");
        assert_ne!(a.key(), tiny(6, 1).key());
        let p = a.clone().with_probes(Probes {
            species_moments: Some(0.1),
            ..Probes::default()
        });
        assert_ne!(a.key(), p.key(), "probes are part of the key");
    }

    #[test]
    fn a_spec_survives_its_text_form() {
        let s = tiny(5, 3).with_probes(Probes {
            snapshots_at: vec![0.5],
            ..Probes::default()
        });
        let t = s.to_text().unwrap();
        let back = RunSpec::from_text(&t).unwrap();
        assert_eq!(back.key(), s.key());
        assert_eq!(execute(&back, "x").obs, execute(&s, "x").obs);
        let tampered = t.replace(&s.key().0, "0123");
        assert!(RunSpec::from_text(&tampered).unwrap_err().contains("key"));
    }

    #[test]
    fn store_round_trip_resume_and_damage() {
        let dir = std::env::temp_dir().join(format!("tamis-validate-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let store = Store::open(&dir).unwrap();
        let specs = [tiny(4, 1), tiny(4, 2), tiny(4, 1)];
        let count = Arc::new(AtomicUsize::new(0));
        let c2 = count.clone();
        let camp = Campaign {
            store: Some(store.clone()),
            jobs: 2,
            commit: "test".into(),
            on_run: Some(Box::new(move |_| {
                c2.fetch_add(1, Ordering::Relaxed);
            })),
            reuse_commit: Some("test".into()),
            store_only: false,
        };
        let mut res = Results::default();
        camp.run(&specs, &mut res).unwrap();
        assert_eq!(count.load(Ordering::Relaxed), 2, "the shared run ran once");
        assert_eq!(store.keys().len(), 2);
        let r = res.get(&specs[0]).unwrap();
        assert_eq!(r.obs.released, 4);
        assert_eq!(store.load(&r.key).as_ref(), Some(r));
        // A resumed campaign runs nothing.
        let mut again = Results::default();
        camp.run(&specs, &mut again).unwrap();
        assert_eq!(count.load(Ordering::Relaxed), 2);
        assert_eq!(again.get(&specs[1]).unwrap(), res.get(&specs[1]).unwrap());
        // A damaged record is run again, with the same result (determinism).
        let k1 = specs[1].key();
        std::fs::write(dir.join(format!("{k1}.bin")), b"garbage").unwrap();
        let mut third = Results::default();
        camp.run(&specs, &mut third).unwrap();
        assert_eq!(count.load(Ordering::Relaxed), 3);
        let (a, b) = (third.get(&specs[1]).unwrap(), res.get(&specs[1]).unwrap());
        assert_eq!(a.obs, b.obs);
        assert!(
            !std::fs::read_dir(&dir)
                .unwrap()
                .flatten()
                .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        );
        // Records of another commit are not reused unless resuming across commits.
        let other = Campaign {
            commit: "other".into(),
            reuse_commit: Some("other".into()),
            ..Campaign::in_memory(1)
        };
        let other = Campaign {
            store: Some(store.clone()),
            ..other
        };
        let mut fourth = Results::default();
        other.run(&specs[..1], &mut fourth).unwrap();
        assert_eq!(fourth.get(&specs[0]).unwrap().commit, "other");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_finished_run_records_its_engine_time() {
        let r = execute(&tiny(4, 1), "test");
        assert!(
            r.error.is_none() && r.wall_s > 0.0,
            "{:?} {}",
            r.error,
            r.wall_s
        );
    }

    #[test]
    fn a_spent_event_budget_is_an_account_that_cannot_stand_for_its_scene() {
        assert_eq!(
            format!("{:?}", tamis::event::EventStop::EventBudget),
            STOP_EVENT_BUDGET,
            "the engine's stop reason as `execute` records it"
        );
        let mut r = execute(&tiny(4, 1), "test");
        assert!(r.ok().is_ok(), "{:?}", r.error);
        // As a run stopped by the budget records it: one particle still flying.
        r.stop = STOP_EVENT_BUDGET.into();
        r.still_inside = 1;
        r.summary.exited = 3;
        r.work = 2_000_004;
        let e = r.ok().unwrap_err();
        assert!(
            e.contains("event budget spent after 2000004 events")
                && e.contains("3 of 4 particles exited")
                && e.contains("1 still inside"),
            "{e}"
        );
    }

    #[test]
    fn a_failing_scene_is_a_record_not_a_lost_run() {
        let mut s = tiny(4, 1);
        s.scene.contact.e_pg = 1.5;
        let r = execute(&s, "test");
        let e = r.ok().unwrap_err();
        assert!(e.contains("e_pg"), "{e}");
        assert_eq!(
            r.wall_s, 0.0,
            "a scene that cannot be built never reaches the engine"
        );
    }
}
