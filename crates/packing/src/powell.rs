//! Powell's sequential deposition (Powell 1980; Lominé 2007 §3.3).
//!
//! Spheres are placed one at a time and never move:
//!
//! 1. **Seed**: three mutually touching spheres on the floor in the lower corner of the box.
//! 2. **First layer** (module `first_layer`): each new sphere touches the floor and two placed
//!    spheres; candidates are taken in random order (Powell's "random uncovered sphere") until
//!    none is left that fits.
//! 3. **Main phase**: each new sphere touches three placed spheres, does not overlap any other
//!    sphere (periodic images included), and its bottom `z - r` lies in the *work zone*, a band
//!    `[z₀, z₀ + w]` with `w` = [`PowellParams::zone_thickness`] mean diameters (thesis: about
//!    1/5). Among admissible sites the lowest is kept, which is what makes the packing dense.
//!
//! How the points Lominé 2007 §3.3 leaves open are resolved (details and measurements in
//! `docs/packing.md`):
//!
//! - *Lowest site*: Powell draws a random "uncovered" sphere, tries partner pairs near it and
//!   keeps the lowest admissible site; after "a certain number" of failures the zone is raised.
//!   We keep every candidate site of the surface in a priority queue keyed by height
//!   (module `sites`) and take the **lowest site of the zone that admits the sphere drawn**,
//!   the limit of unboundedly many retries. An *uncovered* sphere is one that still supports
//!   a queued candidate; the surface is *covered* when no candidate of the zone fits any
//!   probe radius, and then the zone is raised.
//! - *Keys*: candidates are kept for a few *probe radii* spaced geometrically from the smallest
//!   to the largest radius the dispersion allows (the mean radius alone when monodisperse); a
//!   candidate is keyed by the bottom height `z - r` of its site for the smallest probe that
//!   fits, and its site for the radius drawn is recomputed when it is popped. The zone
//!   `[z₀, z₀ + w]` bounds these keys.
//! - *Partners*: every pair of spheres `j, k` whose centres lie within `r_n + r_j + 2 r_p` of
//!   the newly placed sphere `n` and within `r_j + r_k + 2 r_p` of each other (`r_p` the
//!   largest probe) forms a candidate with `n` if its site is free for a probe radius.
//! - *Zone increment*: `w` (one zone thickness) at a time; candidates left below the zone are
//!   dropped, never filled later (the zone has passed them).
//! - *Retries*: a candidate that does not fit the radius drawn but fits another probe is put
//!   back, at most [`MAX_DEFERS`] times; one that fits none is dropped for good. A radius that
//!   fits nothing in the zone while other radii would is set aside until the zone rises. Each
//!   candidate is examined a bounded number of times, so the work is bounded (no endless loop).
//! - *Dispersion*: see [`crate::radius`].
//!
//! Positions are solved in closed form and polished ([`crate::trilateration`]) so contacts are
//! exact to ~1e-15 D; a site overlapping any sphere by more than [`OVERLAP_TOL`]·D is refused.

use std::collections::BinaryHeap;
use std::ops::Bound::{Excluded, Included, Unbounded};

use glam::DVec3;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use tamis_core::{Bed, Domain, MaterialId, check_count, check_interval};

use crate::grid::Grid;
use crate::sites::Candidate;
use crate::trilateration::{floor_site, three_sphere_site, three_sphere_site_unpolished};
use crate::{DiameterSampler, Distribution, PackingError};

/// Overlap tolerated between a new sphere and any placed one, in mean diameters. Contacts are
/// exact to ~1e-15 D, so this only absorbs rounding; the max overlap of a packing is below it.
pub const OVERLAP_TOL: f64 = 1e-10;

/// How many times a candidate that fits a mean sphere but not the radius drawn is put back.
pub const MAX_DEFERS: u8 = 32;

/// Smallest lateral box size, in largest diameters: below it, a sphere could touch two
/// periodic images of the same neighbour and the minimum-image rule would be ambiguous.
pub const MIN_LATERAL_DIAMETERS: f64 = 4.0;

/// Largest sphere count (indices are stored as `u32`).
pub const MAX_COUNT: usize = 100_000_000;

/// Packing fraction used to size boxes before generating (measured bulk value ≈ 0.59).
pub const ESTIMATED_PACKING_FRACTION: f64 = 0.59;

/// Parameters of a Powell packing. Lengths in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowellParams {
    /// Number of spheres wanted (≥ 1).
    pub count: usize,
    /// Mean diameter `D`, m.
    pub mean_diameter: f64,
    /// Relative size dispersion `δ` (see [`crate::radius`]): thesis 0.20, JSTAT 0.05.
    pub dispersion: f64,
    /// Shape of the diameter distribution.
    pub distribution: Distribution,
    /// Lateral periodic box `(lx, ly)`, m; each at least [`MIN_LATERAL_DIAMETERS`] largest
    /// diameters.
    pub lateral_size: (f64, f64),
    /// Optional ceiling, m: deposition stops before a sphere's top `z + r` would exceed it.
    pub max_height: Option<f64>,
    /// Work-zone thickness, in mean diameters (thesis: "about a fifth of a grain").
    pub zone_thickness: f64,
    /// How the site of each main-phase sphere is chosen in the zone.
    #[serde(default)]
    pub selection: Selection,
    /// Seed of the Xoshiro256++ generator; the same seed gives a bit-identical packing.
    pub seed: u64,
}

impl PowellParams {
    /// `count` spheres of mean diameter `mean_diameter` (m) over an `lx × ly` base (m), with
    /// 5 % uniform dispersion (the JSTAT value), zone D/5, no ceiling, seed 0.
    pub fn new(count: usize, mean_diameter: f64, lateral_size: (f64, f64)) -> Self {
        Self {
            count,
            mean_diameter,
            dispersion: 0.05,
            distribution: Distribution::Uniform,
            lateral_size,
            max_height: None,
            zone_thickness: 0.2,
            selection: Selection::LowestInZone,
            seed: 0,
        }
    }

    /// Like [`PowellParams::new`] with a square base sized so the bed comes out about as tall
    /// as it is wide (`L³ φ = N π D³/6` with φ = [`ESTIMATED_PACKING_FRACTION`]), and never
    /// narrower than [`MIN_LATERAL_DIAMETERS`]·1.5 D.
    pub fn cubic(count: usize, mean_diameter: f64) -> Self {
        let side = cubic_side(count, mean_diameter);
        Self::new(count, mean_diameter, (side, side))
    }

    /// A bed filling an `lx × ly` base (m) up to `height` (m): the count is an upper estimate
    /// and [`PowellParams::max_height`] stops the deposition (with [`StopReason::MaxHeight`])
    /// before a sphere would poke above `height`.
    pub fn filling(height: f64, mean_diameter: f64, lateral_size: (f64, f64)) -> Self {
        let volume = lateral_size.0 * lateral_size.1 * height;
        let estimate = volume * 0.7 / (std::f64::consts::PI / 6.0 * mean_diameter.powi(3));
        let count = if estimate.is_finite() && estimate > 0.0 {
            (estimate.ceil() as usize).saturating_add(16).min(MAX_COUNT)
        } else {
            0
        };
        Self {
            max_height: Some(height),
            ..Self::new(count, mean_diameter, lateral_size)
        }
    }

    /// Builder: sets the dispersion and the distribution.
    pub fn with_dispersion(mut self, dispersion: f64, distribution: Distribution) -> Self {
        self.dispersion = dispersion;
        self.distribution = distribution;
        self
    }

    /// Builder: sets the seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Builder: sets the ceiling `max_height`, m.
    pub fn with_max_height(mut self, max_height: f64) -> Self {
        self.max_height = Some(max_height);
        self
    }

    /// The diameter sampler these parameters describe.
    ///
    /// # Errors
    /// As [`DiameterSampler::new`].
    pub fn sampler(&self) -> Result<DiameterSampler, PackingError> {
        DiameterSampler::new(self.mean_diameter, self.dispersion, self.distribution)
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`PackingError`] naming the first bad parameter, its value and the bound.
    pub fn validate(&self) -> Result<(), PackingError> {
        check_count("count", self.count, 1, MAX_COUNT)?;
        let sampler = self.sampler()?;
        let dmax = sampler.max();
        for (what, l) in [
            (
                "lateral_size.0 (lx, m, >= MIN_LATERAL_DIAMETERS largest diameters)",
                self.lateral_size.0,
            ),
            (
                "lateral_size.1 (ly, m, >= MIN_LATERAL_DIAMETERS largest diameters)",
                self.lateral_size.1,
            ),
        ] {
            check_interval(what, l, Included(MIN_LATERAL_DIAMETERS * dmax), Unbounded)?;
        }
        if let Some(h) = self.max_height {
            check_interval(
                "max_height (m, >= the largest diameter)",
                h,
                Included(dmax),
                Unbounded,
            )?;
        }
        check_interval(
            "zone_thickness (mean diameters)",
            self.zone_thickness,
            Excluded(0.0),
            Included(2.0),
        )?;
        if let Selection::RandomSphere { tries } = self.selection {
            check_count("selection tries", tries as usize, 1, usize::MAX)?;
        }
        Ok(())
    }
}

/// How the main phase chooses the site of each new sphere within the work zone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Selection {
    /// The lowest admissible site of the whole zone (priority queue; the default, fast).
    #[default]
    LowestInZone,
    /// Powell's rule read literally (module `random_sphere`): a random sphere not yet found
    /// covered in this zone, and the lowest admissible site among its partner pairs; the zone
    /// is raised after `tries` consecutive failures or when every sphere is covered.
    RandomSphere {
        /// Consecutive failures that raise the zone (Powell's "a certain number").
        tries: u32,
    },
}

/// Folds `x` into `[-l/2, l/2]`; the branches avoid a libm `round` call in the hot loops for
/// the usual case of a separation between two wrapped positions.
#[inline]
fn fold(x: f64, l: f64) -> f64 {
    let h = 0.5 * l;
    if x > h {
        if x <= 3.0 * h {
            x - l
        } else {
            x - l * (x / l).round()
        }
    } else if x < -h {
        if x >= -3.0 * h {
            x + l
        } else {
            x - l * (x / l).round()
        }
    } else {
        x
    }
}

/// Side of the square base that makes `count` spheres of diameter `d` about as tall as wide.
pub(crate) fn cubic_side(count: usize, d: f64) -> f64 {
    let volume = count as f64 * std::f64::consts::PI / 6.0 * d.powi(3);
    (volume / ESTIMATED_PACKING_FRACTION)
        .cbrt()
        .max(1.5 * MIN_LATERAL_DIAMETERS * d)
}

/// Why the deposition stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// All requested spheres were placed.
    Complete,
    /// The next sphere would have poked above `max_height`.
    MaxHeight,
    /// No admissible site was left for the radius drawn (box full, or pathological input).
    NoSite,
}

/// What happened during a deposition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PackingReport {
    /// Spheres requested.
    pub requested: usize,
    /// Spheres placed (`< requested` unless `stop` is `Complete`).
    pub placed: usize,
    /// Spheres resting on the floor (seed + first layer).
    pub first_layer: usize,
    /// Why the deposition stopped.
    pub stop: StopReason,
    /// How many times the work zone was raised (in steps of the zone thickness).
    pub zone_raises: usize,
    /// Final bottom of the work zone, m.
    pub zone_bottom: f64,
    /// Candidate sites examined (popped from the queue).
    pub candidates_examined: u64,
    /// Times a drawn radius fitted no site of the zone (or of the floor) while other radii
    /// would have, and was set aside until the zone rose (used first then).
    pub radii_set_aside: u64,
    /// Top of the packing, `max(z + r)`, m.
    pub top: f64,
}

/// A packing of spheres on the floor `z = 0` of a laterally periodic box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    /// Centres, m, wrapped into `[0, lx) × [0, ly)`.
    pub centers: Vec<DVec3>,
    /// Radii, m.
    pub radii: Vec<f64>,
    /// The box: periodic in x and y, `z` from the floor to the packing's top.
    pub domain: Domain,
    /// How the deposition went.
    pub report: PackingReport,
}

impl Packing {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.centers.len()
    }

    /// Whether no sphere was placed.
    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Top of the packing, `max(z + r)`, m — the "bed top" used for the blob gap (see
    /// docs/thesis.md, "Bed top").
    pub fn top(&self) -> f64 {
        self.report.top
    }

    /// Mean diameter of the placed spheres, m.
    pub fn mean_diameter(&self) -> f64 {
        2.0 * self.radii.iter().sum::<f64>() / self.radii.len().max(1) as f64
    }

    /// The packing as a fixed bed of the given material.
    pub fn to_bed(&self, material: MaterialId) -> Bed {
        Bed {
            pos: self.centers.clone(),
            radius: self.radii.clone(),
            material: vec![material; self.len()],
        }
    }

    /// Consumes the packing into a fixed bed of the given material.
    pub fn into_bed(self, material: MaterialId) -> Bed {
        let n = self.len();
        Bed {
            pos: self.centers,
            radius: self.radii,
            material: vec![material; n],
        }
    }
}

/// Generates a Powell packing.
///
/// Never panics and always terminates: if the target cannot be reached, the spheres placed so
/// far are returned and [`PackingReport::stop`] says why.
///
/// # Errors
/// [`PackingError`] if the parameters are invalid ([`PowellParams::validate`]).
pub fn generate(params: &PowellParams) -> Result<Packing, PackingError> {
    params.validate()?;
    let mut dep = Deposit::new(params)?;
    let stop = dep.run(params.selection);
    dep.finish(stop)
}

/// Why [`Deposit::pop_admissible`] found no site.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Miss {
    /// The deposition is over.
    Stop(StopReason),
    /// Nothing fits the radius drawn, but the zone holds candidates for other radii.
    SetAside,
}

/// Largest number of probe radii.
const MAX_PROBES: usize = 8;

/// Largest ratio between consecutive probe radii (fewer probes are used if [`MAX_PROBES`]
/// would be exceeded).
const PROBE_RATIO: f64 = 1.25;

/// The probe radii of a deposition (see [`Deposit::probes`]): geometrically spaced from the
/// smallest to the largest radius the dispersion allows, at most [`PROBE_RATIO`] apart.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Probes {
    radii: [f64; MAX_PROBES],
    len: usize,
}

impl Probes {
    fn new(s: &DiameterSampler) -> Self {
        let (lo, hi) = (0.5 * s.min(), 0.5 * s.max());
        let mut radii = [0.5 * s.mean(); MAX_PROBES];
        if hi <= lo {
            return Self { radii, len: 1 };
        }
        let ratio = hi / lo;
        let len = ((ratio.ln() / PROBE_RATIO.ln()).ceil() as usize + 1).clamp(2, MAX_PROBES);
        for (k, r) in radii.iter_mut().enumerate().take(len) {
            *r = lo * ratio.powf(k as f64 / (len - 1) as f64);
        }
        radii[len - 1] = hi;
        Self { radii, len }
    }

    /// The probe radii, smallest first, m.
    pub(crate) fn iter(&self) -> std::slice::Iter<'_, f64> {
        self.radii[..self.len].iter()
    }

    /// Number of probe radii.
    pub(crate) fn len(&self) -> usize {
        self.len
    }
}

impl std::ops::Index<usize> for Probes {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.radii[..self.len][i]
    }
}

/// The state of one deposition.
pub(crate) struct Deposit {
    pub lx: f64,
    pub ly: f64,
    pub count: usize,
    pub max_height: Option<f64>,
    pub centers: Vec<DVec3>,
    pub radii: Vec<f64>,
    pub grid: Grid,
    pub rng: Xoshiro256PlusPlus,
    pub sampler: DiameterSampler,
    /// Probe radii, m (from the smallest to the largest possible radius; the mean radius alone
    /// when monodisperse): a candidate is kept while a sphere of one of them fits it, and
    /// keyed by the first (smallest) that does.
    pub probes: Probes,
    /// Largest possible radius, m.
    pub r_max: f64,
    /// Overlap tolerance, m.
    pub tol: f64,
    /// Radius of the next sphere, m.
    pub next_r: f64,
    pub heap: BinaryHeap<Candidate>,
    /// Radii set aside until the zone rises, m.
    pub aside: Vec<f64>,
    /// Radii released by a zone raise, used before new draws, m.
    pub ready: Vec<f64>,
    /// How many times a radius was set aside.
    pub set_asides: u64,
    pub deferred: Vec<Candidate>,
    pub examined: u64,
    pub first_layer: usize,
    pub zone_lo: f64,
    pub zone_w: f64,
    pub zone_raises: usize,
    scratch: Vec<(u32, DVec3, f64)>,
}

impl Deposit {
    pub(crate) fn new(p: &PowellParams) -> Result<Self, PackingError> {
        let sampler = p.sampler()?;
        let d = p.mean_diameter;
        let (lx, ly) = p.lateral_size;
        let dmax = sampler.max();
        let est_height = p.count as f64 * std::f64::consts::PI / 6.0 * d.powi(3)
            / (ESTIMATED_PACKING_FRACTION * lx * ly)
            * 1.2
            + 2.0 * dmax;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(p.seed);
        let next_r = 0.5 * sampler.sample(&mut rng);
        Ok(Self {
            lx,
            ly,
            count: p.count,
            max_height: p.max_height,
            centers: Vec::with_capacity(p.count.min(1 << 20)),
            radii: Vec::with_capacity(p.count.min(1 << 20)),
            grid: Grid::new(lx, ly, dmax, est_height.min(1e6 * dmax)),
            rng,
            sampler,
            probes: Probes::new(&sampler),
            r_max: 0.5 * dmax,
            tol: OVERLAP_TOL * d,
            next_r,
            heap: BinaryHeap::new(),
            aside: Vec::new(),
            ready: Vec::new(),
            set_asides: 0,
            deferred: Vec::new(),
            examined: 0,
            first_layer: 0,
            zone_lo: 0.0,
            zone_w: p.zone_thickness * d,
            zone_raises: 0,
            scratch: Vec::new(),
        })
    }

    /// Lateral minimum image of `a - b`.
    #[inline]
    pub(crate) fn delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        let mut d = a - b;
        d.x = fold(d.x, self.lx);
        d.y = fold(d.y, self.ly);
        d
    }

    #[inline]
    fn wrap(&self, mut p: DVec3) -> DVec3 {
        p.x = p.x.rem_euclid(self.lx);
        if p.x >= self.lx {
            p.x = 0.0;
        }
        p.y = p.y.rem_euclid(self.ly);
        if p.y >= self.ly {
            p.y = 0.0;
        }
        p
    }

    /// Places a sphere (wrapping its centre), returns its index, draws the next radius.
    pub(crate) fn place(&mut self, p: DVec3, r: f64) -> usize {
        let p = self.wrap(p);
        let i = self.centers.len();
        self.centers.push(p);
        self.radii.push(r);
        self.grid.insert(i, p, &self.centers);
        self.draw_next();
        i
    }

    /// Whether a sphere of radius `r` at `p` would cut the floor or overlap a placed sphere.
    #[inline]
    pub(crate) fn overlaps(&self, p: DVec3, r: f64) -> bool {
        if p.z < r - self.tol {
            return true;
        }
        let mut hit = false;
        self.grid.for_each_near(p, r + self.r_max, |j| {
            if !hit {
                let s = r + self.radii[j] - self.tol;
                hit = self.delta(self.centers[j], p).length_squared() < s * s;
            }
        });
        hit
    }

    /// Position of the site `c` for a sphere of radius `r` (unwrapped, near `ids[0]`).
    pub(crate) fn site(&self, c: &Candidate, r: f64) -> Option<DVec3> {
        let [i, j, k] = c.ids.map(|x| x as usize);
        let a = self.centers[i];
        let b = a + self.delta(self.centers[j], a);
        if c.on_floor() {
            let left = c.ids[2] == crate::sites::FLOOR_LEFT;
            floor_site([a, b], [r + self.radii[i], r + self.radii[j]], r, left)
        } else {
            let e = a + self.delta(self.centers[k], a);
            three_sphere_site(
                [a, b, e],
                [r + self.radii[i], r + self.radii[j], r + self.radii[k]],
            )
        }
    }

    /// The site for radius `r` if it exists and is free.
    pub(crate) fn admissible(&self, c: &Candidate, r: f64) -> Option<DVec3> {
        let p = self.site(c, r)?;
        (!self.overlaps(p, r)).then_some(p)
    }

    /// Pops candidates, lowest key first, until one admits the radius drawn.
    ///
    /// With `zoned` (main phase) only candidates whose key lies in the work zone
    /// `[z₀, z₀ + w]` are tried and those below it are dropped. A candidate that does not fit
    /// the radius drawn but fits another probe radius is put back afterwards, at most
    /// [`MAX_DEFERS`] times; one that fits none is dropped for good. When nothing fits:
    /// if some candidates of the zone fit other radii, the radius drawn is set aside
    /// ([`Miss::SetAside`]) until the zone rises; if none do, the zone is covered and is raised
    /// by `w` (main phase) or the layer is over (first layer, [`StopReason::NoSite`]).
    pub(crate) fn pop_admissible(&mut self, zoned: bool) -> Result<DVec3, Miss> {
        let r = self.next_r;
        let found = loop {
            let zone_top = self.zone_lo + self.zone_w;
            let exhausted = match self.heap.peek() {
                None => true,
                Some(c) => zoned && c.key > zone_top,
            };
            if exhausted {
                if !self.deferred.is_empty() {
                    break Err(Miss::SetAside);
                }
                if !zoned || self.heap.is_empty() {
                    break Err(Miss::Stop(StopReason::NoSite));
                }
                self.zone_lo += self.zone_w;
                self.zone_raises += 1;
                self.ready.append(&mut self.aside);
                if self.max_height.is_some_and(|h| self.zone_lo + 2.0 * r > h) {
                    break Err(Miss::Stop(StopReason::MaxHeight));
                }
                continue;
            }
            let Some(c) = self.heap.pop() else {
                continue;
            };
            self.examined += 1;
            if zoned && c.key < self.zone_lo - self.tol {
                continue;
            }
            if let Some(p) = self.admissible(&c, r) {
                break Ok(p);
            }
            if c.defers < MAX_DEFERS
                && self
                    .probes
                    .iter()
                    .any(|&q| q != r && self.admissible(&c, q).is_some())
            {
                self.deferred.push(Candidate {
                    defers: c.defers + 1,
                    ..c
                });
            }
        };
        self.restore_deferred();
        found
    }

    /// Sets the radius drawn aside until the zone rises and draws the next one.
    pub(crate) fn set_aside(&mut self) {
        self.aside.push(self.next_r);
        self.set_asides += 1;
        self.draw_next();
    }

    /// The next radius: one set aside earlier and released by a zone raise, else a new draw.
    fn draw_next(&mut self) {
        self.next_r = match self.ready.pop() {
            Some(r) => r,
            None => 0.5 * self.sampler.sample(&mut self.rng),
        };
    }

    fn restore_deferred(&mut self) {
        for c in self.deferred.drain(..) {
            self.heap.push(c);
        }
    }

    fn run(&mut self, selection: Selection) -> StopReason {
        if let Some(stop) = self.seed_and_first_layer() {
            return stop;
        }
        match selection {
            Selection::LowestInZone => self.main_phase(),
            Selection::RandomSphere { tries } => {
                self.ready.append(&mut self.aside);
                self.main_phase_random_sphere(tries)
            }
        }
    }

    /// Queues every three-sphere candidate whose newest support is sphere `n` (its partners
    /// have smaller indices); every placed sphere near `n` counts for the overlap test.
    pub(crate) fn push_triples(&mut self, n: usize) {
        let cn = self.centers[n];
        let rn = self.radii[n];
        let probes = self.probes;
        let two_top = 2.0 * probes[probes.len() - 1];
        let mut near = std::mem::take(&mut self.scratch);
        near.clear();
        self.grid.for_each_near(cn, rn + self.r_max + two_top, |j| {
            if j != n {
                let d = self.delta(self.centers[j], cn);
                let rj = self.radii[j];
                let reach = rn + rj + two_top;
                if d.length_squared() < reach * reach {
                    near.push((j as u32, cn + d, rj));
                }
            }
        });
        let mut last_blocker = 0;
        for a in 0..near.len() {
            let (j, pj, rj) = near[a];
            if j as usize > n {
                continue;
            }
            for &(k, pk, rk) in &near[a + 1..] {
                if k as usize > n {
                    continue;
                }
                let reach = rj + rk + two_top;
                if pj.distance_squared(pk) >= reach * reach {
                    continue;
                }
                for &r in probes.iter() {
                    let Some(p) =
                        three_sphere_site_unpolished([cn, pj, pk], [r + rn, r + rj, r + rk])
                    else {
                        continue;
                    };
                    let key = p.z - r;
                    if key < -self.tol || key < self.zone_lo - self.tol {
                        continue;
                    }
                    let blocks = |&(m, pm, rm): &(u32, DVec3, f64)| {
                        let s = r + rm - self.tol;
                        m != j && m != k && p.distance_squared(pm) < s * s
                    };
                    // Neighbouring pairs are usually blocked by the same sphere: try it first.
                    if blocks(&near[last_blocker]) {
                        continue;
                    }
                    if let Some(b) = near.iter().position(blocks) {
                        last_blocker = b;
                        continue;
                    }
                    self.heap.push(Candidate {
                        key,
                        ids: [n as u32, j, k],
                        defers: 0,
                    });
                    break;
                }
            }
        }
        self.scratch = near;
    }

    fn main_phase(&mut self) -> StopReason {
        self.heap.clear();
        // Radii that found no room in the first layer come first.
        self.ready.append(&mut self.aside);
        for n in 0..self.centers.len() {
            self.push_triples(n);
        }
        while self.centers.len() < self.count {
            let p = match self.pop_admissible(true) {
                Ok(p) => p,
                Err(Miss::SetAside) => {
                    self.set_aside();
                    continue;
                }
                Err(Miss::Stop(stop)) => return stop,
            };
            let r = self.next_r;
            if self.max_height.is_some_and(|h| p.z + r > h) {
                return StopReason::MaxHeight;
            }
            let n = self.place(p, r);
            self.push_triples(n);
        }
        StopReason::Complete
    }

    fn finish(self, stop: StopReason) -> Result<Packing, PackingError> {
        let top = self
            .centers
            .iter()
            .zip(&self.radii)
            .map(|(p, r)| p.z + r)
            .fold(0.0, f64::max);
        let domain = Domain::laterally_periodic(self.lx, self.ly, top.max(self.r_max))?;
        Ok(Packing {
            report: PackingReport {
                requested: self.count,
                placed: self.centers.len(),
                first_layer: self.first_layer,
                stop,
                zone_raises: self.zone_raises,
                zone_bottom: self.zone_lo,
                candidates_examined: self.examined,
                radii_set_aside: self.set_asides,
                top,
            },
            centers: self.centers,
            radii: self.radii,
            domain,
        })
    }
}
