//! Chapter 3: the packing (Fig 3.2).

use crate::registry::FigureSpec;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[];
