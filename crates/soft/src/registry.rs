//! The registry of supported combinations: a run's runtime choices are matched here, once, and
//! dispatched to a specialised [`Engine`]`<N, T, I, PP>`.
//!
//! | slot | choices |
//! |---|---|
//! | normal law `N` | [`Lsd`] (3.27), [`LsdNoAttraction`] (3.33) |
//! | tangential law `T` | [`Frictionless`], [`CundallStrack`] (3.39)–(3.40) |
//! | integrator `I` | [`SCHEMES`]: Störmer, velocity Verlet (half/full-step velocity), Gear 4; rotation on or off |
//! | particle contacts `PP` | on, or off (tracer mode) |
//! | neighbour search | any `tamis_broadphase::Method` (dynamic: it runs once per step, outside the pair loop) |
//!
//! Rotation defaults to "on exactly when the tangential law needs it"; it can be forced off
//! (friction forces without spin) or on (for benchmarks) with [`RunChoice::rotation`].

use serde::{Deserialize, Serialize};
use tamis_broadphase::Method;
use tamis_contact::{
    Conventions, CundallStrack, Frictionless, LinearSpringDashpot, Lsd, LsdNoAttraction, NormalLaw,
    PairLaw, TangentialLaw, derive,
};
use tamis_core::System;
use tamis_integrate::{Integrator, Scheme, SchemeVisitor};

use crate::{ClassLaws, Engine, SoftConfig, SoftError, SoftOutcome};

/// Normal-law choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NormalChoice {
    /// Linear spring–dashpot as printed, (3.27), damping from (3.44).
    Lsd,
    /// Linear spring–dashpot with the max(0, ·) fix (3.33), damping set so the clamped law
    /// realises e_n exactly (Schwager & Pöschel 2007).
    LsdNoAttraction,
}

/// Tangential-law choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TangentialChoice {
    /// No tangential force (no rotation, no history).
    Frictionless,
    /// Cundall–Strack spring with Coulomb cap (3.39)–(3.40), no tangential damping.
    CundallStrack,
}

/// The pair-law slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LawChoice {
    /// Normal slot.
    pub normal: NormalChoice,
    /// Tangential slot.
    pub tangential: TangentialChoice,
}

/// Parameters of one contact class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairParams {
    /// Normal stiffness k_n, N/m.
    pub k_n: f64,
    /// Normal restitution e_n ∈ (0, 1].
    pub e_n: f64,
    /// Tangential stiffness k_t, N/m (`None`: (2/7) k_n, (3.47) with e_t = e_n).
    pub k_t: Option<f64>,
    /// Coulomb friction coefficient μ.
    pub mu: f64,
    /// Effective mass m_ij used to set the class's damping, kg (thesis §3.5.3: m_i for
    /// particle–grain, m_i/2 for equal particles).
    pub m_ij: f64,
}

/// Everything the registry needs to pick and build an engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunChoice {
    /// Pair-law slots.
    pub laws: LawChoice,
    /// Integrator.
    pub scheme: Scheme,
    /// Integrate angular velocities (`None`: exactly when the tangential law needs it).
    pub rotation: Option<bool>,
    /// Particle–particle contacts (false = tracer mode).
    pub particle_contacts: bool,
    /// Neighbour-search method key of `tamis_broadphase::Method` (default
    /// `"cell-verlet-strict"`, its documented default).
    pub search: String,
    /// Particle–grain class.
    pub pg: PairParams,
    /// Particle–particle class.
    pub pp: PairParams,
    /// Contact conventions (lever arm, spring rotation); default: the thesis's.
    #[serde(default)]
    pub conventions: Conventions,
}

/// A generic action on a freshly built (or restored) engine, whatever its concrete type.
pub trait EngineVisitor {
    /// The result.
    type Output;
    /// Runs with the engine.
    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        engine: Engine<N, T, I, PP>,
    ) -> Result<Self::Output, SoftError>;
}

fn lsd<const NA: bool>(p: &PairParams) -> Result<LinearSpringDashpot<NA>, SoftError> {
    LinearSpringDashpot::<NA>::from_restitution(p.e_n, p.k_n, p.m_ij, derive::Targeting::Exact)
        .map_err(SoftError::from)
}

fn cundall(p: &PairParams) -> Result<CundallStrack, SoftError> {
    let k_t = match p.k_t {
        Some(k) => k,
        None => derive::tangential_stiffness(p.k_n, p.e_n, p.e_n)?,
    };
    CundallStrack::new(k_t, p.mu).map_err(SoftError::from)
}

/// Builds the engine for `choice` and hands it to `visitor`.
///
/// # Errors
/// [`SoftError`] for invalid parameters or state, or whatever the visitor returns.
pub fn with_engine<V: EngineVisitor>(
    system: System,
    choice: &RunChoice,
    cfg: SoftConfig,
    visitor: V,
) -> Result<V::Output, SoftError> {
    dispatch(Fresh { system, cfg }, choice, visitor)
}

/// Restores the engine of `choice` from [`Engine::checkpoint`] bytes and hands it to
/// `visitor`: the same laws, integrator and neighbour search as [`with_engine`] derives from
/// `choice`, then [`Engine::restore`] (state, contact histories, integrator state, counters and
/// dissipated energy continue from the checkpoint, so the run goes on bit for bit as if
/// uninterrupted). The run settings are the checkpoint's ([`Engine::set_stop_rule`] extends
/// them).
///
/// # Errors
/// [`SoftError::CheckpointMismatch`] when the checkpoint was written by another engine type
/// (laws, integrator, rotation, particle contacts) or format version; [`SoftError::Core`]
/// when the bytes do not decode (never a panic, whatever the bytes); as [`with_engine`] for
/// an invalid `choice`; whatever the visitor returns.
pub fn with_restored<V: EngineVisitor>(
    bytes: &[u8],
    choice: &RunChoice,
    visitor: V,
) -> Result<V::Output, SoftError> {
    dispatch(Restored { bytes }, choice, visitor)
}

/// Where an engine comes from: a fresh state, or a checkpoint.
trait Origin {
    fn build<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        laws: ClassLaws<N, T>,
        integ: I,
        method: Method,
    ) -> Result<Engine<N, T, I, PP>, SoftError>;
}

/// A validated state and its run settings ([`Engine::new`]).
struct Fresh {
    system: System,
    cfg: SoftConfig,
}

impl Origin for Fresh {
    fn build<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        laws: ClassLaws<N, T>,
        integ: I,
        method: Method,
    ) -> Result<Engine<N, T, I, PP>, SoftError> {
        Engine::new(self.system, laws, integ, method, self.cfg)
    }
}

/// Checkpoint bytes ([`Engine::restore`]).
struct Restored<'a> {
    bytes: &'a [u8],
}

impl Origin for Restored<'_> {
    fn build<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        laws: ClassLaws<N, T>,
        integ: I,
        method: Method,
    ) -> Result<Engine<N, T, I, PP>, SoftError> {
        Engine::restore(self.bytes, laws, integ, method)
    }
}

/// The single dispatch point: `choice` matched once to a specialised engine built from
/// `origin`, handed to `visitor`.
fn dispatch<O: Origin, V: EngineVisitor>(
    origin: O,
    choice: &RunChoice,
    visitor: V,
) -> Result<V::Output, SoftError> {
    use NormalChoice as Nc;
    use TangentialChoice as Tc;
    // Before the laws are derived: an impossible combination says so, not a law's parameter.
    check_choice(choice)?;
    let (pg, pp) = (&choice.pg, &choice.pp);
    let c = choice.conventions;
    match (choice.laws.normal, choice.laws.tangential) {
        (Nc::Lsd, Tc::Frictionless) => {
            let laws = ClassLaws {
                pg: PairLaw::frictionless(lsd::<false>(pg)?),
                pp: PairLaw::frictionless(lsd::<false>(pp)?),
            }
            .with_conventions(c);
            pick::<Lsd, Frictionless, Translational, O, V>(origin, laws, choice, visitor)
        }
        (Nc::LsdNoAttraction, Tc::Frictionless) => {
            let laws = ClassLaws {
                pg: PairLaw::frictionless(lsd::<true>(pg)?),
                pp: PairLaw::frictionless(lsd::<true>(pp)?),
            }
            .with_conventions(c);
            pick::<LsdNoAttraction, Frictionless, Translational, O, V>(
                origin, laws, choice, visitor,
            )
        }
        (Nc::Lsd, Tc::CundallStrack) => {
            let laws = ClassLaws {
                pg: PairLaw::new(lsd::<false>(pg)?, cundall(pg)?),
                pp: PairLaw::new(lsd::<false>(pp)?, cundall(pp)?),
            }
            .with_conventions(c);
            pick::<Lsd, CundallStrack, Rotational, O, V>(origin, laws, choice, visitor)
        }
        (Nc::LsdNoAttraction, Tc::CundallStrack) => {
            let laws = ClassLaws {
                pg: PairLaw::new(lsd::<true>(pg)?, cundall(pg)?),
                pp: PairLaw::new(lsd::<true>(pp)?, cundall(pp)?),
            }
            .with_conventions(c);
            pick::<LsdNoAttraction, CundallStrack, Rotational, O, V>(origin, laws, choice, visitor)
        }
    }
}

/// Everything but the integrator, for the scheme's visitor.
struct Parts<N: NormalLaw, T: TangentialLaw, O, V> {
    origin: O,
    laws: ClassLaws<N, T>,
    method: Method,
    visitor: V,
}

/// [`Parts`] with particle contacts fixed at the type level.
struct Build<N: NormalLaw, T: TangentialLaw, O, V, const PP: bool>(Parts<N, T, O, V>);

impl<N: NormalLaw, T: TangentialLaw, O: Origin, V: EngineVisitor, const PP: bool> SchemeVisitor
    for Build<N, T, O, V, PP>
{
    type Output = Result<V::Output, SoftError>;
    fn visit<I: Integrator>(self, integ: I) -> Self::Output {
        let p = self.0;
        let engine = p.origin.build::<N, T, I, PP>(p.laws, integ, p.method)?;
        p.visitor.visit(engine)
    }
}

impl<N: NormalLaw, T: TangentialLaw, O, V> Parts<N, T, O, V> {
    fn into_build<const PP: bool>(self) -> Build<N, T, O, V, PP> {
        Build(self)
    }
}

/// Whether a tangential law's engines are instantiated with rotation (type-level, so that
/// frictionless laws never instantiate rotating engines).
trait RotationSet {
    fn dispatch<N: NormalLaw, T: TangentialLaw, O: Origin, V: EngineVisitor>(
        pp: bool,
        rotation: bool,
        scheme_choice: Scheme,
        build: Parts<N, T, O, V>,
    ) -> Result<V::Output, SoftError>;
}

struct Translational;
struct Rotational;

impl RotationSet for Translational {
    fn dispatch<N: NormalLaw, T: TangentialLaw, O: Origin, V: EngineVisitor>(
        pp: bool,
        _rotation: bool,
        s: Scheme,
        b: Parts<N, T, O, V>,
    ) -> Result<V::Output, SoftError> {
        if pp {
            scheme::<false, _, _>(s, b.into_build::<true>())
        } else {
            scheme::<false, _, _>(s, b.into_build::<false>())
        }
    }
}

impl RotationSet for Rotational {
    fn dispatch<N: NormalLaw, T: TangentialLaw, O: Origin, V: EngineVisitor>(
        pp: bool,
        rotation: bool,
        s: Scheme,
        b: Parts<N, T, O, V>,
    ) -> Result<V::Output, SoftError> {
        match (pp, rotation) {
            (true, true) => scheme::<true, _, _>(s, b.into_build::<true>()),
            (false, true) => scheme::<true, _, _>(s, b.into_build::<false>()),
            (true, false) => scheme::<false, _, _>(s, b.into_build::<true>()),
            (false, false) => scheme::<false, _, _>(s, b.into_build::<false>()),
        }
    }
}

fn pick<N: NormalLaw, T: TangentialLaw, R: RotationSet, O: Origin, V: EngineVisitor>(
    origin: O,
    laws: ClassLaws<N, T>,
    choice: &RunChoice,
    visitor: V,
) -> Result<V::Output, SoftError> {
    // `check_choice` has accepted the key and the rotation.
    let method = search_method(&choice.search)?;
    let rotation = choice.rotation.unwrap_or(T::NEEDS_ROTATION);
    R::dispatch(
        choice.particle_contacts,
        rotation,
        choice.scheme,
        Parts {
            origin,
            laws,
            method,
            visitor,
        },
    )
}

fn search_method(key: &str) -> Result<Method, SoftError> {
    Method::from_key(key).ok_or_else(|| SoftError::UnknownSearch {
        key: key.to_string(),
        known: Method::ALL
            .iter()
            .map(|m| m.key())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

fn scheme_not_in_registry(scheme: Scheme) -> SoftError {
    SoftError::SchemeNotInRegistry {
        scheme: scheme.name(),
        known: SCHEMES.map(|s| s.name()).join(", "),
    }
}

/// Checks, without building anything, that `choice` is a combination the registry holds: a
/// known neighbour-search key, an integrator of [`SCHEMES`], rotation only with a tangential
/// law that exerts torques. [`with_engine`] and [`with_restored`] start with it; a caller that builds a state first
/// calls it to reject a choice before any work starts.
///
/// # Errors
/// [`SoftError::UnknownSearch`], [`SoftError::SchemeNotInRegistry`] or
/// [`SoftError::RotationWithoutFriction`].
pub fn check_choice(choice: &RunChoice) -> Result<(), SoftError> {
    search_method(&choice.search)?;
    if !SCHEMES.contains(&choice.scheme) {
        return Err(scheme_not_in_registry(choice.scheme));
    }
    let torques = match choice.laws.tangential {
        TangentialChoice::Frictionless => false,
        TangentialChoice::CundallStrack => true,
    };
    if choice.rotation == Some(true) && !torques {
        return Err(SoftError::RotationWithoutFriction);
    }
    Ok(())
}

/// The integrators the engine is instantiated for: a subset of `tamis_integrate::Scheme`
/// (each one multiplies the number of specialised engines).
pub const SCHEMES: [Scheme; 4] = [
    Scheme::Stormer,
    Scheme::VelocityVerletHalf,
    Scheme::VelocityVerletFull,
    Scheme::Gear4,
];

fn scheme<const ROT: bool, V: SchemeVisitor<Output = Result<O, SoftError>>, O>(
    scheme: Scheme,
    v: V,
) -> Result<O, SoftError> {
    use tamis_integrate::{FullStep, Gear, HalfStep, Stormer, VelocityVerlet};
    match scheme {
        Scheme::Stormer => v.visit(Stormer::<ROT>::new()),
        Scheme::VelocityVerletHalf => v.visit(VelocityVerlet::<HalfStep, ROT>::new()),
        Scheme::VelocityVerletFull => v.visit(VelocityVerlet::<FullStep, ROT>::new()),
        Scheme::Gear4 => v.visit(Gear::<4, ROT>::new()),
        other => Err(scheme_not_in_registry(other)),
    }
}

struct RunToEnd;

impl EngineVisitor for RunToEnd {
    type Output = SoftOutcome;
    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        engine: Engine<N, T, I, PP>,
    ) -> Result<SoftOutcome, SoftError> {
        engine.run()
    }
}

/// Builds the engine for `choice` and runs it to the stop rule.
///
/// # Errors
/// [`SoftError`] for invalid input or a failed run (a particle leaving the box…).
pub fn run(system: System, choice: &RunChoice, cfg: SoftConfig) -> Result<SoftOutcome, SoftError> {
    with_engine(system, choice, cfg, RunToEnd)
}
