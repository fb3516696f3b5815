//! Verlet lists (Verlet 1967; thesis §3.6.1): keep the pairs within `rᵢ + rⱼ + skin` found at
//! the last rebuild and reuse them until a displacement rule says they may be stale.
//!
//! [`VerletList`] wraps any exact search `S` that builds the list:
//! - `VerletList<BruteForce>` ([`Verlet`]) is the thesis's list, whose rebuild is O(N²);
//! - `VerletList<SortedBins>` ([`CellVerlet`]) builds it from cells, as LAMMPS and LIGGGHTS do,
//!   and is the crate's default ([`crate::DefaultSearch`]).
//!
//! The rebuild rules, with `L_Verlet = 2 r_max + skin` the list range of the largest pair and
//! displacements measured from the positions at the last rebuild (minimum image):
//! - [`VerletRule::Strict`]: rebuild as soon as any mobile has moved more than
//!   `Δr = L_Verlet/2 − r_max = skin/2`. Two spheres not in the list were more than
//!   `rᵢ + rⱼ + skin` apart; to touch they must close `skin`, which needs one of them to move
//!   more than `skin/2` (a fixed bed sphere does not move). **Guaranteed**: the list contains
//!   every pair in contact.
//! - [`VerletRule::FastestParticle`]: the thesis's looser rule, rebuild once the fastest particle
//!   has travelled more than `L_Verlet/2 = r_max + skin/2`. Fewer rebuilds, **no guarantee**: a
//!   head-on pair can be missed (there is a test showing it).
//!
//! An update with a different number of mobiles (exits) always rebuilds. Radii are assumed
//! unchanged between rebuilds.
//!
//! **When to use it:** whenever particles move much less than a skin per step, as in every
//! soft-sphere run (dt ≈ t_c/100): most steps then cost one O(N) displacement check.

use tamis_core::{DVec3, Domain};

use crate::{
    Binning, BroadphaseError, BruteForce, BuildSearch, Exact, NeighbourSearch, PairLists,
    RebuildPolicy, Refresh, SearchConfig, SearchStats, SortedBins,
};

/// When a Verlet list is rebuilt (see docs/thesis.md, "Verlet rebuild rule").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VerletRule {
    /// Rebuild once any displacement exceeds `skin/2` (guaranteed; thesis's `Δr`).
    Strict,
    /// Rebuild once the largest displacement exceeds `r_max + skin/2` (thesis's looser rule;
    /// not guaranteed).
    FastestParticle,
}

/// A Verlet list built by the exact search `S`.
#[derive(Debug, Clone)]
pub struct VerletList<S> {
    inner: S,
    rule: VerletRule,
    reference: Vec<DVec3>,
    updates: u64,
    max_displacement: f64,
}

/// The thesis's Verlet list, built by brute force.
pub type Verlet = VerletList<BruteForce>;

/// A Verlet list built from sorted cells and the static bed index.
pub type CellVerlet = VerletList<SortedBins>;

impl<S: NeighbourSearch> VerletList<S> {
    /// Wraps `inner` (whose configured skin is the Verlet skin).
    pub fn with_inner(inner: S, rule: VerletRule) -> Self {
        Self {
            inner,
            rule,
            reference: Vec::new(),
            updates: 0,
            max_displacement: 0.0,
        }
    }

    /// Displacement beyond which the list is rebuilt, m.
    pub fn threshold(&self) -> f64 {
        let cfg = self.inner.config();
        match self.rule {
            VerletRule::Strict => 0.5 * cfg.skin,
            VerletRule::FastestParticle => cfg.max_mobile_radius + 0.5 * cfg.skin,
        }
    }

    /// The rule in use.
    pub fn rule(&self) -> VerletRule {
        self.rule
    }

    /// Largest displacement since the last rebuild seen by the last update, m.
    pub fn max_displacement(&self) -> f64 {
        self.max_displacement
    }

    /// The search that builds the list.
    pub fn inner(&self) -> &S {
        &self.inner
    }
}

impl<B: Binning> VerletList<Exact<B>> {
    /// A Verlet list built by the exact search `Exact<B>` (e.g. [`Verlet::new`],
    /// [`CellVerlet::new`]).
    ///
    /// # Errors
    /// As [`Exact::new`].
    pub fn new(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        cfg: SearchConfig,
        rule: VerletRule,
    ) -> Result<Self, BroadphaseError> {
        Ok(Self::with_inner(
            Exact::new(domain, bed_pos, bed_radius, cfg)?,
            rule,
        ))
    }
}

impl<B: Binning> BuildSearch for VerletList<Exact<B>> {
    /// With the strict rule.
    fn build(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        cfg: SearchConfig,
    ) -> Result<Self, BroadphaseError> {
        Self::new(domain, bed_pos, bed_radius, cfg, VerletRule::Strict)
    }
}

impl<S: NeighbourSearch> NeighbourSearch for VerletList<S> {
    fn name(&self) -> &'static str {
        match self.rule {
            VerletRule::Strict => "Verlet list (strict)",
            VerletRule::FastestParticle => "Verlet list (fastest particle)",
        }
    }

    fn config(&self) -> &SearchConfig {
        self.inner.config()
    }

    fn domain(&self) -> &Domain {
        self.inner.domain()
    }

    fn rebuild(&mut self, pos: &[DVec3], radius: &[f64]) -> Result<(), BroadphaseError> {
        self.inner.rebuild(pos, radius)?;
        self.reference.clear();
        self.reference.extend_from_slice(pos);
        self.max_displacement = 0.0;
        Ok(())
    }

    fn update(&mut self, pos: &[DVec3], radius: &[f64]) -> Result<Refresh, BroadphaseError> {
        self.updates += 1;
        if pos.len() != self.reference.len() {
            self.rebuild(pos, radius)?;
            return Ok(Refresh::Rebuilt);
        }
        let domain = *self.inner.domain();
        let mut max2 = 0.0f64;
        for (index, (&p, &q)) in pos.iter().zip(&self.reference).enumerate() {
            let d2 = domain.min_image(p - q).length_squared();
            // NaN fails every comparison: catch it here, where it would poison the maximum.
            if d2.is_nan() {
                return Err(BroadphaseError::BadPosition {
                    what: "mobile sphere",
                    index,
                    value: p.to_array(),
                });
            }
            max2 = max2.max(d2);
        }
        self.max_displacement = max2.sqrt();
        let t = self.threshold();
        if max2 > t * t {
            self.rebuild(pos, radius)?;
            Ok(Refresh::Rebuilt)
        } else {
            Ok(Refresh::Kept)
        }
    }

    fn pairs(&self) -> PairLists<'_> {
        self.inner.pairs()
    }

    fn rebuild_policy(&self) -> RebuildPolicy {
        RebuildPolicy::Displacement {
            threshold: self.threshold(),
        }
    }

    fn stats(&self) -> SearchStats {
        SearchStats {
            updates: self.updates,
            ..self.inner.stats()
        }
    }
}
