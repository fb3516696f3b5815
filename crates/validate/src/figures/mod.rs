//! The registry's entries, one module per family of figures.

pub mod engines;
pub mod entry;
pub mod mixing;
pub mod packing;
pub mod spreading;
pub mod transit;

use crate::registry::FigureSpec;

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
