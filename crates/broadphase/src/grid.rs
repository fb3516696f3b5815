//! A uniform cell grid over a (partly) periodic [`Domain`], shared by every cell method.
//!
//! Along a periodic axis the grid covers one period and cell indices wrap. Along a bounded axis
//! the grid covers `[lo, hi)` of the domain and positions outside are *clamped* into the edge
//! cells, so an edge cell extends to infinity on its outer side. Clamping is monotone and never
//! increases an index difference, so "partners lie in the neighbouring cells" stays true for
//! spheres that have left the box (e.g. a blob released above it, or exited particles).
//!
//! Cells are never smaller than the requested minimum size (times 1 + 1e-9, so round-off in
//! `floor((x - lo) / h)` cannot put two spheres closer than `h` two cells apart).
//!
//! With fewer than `2 reach + 1` cells along a periodic axis the neighbour stencil would visit a
//! cell twice; [`Grid::for_each_neighbour`] visits every distinct cell exactly once instead, so no
//! pair is reported twice. Minimum-image uniqueness itself is checked by the searches
//! ([`crate::BroadphaseError::PeriodicBoxTooSmall`]).

use tamis_core::{DVec3, Domain};

use crate::BroadphaseError;

/// Largest number of cells a grid may have by default (2^27 ≈ 1.3e8, i.e. 512 MiB per `u32` array).
pub const DEFAULT_MAX_CELLS: u128 = 1 << 27;

/// Relative margin added to the minimum cell size against round-off.
const CELL_MARGIN: f64 = 1e-9;

/// A uniform grid of cells over a domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    lo: DVec3,
    cell: DVec3,
    inv_cell: DVec3,
    n: [u32; 3],
    periodic: [bool; 3],
}

/// Indices of the cells along one axis within a stencil, with periodic wrap.
#[derive(Debug, Clone, Copy)]
struct Span {
    start: i64,
    count: u32,
    n: i64,
}

impl Span {
    #[inline]
    fn get(&self, t: u32) -> u32 {
        let mut v = self.start + t as i64;
        if v < 0 {
            v += self.n;
        } else if v >= self.n {
            v -= self.n;
        }
        v as u32
    }
}

impl Grid {
    /// A grid whose cells are at least `min_cell` metres wide along every axis.
    ///
    /// # Errors
    /// [`BroadphaseError`] if `min_cell` is not finite and positive, if a periodic axis is
    /// shorter than one cell, or if more than [`DEFAULT_MAX_CELLS`] cells would be needed.
    pub fn new(domain: &Domain, min_cell: f64) -> Result<Self, BroadphaseError> {
        Self::with_limit(domain, min_cell, DEFAULT_MAX_CELLS)
    }

    /// As [`Grid::new`] with an explicit cell-count limit.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn with_limit(
        domain: &Domain,
        min_cell: f64,
        max_cells: u128,
    ) -> Result<Self, BroadphaseError> {
        tamis_core::check_positive("minimum cell size (m)", min_cell)?;
        let len = domain.lengths();
        let periodic = domain.periodic();
        let h = min_cell * (1.0 + CELL_MARGIN);
        let mut n = [1u32; 3];
        let mut total: u128 = 1;
        for a in 0..3 {
            let k = (len[a] / h).floor();
            if k < 1.0 {
                if periodic[a] {
                    return Err(BroadphaseError::BoxSmallerThanCell {
                        axis: a,
                        length: len[a],
                        cell: min_cell,
                    });
                }
                n[a] = 1;
            } else {
                let k = k.min(f64::from(u32::MAX / 2));
                n[a] = k as u32;
            }
            total *= u128::from(n[a]);
        }
        if total > max_cells {
            return Err(BroadphaseError::TooManyCells {
                cells: total,
                limit: max_cells,
            });
        }
        let cell = DVec3::new(
            len.x / f64::from(n[0]),
            len.y / f64::from(n[1]),
            len.z / f64::from(n[2]),
        );
        Ok(Self {
            lo: domain.lo(),
            cell,
            inv_cell: DVec3::ONE / cell,
            n,
            periodic,
        })
    }

    /// A grid with cells at least `min_cell` wide, enlarged as needed so that it has at most
    /// `max_cells` cells.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn fitting(
        domain: &Domain,
        min_cell: f64,
        max_cells: u128,
    ) -> Result<Self, BroadphaseError> {
        let mut h = min_cell;
        loop {
            match Self::with_limit(domain, h, max_cells) {
                Err(BroadphaseError::TooManyCells { .. }) => h *= 1.25,
                other => return other,
            }
        }
    }

    /// Number of cells along each axis.
    pub fn dims(&self) -> [u32; 3] {
        self.n
    }

    /// Total number of cells.
    pub fn len(&self) -> usize {
        self.n[0] as usize * self.n[1] as usize * self.n[2] as usize
    }

    /// Whether the grid has no cells (never true: every grid has at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cell edge lengths, m (each at least the requested minimum).
    pub fn cell_size(&self) -> DVec3 {
        self.cell
    }

    /// Lower corner of the grid, m.
    pub fn lo(&self) -> DVec3 {
        self.lo
    }

    /// Which axes wrap.
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// Integer cell coordinates of a point: wrapped along periodic axes, clamped along bounded ones.
    #[inline]
    pub fn coords(&self, p: DVec3) -> [u32; 3] {
        let mut c = [0u32; 3];
        for a in 0..3 {
            let f = ((p[a] - self.lo[a]) * self.inv_cell[a]).floor();
            let n = self.n[a];
            c[a] = if self.periodic[a] {
                (f as i64).rem_euclid(i64::from(n)) as u32
            } else if f <= 0.0 {
                0
            } else if f >= f64::from(n - 1) {
                n - 1
            } else {
                f as u32
            };
        }
        c
    }

    /// Linear index of cell coordinates (`x` fastest).
    #[inline]
    pub fn index(&self, c: [u32; 3]) -> u32 {
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    /// Cell coordinates of a linear index.
    #[inline]
    pub fn unindex(&self, i: u32) -> [u32; 3] {
        let x = i % self.n[0];
        let r = i / self.n[0];
        [x, r % self.n[1], r / self.n[1]]
    }

    /// Linear index of the cell containing `p`.
    #[inline]
    pub fn cell_of(&self, p: DVec3) -> u32 {
        self.index(self.coords(p))
    }

    /// The nominal box of a cell, `(lo, hi)`, m. Edge cells along bounded axes extend to ±∞ on
    /// their outer side (they also hold clamped positions).
    pub fn cell_box(&self, c: [u32; 3]) -> (DVec3, DVec3) {
        let mut lo = DVec3::ZERO;
        let mut hi = DVec3::ZERO;
        for a in 0..3 {
            lo[a] = self.lo[a] + f64::from(c[a]) * self.cell[a];
            hi[a] = self.lo[a] + f64::from(c[a] + 1) * self.cell[a];
            if !self.periodic[a] {
                if c[a] == 0 {
                    lo[a] = f64::NEG_INFINITY;
                }
                if c[a] == self.n[a] - 1 {
                    hi[a] = f64::INFINITY;
                }
            }
        }
        (lo, hi)
    }

    #[inline]
    fn span(&self, a: usize, c: u32, reach: u32) -> Span {
        let n = self.n[a];
        if self.periodic[a] {
            if u64::from(reach) * 2 + 1 >= u64::from(n) {
                Span {
                    start: 0,
                    count: n,
                    n: i64::from(n),
                }
            } else {
                Span {
                    start: i64::from(c) - i64::from(reach),
                    count: 2 * reach + 1,
                    n: i64::from(n),
                }
            }
        } else {
            let lo = c.saturating_sub(reach);
            let hi = c.saturating_add(reach).min(n - 1);
            Span {
                start: i64::from(lo),
                count: hi - lo + 1,
                n: i64::from(n),
            }
        }
    }

    /// Calls `f` with the linear index of every distinct cell within `reach` cells of `c` along
    /// each axis (the cell itself included; `reach = 1` gives the 26 neighbours), wrapping along
    /// periodic axes and clipping along bounded ones.
    #[inline]
    pub fn for_each_neighbour(&self, c: [u32; 3], reach: u32, mut f: impl FnMut(u32)) {
        let sx = self.span(0, c[0], reach);
        let sy = self.span(1, c[1], reach);
        let sz = self.span(2, c[2], reach);
        let nx = self.n[0];
        let ny = self.n[1];
        for tz in 0..sz.count {
            let z = sz.get(tz);
            for ty in 0..sy.count {
                let row = (z * ny + sy.get(ty)) * nx;
                for tx in 0..sx.count {
                    f(row + sx.get(tx));
                }
            }
        }
    }

    /// The cell across a face of cell `c`: `axis` 0..3, `positive` for the upper face.
    /// Wraps along periodic axes; `None` across the outer face of a bounded axis.
    pub fn across(&self, c: [u32; 3], axis: usize, positive: bool) -> Option<[u32; 3]> {
        let n = self.n[axis];
        let mut d = c;
        if positive {
            if c[axis] + 1 < n {
                d[axis] += 1;
            } else if self.periodic[axis] {
                d[axis] = 0;
            } else {
                return None;
            }
        } else if c[axis] > 0 {
            d[axis] -= 1;
        } else if self.periodic[axis] {
            d[axis] = n - 1;
        } else {
            return None;
        }
        Some(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_wrap_and_clamp() {
        let d = Domain::laterally_periodic(1.0, 1.0, 1.0).unwrap();
        let g = Grid::new(&d, 0.25).unwrap();
        assert_eq!(g.dims(), [3, 3, 3]);
        assert_eq!(g.coords(DVec3::new(-0.01, 1.01, 5.0)), [2, 0, 2]);
        assert_eq!(g.coords(DVec3::new(0.5, 0.5, -3.0)), [1, 1, 0]);
        let c = g.unindex(g.index([2, 1, 0]));
        assert_eq!(c, [2, 1, 0]);
    }

    #[test]
    fn small_periodic_stencil_visits_each_cell_once() {
        let d = Domain::new(DVec3::ZERO, DVec3::new(1.0, 2.0, 1.0), [true, true, false]).unwrap();
        let g = Grid::new(&d, 0.5).unwrap();
        assert_eq!(g.dims(), [1, 3, 1]);
        let mut seen = Vec::new();
        g.for_each_neighbour([0, 1, 0], 1, |c| seen.push(c));
        seen.sort_unstable();
        assert_eq!(seen, vec![0, 1, 2]);
        let mut seen = Vec::new();
        g.for_each_neighbour([0, 0, 0], 5, |c| seen.push(c));
        assert_eq!(seen.len(), 3);
    }

    #[test]
    fn rejects_box_smaller_than_cell() {
        let d = Domain::laterally_periodic(0.1, 1.0, 1.0).unwrap();
        let e = Grid::new(&d, 0.2).unwrap_err();
        assert!(e.to_string().contains("axis 0 = 0.1"), "{e}");
        assert!(Grid::new(&d, 0.0).is_err());
        assert!(Grid::new(&d, f64::NAN).is_err());
        // A bounded axis shorter than a cell is fine: one cell.
        let d = Domain::new(DVec3::ZERO, DVec3::new(1.0, 1.0, 0.1), [true, true, false]).unwrap();
        assert_eq!(Grid::new(&d, 0.2).unwrap().dims()[2], 1);
    }

    #[test]
    fn too_many_cells_is_an_error_and_fitting_enlarges() {
        let d = Domain::laterally_periodic(1.0, 1.0, 1.0).unwrap();
        assert!(matches!(
            Grid::with_limit(&d, 0.01, 1000),
            Err(BroadphaseError::TooManyCells { .. })
        ));
        let g = Grid::fitting(&d, 0.01, 1000).unwrap();
        assert!(g.len() <= 1000 && g.cell_size().x >= 0.01);
    }
}
