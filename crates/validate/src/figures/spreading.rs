//! Chapter 4: the cloud's spreading — altitude and lateral pdfs (Figs 4.24–4.26), ⟨ΔR²⟩ and ⟨Δz²⟩ (4.27, 4.28), D_⊥, D_∥ and D*_∥ (4.29–4.36), JSTAT Figs 11, 12.

use crate::registry::FigureSpec;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[];
