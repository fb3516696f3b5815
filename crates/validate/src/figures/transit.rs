//! Chapter 4: transit times and velocities, ⟨t⟩ and V against N_p, D/d, e_pg, e_pp (Figs 4.11–4.23) and JSTAT Figs 9, 10, 13.

use crate::registry::FigureSpec;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[];
