//! The blob of small particles released above the bed (Lominé 2007 §3.4.3 and Fig 3.7).
//!
//! Built with the same Powell method at the dilated diameter `d* = d + ε`, then every diameter
//! is reset to `d`: no two particles touch at t = 0 (each pair keeps a gap ≥ ε), as the
//! event-driven method requires. The choices for the points the thesis leaves open (see
//! docs/thesis.md, "Blob ε", "Bed top" and "Two blobs: l_sep"):
//!
//! - **Cube shape**: a monodisperse Powell packing is grown in a laterally periodic box a little
//!   wider than the cube side `a = (N π d*³ / (6 φ))^{1/3}` (φ ≈ 0.59) and the `N` particles
//!   nearest (in the max-norm) to the point `(box centre, a/2)` are kept. This cuts a cube out
//!   of the packing for any `N ≥ 1` instead of wrapping a periodic packing (whose opposite
//!   faces would interlock).
//! - **Placement**: horizontally, the bounding box of the centres is centred on
//!   [`BlobParams::centre_xy`]; vertically, the lowest particle's bottom `z - d/2` is at
//!   [`BlobParams::bottom_z`]. For the thesis set-up use [`bottom_above_bed`]: one mean bed
//!   diameter above the **bed top, defined as `max(z + R)` over the bed**.
//! - **Two blobs** ([`blob_pair`], chapter 5): side by side along x, symmetric about
//!   `first.centre_xy`, with `l_sep` the **face-to-face gap** between the particles' extents
//!   (max `x + d/2` of the left blob to min `x - d/2` of the right). Face-to-face because the
//!   thesis' values (0.2 D to 1 D) are smaller than the blobs themselves, so centre-to-centre
//!   distances that small would make the blobs overlap.

use std::ops::Bound::{Excluded, Included};

use glam::DVec3;
use serde::{Deserialize, Serialize};
use tamis_core::{
    Material, MaterialId, Particles, check_count, check_finite, check_interval, check_non_negative,
    check_positive,
};

use crate::powell::{ESTIMATED_PACKING_FRACTION, MIN_LATERAL_DIAMETERS};
use crate::{PackingError, PackingReport, PowellParams, generate};

/// Parameters of a blob. Lengths in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlobParams {
    /// Number of particles (≥ 1).
    pub count: usize,
    /// Particle diameter `d`, m.
    pub diameter: f64,
    /// Dilation `ε` used while packing (`d* = d + ε`), m; `0 < ε ≤ d`. The thesis only says
    /// "very small"; `d / 100` is the default ([`BlobParams::new`]; see docs/thesis.md,
    /// "Blob ε").
    pub epsilon: f64,
    /// Horizontal position of the blob centre `(x, y)`, m.
    pub centre_xy: (f64, f64),
    /// Height of the lowest particle's bottom, m.
    pub bottom_z: f64,
    /// Seed of the packing.
    pub seed: u64,
}

impl BlobParams {
    /// `count` particles of diameter `diameter` with `ε = d/100`, centred on `centre_xy`,
    /// bottom at `bottom_z`, seed 0.
    pub fn new(count: usize, diameter: f64, centre_xy: (f64, f64), bottom_z: f64) -> Self {
        Self {
            count,
            diameter,
            epsilon: 0.01 * diameter,
            centre_xy,
            bottom_z,
            seed: 0,
        }
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`PackingError`] naming the first bad parameter.
    pub fn validate(&self) -> Result<(), PackingError> {
        check_count("blob count", self.count, 1, crate::powell::MAX_COUNT)?;
        check_positive("blob diameter (m)", self.diameter)?;
        check_interval(
            "blob epsilon (m, <= the diameter)",
            self.epsilon,
            Excluded(0.0),
            Included(self.diameter),
        )?;
        check_finite("blob centre_xy.0 (m)", self.centre_xy.0)?;
        check_finite("blob centre_xy.1 (m)", self.centre_xy.1)?;
        check_finite("blob bottom_z (m)", self.bottom_z)?;
        Ok(())
    }
}

/// The blob's bottom height for the thesis set-up: a gap of one mean bed diameter above the
/// bed top `max(z + R)`, m.
pub fn bottom_above_bed(bed_top: f64, bed_mean_diameter: f64) -> f64 {
    bed_top + bed_mean_diameter
}

/// A blob of identical particles, not touching each other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Blob {
    /// Centres, m (not wrapped: the blob lives in open space).
    pub centers: Vec<DVec3>,
    /// Particle diameter `d`, m.
    pub diameter: f64,
    /// Diameter used while packing, `d + ε`, m.
    pub packed_diameter: f64,
    /// Report of the Powell packing the blob was cut from.
    pub source: PackingReport,
}

impl Blob {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.centers.len()
    }

    /// Whether the blob is empty.
    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Axis-aligned extent of the particles (centres ± d/2): `(lo, hi)`, m.
    pub fn extent(&self) -> (DVec3, DVec3) {
        let r = DVec3::splat(0.5 * self.diameter);
        let lo = self
            .centers
            .iter()
            .copied()
            .fold(DVec3::INFINITY, DVec3::min);
        let hi = self
            .centers
            .iter()
            .copied()
            .fold(DVec3::NEG_INFINITY, DVec3::max);
        (lo - r, hi + r)
    }

    /// Moves every particle by `by`, m.
    pub fn translate(&mut self, by: DVec3) {
        for c in &mut self.centers {
            *c += by;
        }
    }

    /// Mobile particles at rest (the thesis' initial condition), ids `first_id..`, mass from
    /// the material's density; `rotation` decides whether angular velocity is stored.
    pub fn to_particles(
        &self,
        material_id: MaterialId,
        material: &Material,
        first_id: u32,
        rotation: bool,
    ) -> Particles {
        let r = 0.5 * self.diameter;
        let m = material.sphere_mass(r);
        let mut p = Particles::new(rotation);
        for (k, c) in self.centers.iter().enumerate() {
            p.push(first_id + k as u32, *c, DVec3::ZERO, r, m, material_id);
        }
        p
    }
}

/// Builds a cube-shaped blob (see the module docs).
///
/// # Errors
/// [`PackingError`] for invalid parameters.
pub fn blob(params: &BlobParams) -> Result<Blob, PackingError> {
    params.validate()?;
    let n = params.count;
    let ds = params.diameter + params.epsilon;
    let side = (n as f64 * std::f64::consts::PI / 6.0 / ESTIMATED_PACKING_FRACTION).cbrt() * ds;
    let lateral = (side + 2.0 * ds).max((MIN_LATERAL_DIAMETERS + 0.5) * ds);
    // Enough particles to fill the box up to the cube's top plus a margin for the surface.
    let source_count = ((lateral * lateral * (side + 3.0 * ds) * ESTIMATED_PACKING_FRACTION)
        / (std::f64::consts::PI / 6.0 * ds.powi(3)))
    .ceil() as usize;
    let source_count = source_count.max(n + n / 4 + 8);
    let mut pp = PowellParams::new(source_count, ds, (lateral, lateral));
    pp.dispersion = 0.0;
    pp.seed = params.seed;
    let packing = generate(&pp)?;
    let centre = DVec3::new(0.5 * lateral, 0.5 * lateral, 0.5 * side);
    let mut order: Vec<(f64, usize)> = packing
        .centers
        .iter()
        .enumerate()
        .map(|(i, c)| ((*c - centre).abs().max_element(), i))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut centers: Vec<DVec3> = order
        .iter()
        .take(n)
        .map(|&(_, i)| packing.centers[i])
        .collect();
    centers.sort_by(|a, b| a.z.total_cmp(&b.z).then(a.y.total_cmp(&b.y)));
    let mut b = Blob {
        centers,
        diameter: params.diameter,
        packed_diameter: ds,
        source: packing.report,
    };
    let (lo, hi) = b.extent();
    let target = DVec3::new(
        params.centre_xy.0,
        params.centre_xy.1,
        params.bottom_z - lo.z,
    );
    let mid = 0.5 * (lo + hi);
    b.translate(DVec3::new(target.x - mid.x, target.y - mid.y, target.z));
    Ok(b)
}

/// Two blobs side by side along x (chapter 5): `first` on the −x side, `second` on the +x
/// side, symmetric about `first.centre_xy`, with a face-to-face gap `l_sep` (m) between them.
/// Each keeps its own `bottom_z`; `second.centre_xy` is ignored.
///
/// # Errors
/// [`PackingError`] for invalid parameters or a negative or non-finite `l_sep`.
pub fn blob_pair(
    first: &BlobParams,
    second: &BlobParams,
    l_sep: f64,
) -> Result<(Blob, Blob), PackingError> {
    check_non_negative("l_sep (m, face-to-face gap)", l_sep)?;
    let mut a = blob(first)?;
    let mut b = blob(second)?;
    let (cx, cy) = first.centre_xy;
    let (alo, ahi) = a.extent();
    let (blo, bhi) = b.extent();
    a.translate(DVec3::new(
        cx - 0.5 * l_sep - ahi.x,
        cy - 0.5 * (alo.y + ahi.y),
        0.0,
    ));
    b.translate(DVec3::new(
        cx + 0.5 * l_sep - blo.x,
        cy - 0.5 * (blo.y + bhi.y),
        0.0,
    ));
    Ok((a, b))
}
