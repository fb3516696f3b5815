//! # tamis-broadphase
//!
//! Neighbour search for strongly bidisperse granular scenes: a fixed bed of large spheres
//! (diameter D) and many small mobile spheres (d, D/d = 6.5–20), in a box periodic in x and y
//! (Lominé 2007 §3.6, Annexes E and F). Lengths in metres.
//!
//! Every method implements [`NeighbourSearch`]: built once over the fixed bed (which is indexed
//! then and never re-binned), then fed the mobiles' positions and radii (struct-of-arrays slices)
//! at every step, it delivers candidate mobile–mobile and mobile–fixed pairs into reusable
//! buffers. See [`search`] for the exact guarantee. Methods, one module each, whose docs say when
//! to use them:
//!
//! | type | thesis | pairs |
//! |---|---|---|
//! | [`BruteForce`] | §3.6 | exact, O(N²) — the reference |
//! | [`Verlet`] | §3.6.1 | list of the last rebuild (brute-force built) |
//! | [`Cells`] | §3.6.2 | exact, one grid, id vector per cell |
//! | [`LinkedCells`] | §3.6.3, Annex E | exact, one grid, head/next arrays |
//! | [`FineMesh`] | §3.6.4 | exact, one fine grid, ±n_k stencil for bed pairs |
//! | [`TwoMesh`] | §3.6.5 | exact, coarse bed grid + fine mobile grid |
//! | [`DoubleLink`] | §3.6.6, Annex F | exact, two meshes, O(1) cell moves |
//! | [`SortedBins`] | LAMMPS binning | exact, static [`BedIndex`] + hashed sorted bins |
//! | [`CellVerlet`] | LAMMPS/LIGGGHTS | list of the last rebuild (cell built) — **default** |
//!
//! Every exact method is an [`Exact<B>`] over a [`Binning`] `B` (the method-specific half:
//! how mobiles are filed and pairs found); [`Exact`] holds the shared plumbing once.
//! [`Method`] is the registry for runtime choice; [`DefaultSearch`] names the default type.
//!
//! For the event-driven engine: [`Grid`] (cells, neighbour iteration with periodic wrap),
//! [`Grid::exit`] (when and through which face a parabolic flight leaves its cell),
//! [`DoubleLinkCells`] (O(1) [`DoubleLinkCells::move_to`]) and [`BedIndex`] (the bed spheres a
//! mobile in a cell can touch, with their periodic image).
//!
//! # How an engine uses it
//! ```
//! use tamis_broadphase::{DefaultSearch, NeighbourSearch, SearchConfig, VerletRule};
//! use tamis_core::{DVec3, Domain};
//!
//! let domain = Domain::laterally_periodic(0.2, 0.2, 0.3)?;
//! // The fixed bed: indexed once, here.
//! let bed_pos = [DVec3::new(0.1, 0.1, 0.008)];
//! let bed_r = [0.008];
//! let cfg = SearchConfig::new(1e-4, 5e-4); // skin 0.1 d, d = 1 mm
//! let mut search = DefaultSearch::new(&domain, &bed_pos, &bed_r, cfg, VerletRule::Strict)?;
//! let mut pos = vec![DVec3::new(0.1, 0.1, 0.0165), DVec3::new(0.1, 0.1009, 0.0165)];
//! let radius = vec![5e-4; 2];
//! search.rebuild(&pos, &radius)?;
//! for _step in 0..10 {
//!     pos[0].z -= 1e-6; // the integrator moves the particles ...
//!     search.update(&pos, &radius)?; // ... then the search catches up (O(N) most steps)
//!     let pairs = search.pairs();
//!     assert_eq!(pairs.mobile, &[(0, 1)]); // candidates: test the overlap of each
//!     assert!(pairs.fixed.contains(&(0, 0))); // (mobile 0, bed sphere 0)
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod bed_index;
pub mod brute_force;
pub mod cells;
pub mod crossing;
pub mod double_link;
pub mod error;
pub mod exact;
pub mod fine_mesh;
pub mod grid;
pub mod linked_cells;
pub mod registry;
pub mod search;
pub mod sorted_bins;
pub mod two_mesh;
pub mod verlet;

pub use bed_index::{BedEntry, BedIndex};
pub use brute_force::{AllPairs, BruteForce};
pub use cells::{CellVecs, Cells};
pub use crossing::{Crossing, upward_root};
pub use double_link::{DoubleLink, DoubleLinkBins, DoubleLinkCells};
pub use error::BroadphaseError;
pub use exact::{Binning, BuildSearch, Exact};
pub use fine_mesh::{FineBins, FineMesh};
pub use grid::Grid;
pub use linked_cells::{CellChains, LinkedBins, LinkedCells};
pub use registry::{Method, SearchVisitor};
pub use search::{
    NeighbourSearch, PairLists, RebuildPolicy, Refresh, SearchConfig, SearchCore, SearchStats,
};
pub use sorted_bins::{HashedBins, SortedBins};
pub use two_mesh::{TwoMesh, TwoMeshBins};
pub use verlet::{CellVerlet, Verlet, VerletList, VerletRule};

/// The fastest method on the percolation benchmarks (see `docs/broadphase.md`): a cell-built
/// Verlet list with the strict rule. Build it with
/// `DefaultSearch::new(domain, bed_pos, bed_radius, cfg, VerletRule::Strict)`.
pub type DefaultSearch = CellVerlet;
