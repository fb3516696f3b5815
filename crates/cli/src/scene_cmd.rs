//! `tamis scene default|check|show`, and the one way every command reads a scene: a file (or
//! the thesis default) with `--set` overrides, refused with the file, line and column of the
//! mistake.

use std::path::Path;

use tamis::scene::{BuiltScene, Scene, SceneFile};

use crate::CliError;

/// Reads `path` (none = the thesis default scene) and applies `set` (`key=value` strings, in
/// order after the file).
///
/// # Errors
/// [`CliError::Io`] if the file cannot be read; [`CliError::Scene`] naming the file, line,
/// column and key of the first mistake.
pub fn load(path: Option<&Path>, set: &[String]) -> Result<SceneFile, CliError> {
    let (text, origin) = match path {
        Some(p) => (
            std::fs::read_to_string(p).map_err(|e| CliError::io(p, e))?,
            p.display().to_string(),
        ),
        None => (String::new(), "default scene".to_string()),
    };
    SceneFile::parse(&text, &origin, set).map_err(|e| CliError::Scene(e.to_string()))
}

/// Builds a loaded scene (the bed, the blobs, every runtime choice checked), its errors at
/// the line and column of the key they concern.
///
/// # Errors
/// [`CliError::Scene`].
pub fn build(file: &SceneFile) -> Result<BuiltScene, CliError> {
    file.build().map_err(|e| CliError::Scene(e.to_string()))
}

/// `tamis scene default`: the default scene with every key, commented.
///
/// # Errors
/// [`CliError::Io`] if `out` cannot be written.
pub fn default(out: Option<&Path>) -> Result<(), CliError> {
    let text = Scene::default_toml();
    match out {
        Some(p) => std::fs::write(p, text).map_err(|e| CliError::io(p, e)),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// `tamis scene check`: builds the scene (not the run) and prints the resolved values, the
/// cost estimates and the warnings.
///
/// # Errors
/// As [`load`]; [`CliError::Scene`] if the scene does not build.
pub fn check(path: Option<&Path>, set: &[String]) -> Result<(), CliError> {
    let report = load(path, set)?
        .check()
        .map_err(|e| CliError::Scene(e.to_string()))?;
    print!("{report}");
    Ok(())
}

/// `tamis scene show`: the scene with every key resolved.
///
/// # Errors
/// As [`load`].
pub fn show(path: Option<&Path>, set: &[String]) -> Result<(), CliError> {
    let l = load(path, set)?;
    let text = l
        .scene
        .to_toml_resolved()
        .map_err(|e| CliError::Scene(e.to_string()))?;
    print!("{text}");
    Ok(())
}
