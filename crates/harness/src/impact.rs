//! A single impact, run until the spheres separate, and what it measures: normal and tangential
//! restitution, contact time, maximum overlap, force–time curve, energy trace, rebound angle and
//! spin (the quantities of the Chung & Ooi 2011 benchmarks).

use std::ops::Bound::{Excluded, Included};

use glam::DVec3;
use tamis_integrate::{Integrator, check_time_step};

use crate::{Body, ContactModel, Geometry, HarnessError, TwoBody};

/// An impact set-up. Sphere i approaches its partner along −z (the contact normal is +z) with
/// `normal_speed`, slides along +x with `tangential_speed` and spins with `spin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// What i hits.
    pub geometry: Geometry,
    /// Sphere i.
    pub body: Body,
    /// The partner sphere j (ignored for a plane; its mass is ignored when fixed).
    pub partner: Body,
    /// Normal approach speed of i relative to j, m/s (> 0).
    pub normal_speed: f64,
    /// Initial tangential velocity of i along +x, m/s.
    pub tangential_speed: f64,
    /// Initial angular velocity of i, rad/s (needs a rotating integrator if non-zero).
    pub spin: DVec3,
    /// Initial angular velocity of a mobile partner, rad/s.
    pub partner_spin: DVec3,
    /// Gravity, m/s² (usually zero for restitution measurements).
    pub gravity: DVec3,
    /// Time step, s; must satisfy dt ≤ t_c/10 ([`check_time_step`]).
    pub dt: f64,
    /// Where the contact onset falls inside a step, in [0, 1): the initial gap is
    /// `onset_phase · normal_speed · dt`. 0 aligns the onset with a step boundary, which hides
    /// the onset error every real contact has.
    pub onset_phase: f64,
    /// Steps after which the run gives up, whether or not the spheres separated.
    pub max_steps: usize,
    /// Free-flight steps run after separation before the outgoing velocities are read (lets
    /// multi-step schemes flush the contact from their history).
    pub tail_steps: usize,
    /// Keep the force–time curve and the energy trace.
    pub record: bool,
}

impl Impact {
    /// A normal impact with defaults: no tangential speed, spin or gravity, onset phase 0.5,
    /// 20 tail steps, no recording, at most 10⁷ steps.
    pub fn normal(
        geometry: Geometry,
        body: Body,
        partner: Body,
        normal_speed: f64,
        dt: f64,
    ) -> Self {
        Self {
            geometry,
            body,
            partner,
            normal_speed,
            tangential_speed: 0.0,
            spin: DVec3::ZERO,
            partner_spin: DVec3::ZERO,
            gravity: DVec3::ZERO,
            dt,
            onset_phase: 0.5,
            max_steps: 10_000_000,
            tail_steps: 20,
            record: false,
        }
    }

    /// An oblique impact at `angle` (rad, from the normal) with speed `speed` (m/s).
    pub fn oblique(
        geometry: Geometry,
        body: Body,
        partner: Body,
        speed: f64,
        angle: f64,
        dt: f64,
    ) -> Self {
        let mut s = Self::normal(geometry, body, partner, speed * angle.cos(), dt);
        s.tangential_speed = speed * angle.sin();
        s
    }

    /// Effective mass and radius of the pair.
    pub fn effective(&self) -> tamis_contact::Effective {
        crate::two_body::effective(self.geometry, &self.body, &self.partner)
    }

    /// Runs the impact with integrator `integ` and contact model `model`.
    ///
    /// # Errors
    /// - [`HarnessError::TimeStep`] when dt > t_c/10 (t_c from the model at this impact speed),
    ///   naming both values;
    /// - [`HarnessError::Core`] for a non-positive speed or an onset phase outside [0, 1),
    ///   [`HarnessError::Body`] for a bad body;
    /// - [`HarnessError::RotationRequired`] for a frictional model with a translation-only
    ///   integrator;
    /// - [`HarnessError::NoSeparation`] when the spheres have not separated after `max_steps`.
    pub fn run<I: Integrator, M: ContactModel>(
        &self,
        integ: I,
        model: M,
    ) -> Result<ImpactResult, HarnessError> {
        tamis_core::check_positive("normal impact speed (m/s)", self.normal_speed)?;
        // Phase 1 is phase 0 one step later: half-open keeps each onset once.
        tamis_core::check_interval(
            "onset phase",
            self.onset_phase,
            Included(0.0),
            Excluded(1.0),
        )?;
        let eff = self.effective();
        let t_c = model.contact_time(&eff, self.normal_speed);
        check_time_step(self.dt, t_c)?;
        let dt = self.dt;

        let gap = self.onset_phase * self.normal_speed * dt;
        let sum = self.body.radius
            + if self.geometry == Geometry::SpherePlane {
                0.0
            } else {
                self.partner.radius
            };
        let v_i = DVec3::new(self.tangential_speed, 0.0, -self.normal_speed);
        let mut sys = TwoBody::new(
            self.geometry,
            self.body,
            self.partner,
            model,
            integ,
            self.gravity,
            (DVec3::new(0.0, 0.0, sum + gap), v_i, self.spin),
            (DVec3::ZERO, self.partner_spin),
        )?;
        // Relative gravity: zero when both spheres fall together.
        let g_rel = if self.geometry.partner_moves() {
            DVec3::ZERO
        } else {
            self.gravity
        };

        let mut out = ImpactResult {
            contact_point_velocity_before: sys.contact_point_velocity(),
            velocity_before: sys.vel[0],
            omega_before: self.spin,
            energy_before: sys.energy(),
            ..ImpactResult::default()
        };
        let e0 = out.energy_before;
        let mut prev_overlap = sys.overlap();
        let mut prev_time = 0.0;
        let mut prev_v_rel = sys.relative_velocity();
        let mut t_on = None;
        let mut t_off = None;
        // The last two non-zero force samples, for extrapolating the end of the force.
        let mut touched = false;
        let mut force_ended = false;
        let mut f_last: Option<(f64, f64)> = None;
        let mut f_prev: Option<(f64, f64)> = None;
        let mut f_end = None;
        let mut tail = 0usize;
        let mut v_before_rel = None;

        for step in 0..self.max_steps {
            let f = sys.step(dt);
            let fnorm = f.contact.normal_force;
            if fnorm != 0.0 {
                out.max_force = out.max_force.max(fnorm.abs());
                if !force_ended {
                    touched = true;
                    f_prev = f_last;
                    f_last = Some((f.time, fnorm));
                }
            } else if touched && !force_ended {
                force_ended = true;
                // The force vanished while the spheres still overlap (LSD with the fix (3.33),
                // Walton–Braun unloading): extrapolate the last two positive samples to zero.
                // Otherwise it ended with the overlap, and the geometric end is used.
                if f.overlap > 0.0
                    && let (Some((t1, f1)), Some((t2, f2))) = (f_prev, f_last)
                    && f2 > 0.0
                    && f1 > f2
                {
                    f_end = Some((t2 + f2 * (t2 - t1) / (f1 - f2)).clamp(t2, f.time));
                }
            }
            out.max_overlap = out.max_overlap.max(f.overlap);
            if self.record {
                out.curve.push(ForceSample {
                    time: f.time,
                    overlap: f.overlap,
                    normal_force: fnorm,
                    tangential_force: f.contact.tangential_force.length(),
                });
            }
            let overlap = sys.overlap();
            let time = sys.time;
            if t_on.is_none() && prev_overlap <= 0.0 && overlap > 0.0 {
                let s = -prev_overlap / (overlap - prev_overlap);
                let t = prev_time + s * (time - prev_time);
                t_on = Some(t);
                v_before_rel = Some(prev_v_rel + g_rel * (t - prev_time));
            }
            if t_on.is_some() && t_off.is_none() && prev_overlap > 0.0 && overlap <= 0.0 {
                let s = prev_overlap / (prev_overlap - overlap);
                t_off = Some(prev_time + s * (time - prev_time));
            }
            if self.record {
                out.energy.push(EnergySample {
                    time,
                    kinetic: sys.kinetic_energy(),
                    potential: sys.potential_energy(),
                    elastic: sys.elastic_energy(),
                });
            }
            if e0 > 0.0 {
                out.max_energy_gain = out.max_energy_gain.max((sys.energy() - e0) / e0);
            }
            prev_overlap = overlap;
            prev_time = time;
            prev_v_rel = sys.relative_velocity();
            out.steps = step + 1;
            if t_off.is_some() && force_ended {
                if tail >= self.tail_steps {
                    out.separated = true;
                    break;
                }
                tail += 1;
            }
        }
        if !out.separated {
            return Err(HarnessError::NoSeparation {
                steps: self.max_steps,
                overlap: sys.overlap(),
            });
        }
        let (t_on, t_off) = (t_on.unwrap_or(0.0), t_off.unwrap_or(0.0));
        let since = sys.time - t_off;
        let n = DVec3::Z;
        let v_in = v_before_rel.unwrap_or(out.velocity_before);
        let v_out = sys.relative_velocity() - g_rel * since;
        out.overlap_time = t_off - t_on;
        out.contact_time = f_end.unwrap_or(t_off) - t_on;
        out.restitution = -v_out.dot(n) / v_in.dot(n);
        out.velocity_after = sys.vel[0] - self.gravity * since;
        out.omega_after = if I::ROTATION {
            sys.omega[0]
        } else {
            DVec3::ZERO
        };
        if sys.geometry.partner_moves() {
            out.partner_velocity_after = sys.vel[1] - self.gravity * since;
            if I::ROTATION {
                out.partner_omega_after = sys.omega[1];
            }
        }
        out.contact_point_velocity_after = sys.contact_point_velocity() - g_rel * since;
        let vt_in = out.contact_point_velocity_before.x;
        out.tangential_restitution = if vt_in != 0.0 {
            -out.contact_point_velocity_after.x / vt_in
        } else {
            f64::NAN
        };
        out.energy_after = sys.energy();
        out.t_on = t_on;
        Ok(out)
    }
}

/// One force sample (at the scheme's force-evaluation time).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ForceSample {
    /// Time, s.
    pub time: f64,
    /// Overlap at the force evaluation, m (≤ 0 when apart).
    pub overlap: f64,
    /// Normal force, N (positive = repulsive).
    pub normal_force: f64,
    /// Magnitude of the tangential force, N.
    pub tangential_force: f64,
}

/// One energy sample after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct EnergySample {
    /// Time, s.
    pub time: f64,
    /// Kinetic energy (translation + rotation), J.
    pub kinetic: f64,
    /// Gravitational potential energy, J.
    pub potential: f64,
    /// Elastic energy stored in the contact, J.
    pub elastic: f64,
}

impl EnergySample {
    /// Total energy, J.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.elastic
    }
}

/// What an impact measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImpactResult {
    /// Whether the spheres separated (always true in an `Ok` result).
    pub separated: bool,
    /// Steps run.
    pub steps: usize,
    /// Normal restitution e_n = −(V_ij·n)_out / (V_ij·n)_in (thesis (3.32) definition).
    pub restitution: f64,
    /// Tangential restitution of the contact point, e_t = −(V_r·x)_out / (V_r·x)_in (NaN for a
    /// normal impact without spin).
    pub tangential_restitution: f64,
    /// Duration of a non-zero normal force, s (interpolated at both ends): (3.30) for the LSD
    /// as printed, (3.35) for Walton–Braun.
    pub contact_time: f64,
    /// Duration of geometric overlap δ > 0, s (interpolated at both ends).
    pub overlap_time: f64,
    /// Time at which the overlap began, s.
    pub t_on: f64,
    /// Largest overlap seen at a force evaluation, m.
    pub max_overlap: f64,
    /// Largest |F_n|, N.
    pub max_force: f64,
    /// Velocity of i before the impact, m/s.
    pub velocity_before: DVec3,
    /// Velocity of i after the impact (gravity since separation removed), m/s.
    pub velocity_after: DVec3,
    /// Angular velocity of i before, rad/s.
    pub omega_before: DVec3,
    /// Angular velocity of i after, rad/s.
    pub omega_after: DVec3,
    /// Velocity of a mobile partner after, m/s.
    pub partner_velocity_after: DVec3,
    /// Angular velocity of a mobile partner after, rad/s.
    pub partner_omega_after: DVec3,
    /// Contact-point relative velocity (3.2) before, m/s.
    pub contact_point_velocity_before: DVec3,
    /// Contact-point relative velocity after, m/s.
    pub contact_point_velocity_after: DVec3,
    /// Total energy before, J.
    pub energy_before: f64,
    /// Total energy after, J.
    pub energy_after: f64,
    /// Largest (E(t) − E_before)/E_before over the run.
    pub max_energy_gain: f64,
    /// Force–time curve (when recording).
    pub curve: Vec<ForceSample>,
    /// Energy trace (when recording).
    pub energy: Vec<EnergySample>,
}

impl ImpactResult {
    /// Incident angle of the contact point, atan(|V_t| / |V_n|), rad (Chung & Ooi 2011 Fig. 9).
    pub fn incident_angle(&self) -> f64 {
        let v = self.contact_point_velocity_before;
        v.x.hypot(v.y).atan2(-v.z)
    }

    /// Rebound angle of the contact point, atan(V_t / V_n) after (signed: negative when the
    /// contact point reverses), rad.
    pub fn rebound_angle(&self) -> f64 {
        let v = self.contact_point_velocity_after;
        v.x.atan2(v.z)
    }

    /// Rebound angle of the centre of mass, atan(v_x / v_z) after, rad.
    pub fn rebound_angle_centre(&self) -> f64 {
        self.velocity_after.x.atan2(self.velocity_after.z)
    }

    /// Fraction of the incoming energy lost, 1 − E_after/E_before.
    pub fn energy_loss(&self) -> f64 {
        1.0 - self.energy_after / self.energy_before
    }
}

/// Statistics of an impact repeated over contact-onset phases (see [`Impact::run_phases`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PhaseStats {
    /// Number of runs.
    pub runs: usize,
    /// Mean restitution.
    pub mean_restitution: f64,
    /// Smallest restitution.
    pub min_restitution: f64,
    /// Largest restitution.
    pub max_restitution: f64,
    /// Mean contact time, s.
    pub mean_contact_time: f64,
    /// Shortest contact time, s.
    pub min_contact_time: f64,
    /// Longest contact time, s.
    pub max_contact_time: f64,
}

impl PhaseStats {
    /// Bias of the restitution, `mean − e_ref`.
    pub fn restitution_bias(&self, e_ref: f64) -> f64 {
        self.mean_restitution - e_ref
    }

    /// Worst per-collision restitution error, `max |e − e_ref|`.
    pub fn restitution_spread(&self, e_ref: f64) -> f64 {
        (self.max_restitution - e_ref)
            .abs()
            .max((self.min_restitution - e_ref).abs())
    }

    /// Relative bias of the contact time, `mean/t_ref − 1`.
    pub fn contact_time_bias(&self, t_ref: f64) -> f64 {
        self.mean_contact_time / t_ref - 1.0
    }

    /// Worst relative per-collision contact-time error.
    pub fn contact_time_spread(&self, t_ref: f64) -> f64 {
        (self.max_contact_time / t_ref - 1.0)
            .abs()
            .max((self.min_contact_time / t_ref - 1.0).abs())
    }
}

impl Impact {
    /// Runs the impact `n` times with the contact onset at phases (k + ½)/n of a step and with
    /// t_c/dt shifted by u_k ∈ [0, 1) (golden-ratio sequence; dt_k = dt / (1 + u_k dt/t_c),
    /// t_c from the model), so that both the start and the end of the contact fall at every
    /// phase within a step, as they do in a real simulation.
    ///
    /// Why both: a dashpot makes the force jump at the onset (by ν_n v_0 for the LSD), an O(dt)
    /// impulse error of either sign depending on the onset phase. With t_c/dt an integer the
    /// LSD's end jump cancels it exactly, which hides the error; averaged over phases it
    /// mostly cancels too, so the mean is the scheme's **bias** and the min/max its
    /// per-collision **spread**.
    ///
    /// # Errors
    /// As [`Impact::run`], or [`HarnessError::Core`] for `n = 0`.
    pub fn run_phases<I: Integrator, M: ContactModel + Clone>(
        &self,
        integ: I,
        model: M,
        n: usize,
    ) -> Result<PhaseStats, HarnessError> {
        tamis_core::check_count("number of onset phases", n, 1, usize::MAX)?;
        let t_c = model.contact_time(&self.effective(), self.normal_speed);
        let mut st = PhaseStats {
            runs: n,
            min_restitution: f64::INFINITY,
            max_restitution: f64::NEG_INFINITY,
            min_contact_time: f64::INFINITY,
            max_contact_time: f64::NEG_INFINITY,
            ..PhaseStats::default()
        };
        for k in 0..n {
            let mut imp = *self;
            imp.onset_phase = (k as f64 + 0.5) / n as f64;
            let u = (k as f64 * 0.618_033_988_749_894_9).fract();
            if t_c.is_finite() && t_c > 0.0 {
                imp.dt = self.dt / (1.0 + u * self.dt / t_c);
            }
            let r = imp.run(integ.clone(), model.clone())?;
            st.mean_restitution += r.restitution / n as f64;
            st.min_restitution = st.min_restitution.min(r.restitution);
            st.max_restitution = st.max_restitution.max(r.restitution);
            st.mean_contact_time += r.contact_time / n as f64;
            st.min_contact_time = st.min_contact_time.min(r.contact_time);
            st.max_contact_time = st.max_contact_time.max(r.contact_time);
        }
        Ok(st)
    }
}
