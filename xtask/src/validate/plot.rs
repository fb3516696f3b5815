//! The report's SVG plots: `tamis_cli::svg`, the workspace's one plotting implementation, with
//! its typed error turned into the `String` every figure of the report returns.

use std::path::Path;

pub use tamis_cli::svg::{Axes, Series};

/// [`tamis_cli::svg::xy`] with the error as text.
pub fn xy(path: &Path, axes: &Axes, series: &[Series]) -> Result<(), String> {
    tamis_cli::svg::xy(path, axes, series).map_err(|e| e.to_string())
}
