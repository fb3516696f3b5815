//! # tamis-contact
//!
//! Soft-sphere contact laws of Lominé (2007) §3.5.2, composed LAMMPS-GRANULAR / MercuryDPM
//! style from two fixed slots:
//!
//! - a [`NormalLaw`] (scalar normal force from the overlap δ and its rate dδ/dt):
//!   [`Hertz`] (3.21), [`ViscoelasticHertz`] (3.22), the linear spring–dashpot
//!   [`Lsd`] as printed (3.27) and [`LsdNoAttraction`] with the max(0, ·) fix (3.33),
//!   and the hysteretic [`WaltonBraun`] law (3.34)–(3.35);
//! - a [`TangentialLaw`] (tangential force vector from the normal force and the tangential
//!   relative velocity at the contact point): [`Frictionless`] (zero-sized, costs nothing),
//!   [`Coulomb`] (3.36), [`HaffWerner`] (3.37)–(3.38), [`CundallStrack`] (3.39)–(3.40) with its
//!   viscous variant (Silbert et al. 2001), and [`WaltonBraunTangential`] (3.41)–(3.42);
//!
//! combined by [`PairLaw<N, T>`], whose kernel [`PairLaw::force`] turns a contact [`Frame`]
//! ((3.18)–(3.20)) and the relative [`Motion`] into a [`ContactForce`].
//!
//! Parameters are precomputed per pair class (particle–grain, particle–particle) when a scene is
//! built, from restitution coefficients and stiffnesses by the functions of [`mod@derive`]; the
//! constructors validate them and return [`ContactError`]. The kernels themselves are
//! infallible, allocation-free and `#[inline]`; laws never see particle indices.
//!
//! ## Conventions (shared by every law)
//! - The pair is (i, j); the unit normal `n` points from j to i (thesis (3.1)); a plane or a
//!   fixed grain plays j.
//! - δ = R_i + R_j − |r_i − r_j| (3.18), in contact when δ > 0; dδ/dt = −(V_i − V_j)·n.
//! - The normal force magnitude returned by a [`NormalLaw`] is positive when repulsive; the
//!   force on i is `F_n n + F_t`, the force on j its opposite (Newton's third law).
//! - Per-contact history (`History`) is created with `Default::default()` at first touch, kept
//!   while δ > 0 and dropped when the pair separates (δ ≤ 0). Engines store one
//!   [`ContactHistory<N, T>`] per touching pair; a law whose `History` is `()` stores nothing.
//! - SI units throughout: m, s, kg, N, Pa.
//!
//! ```
//! use tamis_contact::derive::{self, Targeting};
//! use tamis_contact::{ContactHistory, CundallStrack, DVec3, Effective, Frame, LsdNoAttraction};
//! use tamis_contact::{Motion, PairLaw, check_time_step};
//!
//! // Particle–grain class of the thesis: steel d = 1 mm on a fixed 4 mm grain, k_npg = 2e5 N/m.
//! let m = 4.084e-6;
//! let eff = Effective::sphere_fixed_sphere(m, 0.5e-3, 2e-3);
//! let normal = LsdNoAttraction::from_restitution(0.84, 2e5, eff.mass, Targeting::Exact)?;
//! let k_t = derive::tangential_stiffness(2e5, 0.84, 0.84)?;
//! let law = PairLaw::new(normal, CundallStrack::new(k_t, 0.3)?);
//! let dt = 6e-8;
//! check_time_step(dt, law.contact_time(&eff, 1.0))?;
//!
//! let mut history = ContactHistory::default();
//! let frame = Frame::sphere_sphere(DVec3::new(0.0, 0.0, 2.49e-3), 0.5e-3, 2e-3).unwrap();
//! let motion = Motion::translation(DVec3::new(0.1, 0.0, -1.0));
//! let f = law.force(&frame, &motion, &eff, dt, &mut history);
//! assert!(f.normal_force > 0.0);
//! assert!(f.tangential_force.length() <= 0.3 * f.normal_force);
//! assert!(f.tangential_force.x < 0.0); // opposes the slip
//! # Ok::<(), tamis_contact::ContactError>(())
//! ```
#![warn(missing_docs)]

pub mod conventions;
pub mod derive;
pub mod error;
pub mod frame;
pub mod normal;
pub mod tangential;

pub use conventions::{Conventions, LeverArm, SpringRotation};
pub use error::{ContactError, check_time_step};
pub use frame::{Frame, Motion};
pub use normal::{
    Hertz, LinearSpringDashpot, Lsd, LsdNoAttraction, ViscoelasticHertz, WaltonBraun,
    WaltonBraunHistory,
};
pub use tamis_core::DVec3;
pub use tangential::{
    Coulomb, CundallStrack, Frictionless, HaffWerner, WaltonBraunTangential,
    WaltonBraunTangentialHistory,
};

/// Effective (reduced) quantities of a pair, computed per pair from the two spheres.
///
/// - `mass` m_ij = (1/m_i + 1/m_j)⁻¹, kg (thesis (3.9)); for a fixed grain or a plane m_ij = m_i.
/// - `radius` R_eff = (1/R_i + 1/R_j)⁻¹, m (thesis (3.21)); for a plane R_eff = R_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effective {
    /// Effective mass m_ij, kg.
    pub mass: f64,
    /// Effective radius R_eff, m.
    pub radius: f64,
}

impl Effective {
    /// Effective quantities of two mobile spheres of masses `m_i`, `m_j` (kg) and radii `r_i`,
    /// `r_j` (m).
    #[inline]
    pub fn sphere_sphere(m_i: f64, m_j: f64, r_i: f64, r_j: f64) -> Self {
        Self {
            mass: m_i * m_j / (m_i + m_j),
            radius: r_i * r_j / (r_i + r_j),
        }
    }

    /// A mobile sphere (mass `m_i`, radius `r_i`) against a fixed sphere of radius `r_j`
    /// (infinite mass, thesis §3.5.3: m_ij = m_i for bed contacts).
    #[inline]
    pub fn sphere_fixed_sphere(m_i: f64, r_i: f64, r_j: f64) -> Self {
        Self {
            mass: m_i,
            radius: r_i * r_j / (r_i + r_j),
        }
    }

    /// A mobile sphere against a fixed plane (infinite mass and radius): m_ij = m_i, R_eff = R_i.
    #[inline]
    pub fn sphere_plane(m_i: f64, r_i: f64) -> Self {
        Self {
            mass: m_i,
            radius: r_i,
        }
    }
}

/// A normal contact law: the scalar normal force from the overlap and its rate.
///
/// Implementations hold their parameters (stiffness, damping…) precomputed for one pair class.
pub trait NormalLaw: Copy + core::fmt::Debug + Send + Sync + 'static {
    /// Per-contact state (`()` for history-free laws); serde for bit-exact checkpoints.
    type History: Copy
        + Default
        + core::fmt::Debug
        + PartialEq
        + Send
        + Sync
        + serde::Serialize
        + serde::de::DeserializeOwned
        + 'static;
    /// Whether [`Self::History`] carries state (false ⇔ `History = ()`).
    const HAS_HISTORY: bool;
    /// Short name for reports and registries, e.g. `"lsd"`.
    const NAME: &'static str;

    /// Normal force magnitude F_n, N, positive = repulsive, for overlap `overlap` = δ > 0 (m)
    /// and overlap rate `overlap_rate` = dδ/dt (m/s; positive while approaching).
    /// Only called while δ > 0; may update `history`.
    fn force(
        &self,
        overlap: f64,
        overlap_rate: f64,
        eff: &Effective,
        history: &mut Self::History,
    ) -> f64;

    /// Elastic energy stored in the contact at overlap δ (J), used by energy budgets
    /// (e.g. (2/5) k_n √R_eff δ^{5/2} for Hertz, ½ k_n δ² for the LSD).
    fn elastic_energy(&self, overlap: f64, eff: &Effective, history: &Self::History) -> f64;

    /// Duration of a binary collision (s) for a pair with effective quantities `eff` and normal
    /// impact speed `impact_speed` (m/s; ignored by linear laws), used for the time-step check
    /// [`check_time_step`].
    fn contact_time(&self, eff: &Effective, impact_speed: f64) -> f64;
}

/// A tangential contact law: the tangential force vector.
pub trait TangentialLaw: Copy + core::fmt::Debug + Send + Sync + 'static {
    /// Per-contact state (`()` for history-free laws), e.g. the Cundall–Strack spring vector;
    /// serde for bit-exact checkpoints.
    type History: Copy
        + Default
        + core::fmt::Debug
        + PartialEq
        + Send
        + Sync
        + serde::Serialize
        + serde::de::DeserializeOwned
        + 'static;
    /// Whether [`Self::History`] carries state.
    const HAS_HISTORY: bool;
    /// Short name for reports and registries, e.g. `"cundall_strack"`.
    const NAME: &'static str;
    /// Whether the law produces tangential forces, hence torques, so the engine must integrate
    /// angular velocities (false only for [`Frictionless`]).
    const NEEDS_ROTATION: bool;

    /// Tangential force on i, N, a vector perpendicular to `normal`.
    ///
    /// - `normal_force`: F_n from the normal slot, N (negative only for laws that may attract,
    ///   e.g. [`Lsd`] as printed; the Coulomb bound uses |F_n|, thesis (3.36));
    /// - `tangential_velocity`: V^t of i relative to j at the contact point (3.4), m/s,
    ///   perpendicular to `normal`;
    /// - `normal`: unit normal n (j → i) of the current step; laws with a spring history rotate
    ///   it into the current tangent plane;
    /// - `dt`: time step, s (the history advances by one step per call).
    ///
    /// Every implementation satisfies |F_t| ≤ μ |F_n|.
    fn force(
        &self,
        normal_force: f64,
        tangential_velocity: DVec3,
        normal: DVec3,
        dt: f64,
        eff: &Effective,
        history: &mut Self::History,
    ) -> DVec3;

    /// The history of the same contact seen from the partner: the roles of i and j swapped
    /// (the spring of i relative to j becomes that of j relative to i). An engine that files a
    /// pair under one particle and later under the other (after a re-numbering) hands the
    /// history over with this, so the force on each particle is unchanged.
    fn swapped(history: Self::History) -> Self::History;

    /// Elastic energy stored in the contact's tangential spring (J), for energy budgets: for
    /// [`CundallStrack`] ½ k_t |φ|² with φ the spring of (3.39). The default, for laws that
    /// store no spring, is 0; a budget then counts all the work of F_t as dissipated.
    fn elastic_energy(&self, history: &Self::History) -> f64 {
        let _ = history;
        0.0
    }

    /// The same law with springs that follow the tangent plane by `rotation`; laws without a
    /// spring history ignore it.
    fn with_spring_rotation(self, rotation: SpringRotation) -> Self {
        let _ = rotation;
        self
    }
}

/// Per-contact history of a [`PairLaw<N, T>`]: the normal and tangential slots' states.
/// Zero-sized when both slots are history-free.
pub struct ContactHistory<N: NormalLaw, T: TangentialLaw> {
    /// Normal slot history.
    pub normal: N::History,
    /// Tangential slot history.
    pub tangential: T::History,
}

impl<N: NormalLaw, T: TangentialLaw> Clone for ContactHistory<N, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<N: NormalLaw, T: TangentialLaw> Copy for ContactHistory<N, T> {}

impl<N: NormalLaw, T: TangentialLaw> ContactHistory<N, T> {
    /// The history seen from the partner ([`TangentialLaw::swapped`]; the normal slots' states
    /// — overlaps, loads — do not depend on which particle is i).
    pub fn swapped(self) -> Self {
        Self {
            normal: self.normal,
            tangential: T::swapped(self.tangential),
        }
    }
}
impl<N: NormalLaw, T: TangentialLaw> Default for ContactHistory<N, T> {
    fn default() -> Self {
        Self {
            normal: N::History::default(),
            tangential: T::History::default(),
        }
    }
}
impl<N: NormalLaw, T: TangentialLaw> PartialEq for ContactHistory<N, T> {
    fn eq(&self, other: &Self) -> bool {
        self.normal == other.normal && self.tangential == other.tangential
    }
}
impl<N: NormalLaw, T: TangentialLaw> serde::Serialize for ContactHistory<N, T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (&self.normal, &self.tangential).serialize(s)
    }
}
impl<'de, N: NormalLaw, T: TangentialLaw> serde::Deserialize<'de> for ContactHistory<N, T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (normal, tangential) = <(N::History, T::History)>::deserialize(d)?;
        Ok(Self { normal, tangential })
    }
}
impl<N: NormalLaw, T: TangentialLaw> core::fmt::Debug for ContactHistory<N, T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ContactHistory")
            .field("normal", &self.normal)
            .field("tangential", &self.tangential)
            .finish()
    }
}

/// The force and torques of one contact, as returned by [`PairLaw::force`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Total contact force on i, N (j receives `-force`).
    pub force: DVec3,
    /// Torque on i about its centre, N·m: (−R_i n) × F_t.
    pub torque_i: DVec3,
    /// Torque on j about its centre, N·m: (R_j n) × (−F_t) (zero for a plane).
    pub torque_j: DVec3,
    /// Normal force magnitude F_n, N (positive = repulsive).
    pub normal_force: f64,
    /// Tangential force on i, N.
    pub tangential_force: DVec3,
}

/// A contact law composed of a normal slot `N` and a tangential slot `T`, with parameters for
/// one pair class. `PairLaw<Lsd, Frictionless>` is the thesis production normal law without
/// friction; `PairLaw<LsdNoAttraction, CundallStrack>` adds the Silbert et al. (2001) friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairLaw<N: NormalLaw, T: TangentialLaw> {
    /// Normal slot.
    pub normal: N,
    /// Tangential slot.
    pub tangential: T,
    /// Lever arm to the contact point (default: the radius, thesis (3.2)).
    pub lever_arm: LeverArm,
}

impl<N: NormalLaw> PairLaw<N, Frictionless> {
    /// A frictionless pair law.
    pub fn frictionless(normal: N) -> Self {
        Self {
            normal,
            tangential: Frictionless,
            lever_arm: LeverArm::Radius,
        }
    }
}

impl<N: NormalLaw, T: TangentialLaw> PairLaw<N, T> {
    /// Whether [`ContactHistory<N, T>`] carries state.
    pub const HAS_HISTORY: bool = N::HAS_HISTORY || T::HAS_HISTORY;
    /// Whether the engine must integrate angular velocities.
    pub const NEEDS_ROTATION: bool = T::NEEDS_ROTATION;

    /// A pair law from its two slots.
    pub fn new(normal: N, tangential: T) -> Self {
        Self {
            normal,
            tangential,
            lever_arm: LeverArm::Radius,
        }
    }

    /// The same law with `conventions` (lever arm here, spring rotation in the tangential
    /// slot).
    pub fn with_conventions(mut self, conventions: Conventions) -> Self {
        self.lever_arm = conventions.lever_arm;
        self.tangential = self.tangential.with_spring_rotation(conventions.spring);
        self
    }

    /// Contact force and torques for a touching pair (`frame.overlap > 0`).
    ///
    /// Relative velocity at the contact point (3.2): V_r = V_ij − (R_i ω_i + R_j ω_j) × n;
    /// dδ/dt = −V_ij·n; V^t = V_r − (V_r·n) n (3.3)–(3.4); F = F_n n + F_t (3.20).
    /// With [`Frictionless`] the angular velocities are never read and the torques are zero.
    #[inline]
    pub fn force(
        &self,
        frame: &Frame,
        motion: &Motion,
        eff: &Effective,
        dt: f64,
        history: &mut ContactHistory<N, T>,
    ) -> ContactForce {
        let n = frame.normal;
        let overlap_rate = -motion.v_ij.dot(n);
        let f_n = self
            .normal
            .force(frame.overlap, overlap_rate, eff, &mut history.normal);
        if !T::NEEDS_ROTATION {
            return ContactForce {
                force: f_n * n,
                torque_i: DVec3::ZERO,
                torque_j: DVec3::ZERO,
                normal_force: f_n,
                tangential_force: DVec3::ZERO,
            };
        }
        let arm_i = self.lever_arm.arm(frame.arm_i, frame.overlap);
        let arm_j = self.lever_arm.arm(frame.arm_j, frame.overlap);
        let v_r = motion.v_ij - (arm_i * motion.w_i + arm_j * motion.w_j).cross(n);
        let v_t = v_r - v_r.dot(n) * n;
        let f_t = self
            .tangential
            .force(f_n, v_t, n, dt, eff, &mut history.tangential);
        let nxf = n.cross(f_t);
        ContactForce {
            force: f_n * n + f_t,
            torque_i: -arm_i * nxf,
            torque_j: -arm_j * nxf,
            normal_force: f_n,
            tangential_force: f_t,
        }
    }

    /// Sphere–sphere convenience kernel: builds the [`Frame`] from the (minimum-image)
    /// separation `r_ij = r_i − r_j` and the radii, and returns `None` when the spheres do not
    /// overlap (the caller then drops the pair's history).
    #[inline]
    pub fn sphere_sphere(
        &self,
        r_ij: DVec3,
        radius_i: f64,
        radius_j: f64,
        motion: &Motion,
        eff: &Effective,
        dt: f64,
        history: &mut ContactHistory<N, T>,
    ) -> Option<ContactForce> {
        let frame = Frame::sphere_sphere(r_ij, radius_i, radius_j)?;
        Some(self.force(&frame, motion, eff, dt, history))
    }

    /// Duration of a binary collision for this pair class (s), see [`NormalLaw::contact_time`].
    pub fn contact_time(&self, eff: &Effective, impact_speed: f64) -> f64 {
        self.normal.contact_time(eff, impact_speed)
    }
}
