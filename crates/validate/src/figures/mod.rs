//! The registry's entries, one module per family of figures.

pub mod engines;
pub mod entry;
pub mod mixing;
pub mod packing;
pub mod spreading;
pub mod transit;

use crate::registry::FigureSpec;

/// Every numerical figure and table of the thesis (chapters 3–5 and the JSTAT paper of Annex A,
/// as `shared/validation/plan.md` lists them), which the registry must cover. Figures 3.1,
/// 3.3–3.19, 4.1, 5.1 and JSTAT 8 are drawings or snapshots; chapter 2 and JSTAT Figs 1–7 are
/// experimental data.
pub const THESIS_FIGURES: &[&str] = &[
    "3.2", "4.2", "4.3", "4.4", "4.5", "4.6", "4.7", "4.8", "4.9", "4.10", "4.11", "4.12", "4.13",
    "4.14", "4.15", "4.16", "4.17", "4.18", "4.19", "4.20", "4.21", "4.22", "4.23", "4.24", "4.25",
    "4.26", "4.27", "4.28", "4.29", "4.30", "4.31", "4.32", "4.33", "4.34", "4.35", "4.36", "5.2",
    "5.3", "5.4", "5.5", "5.6", "5.7", "5.8", "5.9", "5.10", "5.11", "T5.1", "J9", "J10", "J11",
    "J12", "J13",
];

/// Every registered figure, in the thesis's order (chapter 3, 4, 5, then Annex A).
pub fn all() -> Vec<&'static FigureSpec> {
    let mut v: Vec<&'static FigureSpec> = [
        packing::FIGURES,
        transit::FIGURES,
        entry::FIGURES,
        spreading::FIGURES,
        mixing::FIGURES,
        engines::FIGURES,
    ]
    .iter()
    .flat_map(|f| f.iter())
    .collect();
    v.sort_by_key(|f| order(f.id));
    v
}

/// Sort key of a figure id: chapter, then number; "T" tables after their chapter's figures,
/// "J" (Annex A) after the chapters, "X" (tamis's own cross-checks: engines, controls) last.
fn order(id: &str) -> (u32, u32, u32) {
    let (kind, rest) = match id.as_bytes().first() {
        Some(b'X') => (3, &id[1..]),
        Some(b'J') => (2, &id[1..]),
        Some(b'T') => (1, &id[1..]),
        _ => (0, id),
    };
    let mut it = rest.split('.').map(|s| s.parse::<u32>().unwrap_or(0));
    let (a, b) = (it.next().unwrap_or(0), it.next().unwrap_or(0));
    match kind {
        2 => (100, a, b),
        3 => (200, a, b),
        _ => (a, kind, b),
    }
}
