//! The report's SVG plots: a figure's [`tamis_validate::registry::Plot`] drawn with
//! `tamis_cli::svg`, the workspace's one plotting implementation. Failed points are not drawn
//! (the report's tables list them with their reason).

use std::path::Path;

use tamis_cli::svg::{Axes, Series, xy};
use tamis_validate::registry::Plot;

/// The SVG file a plot is drawn into, in the report folder.
pub fn file_name(plot: &Plot) -> String {
    format!("{}.svg", plot.name)
}

/// Draws `plot` into `dir/<plot.name>.svg`; returns the file name.
pub fn draw(dir: &Path, plot: &Plot) -> Result<String, String> {
    let file = file_name(plot);
    let series: Vec<Series> = plot
        .series
        .iter()
        .map(|s| {
            let mut pts: Vec<(f64, f64, f64)> = s
                .points
                .iter()
                .filter_map(|p| p.y.as_ref().ok().map(|e| (p.x, e.value, e.std_error)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::new(s.label.clone(), pts)
        })
        .collect();
    xy(
        &dir.join(&file),
        &Axes::new(
            plot.title.clone(),
            plot.x_label.clone(),
            plot.y_label.clone(),
        ),
        &series,
    )
    .map_err(|e| e.to_string())?;
    Ok(file)
}
