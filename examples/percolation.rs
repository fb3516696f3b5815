//! The main job: the thesis's percolation experiment, run to completion.
//!
//! ```text
//! cargo run --release --example percolation -- [--particles N] [--ratio D/d] [--epg e]
//!     [--epp e] [--height H/D] [--seed S] [--engine soft|event] [--threads T]
//!     [--scene scene.toml] [--print-scene] [--data FILE.data --steps S]
//! ```
//!
//! Without flags it runs `Scene::thesis_default()` (1,000 steel particles, D/d = 10,
//! H/D = 14). The engine is the scene's (`engine = "soft"` unless the scene file or `--engine`
//! says otherwise; `--steps` applies to the soft engine only). Progress goes to stderr; the
//! last line of stdout is one JSON object with the summary (`released`, `exited`, `trapped`,
//! `mean_transit_time_s`, `stationary_velocity_m_s`, `d_perp_m2_s`, `d_par_m2_s`, `steps`,
//! `wall_s`, `ns_per_particle_step`, …).

use std::process::ExitCode;

use tamis::scene::{BedSpec, EngineKind, Scene};

fn usage() -> &'static str {
    "usage: percolation [--particles N] [--ratio D/d] [--epg e] [--epp e] [--height H/D] [--seed S] [--engine soft|event] [--threads T] [--scene FILE.toml] [--print-scene] [--data FILE.data (peer scene)] [--steps S]"
}

struct Args {
    scene: Scene,
    print: bool,
    steps: Option<u64>,
}

fn parse_args() -> Result<Args, String> {
    let mut scene = Scene::thesis_default();
    let mut steps = None;
    let mut engine = None;
    let mut print = false;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    let value = |i: &mut usize, name: &str| -> Result<String, String> {
        *i += 1;
        args.get(*i)
            .cloned()
            .ok_or_else(|| format!("{name} needs a value; {}", usage()))
    };
    let num = |s: String, name: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .map_err(|_| format!("{name} = {s:?} is not a number"))
    };
    while i < args.len() {
        let a = args[i].clone();
        match a.as_str() {
            "--scene" => {
                let path = value(&mut i, &a)?;
                let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
                scene = Scene::from_toml(&text).map_err(|e| e.to_string())?;
            }
            "--particles" => {
                let v = value(&mut i, &a)?;
                scene.blobs[0].count = v
                    .parse::<i64>()
                    .map_err(|_| format!("--particles = {v:?} is not an integer"))?;
            }
            "--ratio" => {
                let r = num(value(&mut i, &a)?, &a)?;
                if r.is_nan() || r <= 0.0 {
                    return Err(format!("--ratio = {r} must be > 0"));
                }
                if let BedSpec::Powell { diameter, .. } = scene.bed {
                    for b in &mut scene.blobs {
                        b.diameter = diameter / r;
                    }
                }
            }
            "--epg" => scene.contact.e_pg = num(value(&mut i, &a)?, &a)?,
            "--epp" => scene.contact.e_pp = num(value(&mut i, &a)?, &a)?,
            "--height" => {
                let h = num(value(&mut i, &a)?, &a)?;
                if let BedSpec::Powell { height_over_d, .. } = &mut scene.bed {
                    *height_over_d = h;
                }
            }
            "--seed" => {
                let v = value(&mut i, &a)?;
                let s = v
                    .parse::<u64>()
                    .map_err(|_| format!("--seed = {v:?} is not an integer"))?;
                scene.reseed(s);
            }
            "--threads" => {
                let v = value(&mut i, &a)?;
                scene.threads = v
                    .parse()
                    .map_err(|_| format!("--threads = {v:?} is not an integer"))?;
            }
            "--engine" => {
                engine = Some(EngineKind::from_key(&value(&mut i, &a)?).map_err(|e| e.to_string())?)
            }
            "--data" => {
                let path = value(&mut i, &a)?;
                let threads = scene.threads;
                scene = tamis::percolation::peer_scene(&path);
                scene.threads = threads;
            }
            "--steps" => {
                let v = value(&mut i, &a)?;
                steps = Some(
                    v.parse()
                        .map_err(|_| format!("--steps = {v:?} is not an integer"))?,
                );
            }
            "--print-scene" => print = true,
            "-h" | "--help" => return Err(usage().into()),
            other => return Err(format!("unknown flag {other:?}; {}", usage())),
        }
        i += 1;
    }
    // After the loop, so that a later --scene or --data does not undo it.
    if let Some(e) = engine {
        scene.engine = e;
    }
    if steps.is_some() && scene.engine != EngineKind::Soft {
        return Err("--steps applies to the soft engine only".into());
    }
    Ok(Args {
        scene,
        print,
        steps,
    })
}

fn main() -> ExitCode {
    let Args {
        scene,
        print,
        steps,
    } = match parse_args() {
        Ok(x) => x,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    if print {
        match scene.to_toml() {
            Ok(t) => println!("{t}"),
            Err(e) => eprintln!("{e}"),
        }
        return ExitCode::SUCCESS;
    }
    let t0 = std::time::Instant::now();
    let built = match scene.build() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("scene: {e}");
            return ExitCode::from(2);
        }
    };
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "scene: {} bed spheres (D = {:.4} m, top {:.4} m), {} particles (d = {:.5} m), dt = {:.3e} s (t_c = {:.3e} s), built in {:.2} s",
        built.system.bed.len(),
        built.bed_diameter,
        built.bed_top,
        built.system.particles.len(),
        built.particle_diameter,
        built.config.dt,
        built.t_c,
        t0.elapsed().as_secs_f64()
    );
    let summary = match steps {
        Some(n) => tamis::percolation::run_soft_steps(&built, n)
            .map(|(_, s)| s)
            .map_err(|e| e.to_string()),
        None => tamis::percolation::run_progress(&built, true)
            .map(|(_, s)| s)
            .map_err(|e| e.to_string()),
    };
    let summary = match summary {
        Ok(s) => s,
        Err(e) => {
            eprintln!("run: {e}");
            return ExitCode::FAILURE;
        }
    };
    for n in &summary.notes {
        eprintln!("note: {n}");
    }
    match serde_json::to_string(&summary) {
        Ok(j) => println!("{j}"),
        Err(e) => {
            eprintln!("summary: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
