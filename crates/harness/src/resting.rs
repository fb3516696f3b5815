//! A sphere released at zero overlap on a plane under gravity and left for N steps: the
//! "resting contact" hard case (no energy gain, no creep through the plane, the LSD overlap
//! settles at m g / k_n).

use glam::DVec3;
use tamis_integrate::{Integrator, check_time_step};

use crate::{Body, ContactModel, Geometry, HarnessError, TwoBody};

/// Resting set-up: sphere `body` touching the plane z = 0 at zero overlap and zero velocity,
/// under gravity `g` (m/s², along −z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resting {
    /// The sphere.
    pub body: Body,
    /// Gravitational acceleration, m/s² (> 0, acts along −z).
    pub g: f64,
    /// Time step, s.
    pub dt: f64,
    /// Steps to run.
    pub steps: usize,
}

/// What a resting run measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RestingResult {
    /// Overlap after the last step, m.
    pub final_overlap: f64,
    /// Mean overlap over the last 10 % of the steps, m.
    pub mean_overlap_tail: f64,
    /// Largest overlap seen, m.
    pub max_overlap: f64,
    /// Smallest overlap seen after the first contact (negative = the sphere left the plane), m.
    pub min_overlap: f64,
    /// Speed after the last step, m/s.
    pub final_speed: f64,
    /// Largest total energy minus the initial energy, J (≤ 0 means no energy gain).
    pub max_energy_gain: f64,
    /// Total energy after the last step minus the initial energy, J.
    pub final_energy_change: f64,
    /// Energy scale m g δ_max for judging the two above, J.
    pub energy_scale: f64,
}

impl Resting {
    /// Runs with integrator `integ` and model `model`; t_c is taken at the impact speed
    /// √(2 g δ) of a fall through the static overlap scale, floored at 1e-6 m/s.
    ///
    /// # Errors
    /// [`HarnessError::TimeStep`] for dt > t_c/10, [`HarnessError::Core`] or
    /// [`HarnessError::Body`] for bad inputs,
    /// [`HarnessError::RotationRequired`] for a frictional model without rotation.
    pub fn run<I: Integrator, M: ContactModel>(
        &self,
        integ: I,
        model: M,
    ) -> Result<RestingResult, HarnessError> {
        tamis_core::check_positive("gravity g (m/s^2)", self.g)?;
        let eff = crate::two_body::effective(Geometry::SpherePlane, &self.body, &self.body);
        let t_c = model.contact_time(&eff, (self.g * self.dt).max(1e-6));
        check_time_step(self.dt, t_c)?;
        let gravity = DVec3::new(0.0, 0.0, -self.g);
        let mut sys = TwoBody::new(
            Geometry::SpherePlane,
            self.body,
            self.body,
            model,
            integ,
            gravity,
            (
                DVec3::new(0.0, 0.0, self.body.radius),
                DVec3::ZERO,
                DVec3::ZERO,
            ),
            (DVec3::ZERO, DVec3::ZERO),
        )?;
        let e0 = sys.energy();
        let tail_from = self.steps - self.steps / 10;
        let mut out = RestingResult {
            min_overlap: f64::INFINITY,
            max_energy_gain: f64::NEG_INFINITY,
            ..RestingResult::default()
        };
        let mut tail_sum = 0.0;
        let mut touched = false;
        for k in 0..self.steps {
            sys.step(self.dt);
            let d = sys.overlap();
            touched |= d > 0.0;
            if touched {
                out.min_overlap = out.min_overlap.min(d);
            }
            out.max_overlap = out.max_overlap.max(d);
            out.max_energy_gain = out.max_energy_gain.max(sys.energy() - e0);
            if k >= tail_from {
                tail_sum += d;
            }
        }
        out.final_overlap = sys.overlap();
        out.mean_overlap_tail = tail_sum / (self.steps - tail_from).max(1) as f64;
        out.final_speed = sys.vel[0].length();
        out.final_energy_change = sys.energy() - e0;
        out.energy_scale = self.body.mass * self.g * out.max_overlap.max(f64::MIN_POSITIVE);
        Ok(out)
    }
}
