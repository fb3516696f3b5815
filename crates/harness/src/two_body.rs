//! The two-body system every harness mode steps: sphere i against a mobile sphere, a fixed
//! sphere or a plane, integrated by any [`Integrator`] with any [`ContactModel`].
//!
//! Frame: the contact normal is +z (from j to i, thesis (3.1)); sphere i starts above its
//! partner, which sits at the origin (or is the plane z = 0).

use glam::DVec3;
use tamis_contact::{ContactForce, Effective, Frame, Motion};
use tamis_integrate::{Integrator, State};

use crate::{ContactModel, HarnessError};

/// What sphere i hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Geometry {
    /// Two mobile spheres (Chung & Ooi 2011 test 2 style).
    SphereSphere,
    /// A mobile sphere against a fixed sphere of infinite mass (a bed grain, thesis §3.5.3).
    SphereFixedSphere,
    /// A mobile sphere against a fixed plane z = 0 (Chung & Ooi 2011 tests 1, 3–8).
    SpherePlane,
}

impl Geometry {
    /// Whether the partner is integrated.
    pub fn partner_moves(self) -> bool {
        self == Geometry::SphereSphere
    }
}

/// A sphere's mass properties.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Body {
    /// Mass, kg.
    pub mass: f64,
    /// Radius, m.
    pub radius: f64,
    /// Moment of inertia about a diameter, kg·m².
    pub inertia: f64,
}

impl Body {
    /// A solid sphere, I = (2/5) m R².
    pub fn solid(mass: f64, radius: f64) -> Self {
        Self {
            mass,
            radius,
            inertia: 0.4 * mass * radius * radius,
        }
    }

    /// A solid sphere of radius `radius` (m) and density `density` (kg/m³).
    pub fn of_density(radius: f64, density: f64) -> Self {
        Self::solid(
            density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3),
            radius,
        )
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`HarnessError::Body`] naming `which` body, with the failed check (the first
    /// non-positive or non-finite field) as its source.
    pub fn validate(&self, which: &'static str) -> Result<(), HarnessError> {
        let body = |source| HarnessError::Body { which, source };
        tamis_core::check_positive("mass (kg)", self.mass).map_err(body)?;
        tamis_core::check_positive("radius (m)", self.radius).map_err(body)?;
        tamis_core::check_positive("inertia (kg m^2)", self.inertia).map_err(body)?;
        Ok(())
    }
}

/// Effective mass and radius of the pair, thesis (3.9)/(3.21).
pub fn effective(geometry: Geometry, body: &Body, partner: &Body) -> Effective {
    match geometry {
        Geometry::SphereSphere => {
            Effective::sphere_sphere(body.mass, partner.mass, body.radius, partner.radius)
        }
        Geometry::SphereFixedSphere => {
            Effective::sphere_fixed_sphere(body.mass, body.radius, partner.radius)
        }
        Geometry::SpherePlane => Effective::sphere_plane(body.mass, body.radius),
    }
}

/// Result of one step at the force-evaluation point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepForce {
    /// Time of the force evaluation, s.
    pub time: f64,
    /// Overlap at the force evaluation (≤ 0 when apart), m.
    pub overlap: f64,
    /// Contact force and torques (zero when apart).
    pub contact: ContactForce,
}

const NO_FORCE: ContactForce = ContactForce {
    force: DVec3::ZERO,
    torque_i: DVec3::ZERO,
    torque_j: DVec3::ZERO,
    normal_force: 0.0,
    tangential_force: DVec3::ZERO,
};

/// Sphere i and its partner, integrated by `I` under the contact model `M` and gravity.
#[derive(Debug, Clone)]
pub struct TwoBody<I: Integrator, M: ContactModel> {
    /// The geometry.
    pub geometry: Geometry,
    /// Sphere i.
    pub body: Body,
    /// The partner (its mass is unused when fixed, ignored entirely for a plane).
    pub partner: Body,
    /// Effective quantities of the pair.
    pub eff: Effective,
    /// Gravity, m/s².
    pub gravity: DVec3,
    /// The contact model.
    pub model: M,
    /// The integrator.
    pub integ: I,
    /// Centres (i first, then the partner when it moves), m.
    pub pos: Vec<DVec3>,
    /// Velocities, m/s.
    pub vel: Vec<DVec3>,
    /// Angular velocities, rad/s (empty unless `I::ROTATION`).
    pub omega: Vec<DVec3>,
    /// Accelerations of the last force evaluation, m/s².
    acc: Vec<DVec3>,
    /// Angular accelerations of the last force evaluation, rad/s² (rotation only).
    alpha: Vec<DVec3>,
    /// Time, s.
    pub time: f64,
    in_contact: bool,
}

impl<I: Integrator, M: ContactModel> TwoBody<I, M> {
    /// Builds the system. `pos_i`, `vel_i`, `omega_i` are sphere i's initial state; the
    /// partner starts at the origin with `vel_j`, `omega_j` (used only when it moves).
    ///
    /// # Errors
    /// [`HarnessError::RotationRequired`] when the model has friction and `I` does not
    /// integrate rotation; [`HarnessError::Body`] for bad bodies.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        geometry: Geometry,
        body: Body,
        partner: Body,
        model: M,
        integ: I,
        gravity: DVec3,
        (pos_i, vel_i, omega_i): (DVec3, DVec3, DVec3),
        (vel_j, omega_j): (DVec3, DVec3),
    ) -> Result<Self, HarnessError> {
        body.validate("sphere i")?;
        if geometry != Geometry::SpherePlane {
            partner.validate("partner sphere j")?;
        }
        if M::NEEDS_ROTATION && !I::ROTATION {
            return Err(HarnessError::RotationRequired { scheme: I::NAME });
        }
        let eff = effective(geometry, &body, &partner);
        let mut s = Self {
            geometry,
            body,
            partner,
            eff,
            gravity,
            model,
            integ,
            pos: vec![pos_i],
            vel: vec![vel_i],
            omega: Vec::new(),
            acc: vec![gravity],
            alpha: Vec::new(),
            time: 0.0,
            in_contact: false,
        };
        if I::ROTATION {
            s.omega.push(omega_i);
            s.alpha.push(DVec3::ZERO);
        }
        if geometry.partner_moves() {
            s.pos.push(DVec3::ZERO);
            s.vel.push(vel_j);
            s.acc.push(gravity);
            if I::ROTATION {
                s.omega.push(omega_j);
                s.alpha.push(DVec3::ZERO);
            }
        }
        // Initial accelerations for the integrators' start-up, (3.49): evaluate the forces of
        // the initial state (the spheres may start in contact).
        s.integ.clear();
        s.evaluate(0.0);
        for k in 0..s.pos.len() {
            let alpha = if I::ROTATION { s.alpha[k] } else { DVec3::ZERO };
            s.integ.push(s.acc[k], alpha);
        }
        s.model.separate();
        s.in_contact = false;
        Ok(s)
    }

    /// Contact frame at the current columns.
    pub fn frame(&self) -> Option<Frame> {
        match self.geometry {
            Geometry::SphereSphere => Frame::sphere_sphere(
                self.pos[0] - self.pos[1],
                self.body.radius,
                self.partner.radius,
            ),
            Geometry::SphereFixedSphere => {
                Frame::sphere_sphere(self.pos[0], self.body.radius, self.partner.radius)
            }
            Geometry::SpherePlane => {
                Frame::sphere_plane(self.pos[0], self.body.radius, DVec3::ZERO, DVec3::Z)
            }
        }
    }

    /// Signed overlap at the current columns (negative = gap), m.
    pub fn overlap(&self) -> f64 {
        match self.geometry {
            Geometry::SphereSphere => {
                self.body.radius + self.partner.radius - (self.pos[0] - self.pos[1]).length()
            }
            Geometry::SphereFixedSphere => {
                self.body.radius + self.partner.radius - self.pos[0].length()
            }
            Geometry::SpherePlane => self.body.radius - self.pos[0].z,
        }
    }

    /// Unit normal from j to i at the current columns.
    pub fn normal(&self) -> DVec3 {
        match self.geometry {
            Geometry::SphereSphere => (self.pos[0] - self.pos[1]).normalize_or(DVec3::Z),
            Geometry::SphereFixedSphere => self.pos[0].normalize_or(DVec3::Z),
            Geometry::SpherePlane => DVec3::Z,
        }
    }

    fn omega_i(&self) -> DVec3 {
        if I::ROTATION {
            self.omega[0]
        } else {
            DVec3::ZERO
        }
    }

    fn omega_j(&self) -> DVec3 {
        if I::ROTATION && self.geometry.partner_moves() {
            self.omega[1]
        } else {
            DVec3::ZERO
        }
    }

    /// Velocity of i relative to j, m/s.
    pub fn relative_velocity(&self) -> DVec3 {
        if self.geometry.partner_moves() {
            self.vel[0] - self.vel[1]
        } else {
            self.vel[0]
        }
    }

    /// Relative velocity at the contact point, (3.2): V_ij − (R_i ω_i + R_j ω_j) × n, m/s
    /// (R_j = 0 for a plane).
    pub fn contact_point_velocity(&self) -> DVec3 {
        let n = self.normal();
        let r_j = if self.geometry == Geometry::SpherePlane {
            0.0
        } else {
            self.partner.radius
        };
        self.relative_velocity()
            - (self.body.radius * self.omega_i() + r_j * self.omega_j()).cross(n)
    }

    /// Evaluates the forces at the current columns into `acc`/`alpha`.
    fn evaluate(&mut self, dt: f64) -> StepForce {
        let (overlap, contact) = match self.frame() {
            Some(frame) => {
                let motion = Motion {
                    v_ij: self.relative_velocity(),
                    w_i: self.omega_i(),
                    w_j: self.omega_j(),
                };
                self.in_contact = true;
                (
                    frame.overlap,
                    self.model.force(&frame, &motion, &self.eff, dt),
                )
            }
            None => {
                if self.in_contact {
                    self.model.separate();
                    self.in_contact = false;
                }
                (self.overlap(), NO_FORCE)
            }
        };
        self.acc[0] = self.gravity + contact.force / self.body.mass;
        if I::ROTATION {
            self.alpha[0] = contact.torque_i / self.body.inertia;
        }
        if self.geometry.partner_moves() {
            self.acc[1] = self.gravity - contact.force / self.partner.mass;
            if I::ROTATION {
                self.alpha[1] = contact.torque_j / self.partner.inertia;
            }
        }
        StepForce {
            time: self.time,
            overlap,
            contact,
        }
    }

    /// Advances one step of `dt` seconds; returns the force evaluated during it.
    #[inline]
    pub fn step(&mut self, dt: f64) -> StepForce {
        let mut st = State {
            pos: &mut self.pos,
            vel: &mut self.vel,
            omega: &mut self.omega,
        };
        self.integ.predict(&mut st, dt);
        let t0 = self.time;
        let mut f = self.evaluate(dt);
        f.time = t0 + I::FORCE_OFFSET * dt;
        let mut st = State {
            pos: &mut self.pos,
            vel: &mut self.vel,
            omega: &mut self.omega,
        };
        self.integ.correct(&mut st, &self.acc, &self.alpha, dt);
        self.time = t0 + dt;
        f
    }

    /// Kinetic energy (translation and rotation), J.
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.5 * self.body.mass * self.vel[0].length_squared();
        if I::ROTATION {
            e += 0.5 * self.body.inertia * self.omega[0].length_squared();
        }
        if self.geometry.partner_moves() {
            e += 0.5 * self.partner.mass * self.vel[1].length_squared();
            if I::ROTATION {
                e += 0.5 * self.partner.inertia * self.omega[1].length_squared();
            }
        }
        e
    }

    /// Gravitational potential energy relative to the origin, J.
    pub fn potential_energy(&self) -> f64 {
        let mut e = -self.body.mass * self.gravity.dot(self.pos[0]);
        if self.geometry.partner_moves() {
            e -= self.partner.mass * self.gravity.dot(self.pos[1]);
        }
        e
    }

    /// Elastic energy stored in the contact at the current overlap, J.
    pub fn elastic_energy(&self) -> f64 {
        let d = self.overlap();
        if d > 0.0 {
            self.model.elastic_energy(d, &self.eff)
        } else {
            0.0
        }
    }

    /// Total mechanical energy, J.
    pub fn energy(&self) -> f64 {
        self.kinetic_energy() + self.potential_energy() + self.elastic_energy()
    }
}
