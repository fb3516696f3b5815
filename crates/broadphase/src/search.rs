//! The neighbour-search seam: [`NeighbourSearch`], its configuration and the pair buffers.
//!
//! # What every method guarantees
//! Write `Δᵢⱼ` for the separation of two sphere centres (the minimum image along periodic axes
//! for mobile–fixed pairs, and for mobile–mobile pairs when
//! [`SearchConfig::mobile_periodic`] is set; the plain difference otherwise) and
//! `ρᵢⱼ = rᵢ + rⱼ + skin` for the *list range*.
//!
//! - **Exact methods** (brute force and every cell method, after each `update`): the candidate
//!   lists hold exactly the pairs with `|Δᵢⱼ| < ρᵢⱼ` at the current positions (up to the last bit
//!   of round-off in `|Δ|`), each pair once: mobile pairs as `(i, j)` with `i < j`, fixed pairs
//!   as `(mobile i, bed k)`.
//! - **Verlet lists** ([`crate::VerletList`]) hold exactly those pairs at the *last rebuild*.
//!   With [`crate::VerletRule::Strict`] they are then guaranteed to contain every pair in
//!   contact, `|Δᵢⱼ| < rᵢ + rⱼ`, at the current positions; with
//!   [`crate::VerletRule::FastestParticle`] this is likely but not guaranteed.
//!
//! Callers must therefore still test each candidate's overlap; candidates are a superset of the
//! contacts, never a subset (except with the fastest-particle rule, as documented).

use tamis_core::{DVec3, Domain};

use crate::BroadphaseError;

/// Parameters shared by every neighbour-search method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchConfig {
    /// Distance added to every contact distance `rᵢ + rⱼ` to form the list range, m (≥ 0).
    /// With a Verlet list it is the Verlet skin; with exact methods it widens the candidate set.
    pub skin: f64,
    /// Largest radius of any mobile sphere the search will see, m (> 0). Cell sizes and the
    /// static bed index are built for it; a larger mobile is rejected.
    pub max_mobile_radius: f64,
    /// Whether mobile–mobile separations use the minimum image along periodic axes. The
    /// event-driven engine keeps it off (moving particles only meet inside one period, Lominé
    /// 2007 §3.4.3); mobile–fixed separations always use it.
    pub mobile_periodic: bool,
}

impl SearchConfig {
    /// A configuration with the given skin and largest mobile radius, mobile pairs periodic.
    pub fn new(skin: f64, max_mobile_radius: f64) -> Self {
        Self {
            skin,
            max_mobile_radius,
            mobile_periodic: true,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`BroadphaseError`] for a negative or non-finite skin or a non-positive radius.
    pub fn validate(&self) -> Result<(), BroadphaseError> {
        tamis_core::check_non_negative("skin (m)", self.skin)?;
        tamis_core::check_positive("max_mobile_radius (m)", self.max_mobile_radius)?;
        Ok(())
    }

    /// Largest mobile–mobile list range `2 r_max + skin`, m.
    pub fn mobile_range(&self) -> f64 {
        2.0 * self.max_mobile_radius + self.skin
    }
}

/// Candidate pairs, borrowed from a search's reusable buffers.
#[derive(Debug, Clone, Copy)]
pub struct PairLists<'a> {
    /// Mobile–mobile pairs `(i, j)`, `i < j`.
    pub mobile: &'a [(u32, u32)],
    /// Mobile–fixed pairs `(mobile i, bed sphere k)`.
    pub fixed: &'a [(u32, u32)],
}

/// Work counters of a search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchStats {
    /// Mobile–mobile distance tests made by the last pair search.
    pub mobile_tests: u64,
    /// Mobile–fixed distance tests made by the last pair search.
    pub fixed_tests: u64,
    /// Full rebuilds since construction.
    pub rebuilds: u64,
    /// Calls to `update` since construction.
    pub updates: u64,
}

/// What an `update` did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refresh {
    /// The structure was rebuilt from scratch.
    Rebuilt,
    /// The structure was updated incrementally (or kept) and the pairs are valid.
    Kept,
}

/// When a caller that keeps its own contact lists (the soft engine) must ask a search for new
/// candidates: the search's own rule, so that every method behaves as documented in any engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RebuildPolicy {
    /// The candidates hold only at the positions of the last call (exact methods): call
    /// [`NeighbourSearch::update`] at every step.
    EveryStep,
    /// The candidates stay valid until some mobile has moved more than `threshold` (m) since
    /// the last [`NeighbourSearch::rebuild`] (Verlet lists, [`crate::VerletRule`]); then
    /// rebuild.
    Displacement {
        /// Largest displacement since the last rebuild for which the lists are still valid, m.
        threshold: f64,
    },
}

/// A neighbour search over mobile spheres and a fixed bed in a (partly) periodic domain.
///
/// Implementations own the fixed bed (indexed once, at construction) and reusable pair buffers;
/// `rebuild` and `update` take the mobiles as struct-of-arrays slices and allocate nothing in the
/// steady state. The mobile count may change between calls (exited particles swap-removed by the
/// caller): an update with a different count rebuilds.
///
/// See the [module documentation](self) for the exact guarantee on the pair lists.
pub trait NeighbourSearch: std::fmt::Debug + Send {
    /// Short name of the method (used in benchmark tables).
    fn name(&self) -> &'static str;

    /// The configuration the search was built with.
    fn config(&self) -> &SearchConfig;

    /// The domain the search was built for.
    fn domain(&self) -> &Domain;

    /// Rebuilds everything about the mobiles and recomputes the candidate pairs.
    ///
    /// # Errors
    /// [`BroadphaseError`] for mismatched lengths, non-finite positions, bad radii or radii above
    /// [`SearchConfig::max_mobile_radius`].
    fn rebuild(&mut self, pos: &[DVec3], radius: &[f64]) -> Result<(), BroadphaseError>;

    /// Brings the structure and pairs up to date after the mobiles moved. The default rebuilds.
    ///
    /// # Errors
    /// As [`NeighbourSearch::rebuild`].
    fn update(&mut self, pos: &[DVec3], radius: &[f64]) -> Result<Refresh, BroadphaseError> {
        self.rebuild(pos, radius)?;
        Ok(Refresh::Rebuilt)
    }

    /// The candidate pairs of the last `rebuild`/`update`.
    fn pairs(&self) -> PairLists<'_>;

    /// When the candidates must be re-found. The default, for exact methods: at every step.
    fn rebuild_policy(&self) -> RebuildPolicy {
        RebuildPolicy::EveryStep
    }

    /// Work counters.
    fn stats(&self) -> SearchStats;
}

/// State every exact search shares: the domain, the configuration, the fixed bed (wrapped into
/// the box), the output buffers and the work counters. A [`crate::Binning`] reads the bed from it
/// and records pairs into it.
#[derive(Debug, Clone)]
pub struct SearchCore {
    pub(crate) domain: Domain,
    pub(crate) cfg: SearchConfig,
    pub(crate) bed_pos: Vec<DVec3>,
    pub(crate) bed_radius: Vec<f64>,
    pub(crate) bed_rmax: f64,
    pub(crate) mobile: Vec<(u32, u32)>,
    pub(crate) fixed: Vec<(u32, u32)>,
    pub(crate) stats: SearchStats,
}

impl SearchCore {
    /// Validates the configuration and bed, and checks minimum-image uniqueness: every
    /// periodic length must be at least twice the largest list range.
    ///
    /// # Errors
    /// [`BroadphaseError`] for a bad configuration, a bad bed sphere or a short periodic axis.
    pub fn new(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        cfg: SearchConfig,
    ) -> Result<Self, BroadphaseError> {
        cfg.validate()?;
        check_spheres("bed sphere", bed_pos, bed_radius, f64::INFINITY)?;
        let bed_rmax = bed_radius.iter().copied().fold(0.0, f64::max);
        let fixed_range = if bed_pos.is_empty() {
            0.0
        } else {
            bed_rmax + cfg.max_mobile_radius + cfg.skin
        };
        let periodic = domain.periodic();
        let len = domain.lengths();
        for a in 0..3 {
            if !periodic[a] {
                continue;
            }
            let mut range = fixed_range;
            if cfg.mobile_periodic {
                range = range.max(cfg.mobile_range());
            }
            if len[a] < 2.0 * range {
                return Err(BroadphaseError::PeriodicBoxTooSmall {
                    axis: a,
                    length: len[a],
                    range,
                });
            }
        }
        Ok(Self {
            domain: *domain,
            cfg,
            bed_pos: bed_pos.iter().map(|&p| domain.wrap(p)).collect(),
            bed_radius: bed_radius.to_vec(),
            bed_rmax,
            mobile: Vec::new(),
            fixed: Vec::new(),
            stats: SearchStats::default(),
        })
    }

    /// The domain.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The configuration.
    pub fn config(&self) -> &SearchConfig {
        &self.cfg
    }

    /// Bed centres, wrapped into the box along periodic axes, m.
    pub fn bed_pos(&self) -> &[DVec3] {
        &self.bed_pos
    }

    /// Bed radii, m.
    pub fn bed_radius(&self) -> &[f64] {
        &self.bed_radius
    }

    /// Validates mobiles.
    #[inline]
    pub(crate) fn check_mobiles(
        &self,
        pos: &[DVec3],
        radius: &[f64],
    ) -> Result<(), BroadphaseError> {
        check_spheres("mobile sphere", pos, radius, self.cfg.max_mobile_radius)
    }

    /// Largest centre distance a mobile–fixed pair can have in the lists, m.
    pub fn fixed_range(&self) -> f64 {
        self.bed_rmax + self.cfg.max_mobile_radius + self.cfg.skin
    }

    /// Mobile–mobile separation under the configured periodicity.
    #[inline]
    pub(crate) fn mobile_delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        if self.cfg.mobile_periodic {
            self.domain.min_image(a - b)
        } else {
            a - b
        }
    }

    /// Tests and records a mobile pair.
    #[inline]
    pub(crate) fn test_mobile(&mut self, i: u32, j: u32, pos: &[DVec3], radius: &[f64]) {
        let (i, j) = if i < j { (i, j) } else { (j, i) };
        let d = self.mobile_delta(pos[i as usize], pos[j as usize]);
        let r = radius[i as usize] + radius[j as usize] + self.cfg.skin;
        self.stats.mobile_tests += 1;
        if d.length_squared() < r * r {
            self.mobile.push((i, j));
        }
    }

    /// Tests and records a mobile–fixed pair.
    #[inline]
    pub(crate) fn test_fixed(&mut self, i: u32, k: u32, pos: &[DVec3], radius: &[f64]) {
        let d = self
            .domain
            .min_image(pos[i as usize] - self.bed_pos[k as usize]);
        let r = radius[i as usize] + self.bed_radius[k as usize] + self.cfg.skin;
        self.stats.fixed_tests += 1;
        if d.length_squared() < r * r {
            self.fixed.push((i, k));
        }
    }

    /// Clears the pair buffers and test counters before a new pair search.
    #[inline]
    pub(crate) fn begin(&mut self) {
        self.mobile.clear();
        self.fixed.clear();
        self.stats.mobile_tests = 0;
        self.stats.fixed_tests = 0;
    }

    /// The pair buffers.
    pub fn pairs(&self) -> PairLists<'_> {
        PairLists {
            mobile: &self.mobile,
            fixed: &self.fixed,
        }
    }
}

/// Validates a struct-of-arrays sphere set.
pub(crate) fn check_spheres(
    what: &'static str,
    pos: &[DVec3],
    radius: &[f64],
    rmax: f64,
) -> Result<(), BroadphaseError> {
    if pos.len() != radius.len() {
        return Err(BroadphaseError::LengthMismatch {
            what,
            positions: pos.len(),
            radii: radius.len(),
        });
    }
    if pos.len() >= u32::MAX as usize {
        return Err(BroadphaseError::TooManySpheres {
            what,
            count: pos.len(),
        });
    }
    for (index, (p, &r)) in pos.iter().zip(radius).enumerate() {
        if !p.is_finite() {
            return Err(BroadphaseError::BadPosition {
                what,
                index,
                value: p.to_array(),
            });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(BroadphaseError::BadRadius {
                what,
                index,
                value: r,
            });
        }
        if r > rmax {
            return Err(BroadphaseError::RadiusTooLarge {
                index,
                value: r,
                max: rmax,
            });
        }
    }
    Ok(())
}
