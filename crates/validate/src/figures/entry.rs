//! Chapter 4: the entry transient — ⟨z⟩(t) and V(t) (Figs 4.2, 4.3), the first-passage time t_init (Figs 4.4–4.10).

use crate::registry::FigureSpec;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[];
