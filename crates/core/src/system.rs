//! The whole simulated state and its binary round trip.

use serde::{Deserialize, Serialize};

use crate::{Bed, CoreError, Domain, MaterialTable, Particles};

/// Domain, materials, fixed bed, mobile particles and the clock: everything needed to
/// restart a simulation (engines add their own per-contact history to their checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct System {
    /// The box.
    pub domain: Domain,
    /// Materials and pair properties.
    pub materials: MaterialTable,
    /// Fixed spheres.
    pub bed: Bed,
    /// Mobile spheres.
    pub particles: Particles,
    /// Simulated time, s.
    pub time: f64,
}

impl System {
    /// A validated system at time 0 ([`System::validate`]).
    ///
    /// # Errors
    /// As [`System::validate`].
    pub fn new(
        domain: Domain,
        materials: MaterialTable,
        bed: Bed,
        particles: Particles,
    ) -> Result<Self, CoreError> {
        let system = Self {
            domain,
            materials,
            bed,
            particles,
            time: 0.0,
        };
        system.validate()?;
        Ok(system)
    }

    /// Checks storage, material ids, and that every sphere lies inside the domain along its
    /// non-periodic axes.
    ///
    /// # Errors
    /// [`CoreError`] naming the first problem.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.bed.validate()?;
        self.particles.validate()?;
        crate::check_finite("system time (s)", self.time)?;
        for &m in self.bed.material.iter().chain(&self.particles.material) {
            self.materials.check_id(m)?;
        }
        for (what, positions) in [
            ("bed sphere", &self.bed.pos),
            ("particle", &self.particles.pos),
        ] {
            for (index, p) in positions.iter().enumerate() {
                if let Some(axis) = self.domain.outside_axis(*p) {
                    return Err(CoreError::OutsideDomain {
                        what,
                        index,
                        position: [p.x, p.y, p.z],
                        axis,
                    });
                }
            }
        }
        Ok(())
    }

    /// Encodes the state with bincode 2 (serde, standard configuration).
    ///
    /// # Errors
    /// [`CoreError::Codec`] if encoding fails.
    pub fn to_bincode(&self) -> Result<Vec<u8>, CoreError> {
        encode(self)
    }

    /// Decodes a state written by [`System::to_bincode`] and validates it.
    ///
    /// # Errors
    /// [`CoreError::Codec`] on malformed bytes, or a validation error.
    pub fn from_bincode(bytes: &[u8]) -> Result<Self, CoreError> {
        let s: Self = decode(bytes)?;
        s.validate()?;
        Ok(s)
    }
}

/// Encodes any serde value with bincode 2's standard configuration (used for checkpoints).
///
/// # Errors
/// [`CoreError::Codec`] if encoding fails.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, CoreError> {
    bincode::serde::encode_to_vec(value, bincode::config::standard())
        .map_err(|e| CoreError::Codec(e.to_string()))
}

/// Decodes a value written by [`encode`]; trailing bytes are an error.
///
/// # Errors
/// [`CoreError::Codec`] on malformed or trailing bytes.
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<T, CoreError> {
    let (v, used) = bincode::serde::decode_from_slice(bytes, bincode::config::standard())
        .map_err(|e| CoreError::Codec(e.to_string()))?;
    if used != bytes.len() {
        return Err(CoreError::Codec(format!(
            "{} trailing bytes after the encoded value",
            bytes.len() - used
        )));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Material, PairProps};
    use glam::DVec3;

    fn sample() -> System {
        let domain = Domain::laterally_periodic(0.1, 0.1, 0.3).unwrap();
        let materials = MaterialTable::new(
            vec![Material::steel(), Material::glass()],
            PairProps::smooth(0.84),
        )
        .unwrap();
        let mut bed = Bed::new();
        bed.push(DVec3::new(0.05, 0.05, 0.008), 0.008, 1);
        let mut particles = Particles::new(true);
        particles.push(
            7,
            DVec3::new(0.01, 0.02, 0.2),
            DVec3::new(0.1, -0.2, -1.0),
            5e-4,
            4e-6,
            0,
        );
        particles.omega.as_mut().unwrap()[0] = DVec3::new(1.0, 2.0, 3.0);
        System {
            domain,
            materials,
            bed,
            particles,
            time: 0.125,
        }
    }

    #[test]
    fn bincode_round_trip_is_exact() {
        let s = sample();
        s.validate().unwrap();
        let bytes = s.to_bincode().unwrap();
        let back = System::from_bincode(&bytes).unwrap();
        assert_eq!(s, back);
        assert!(System::from_bincode(&bytes[..bytes.len() - 3]).is_err());
    }

    #[test]
    fn outside_domain_is_named() {
        let mut s = sample();
        s.particles.pos[0].z = 0.5;
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains("particle 0"), "{e}");
        let mut s = sample();
        s.bed.material[0] = 9;
        assert!(matches!(
            s.validate(),
            Err(CoreError::UnknownMaterial { id: 9, .. })
        ));
    }
}
