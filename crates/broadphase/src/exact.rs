//! The plumbing every exact search shares, written once: [`Exact<B>`] validates input, counts
//! rebuilds and updates, and drives a [`Binning`] — the method-specific half that files the
//! mobiles into its structure and finds the pairs. Each method file defines only its binning
//! and a type alias (`LinkedCells = Exact<LinkedBins>`, …).

use tamis_core::{DVec3, Domain};

use crate::{
    BroadphaseError, NeighbourSearch, PairLists, Refresh, SearchConfig, SearchCore, SearchStats,
};

/// The method-specific half of an exact neighbour search.
pub trait Binning: std::fmt::Debug + Sized + Send {
    /// Short name (benchmark tables).
    const NAME: &'static str;

    /// Builds the static structures — the bed's cells — for `core`'s bed and configuration.
    ///
    /// # Errors
    /// [`BroadphaseError`] if the grid cannot be built (box too small, too many cells).
    fn new(core: &SearchCore) -> Result<Self, BroadphaseError>;

    /// Files every mobile from scratch.
    fn bin(&mut self, core: &SearchCore, pos: &[DVec3]);

    /// Re-files the mobiles incrementally after motion (same count); returns `false` if the
    /// binning has no incremental mode (then [`Binning::bin`] is used).
    fn refile(&mut self, _core: &SearchCore, _pos: &[DVec3]) -> bool {
        false
    }

    /// Finds the pairs into `core` (whose buffers are already cleared).
    fn find(&mut self, core: &mut SearchCore, pos: &[DVec3], radius: &[f64]);
}

/// A search an engine generic over `S` can build itself from the bed (the exact methods and
/// their Verlet lists, the latter with [`crate::VerletRule::Strict`]).
pub trait BuildSearch: NeighbourSearch + Sized {
    /// Builds the search over the given bed (indexed here, once).
    ///
    /// # Errors
    /// As the method's constructor.
    fn build(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        cfg: SearchConfig,
    ) -> Result<Self, BroadphaseError>;
}

impl<B: Binning> BuildSearch for Exact<B> {
    fn build(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        cfg: SearchConfig,
    ) -> Result<Self, BroadphaseError> {
        Self::new(domain, bed_pos, bed_radius, cfg)
    }
}

/// An exact search: the pair lists hold exactly the pairs within `rᵢ + rⱼ + skin` after every
/// `rebuild` and `update` (see [`crate::search`]).
#[derive(Debug, Clone)]
pub struct Exact<B> {
    core: SearchCore,
    bins: B,
    count: Option<usize>,
}

impl<B: Binning> Exact<B> {
    /// Builds the method over the given bed (indexed here, once).
    ///
    /// # Errors
    /// [`BroadphaseError`] for a bad configuration or bed sphere, a periodic box shorter than
    /// twice the interaction range, or a grid that cannot be built.
    pub fn new(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        cfg: SearchConfig,
    ) -> Result<Self, BroadphaseError> {
        let core = SearchCore::new(domain, bed_pos, bed_radius, cfg)?;
        let bins = B::new(&core)?;
        Ok(Self {
            core,
            bins,
            count: None,
        })
    }

    /// The method-specific structure (grids, bed index…).
    pub fn bins(&self) -> &B {
        &self.bins
    }

    /// The shared state (domain, configuration, bed).
    pub fn core(&self) -> &SearchCore {
        &self.core
    }
}

impl<B: Binning> NeighbourSearch for Exact<B> {
    fn name(&self) -> &'static str {
        B::NAME
    }

    fn config(&self) -> &SearchConfig {
        &self.core.cfg
    }

    fn domain(&self) -> &Domain {
        &self.core.domain
    }

    fn rebuild(&mut self, pos: &[DVec3], radius: &[f64]) -> Result<(), BroadphaseError> {
        self.core.check_mobiles(pos, radius)?;
        self.bins.bin(&self.core, pos);
        self.core.begin();
        self.bins.find(&mut self.core, pos, radius);
        self.core.stats.rebuilds += 1;
        self.count = Some(pos.len());
        Ok(())
    }

    fn update(&mut self, pos: &[DVec3], radius: &[f64]) -> Result<Refresh, BroadphaseError> {
        self.core.stats.updates += 1;
        if self.count == Some(pos.len()) {
            self.core.check_mobiles(pos, radius)?;
            if self.bins.refile(&self.core, pos) {
                self.core.begin();
                self.bins.find(&mut self.core, pos, radius);
                return Ok(Refresh::Kept);
            }
        }
        self.rebuild(pos, radius)?;
        Ok(Refresh::Rebuilt)
    }

    fn pairs(&self) -> PairLists<'_> {
        self.core.pairs()
    }

    fn stats(&self) -> SearchStats {
        self.core.stats
    }
}
