//! Where xtask commands write, and the rule that protects committed reports: a *complete* run
//! writes its report where it is committed (`docs/…`); a *partial* run (`validate --only`,
//! `accuracy --quick`, `peers` on a reduced sweep, `peers --physics --only`) writes the same
//! file names under [`PARTIAL_DIR`] instead (git-ignored, inside `/target`), and says so, so
//! that it never replaces a complete report with a reduced one.

use std::path::{Path, PathBuf};

/// Folder of partial reports, relative to the workspace root; it mirrors the committed
/// layout (`target/xtask/partial/docs/validation/README.md`, …) so relative links still work.
pub const PARTIAL_DIR: &str = "target/xtask/partial";

/// The workspace root (the parent of `xtask/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// Where a report committed at `root/committed` goes: there for a complete run, under
/// `root/`[`PARTIAL_DIR`] for a partial one.
pub fn report_path(root: &Path, committed: &str, partial: bool) -> PathBuf {
    if partial {
        root.join(PARTIAL_DIR).join(committed)
    } else {
        root.join(committed)
    }
}

/// The line a partial run prints (stderr) before its outputs.
pub fn announce_partial(what: &str, path: &Path) {
    eprintln!(
        "xtask: {what} is a partial run: writing to {} (the committed report is left as it is)",
        path.display()
    );
}

/// Writes a report to `out` (when given) or to the committed path `committed` under the
/// workspace root ([`report_path`]; a partial run, announced as `what`, under
/// [`PARTIAL_DIR`]), creating its folder, and prints where it went.
pub fn write_report(
    out: Option<PathBuf>,
    committed: &str,
    partial: bool,
    what: &str,
    text: &str,
) -> Result<PathBuf, String> {
    let path = out.unwrap_or_else(|| report_path(&workspace_root(), committed, partial));
    if partial {
        announce_partial(what, &path);
    }
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(path)
}

/// Parses `args` as the command `name`'s clap arguments; `--help` and `--version` print and
/// exit 0, a usage error prints and exits 2 (clap's own `Error::exit`).
pub fn parse_or_exit<T: clap::Parser>(name: &str, args: &[String]) -> T {
    T::try_parse_from(std::iter::once(name.to_string()).chain(args.iter().cloned()))
        .unwrap_or_else(|e| e.exit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_reports_never_land_on_the_committed_path() {
        let root = Path::new("ws");
        let full = report_path(root, "docs/validation/README.md", false);
        let part = report_path(root, "docs/validation/README.md", true);
        assert_eq!(full, root.join("docs/validation/README.md"));
        assert_ne!(part, full);
        assert!(part.starts_with(root.join("target")), "{}", part.display());
        // Same file name: the partial report is the same document, only elsewhere.
        assert_eq!(part.file_name(), full.file_name());
    }
}
