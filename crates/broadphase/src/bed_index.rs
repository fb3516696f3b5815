//! A static index of the fixed bed: for every cell of a grid, the bed spheres — with the
//! periodic image that matters — that a mobile sphere of radius up to `reach` (plus nothing
//! else) centred anywhere in that cell can touch.
//!
//! Built once (the bed never moves, so its lists never change); a query is one cell
//! lookup and a short contiguous slice, with no minimum-image arithmetic: each [`BedEntry`]
//! carries the image centre already shifted into the frame of the box.
//!
//! **When to use it:** always, for mobile–fixed pairs — it is what makes the default
//! [`crate::CellVerlet`] fast, and the event-driven engine can ask it for a cell's bed partners
//! (build it on the engine's own grid with [`BedIndex::on_grid`] so cells coincide).

use tamis_core::{DVec3, Domain};

use crate::search::check_spheres;
use crate::{BroadphaseError, Grid};

/// One bed sphere as seen from a cell: its image centre, radius and index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BedEntry {
    /// Centre of the relevant periodic image, m, in the frame where the query point is wrapped
    /// into the box (for an unwrapped point `p`, add `p - domain.wrap(p)`).
    pub center: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Index of the bed sphere.
    pub index: u32,
}

/// Per-cell lists of reachable bed spheres, in compressed-row form.
#[derive(Debug, Clone)]
pub struct BedIndex {
    domain: Domain,
    grid: Grid,
    start: Vec<u32>,
    entries: Vec<BedEntry>,
    bed_pos: Vec<DVec3>,
    reach: f64,
}

impl BedIndex {
    /// An index on a new grid with cells at least `min_cell` wide (enlarged to stay under
    /// 2^23 cells), for mobiles of radius up to `reach` (m; add any skin to it).
    ///
    /// # Errors
    /// [`BroadphaseError`] for bad spheres, a non-positive `reach` or `min_cell`, or a periodic
    /// box shorter than twice `R_bed + reach`.
    pub fn new(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        reach: f64,
        min_cell: f64,
    ) -> Result<Self, BroadphaseError> {
        let grid = Grid::fitting(domain, min_cell, 1 << 23)?;
        Self::on_grid(grid, domain, bed_pos, bed_radius, reach)
    }

    /// An index on a given grid (e.g. the event-driven engine's mobile grid).
    ///
    /// # Errors
    /// As [`BedIndex::new`].
    pub fn on_grid(
        grid: Grid,
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        reach: f64,
    ) -> Result<Self, BroadphaseError> {
        check_spheres("bed sphere", bed_pos, bed_radius, f64::INFINITY)?;
        tamis_core::check_positive("bed index reach (m)", reach)?;
        let rmax = bed_radius.iter().copied().fold(0.0, f64::max);
        let len = domain.lengths();
        let periodic = domain.periodic();
        for a in 0..3 {
            if periodic[a] && !bed_pos.is_empty() && len[a] < 2.0 * (rmax + reach) {
                return Err(BroadphaseError::PeriodicBoxTooSmall {
                    axis: a,
                    length: len[a],
                    range: rmax + reach,
                });
            }
        }
        let bed_pos: Vec<DVec3> = bed_pos.iter().map(|&p| domain.wrap(p)).collect();
        // Round-off margin: a point filed in a cell may lie an ulp outside its nominal box.
        let scale = domain.lo().abs().max_element() + len.max_element();
        let margin = 1e-9 * (scale + grid.cell_size().max_element());
        let mut counts = vec![0u32; grid.len() + 1];
        for_each_touch(
            &grid,
            domain,
            &bed_pos,
            bed_radius,
            reach + margin,
            |cell, _| {
                counts[cell as usize] += 1;
            },
        );
        let mut start = Vec::with_capacity(counts.len());
        let mut acc = 0u32;
        for &c in &counts {
            start.push(acc);
            acc += c;
        }
        let mut fill = start.clone();
        let mut entries = vec![
            BedEntry {
                center: DVec3::ZERO,
                radius: 0.0,
                index: 0,
            };
            acc as usize
        ];
        for_each_touch(
            &grid,
            domain,
            &bed_pos,
            bed_radius,
            reach + margin,
            |cell, e| {
                let f = &mut fill[cell as usize];
                entries[*f as usize] = e;
                *f += 1;
            },
        );
        Ok(Self {
            domain: *domain,
            grid,
            start,
            entries,
            bed_pos,
            reach,
        })
    }

    /// The grid the lists are keyed on.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Largest mobile radius (plus skin) the lists are complete for, m.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// Bed spheres reachable from anywhere in `cell` (a linear index of [`BedIndex::grid`];
    /// panics if out of range).
    #[inline]
    pub fn cell(&self, cell: u32) -> &[BedEntry] {
        let c = cell as usize;
        &self.entries[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Bed spheres reachable from `p` (which must already be wrapped into the box along periodic
    /// axes, e.g. by `Domain::wrap`).
    #[inline]
    pub fn near_wrapped(&self, p: DVec3) -> &[BedEntry] {
        self.cell(self.grid.cell_of(p))
    }

    /// Bed spheres reachable from `p` (any position; wrapped internally). Entry centres are in
    /// the wrapped frame, see [`BedEntry::center`].
    #[inline]
    pub fn near(&self, p: DVec3) -> &[BedEntry] {
        self.near_wrapped(self.domain.wrap(p))
    }

    /// Periodic-image offset of an entry relative to the bed sphere's stored (wrapped) centre, m.
    pub fn offset(&self, e: &BedEntry) -> DVec3 {
        e.center - self.bed_pos[e.index as usize]
    }

    /// Mean list length per cell (for diagnostics).
    pub fn mean_list_len(&self) -> f64 {
        self.entries.len() as f64 / self.grid.len() as f64
    }
}

/// Calls `f(cell, entry)` for every cell a bed sphere image can reach within `R + reach`.
fn for_each_touch(
    grid: &Grid,
    domain: &Domain,
    bed_pos: &[DVec3],
    bed_radius: &[f64],
    reach: f64,
    mut f: impl FnMut(u32, BedEntry),
) {
    let len = domain.lengths();
    let lo = domain.lo();
    let hi = domain.hi();
    let periodic = domain.periodic();
    let dims = grid.dims();
    let h = grid.cell_size();
    for (k, (&c, &r)) in bed_pos.iter().zip(bed_radius).enumerate() {
        let rho = r + reach;
        let shifts = |a: usize| -> &'static [i32] { if !periodic[a] { &[0] } else { &[-1, 0, 1] } };
        for &sx in shifts(0) {
            for &sy in shifts(1) {
                for &sz in shifts(2) {
                    let q = c + DVec3::new(
                        f64::from(sx) * len.x,
                        f64::from(sy) * len.y,
                        f64::from(sz) * len.z,
                    );
                    let mut range = [(0u32, 0u32); 3];
                    let mut hit = true;
                    for a in 0..3 {
                        if periodic[a] && (q[a] + rho < lo[a] || q[a] - rho > hi[a]) {
                            hit = false;
                            break;
                        }
                        let n = i64::from(dims[a]);
                        let i0 = ((q[a] - rho - lo[a]) / h[a]).floor() as i64;
                        let i1 = ((q[a] + rho - lo[a]) / h[a]).floor() as i64;
                        range[a] = (i0.clamp(0, n - 1) as u32, i1.clamp(0, n - 1) as u32);
                    }
                    if !hit {
                        continue;
                    }
                    for z in range[2].0..=range[2].1 {
                        for y in range[1].0..=range[1].1 {
                            for x in range[0].0..=range[0].1 {
                                let (blo, bhi) = grid.cell_box([x, y, z]);
                                let d = (blo - q).max(DVec3::ZERO).max(q - bhi);
                                if d.length_squared() <= rho * rho {
                                    f(
                                        grid.index([x, y, z]),
                                        BedEntry {
                                            center: q,
                                            radius: r,
                                            index: k as u32,
                                        },
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Every bed sphere within R + r of a point appears in that point's list, with the
        /// image whose centre is at the minimum-image distance.
        #[test]
        fn lists_are_complete(
            bed in prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, -0.1..1.1f64, 0.05..0.15f64), 1..30),
            pts in prop::collection::vec((-0.5..1.5f64, -0.5..1.5f64, -0.3..1.3f64), 1..30),
            r in 0.005..0.03f64,
            cell in 0.005..0.2f64,
        ) {
            let d = Domain::laterally_periodic(1.0, 0.9, 1.0).unwrap();
            let pos: Vec<_> = bed.iter().map(|b| DVec3::new(b.0, b.1 * 0.9, b.2)).collect();
            let rad: Vec<_> = bed.iter().map(|b| b.3).collect();
            let idx = BedIndex::new(&d, &pos, &rad, r, cell).unwrap();
            // Random points, and points just inside the contact shell of each bed sphere.
            let mut probes: Vec<DVec3> = pts.iter().map(|&(x, y, z)| DVec3::new(x, y, z)).collect();
            for (k, &(x, y, z)) in pts.iter().enumerate() {
                let dir = DVec3::new(x - 0.5, y - 0.5, z - 0.5).normalize_or(DVec3::X);
                let b = k % pos.len();
                probes.push(pos[b] + dir * (rad[b] + r * (1.0 - 1e-9)));
            }
            for &p in &probes {
                let list = idx.near(p);
                let pw = d.wrap(p);
                for k in 0..pos.len() {
                    let dist = d.delta(p, pos[k]).length();
                    let found = list.iter().find(|e| e.index as usize == k && (pw - e.center).length() < rad[k] + r + 1e-12);
                    if dist < rad[k] + r {
                        prop_assert!(found.is_some(), "sphere {k} at {dist} missing");
                        let e = found.unwrap();
                        prop_assert!(((pw - e.center).length() - dist).abs() < 1e-12);
                        let off = idx.offset(e);
                        prop_assert!((off / DVec3::new(1.0, 0.9, 1.0) - (off / DVec3::new(1.0, 0.9, 1.0)).round()).abs().max_element() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn rejects_small_periodic_box_and_bad_reach() {
        let d = Domain::laterally_periodic(0.3, 1.0, 1.0).unwrap();
        let e = BedIndex::new(&d, &[DVec3::splat(0.1)], &[0.1], 0.06, 0.1).unwrap_err();
        assert!(e.to_string().contains("axis 0 = 0.3"), "{e}");
        let d = Domain::laterally_periodic(1.0, 1.0, 1.0).unwrap();
        assert!(BedIndex::new(&d, &[DVec3::splat(0.1)], &[0.1], 0.0, 0.1).is_err());
        assert!(BedIndex::new(&d, &[DVec3::splat(f64::NAN)], &[0.1], 0.1, 0.1).is_err());
    }
}
