//! The files of a run folder read back: CSV rows bit for bit, the VTK series with vtkio, the
//! pvd collection with an XML parser, the folder checks, and resume = straight through.

use std::fs;
use std::path::Path;

use tamis::scene::{Outputs, Scene};
use tamis_cli::output::{EnergyRow, OutputError, OutputSet, RunPlan, Snapshot, read_pvd, read_vtu};
use tamis_core::observe::{ExitRecord, MomentSample, PassageRecord, TrappedRecord};
use tamis_core::{Bed, DVec3, Observer};

/// Values whose shortest decimal forms are long, tiny, huge, signed zero, subnormal.
const TRICKY: [f64; 8] = [
    1.0 / 3.0,
    -0.0,
    5e-324,
    -2.2250738585072014e-308,
    1e300,
    0.1 + 0.2,
    123456.78901234567,
    7.0e-6,
];

fn outputs() -> Outputs {
    Outputs {
        records: true,
        moments: true,
        energy_interval: 0.01,
        vtk_interval: 0.1,
        checkpoint_interval: 0.0,
        checkpoint_wall_interval: 0.0,
        checkpoints_kept: 2,
        final_data: false,
    }
}

fn plan(particles: usize) -> RunPlan {
    RunPlan {
        start_time: 0.0,
        time_cap: 1.0,
        particles,
        bed_spheres: 10,
        sample_interval: 0.01,
        checkpoint_bytes: 0,
    }
}

/// Reads a CSV file: its header and its rows as f64 (ids included: they are small integers).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| {
            rec.unwrap()
                .iter()
                .map(|v| v.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

/// The first differing value as (row, column), comparing bits.
fn first_difference(got: &[Vec<f64>], want: &[Vec<f64>]) -> Option<(usize, usize)> {
    if got.len() != want.len() {
        return Some((got.len().min(want.len()), 0));
    }
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        if g.len() != w.len() {
            return Some((i, 0));
        }
        for (j, (a, b)) in g.iter().zip(w).enumerate() {
            if a.to_bits() != b.to_bits() {
                return Some((i, j));
            }
        }
    }
    None
}

fn exit(k: usize) -> ExitRecord {
    ExitRecord {
        id: k as u32,
        time: TRICKY[k % 8] + k as f64,
        x: TRICKY[(k + 1) % 8],
        y: -TRICKY[(k + 2) % 8],
    }
}

fn passage(k: usize) -> PassageRecord {
    PassageRecord {
        id: 1000 + k as u32,
        time: TRICKY[(k + 3) % 8].abs() + k as f64,
    }
}

fn trapped(k: usize) -> TrappedRecord {
    TrappedRecord {
        id: 2000 + k as u32,
        position: DVec3::new(TRICKY[k % 8], TRICKY[(k + 4) % 8], TRICKY[(k + 5) % 8]),
        since: TRICKY[(k + 6) % 8],
    }
}

fn moment(k: usize) -> MomentSample {
    MomentSample {
        time: 0.01 * k as f64,
        count: 100 - k,
        mean: DVec3::new(TRICKY[k % 8], TRICKY[(k + 1) % 8], TRICKY[(k + 2) % 8]),
        var_r: TRICKY[(k + 3) % 8].abs(),
        var_z: TRICKY[(k + 4) % 8].abs(),
    }
}

fn energy(k: usize) -> EnergyRow {
    EnergyRow {
        time: 0.01 * k as f64,
        kinetic: TRICKY[k % 8].abs(),
        potential: -TRICKY[(k + 1) % 8],
        elastic_normal: TRICKY[(k + 2) % 8].abs(),
        elastic_tangential: 1e-12 * k as f64,
        dissipated_normal: TRICKY[(k + 5) % 8].abs(),
        dissipated_tangential: 0.5 * k as f64,
        exited: TRICKY[(k + 6) % 8].abs(),
    }
}

/// A toy state of `n` particles at snapshot `k`.
struct Toy {
    ids: Vec<u32>,
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    omega: Vec<DVec3>,
    radius: Vec<f64>,
    contacts: Vec<u32>,
}

fn toy(n: usize, k: usize) -> Toy {
    let t = k as f64;
    Toy {
        ids: (0..n as u32).map(|i| 3 * i + 7).collect(),
        pos: (0..n)
            .map(|i| DVec3::new(i as f64 * 1e-3, TRICKY[i % 8] * 1e-3, 0.1 - 0.01 * t))
            .collect(),
        vel: (0..n)
            .map(|i| DVec3::new(0.0, 1.0 / (i + 1) as f64, -t))
            .collect(),
        omega: (0..n).map(|i| DVec3::splat(i as f64 + t)).collect(),
        radius: (0..n).map(|i| 8e-4 * (1.0 + 0.01 * i as f64)).collect(),
        contacts: (0..n as u32).map(|i| i % 4).collect(),
    }
}

impl Toy {
    fn snapshot(&self, time: f64) -> Snapshot<'_> {
        Snapshot {
            time,
            ids: &self.ids,
            pos: &self.pos,
            vel: &self.vel,
            omega: &self.omega,
            radius: &self.radius,
            contacts: &self.contacts,
        }
    }
}

/// Feeds rows `range` of every stream, and a snapshot when due, as a run loop would.
fn feed(set: &mut OutputSet, range: std::ops::Range<usize>) {
    for k in range {
        set.exit(&exit(k));
        set.passage(&passage(k));
        set.trapped(&trapped(k));
        let all: Vec<MomentSample> = (0..=k).map(moment).collect();
        set.sync_moments(&all).unwrap();
        let row = energy(k);
        assert!(row.time >= set.energy_due());
        set.push_energy(&row).unwrap();
        let t = 0.01 * k as f64;
        if t >= set.snapshot_due() {
            set.write_snapshot(&toy(12, k).snapshot(t)).unwrap();
        }
    }
}

#[test]
fn csv_rows_read_back_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::open_new(dir.path(), &outputs(), &plan(10), false).unwrap();
    feed(&mut set, 0..24);
    set.finish().unwrap();
    let d = dir.path();

    let (h, rows) = read_csv(&d.join("exits.csv"));
    assert_eq!(h, ["id", "t_s", "x_m", "y_m"]);
    let want: Vec<Vec<f64>> = (0..24)
        .map(exit)
        .map(|e| vec![f64::from(e.id), e.time, e.x, e.y])
        .collect();
    assert_eq!(first_difference(&rows, &want), None);
    // The comparison sees a one-ulp change (the check can fail).
    let mut off = want.clone();
    off[5][2] = f64::from_bits(off[5][2].to_bits() + 1);
    assert_eq!(first_difference(&rows, &off), Some((5, 2)));

    let (h, rows) = read_csv(&d.join("passages.csv"));
    assert_eq!(h, ["id", "t_s"]);
    let want: Vec<Vec<f64>> = (0..24)
        .map(passage)
        .map(|p| vec![f64::from(p.id), p.time])
        .collect();
    assert_eq!(first_difference(&rows, &want), None);

    let (h, rows) = read_csv(&d.join("trapped.csv"));
    assert_eq!(h, ["id", "x_m", "y_m", "z_m", "since_s"]);
    let want: Vec<Vec<f64>> = (0..24)
        .map(trapped)
        .map(|t| {
            vec![
                f64::from(t.id),
                t.position.x,
                t.position.y,
                t.position.z,
                t.since,
            ]
        })
        .collect();
    assert_eq!(first_difference(&rows, &want), None);

    let (h, rows) = read_csv(&d.join("moments.csv"));
    assert_eq!(
        h,
        [
            "t_s", "inside", "mean_x_m", "mean_y_m", "mean_z_m", "var_z_m2", "var_r_m2"
        ]
    );
    let want: Vec<Vec<f64>> = (0..24)
        .map(moment)
        .map(|s| {
            vec![
                s.time,
                s.count as f64,
                s.mean.x,
                s.mean.y,
                s.mean.z,
                s.var_z,
                s.var_r,
            ]
        })
        .collect();
    assert_eq!(first_difference(&rows, &want), None);

    let (h, rows) = read_csv(&d.join("energy.csv"));
    assert_eq!(
        h,
        [
            "t_s",
            "kinetic_j",
            "potential_j",
            "elastic_normal_j",
            "elastic_tangential_j",
            "dissipated_normal_j",
            "dissipated_tangential_j",
            "exited_j",
            "total_j"
        ]
    );
    let want: Vec<Vec<f64>> = (0..24)
        .map(energy)
        .map(|e| {
            vec![
                e.time,
                e.kinetic,
                e.potential,
                e.elastic_normal,
                e.elastic_tangential,
                e.dissipated_normal,
                e.dissipated_tangential,
                e.exited,
                e.total(),
            ]
        })
        .collect();
    assert_eq!(first_difference(&rows, &want), None);
}

#[test]
fn a_vtk_series_reads_back_with_vtkio_and_the_pvd_lists_every_snapshot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::open_new(d, &outputs(), &plan(12), false).unwrap();
    let bed = Bed {
        pos: (0..10)
            .map(|i| DVec3::new(0.016 * i as f64, 0.0, 0.008))
            .collect(),
        radius: (0..10).map(|i| 0.008 + 1e-5 * i as f64).collect(),
        material: vec![0; 10],
    };
    assert!(set.write_bed(&bed).unwrap().is_some());
    // Written once: a second call is a no-op.
    assert!(set.write_bed(&bed).unwrap().is_none());
    feed(&mut set, 0..24);
    set.finish().unwrap();

    // 0.00, 0.10, 0.20 (the cadence is 0.1 s; rows come every 0.01 s).
    let series = read_pvd(&d.join("particles.pvd")).unwrap();
    let times: Vec<f64> = series.iter().map(|(t, _)| *t).collect();
    assert_eq!(times, [0.0, 0.01 * 10.0, 0.01 * 20.0]);
    let listed: Vec<_> = fs::read_dir(d.join("snapshots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(listed.len(), 3, "{listed:?}");
    for (i, (t, path)) in series.iter().enumerate() {
        assert_eq!(
            path,
            &d.join(format!("snapshots/particles_{i:06}.vtu")),
            "{t}"
        );
        let k = (t / 0.01).round() as usize;
        let want = toy(12, k);
        let back = read_vtu(path).unwrap();
        assert_eq!(back.ids, want.ids);
        assert_eq!(back.pos, want.pos);
        assert_eq!(back.vel, want.vel);
        assert_eq!(back.spin, want.omega);
        assert_eq!(back.radius, want.radius);
        let diam: Vec<f64> = want.radius.iter().map(|r| 2.0 * r).collect();
        assert_eq!(back.diameter, diam);
        assert_eq!(back.contacts, want.contacts);
        assert_eq!(back.cells, 12);
    }
    let b = read_vtu(&d.join("bed.vtu")).unwrap();
    assert_eq!(b.pos, bed.pos);
    assert_eq!(b.radius, bed.radius);
    assert_eq!(b.ids, (0..10).collect::<Vec<u32>>());
    assert!(b.vel.is_empty() && b.contacts.is_empty());
    // A different snapshot does not read back equal (the comparison can fail).
    let other = read_vtu(&series[1].1).unwrap();
    assert_ne!(other.pos, toy(12, 0).pos);
}

#[test]
fn a_snapshot_whose_slices_differ_in_length_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::open_new(dir.path(), &outputs(), &plan(12), false).unwrap();
    let t = toy(12, 0);
    let mut s = t.snapshot(0.0);
    s.radius = &t.radius[..11];
    let e = set.write_snapshot(&s).unwrap_err();
    assert!(
        matches!(
            e,
            OutputError::SnapshotShape {
                field: "radius",
                got: 11,
                particles: 12,
                ..
            }
        ),
        "{e}"
    );
    // Empty spin and contacts are allowed: spin written as zeros, contacts left out.
    let mut s = t.snapshot(0.0);
    s.omega = &[];
    s.contacts = &[];
    let p = set.write_snapshot(&s).unwrap().unwrap();
    let back = read_vtu(&p).unwrap();
    assert_eq!(back.spin, vec![DVec3::ZERO; 12]);
    assert!(back.contacts.is_empty());
}

#[test]
fn reopen_after_flush_then_appending_equals_writing_straight_through() {
    let straight = tempfile::tempdir().unwrap();
    let mut set = OutputSet::open_new(straight.path(), &outputs(), &plan(12), false).unwrap();
    feed(&mut set, 0..30);
    set.finish().unwrap();

    let resumed = tempfile::tempdir().unwrap();
    let r = resumed.path();
    let mut set = OutputSet::open_new(r, &outputs(), &plan(12), false).unwrap();
    feed(&mut set, 0..13);
    let state = set.flush().unwrap();
    // The run goes on past the checkpoint (rows and a snapshot at 0.2 s), then dies.
    feed(&mut set, 13..25);
    drop(set);
    let exits_before = fs::read(r.join("exits.csv")).unwrap();
    assert_ne!(
        exits_before,
        fs::read(straight.path().join("exits.csv")).unwrap()
    );
    assert!(r.join("snapshots/particles_000002.vtu").exists());

    // Resumed from the state: the rows after it are replaced by the ones the run writes again.
    let mut set = OutputSet::reopen(r, &outputs(), &state).unwrap();
    assert!(!r.join("snapshots/particles_000002.vtu").exists());
    feed(&mut set, 13..30);
    set.finish().unwrap();
    for f in [
        "exits.csv",
        "passages.csv",
        "trapped.csv",
        "moments.csv",
        "energy.csv",
        "particles.pvd",
        "snapshots/particles_000000.vtu",
        "snapshots/particles_000001.vtu",
        "snapshots/particles_000002.vtu",
    ] {
        let a = fs::read(straight.path().join(f)).unwrap();
        let b = fs::read(r.join(f)).unwrap();
        assert!(a == b, "{f} differs after the resume");
    }
    let n = fs::read_dir(r.join("snapshots")).unwrap().count();
    assert_eq!(n, 3);
}

#[test]
fn reopen_refuses_a_state_that_does_not_fit_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::open_new(d, &outputs(), &plan(12), false).unwrap();
    feed(&mut set, 0..5);
    let state = set.finish().unwrap();
    // An output switched on since.
    let more = Outputs {
        checkpoint_interval: 1.0,
        ..outputs()
    };
    let e = OutputSet::reopen(d, &more, &state).unwrap_err();
    assert!(e.to_string().contains("checkpoints is on now"), "{e}");
    // A file cut shorter than its recorded length.
    let mut cut = state.clone();
    cut.records.as_mut().unwrap().exits.bytes += 1;
    let e = OutputSet::reopen(d, &outputs(), &cut).unwrap_err();
    assert!(
        matches!(&e, OutputError::Shorter { path, .. } if path.ends_with("exits.csv")),
        "{e}"
    );
    // A file replaced by another.
    let other = format!("not,the,header\n{}", "1,2,3\n".repeat(200));
    fs::write(d.join("energy.csv"), other).unwrap();
    let e = OutputSet::reopen(d, &outputs(), &state)
        .unwrap_err()
        .to_string();
    assert!(e.contains("energy.csv") && e.contains("header"), "{e}");
}

#[test]
fn a_folder_holding_a_run_is_refused_unless_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("run");
    let mut set = OutputSet::open_new(&d, &outputs(), &plan(12), false).unwrap();
    feed(&mut set, 0..15);
    set.finish().unwrap();
    fs::write(d.join("summary.json"), "{}").unwrap();
    let e = OutputSet::open_new(&d, &outputs(), &plan(12), false).unwrap_err();
    assert!(
        matches!(
            e,
            OutputError::AlreadyARun {
                marker: "summary.json",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("run"), "{e}");
    let set = OutputSet::open_new(&d, &outputs(), &plan(12), true).unwrap();
    drop(set);
    // The earlier run's snapshots are gone, its CSVs start again.
    assert_eq!(fs::read_dir(d.join("snapshots")).unwrap().count(), 0);
    assert_eq!(
        fs::read_to_string(d.join("exits.csv")).unwrap(),
        "id,t_s,x_m,y_m\n"
    );
    assert!(read_pvd(&d.join("particles.pvd")).unwrap().is_empty());
    // Overwritten by a run without energy: the earlier energy.csv does not stay behind.
    assert!(d.join("energy.csv").exists());
    let no_energy = Outputs {
        energy_interval: 0.0,
        ..outputs()
    };
    drop(OutputSet::open_new(&d, &no_energy, &plan(12), true).unwrap());
    assert!(!d.join("energy.csv").exists());
}

#[test]
fn an_unwritable_folder_is_an_error_at_start_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    // Under a regular file: fails for root too.
    let file = dir.path().join("FILE");
    fs::write(&file, "x").unwrap();
    let target = file.join("sub");
    let e = OutputSet::open_new(&target, &outputs(), &plan(12), false).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("FILE/sub"), "{msg}");
    let e = OutputSet::open_new(&file, &outputs(), &plan(12), false).unwrap_err();
    assert!(e.to_string().contains("not a folder"), "{e}");

    // A read-only folder; root writes there anyway, so that case is only checked as a user.
    use std::os::unix::fs::PermissionsExt;
    let ro = dir.path().join("ro");
    fs::create_dir(&ro).unwrap();
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
    let root = fs::write(ro.join("probe"), "x").is_ok();
    if root {
        eprintln!("running as root: permissions do not bite, read-only folder case skipped");
    } else {
        let e = OutputSet::open_new(&ro, &outputs(), &plan(12), false).unwrap_err();
        assert!(e.to_string().contains("ro"), "{e}");
    }
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn a_run_that_cannot_fit_is_refused_naming_both_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let huge = RunPlan {
        particles: 1 << 40,
        ..plan(0)
    };
    let e = OutputSet::open_new(dir.path(), &outputs(), &huge, false).unwrap_err();
    let OutputError::NoSpace {
        needed, available, ..
    } = e
    else {
        panic!("{e}");
    };
    assert!(needed > available);
    let msg = e.to_string();
    assert!(
        msg.contains(&needed.to_string()) && msg.contains(&available.to_string()),
        "{msg}"
    );
    // The same run without snapshots fits.
    let no_vtk = Outputs {
        vtk_interval: 0.0,
        records: false,
        ..outputs()
    };
    OutputSet::open_new(dir.path(), &no_vtk, &huge, true).unwrap();
}

#[test]
fn the_estimate_bounds_what_a_snapshot_writes() {
    let dir = tempfile::tempdir().unwrap();
    let n = 1000;
    let mut set = OutputSet::open_new(dir.path(), &outputs(), &plan(n), false).unwrap();
    let t = toy(n, 3);
    let start = std::time::Instant::now();
    let p = set.write_snapshot(&t.snapshot(0.0)).unwrap().unwrap();
    for k in 1..10 {
        set.write_snapshot(&t.snapshot(0.1 * k as f64)).unwrap();
    }
    let each = start.elapsed().as_secs_f64() / 10.0;
    let len = fs::metadata(&p).unwrap().len();
    eprintln!(
        "snapshot of {n} particles: {len} bytes ({:.1} per particle), {:.2} ms to write",
        len as f64 / n as f64,
        each * 1e3
    );
    let bound =
        tamis_cli::output::VTU_OVERHEAD + n as u64 * tamis_cli::output::VTU_BYTES_PER_PARTICLE;
    assert!(len <= bound, "{len} > {bound}");
    // And not by far: within 25 %.
    assert!(len * 5 >= bound * 4, "{len} ≪ {bound}");
}

#[test]
fn moments_csv_rows_are_the_engines_samples_bit_for_bit() {
    let mut scene = Scene::small(3.0, 5.0, 40);
    scene.observers.sample_interval = 5e-5;
    let built = scene.build().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::open_new(dir.path(), &outputs(), &plan(40), false).unwrap();
    let (out, _) = tamis::percolation::run_soft_with(&built, 2000, &mut set).unwrap();
    let samples = &out.observations.samples;
    assert!(samples.len() >= 4, "{}", samples.len());
    set.sync_moments(samples).unwrap();
    set.finish().unwrap();
    let (_, rows) = read_csv(&dir.path().join("moments.csv"));
    let want: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| {
            vec![
                s.time,
                s.count as f64,
                s.mean.x,
                s.mean.y,
                s.mean.z,
                s.var_z,
                s.var_r,
            ]
        })
        .collect();
    assert_eq!(first_difference(&rows, &want), None);
}

#[test]
fn damaged_vtu_and_pvd_files_are_errors_naming_them_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::open_new(d, &outputs(), &plan(12), false).unwrap();
    let p = set
        .write_snapshot(&toy(12, 0).snapshot(0.0))
        .unwrap()
        .unwrap();
    drop(set);
    let good = fs::read(&p).unwrap();
    let bad = d.join("bad.vtu");
    // Cut anywhere, or a byte changed in the base64 data (every 97th position).
    let cuts = (0..good.len()).step_by(53).map(|n| good[..n].to_vec());
    let flips = (0..good.len()).step_by(97).map(|i| {
        let mut b = good.clone();
        b[i] = if b[i] == b'A' { b'/' } else { b'A' };
        b
    });
    let mut errors = 0;
    for bytes in cuts.chain(flips) {
        fs::write(&bad, &bytes).unwrap();
        if let Err(e) = read_vtu(&bad) {
            assert!(e.to_string().contains("bad.vtu"), "{e}");
            errors += 1;
        }
    }
    assert!(errors > 0);
    fs::write(
        d.join("bad.pvd"),
        "<VTKFile><Collection><DataSet timestep=\"x\" file=\"a\"/>",
    )
    .unwrap();
    let e = read_pvd(&d.join("bad.pvd")).unwrap_err().to_string();
    assert!(e.contains("bad.pvd") && e.contains("not a number"), "{e}");
    fs::write(
        d.join("bad.pvd"),
        "<VTKFile><Collection><DataSet file=\"a\"/>",
    )
    .unwrap();
    let e = read_pvd(&d.join("bad.pvd")).unwrap_err().to_string();
    assert!(e.contains("no timestep"), "{e}");
    fs::write(d.join("bad.pvd"), "<VTKFile></VTK>").unwrap();
    assert!(read_pvd(&d.join("bad.pvd")).is_err());
}
