//! Checkpoints: rotation, a stale `.tmp`, damaged files detected and skipped, a resume through
//! a checkpoint file, and readers that never panic on arbitrary bytes.

use std::fs;
use std::path::Path;

use proptest::prelude::*;
use tamis::scene::Outputs;
use tamis_cli::output::checkpoint::{decode, encode, read_checkpoint};
use tamis_cli::output::{OutputSet, OutputState, RunPlan, find_latest};
use tamis_core::Observer;
use tamis_core::observe::ExitRecord;

fn outputs(kept: usize) -> Outputs {
    Outputs {
        records: true,
        moments: true,
        energy_interval: 0.0,
        vtk_interval: 0.0,
        checkpoint_interval: 0.1,
        checkpoint_wall_interval: 0.0,
        checkpoints_kept: kept,
        final_data: false,
    }
}

fn plan() -> RunPlan {
    RunPlan {
        start_time: 0.0,
        time_cap: 1.0,
        particles: 10,
        bed_spheres: 10,
        sample_interval: 0.01,
        checkpoint_bytes: 1000,
    }
}

fn engine_bytes(k: usize) -> Vec<u8> {
    (0..1000).map(|i| (i * 31 + k * 7) as u8).collect()
}

fn exit(k: usize) -> ExitRecord {
    ExitRecord {
        id: k as u32,
        time: 0.01 * k as f64,
        x: 1.0 / (k + 1) as f64,
        y: -0.5,
    }
}

/// A run writing an exit every 0.01 s and a checkpoint when due, over rows `range`.
fn run(set: &mut OutputSet, range: std::ops::Range<usize>) {
    for k in range {
        let t = 0.01 * k as f64;
        set.exit(&exit(k));
        if t >= set.checkpoint_due() {
            set.write_checkpoint(t, &engine_bytes(k)).unwrap();
        }
    }
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn the_rotation_keeps_the_newest_k_and_survives_a_stale_tmp() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::open_new(d, &outputs(2), &plan(), false).unwrap();
    // Due at 0.1, 0.2, 0.3, 0.4, 0.5.
    run(&mut set, 0..55);
    assert_eq!(
        names(d),
        ["checkpoint_000003.ckpt", "checkpoint_000004.ckpt"]
    );
    // A crash while writing the next one leaves its .tmp.
    fs::write(
        d.join("checkpoints/checkpoint_000005.ckpt.tmp"),
        b"TAMISCK1 half",
    )
    .unwrap();
    let latest = find_latest(d).unwrap();
    let c = latest.checkpoint.unwrap();
    assert_eq!((c.index, c.time), (4, 0.01 * 50.0));
    assert_eq!(c.engine, engine_bytes(50));
    assert_eq!(latest.skipped.len(), 1);
    assert!(latest.skipped[0].1.to_string().contains(".tmp"));
    // The rotation goes on over it: the .tmp is replaced, the oldest removed.
    run(&mut set, 55..65);
    assert_eq!(
        names(d),
        ["checkpoint_000004.ckpt", "checkpoint_000005.ckpt"]
    );
}

#[test]
fn a_truncated_or_bit_flipped_checkpoint_is_reported_and_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::open_new(d, &outputs(3), &plan(), false).unwrap();
    run(&mut set, 0..35);
    let newest = d.join("checkpoints/checkpoint_000002.ckpt");
    let good = fs::read(&newest).unwrap();
    assert_eq!(find_latest(d).unwrap().checkpoint.unwrap().index, 2);

    // One bit flipped in the engine's bytes (past the JSON, where only the checksum sees it).
    let mut flipped = good.clone();
    let at = flipped.len() - 100;
    flipped[at] ^= 0x10;
    fs::write(&newest, &flipped).unwrap();
    let e = read_checkpoint(&newest).unwrap_err().to_string();
    assert!(
        e.contains("checkpoint_000002.ckpt") && e.contains("corrupted"),
        "{e}"
    );
    let latest = find_latest(d).unwrap();
    assert_eq!(latest.checkpoint.unwrap().index, 1);
    assert_eq!(latest.skipped.len(), 1);
    assert_eq!(latest.skipped[0].0, newest);

    // Truncated by a full disk.
    fs::write(&newest, &good[..good.len() / 2]).unwrap();
    let e = read_checkpoint(&newest).unwrap_err().to_string();
    assert!(e.contains("truncated"), "{e}");
    assert_eq!(find_latest(d).unwrap().checkpoint.unwrap().index, 1);

    // Put back, it is the newest again.
    fs::write(&newest, &good).unwrap();
    assert_eq!(find_latest(d).unwrap().checkpoint.unwrap().index, 2);
    // No checkpoint folder at all: none, and no error.
    let empty = tempfile::tempdir().unwrap();
    assert!(find_latest(empty.path()).unwrap().checkpoint.is_none());
}

#[test]
fn a_run_resumed_from_its_checkpoint_file_writes_what_the_uninterrupted_run_wrote() {
    let straight = tempfile::tempdir().unwrap();
    let mut set = OutputSet::open_new(straight.path(), &outputs(2), &plan(), false).unwrap();
    run(&mut set, 0..60);
    set.finish().unwrap();

    let resumed = tempfile::tempdir().unwrap();
    let r = resumed.path();
    let mut set = OutputSet::open_new(r, &outputs(2), &plan(), false).unwrap();
    run(&mut set, 0..37); // checkpoints at 0.1, 0.2, 0.3; then killed at 0.36
    drop(set);
    let c = find_latest(r).unwrap().checkpoint.unwrap();
    assert_eq!(c.index, 2);
    // The third grid point, 0.1 + 2 × 0.1, rounds above 0.01 × 30: the row after it.
    let k = (c.time / 0.01).round() as usize;
    assert!((30..=31).contains(&k), "{}", c.time);
    assert_eq!(c.engine, engine_bytes(k));
    let mut set = OutputSet::reopen(r, &outputs(2), &c.outputs).unwrap();
    assert!(set.checkpoint_due() > c.time);
    run(&mut set, k + 1..60);
    set.finish().unwrap();
    assert_eq!(
        fs::read(straight.path().join("exits.csv")).unwrap(),
        fs::read(r.join("exits.csv")).unwrap()
    );
    assert_eq!(names(straight.path()), names(r));
    for n in names(r) {
        let a = read_checkpoint(&straight.path().join("checkpoints").join(&n)).unwrap();
        let b = read_checkpoint(&r.join("checkpoints").join(&n)).unwrap();
        assert_eq!(
            (a.index, a.time, &a.outputs, &a.engine),
            (b.index, b.time, &b.outputs, &b.engine)
        );
    }
}

#[test]
fn checkpoints_on_the_wall_clock_alone_read_back_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let wall = Outputs {
        checkpoint_interval: 0.0,
        checkpoint_wall_interval: 600.0,
        ..outputs(2)
    };
    let mut set = OutputSet::open_new(d, &wall, &plan(), false).unwrap();
    assert!(set.checkpoints_on());
    assert_eq!(set.checkpoint_due(), f64::INFINITY);
    for k in 0..10 {
        set.exit(&exit(k));
    }
    // The run loop's wall clock says it is time.
    set.write_checkpoint(0.09, &engine_bytes(9))
        .unwrap()
        .unwrap();
    drop(set);
    let c = find_latest(d).unwrap().checkpoint.unwrap();
    assert_eq!((c.index, c.time), (0, 0.09));
    let set = OutputSet::reopen(d, &wall, &c.outputs).unwrap();
    assert_eq!(set.checkpoint_due(), f64::INFINITY);
}

fn valid_file() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::open_new(dir.path(), &outputs(1), &plan(), false).unwrap();
    run(&mut set, 0..12);
    let c = find_latest(dir.path()).unwrap().checkpoint.unwrap();
    encode(c.time, &c.outputs, &c.engine, &c.path).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_bytes_never_panic_the_readers(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let p = Path::new("checkpoints/checkpoint_000000.ckpt");
        let _ = decode(&bytes, p);
        let mut with_magic = b"TAMISCK1".to_vec();
        with_magic.extend_from_slice(&bytes);
        let _ = decode(&with_magic, p);
        let _ = OutputState::from_json(&bytes, p);
    }

    #[test]
    fn truncated_or_mutated_checkpoints_are_errors_not_panics(
        cut in 0usize..4096,
        flips in proptest::collection::vec((any::<usize>(), 1u8..=255), 1..4),
    ) {
        let good = valid_file();
        let p = Path::new("c.ckpt");
        let cut = cut % good.len();
        prop_assert!(decode(&good[..cut], p).is_err());
        let mut bad = good.clone();
        for (at, x) in &flips {
            let i = at % bad.len();
            bad[i] ^= x;
        }
        if bad != good {
            prop_assert!(decode(&bad, p).is_err());
        }
    }

    #[test]
    fn mutated_state_json_never_panics_reopen(
        flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        lengths in proptest::collection::vec(any::<u64>(), 3),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let mut set = OutputSet::open_new(d, &outputs(1), &plan(), false).unwrap();
        run(&mut set, 0..15);
        let state = set.flush().unwrap();
        drop(set);
        let mut json = state.to_json();
        for (at, x) in &flips {
            let i = at % json.len();
            json[i] ^= x;
        }
        if let Ok(s) = OutputState::from_json(&json, Path::new("state.json")) {
            let _ = OutputSet::reopen(d, &outputs(1), &s);
        }
        let mut s = state.clone();
        if let Some(r) = s.records.as_mut() {
            r.exits.bytes = lengths[0];
            r.passages.bytes = lengths[1] % 64;
            r.trapped.rows = lengths[2];
        }
        let _ = OutputSet::reopen(d, &outputs(1), &s);
    }
}
