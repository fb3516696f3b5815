//! Soft and hard spheres on the same scenes (⟨t⟩, V_stat, D_⊥, D_∥ below N_p ≈ 175), the TC pair rules on a three-grain pocket, and the control run bounding the quick mode's softened MD.

use crate::registry::FigureSpec;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[];
