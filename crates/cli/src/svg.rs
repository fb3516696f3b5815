//! SVG figures (plotters' SVG backend), shared by `tamis plot` and `cargo xtask validate`:
//! x–y series with optional error bars ([`xy`]) and a heat map of counts on a square grid
//! ([`heat_map`]). This is the one plotting implementation of the workspace.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use thiserror::Error;

/// Why a figure could not be drawn.
#[derive(Debug, Error)]
pub enum SvgError {
    /// Nothing drawable: every point has a non-finite coordinate (or a non-positive y on a
    /// log axis), or the grid is empty.
    #[error("plot {}: no finite points to draw", path.display())]
    NoData {
        /// The SVG that was to be written.
        path: PathBuf,
    },
    /// The backend failed (I/O while writing the SVG, or a degenerate range).
    #[error("plot {}: {detail}", path.display())]
    Draw {
        /// The SVG being written.
        path: PathBuf,
        /// The backend's message.
        detail: String,
    },
}

/// One series: points `(x, y, standard error of y)`.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64, f64)>,
    /// Draw markers and error bars (else a thin line only: a closed form or a fit).
    pub markers: bool,
}

impl Series {
    /// Markers with error bars, joined by a line.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: true,
        }
    }

    /// A curve without markers (a closed form or a fit).
    pub fn curve(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points: points.into_iter().map(|(x, y)| (x, y, 0.0)).collect(),
            markers: false,
        }
    }

    /// The outline of a histogram without markers: bin `k` spans `edges[k]..edges[k + 1]` at
    /// height `heights[k]`; the outline starts and ends at 0. Extra edges or heights are
    /// ignored (a histogram has one more edge than bins).
    pub fn steps(label: impl Into<String>, edges: &[f64], heights: &[f64]) -> Self {
        let mut p = Vec::with_capacity(2 * heights.len() + 2);
        for (k, (&h, w)) in heights.iter().zip(edges.windows(2)).enumerate() {
            if k == 0 {
                p.push((w[0], 0.0));
            }
            p.push((w[0], h));
            p.push((w[1], h));
        }
        if let Some(&(x, _)) = p.last() {
            p.push((x, 0.0));
        }
        Self::curve(label, p)
    }
}

/// Axes and title.
#[derive(Debug, Clone)]
pub struct Axes {
    /// Title.
    pub title: String,
    /// x label.
    pub x: String,
    /// y label.
    pub y: String,
    /// Logarithmic y axis.
    pub log_y: bool,
}

impl Axes {
    /// Linear axes.
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x: x.into(),
            y: y.into(),
            log_y: false,
        }
    }
}

/// The series colours, in order (cycled beyond the last): distinguishable on white and in
/// grey-scale print, for every figure of the workspace.
pub const COLORS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(80, 80, 80),
    RGBColor(227, 119, 194),
];

/// Draws `series` into an SVG at `path` (900 × 600 px): axes padded 6 % around the finite
/// points and their error bars, one colour per series, a legend of the labels.
///
/// # Errors
/// [`SvgError::NoData`] when no point is finite, [`SvgError::Draw`] when the backend fails.
pub fn xy(path: &Path, axes: &Axes, series: &[Series]) -> Result<(), SvgError> {
    let err = |e: &dyn std::fmt::Display| SvgError::Draw {
        path: path.to_path_buf(),
        detail: e.to_string(),
    };
    let pts = || series.iter().flat_map(|s| s.points.iter());
    let finite: Vec<(f64, f64, f64)> = pts()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!axes.log_y || p.1 > 0.0))
        .collect();
    if finite.is_empty() {
        return Err(SvgError::NoData {
            path: path.to_path_buf(),
        });
    }
    let (x0, x1) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.0), a.1.max(p.0))
        });
    let (y0, y1) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.1 - p.2), a.1.max(p.1 + p.2))
        });
    let pad = |lo: f64, hi: f64| {
        let w = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
        (lo - 0.06 * w, hi + 0.06 * w)
    };
    let (x0, x1) = pad(x0, x1);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut b = ChartBuilder::on(&root);
    b.caption(&axes.title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(72);
    if axes.log_y {
        let lo = finite.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = finite.iter().map(|p| p.1).fold(0.0f64, f64::max);
        let mut chart = b
            .build_cartesian_2d(x0..x1, (lo / 2.0..hi * 2.0).log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&axes.x)
            .y_desc(&axes.y)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| err(&e))?;
        draw(&mut chart, series, true).map_err(|e| err(&e))?;
    } else {
        let (y0, y1) = pad(y0, y1);
        let mut chart = b.build_cartesian_2d(x0..x1, y0..y1).map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&axes.x)
            .y_desc(&axes.y)
            .draw()
            .map_err(|e| err(&e))?;
        draw(&mut chart, series, false).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

type Chart<'a, Y> =
    ChartContext<'a, SVGBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>;

fn draw<Y>(chart: &mut Chart<'_, Y>, series: &[Series], log_y: bool) -> Result<(), String>
where
    Y: Ranged<ValueType = f64>,
{
    let e = |e: &dyn std::fmt::Display| e.to_string();
    for (k, s) in series.iter().enumerate() {
        let c = COLORS[k % COLORS.len()];
        let p: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0))
            .map(|p| (p.0, p.1))
            .collect();
        let style = c.stroke_width(if s.markers { 2 } else { 1 });
        let anno = chart
            .draw_series(LineSeries::new(p.clone(), style))
            .map_err(|x| e(&x))?;
        anno.label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        if !s.markers {
            continue;
        }
        chart
            .draw_series(p.iter().map(|&q| Circle::new(q, 3, c.filled())))
            .map_err(|x| e(&x))?;
        let bars = s
            .points
            .iter()
            .filter(|p| p.2 > 0.0 && p.0.is_finite() && p.1.is_finite())
            .filter(|p| !log_y || p.1 - p.2 > 0.0)
            .map(|&(x, y, se)| PathElement::new(vec![(x, y - se), (x, y + se)], c));
        chart.draw_series(bars).map_err(|x| e(&x))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|x| e(&x))?;
    Ok(())
}

/// Counts on a square grid of cells, row-major `[iy][ix]`, cell `(ix, iy)` spanning
/// `x0 + ix·cell ..` and `y0 + iy·cell ..` (the receptacle of `tamis_core::Receptacle`).
#[derive(Debug, Clone)]
pub struct Grid<'a> {
    /// Counts, `[iy][ix]`.
    pub counts: &'a [Vec<u32>],
    /// Lower-left corner of cell (0, 0), in plot units.
    pub origin: (f64, f64),
    /// Cell side, in plot units (> 0).
    pub cell: f64,
}

/// The heat map's colour of a count: white at 0 to dark blue at `max` (linear).
fn shade(count: u32, max: u32) -> RGBColor {
    let f = if max == 0 {
        0.0
    } else {
        f64::from(count) / f64::from(max)
    };
    let mix = |lo: f64, hi: f64| (lo + (hi - lo) * f).round() as u8;
    RGBColor(mix(255.0, 8.0), mix(255.0, 48.0), mix(255.0, 107.0))
}

/// Draws `grid` as a heat map into an SVG at `path` (760 × 680 px), with a colour bar from 0
/// to the largest count.
///
/// # Errors
/// [`SvgError::NoData`] for an empty grid or a non-positive or non-finite cell or origin,
/// [`SvgError::Draw`] when the backend fails.
pub fn heat_map(path: &Path, axes: &Axes, grid: &Grid<'_>) -> Result<(), SvgError> {
    let err = |e: &dyn std::fmt::Display| SvgError::Draw {
        path: path.to_path_buf(),
        detail: e.to_string(),
    };
    let ny = grid.counts.len();
    let nx = grid.counts.iter().map(Vec::len).max().unwrap_or(0);
    let (ox, oy) = grid.origin;
    if nx == 0 || !(grid.cell > 0.0 && grid.cell.is_finite() && ox.is_finite() && oy.is_finite()) {
        return Err(SvgError::NoData {
            path: path.to_path_buf(),
        });
    }
    let max = grid.counts.iter().flatten().copied().max().unwrap_or(0);
    let root = SVGBackend::new(path, (760, 680)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(660);
    let (x1, y1) = (ox + nx as f64 * grid.cell, oy + ny as f64 * grid.cell);
    let mut chart = ChartBuilder::on(&main)
        .caption(&axes.title, ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(ox..x1, oy..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&axes.x)
        .y_desc(&axes.y)
        .draw()
        .map_err(|e| err(&e))?;
    let cells = grid.counts.iter().enumerate().flat_map(|(iy, row)| {
        row.iter().enumerate().map(move |(ix, &c)| {
            let (x, y) = (ox + ix as f64 * grid.cell, oy + iy as f64 * grid.cell);
            Rectangle::new(
                [(x, y), (x + grid.cell, y + grid.cell)],
                shade(c, max).filled(),
            )
        })
    });
    chart.draw_series(cells).map_err(|e| err(&e))?;
    // The colour bar: 0 at the bottom, the largest count at the top.
    let top = f64::from(max.max(1));
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(48)
        .margin_bottom(58)
        .margin_right(8)
        .y_label_area_size(44)
        .build_cartesian_2d(0.0..1.0, 0.0..top)
        .map_err(|e| err(&e))?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("exits per cell")
        .draw()
        .map_err(|e| err(&e))?;
    let steps = 64;
    let bands = (0..steps).map(|k| {
        let (lo, hi) = (
            top * k as f64 / steps as f64,
            top * (k + 1) as f64 / steps as f64,
        );
        let c = shade((0.5 * (lo + hi)).round() as u32, max.max(1));
        Rectangle::new([(0.0, lo), (1.0, hi)], c.filled())
    });
    scale.draw_series(bands).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_histogram_outline_rises_from_and_returns_to_zero() {
        let s = Series::steps("h", &[0.0, 1.0, 3.0], &[2.0, 0.5]);
        let expect = [
            (0.0, 0.0),
            (0.0, 2.0),
            (1.0, 2.0),
            (1.0, 0.5),
            (3.0, 0.5),
            (3.0, 0.0),
        ];
        let got: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1)).collect();
        assert_eq!(got, expect);
        assert!(!s.markers);
        assert!(Series::steps("empty", &[], &[]).points.is_empty());
    }

    #[test]
    fn nothing_to_draw_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.svg");
        let axes = Axes::new("t", "x", "y");
        let e = xy(&path, &axes, &[Series::curve("nan", vec![(f64::NAN, 1.0)])]).unwrap_err();
        assert!(matches!(e, SvgError::NoData { .. }) && e.to_string().contains("x.svg"));
        let grid = Grid {
            counts: &[],
            origin: (0.0, 0.0),
            cell: 1.0,
        };
        assert!(matches!(
            heat_map(&path, &axes, &grid),
            Err(SvgError::NoData { .. })
        ));
        let counts = vec![vec![0, 3], vec![1, 2]];
        let grid = Grid {
            counts: &counts,
            origin: (0.0, 0.0),
            cell: 1.0,
        };
        heat_map(&path, &axes, &grid).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        // The largest count gets the darkest shade, an empty cell stays white.
        assert!(
            svg.contains("#08306B") || svg.contains("#08306b"),
            "no dark cell"
        );
        assert_eq!(shade(0, 3), RGBColor(255, 255, 255));
    }
}
