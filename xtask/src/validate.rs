//! `cargo xtask validate [--quick | --full] [--only fig3_2,fig4_14] [--seed S] [--list]`:
//! reproduces the thesis figures (Lominé 2007, chapters 3–5) from tamis' own engines
//! and analysis, and writes `docs/validation/README.md` (tables, the thesis expectation next to
//! the measured trend) and one SVG per figure.
//!
//! `--quick` (the default) runs every figure at reduced sizes and seeds (CI-sized, minutes);
//! `--full` uses thesis-sized parameters. Both are complete reports. `--only` is a partial run:
//! it writes its report and SVGs under `target/xtask/partial/docs/validation/` ([`crate::out`])
//! and leaves the committed `docs/validation/README.md` alone. Nothing is hard-coded: every verdict is computed from
//! the runs of this invocation, and a trend that disagrees with the thesis is reported as such.
//!
//! Layout: [`scene`] describes the shared percolation scene as a `tamis::scene::Scene` and
//! runs it on either engine through the facade, [`trend`] turns a series into a verdict,
//! [`plot`] draws SVGs, [`report`] writes the README; one module per figure family ([`packing`], [`collapse`], [`percolation`], [`dispersion`],
//! [`soft`], [`mixing`]).

mod collapse;
mod dispersion;
mod mixing;
mod packing;
mod percolation;
mod plot;
mod report;
mod scene;
mod soft;
mod trend;

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;

use report::Figure;

#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask validate",
    about = "Reproduce the thesis figures into docs/validation/",
    after_help = "A run with --only is partial: it writes its README.md and SVGs to \
                  target/xtask/partial/docs/validation/ and leaves the committed report in \
                  docs/validation/ as it is."
)]
struct Args {
    /// Reduced sizes and seeds (default).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// Thesis-sized parameters (long).
    #[arg(long)]
    full: bool,
    /// Comma-separated figure ids (default: all; see --list). Partial run: writes to
    /// target/xtask/partial/docs/validation/.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Base seed of every packing and blob.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads for independent runs (results do not depend on it).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Print the figure ids and exit.
    #[arg(long)]
    list: bool,
}

impl Args {
    /// A run of some figures only, whose report must not replace the complete one.
    fn is_partial(&self) -> bool {
        !self.only.is_empty()
    }
}

/// The folder of the report and its SVGs: `docs/validation`, or its partial mirror.
fn out_dir(root: &Path, a: &Args) -> PathBuf {
    crate::out::report_path(root, "docs/validation", a.is_partial())
}

/// Run size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// Reduced N, heights and seeds.
    Quick,
    /// Thesis-sized.
    Full,
}

/// What every figure receives: the size, the seed, where to write, and the shared run cache
/// (figures that need the same scene, e.g. ⟨t⟩ and V_stat against D/d, share its runs).
pub struct Ctx {
    /// Run size.
    pub size: Size,
    /// Base seed.
    pub seed: u64,
    /// Output directory (`docs/validation`).
    pub out: PathBuf,
    /// Runs of the percolation scene already done.
    pub runs: scene::RunCache,
}

impl Ctx {
    /// `quick` or `full` depending on the size.
    pub fn pick<T>(&self, quick: T, full: T) -> T {
        match self.size {
            Size::Quick => quick,
            Size::Full => full,
        }
    }

    /// Seeds of the repeated runs of each point.
    pub fn seeds(&self) -> Vec<u64> {
        let k = self.pick(2, 4);
        (0..k).map(|i| self.seed + i).collect()
    }
}

/// One figure of the registry.
struct Entry {
    id: &'static str,
    run: fn(&mut Ctx) -> Result<Figure, String>,
}

/// Every figure, in report order.
const FIGURES: &[Entry] = &[
    Entry {
        id: "fig3_2",
        run: packing::fig3_2,
    },
    Entry {
        id: "geometry",
        run: packing::geometry,
    },
    Entry {
        id: "collapse",
        run: collapse::collapse,
    },
    Entry {
        id: "fig4_12",
        run: percolation::fig4_12,
    },
    Entry {
        id: "fig4_14",
        run: percolation::fig4_14,
    },
    Entry {
        id: "fig4_16",
        run: percolation::fig4_16,
    },
    Entry {
        id: "fig4_18",
        run: percolation::fig4_18,
    },
    Entry {
        id: "fig4_22",
        run: percolation::fig4_22,
    },
    Entry {
        id: "fig4_27",
        run: dispersion::fig4_27,
    },
    Entry {
        id: "fig4_13",
        run: soft::fig4_13,
    },
    Entry {
        id: "fig4_15",
        run: soft::fig4_15,
    },
    Entry {
        id: "fig4_21",
        run: soft::fig4_21,
    },
    Entry {
        id: "fig5_9",
        run: mixing::fig5_9,
    },
    Entry {
        id: "fig5_10",
        run: mixing::fig5_10,
    },
];

/// Figures not reproduced yet, with the reason (listed in the report).
const PENDING: &[(&str, &str)] = &[];

/// Runs the command.
pub fn run(args: &[String]) -> Result<(), String> {
    let a: Args = crate::out::parse_or_exit("cargo xtask validate", args);
    if a.list {
        for f in FIGURES {
            println!("{}", f.id);
        }
        return Ok(());
    }
    for id in &a.only {
        if !FIGURES.iter().any(|f| f.id == id) {
            let ids: Vec<&str> = FIGURES.iter().map(|f| f.id).collect();
            return Err(format!("unknown figure id {id:?}; ids: {}", ids.join(", ")));
        }
    }
    if a.threads == 0 {
        return Err("--threads = 0: need at least one worker thread".into());
    }
    let size = if a.full { Size::Full } else { Size::Quick };
    let root = crate::out::workspace_root();
    let out = out_dir(&root, &a);
    if a.is_partial() {
        crate::out::announce_partial("validate --only", &out);
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("create {}: {e}", out.display()))?;
    let mut ctx = Ctx {
        size,
        seed: a.seed,
        out: out.clone(),
        runs: scene::RunCache::new(a.threads),
    };
    let t0 = Instant::now();
    let mut figures = Vec::new();
    for f in FIGURES
        .iter()
        .filter(|f| a.only.is_empty() || a.only.iter().any(|o| o == f.id))
    {
        eprintln!("validate: {} ...", f.id);
        let t = Instant::now();
        let mut fig = (f.run)(&mut ctx).map_err(|e| format!("{}: {e}", f.id))?;
        fig.wall_s = t.elapsed().as_secs_f64();
        eprintln!("validate: {} done in {:.1} s", f.id, fig.wall_s);
        figures.push(fig);
    }
    let mut command = String::from("cargo xtask validate");
    for s in args {
        command.push(' ');
        command.push_str(s);
    }
    let header = report::Header {
        command,
        size,
        seed: a.seed,
        commit: crate::sysinfo::git_commit_in(&root),
        wall_s: t0.elapsed().as_secs_f64(),
        threads: a.threads,
    };
    let readme = out.join("README.md");
    report::write(&readme, &header, &figures, PENDING)?;
    println!("wrote {}", readme.display());
    for f in &figures {
        for p in &f.plots {
            println!("wrote {}", out.join(p).display());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> Args {
        Args::try_parse_from(std::iter::once("validate").chain(a.iter().copied()))
            .expect("valid arguments")
    }

    #[test]
    fn only_writes_beside_the_committed_report_never_over_it() {
        let root = Path::new("ws");
        let committed = root.join("docs/validation");
        assert_eq!(out_dir(root, &args(&[])), committed);
        assert_eq!(out_dir(root, &args(&["--full"])), committed);
        let partial = out_dir(root, &args(&["--only", "fig3_2"]));
        assert_ne!(partial, committed);
        assert!(
            !partial.starts_with(root.join("docs")),
            "{}",
            partial.display()
        );
    }
}
