//! Chapter 5: two species — distributions, per-species V_stat and D (Figs 5.2–5.6), the Rose index M(t) and M_∞ (5.7–5.11), Table 5.1.

use crate::registry::FigureSpec;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[];
