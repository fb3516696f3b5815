//! The percolation benchmark scene shared by the benches: a bed of 5,760 large spheres and a
//! blob of small ones, compact (a cube lattice straddling the bed top, as when the released blob
//! lands) or dispersed (uniform through the bed's pore space).
//!
//! The bed is a jittered FCC lattice dilated by 6 % (packing fraction ≈ 0.62, close to the
//! Powell beds' 0.60, Lominé 2007 §3.3) rather than a Powell packing, so that the benches do not
//! depend on the packing crate; the neighbour-search cost depends on density and size ratio, not
//! on the exact bed structure.
#![allow(dead_code)]

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use tamis_broadphase::{BedIndex, SearchConfig};
use tamis_core::{DVec3, Domain};

/// Small-sphere diameter, m.
pub const D_SMALL: f64 = 1e-3;

/// Blob layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blob {
    /// Cube lattice (spacing 1.05 d) whose bottom is 2 D below the bed top.
    Compact,
    /// Uniform random through the bed, not overlapping bed spheres.
    Dispersed,
}

impl Blob {
    pub fn label(self) -> &'static str {
        match self {
            Blob::Compact => "compact",
            Blob::Dispersed => "dispersed",
        }
    }
}

/// A benchmark scene.
pub struct Scene {
    pub ratio: f64,
    pub blob: Blob,
    pub domain: Domain,
    pub bed_pos: Vec<DVec3>,
    pub bed_r: Vec<f64>,
    pub pos: Vec<DVec3>,
    pub r: Vec<f64>,
    /// Per-step displacement of each mobile (random direction, magnitude up to 5e-4 d).
    pub step: Vec<DVec3>,
    pub cfg: SearchConfig,
}

/// Builds the scene for size ratio `ratio` = D/d, `n` mobiles and a blob layout.
pub fn scene(ratio: f64, n: usize, blob: Blob, seed: u64) -> Scene {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let big = ratio * D_SMALL;
    let a = 2f64.sqrt() * big * 1.06;
    let (nx, nz) = (12, 10);
    let basis = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.5, 0.0, 0.5),
        DVec3::new(0.0, 0.5, 0.5),
    ];
    let mut bed_pos = Vec::new();
    for k in 0..nz {
        for j in 0..nx {
            for i in 0..nx {
                for b in basis {
                    let jit = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    ) * 0.015
                        * big;
                    let p = (DVec3::new(i as f64, j as f64, k as f64) + b) * a
                        + DVec3::new(0.25 * a, 0.25 * a, 0.5 * big)
                        + jit;
                    bed_pos.push(p);
                }
            }
        }
    }
    let bed_r: Vec<f64> = bed_pos
        .iter()
        .map(|_| 0.5 * big * (1.0 - 0.02 * rng.random::<f64>()))
        .collect();
    let top = bed_pos
        .iter()
        .zip(&bed_r)
        .map(|(p, r)| p.z + r)
        .fold(0.0, f64::max);
    let lat = nx as f64 * a;
    let side = (n as f64).cbrt().ceil() * 1.05 * D_SMALL;
    let domain = Domain::laterally_periodic(lat, lat, top + side + 2.0 * big).unwrap();
    let r_small = 0.5 * D_SMALL;
    let index = BedIndex::new(&domain, &bed_pos, &bed_r, r_small, big).unwrap();
    let free = |p: DVec3| {
        let q = domain.wrap(p);
        index
            .near_wrapped(q)
            .iter()
            .all(|e| (q - e.center).length() >= e.radius + r_small)
    };
    let mut pos = Vec::with_capacity(n);
    match blob {
        Blob::Compact => {
            let m = (n as f64).cbrt().ceil() as usize;
            let origin = DVec3::new(
                0.5 * lat - 0.5 * side,
                0.5 * lat - 0.5 * side,
                top - 2.0 * big,
            );
            'fill: for k in 0.. {
                for j in 0..m {
                    for i in 0..m {
                        let p = origin
                            + DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5)
                                * 1.05
                                * D_SMALL;
                        if free(p) {
                            pos.push(p);
                            if pos.len() == n {
                                break 'fill;
                            }
                        }
                    }
                }
            }
        }
        Blob::Dispersed => {
            while pos.len() < n {
                let p = DVec3::new(
                    rng.random_range(0.0..lat),
                    rng.random_range(0.0..lat),
                    rng.random_range(r_small..top),
                );
                if free(p) {
                    pos.push(p);
                }
            }
        }
    }
    let step = (0..n)
        .map(|_| {
            let dir = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize_or(DVec3::Z);
            dir * rng.random_range(0.0..5e-4) * D_SMALL
        })
        .collect();
    Scene {
        ratio,
        blob,
        domain,
        bed_pos,
        bed_r,
        pos,
        r: vec![r_small; n],
        step,
        cfg: SearchConfig::new(0.1 * D_SMALL, r_small),
    }
}
