//! Materials and per-pair contact properties.
//!
//! A sphere carries a [`MaterialId`]. Bulk properties (density, Young's modulus, Poisson ratio)
//! belong to the material; restitution and friction belong to a *pair* of materials
//! (Lominé 2007 §3.5.3: e_pg for particle–grain contacts, e_pp for particle–particle ones).

use std::ops::Bound::{Excluded, Included};

use serde::{Deserialize, Serialize};

use crate::CoreError;

/// Index of a material in a [`MaterialTable`].
pub type MaterialId = u16;

/// Which kind of pair a contact belongs to. The thesis parameterises contacts per class:
/// k_npg, e_pg for a mobile particle on a fixed bed grain, k_npp, e_pp between mobile particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PairClass {
    /// A mobile particle against a fixed bed grain ("pg").
    ParticleGrain,
    /// Two mobile particles ("pp").
    ParticleParticle,
}

/// Bulk properties of a material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Human-readable name, e.g. "steel".
    pub name: String,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Young's modulus E, Pa (used by the Hertz laws, thesis (3.21)).
    pub young_modulus: f64,
    /// Poisson ratio ν, dimensionless, in [-1, 0.5).
    pub poisson_ratio: f64,
}

impl Material {
    /// A material, validated.
    ///
    /// # Errors
    /// [`CoreError`] when the density or modulus is not positive or ν is outside (-1, 0.5).
    pub fn new(
        name: impl Into<String>,
        density: f64,
        young_modulus: f64,
        poisson_ratio: f64,
    ) -> Result<Self, CoreError> {
        let m = Self {
            name: name.into(),
            density,
            young_modulus,
            poisson_ratio,
        };
        m.validate()?;
        Ok(m)
    }

    /// Steel: ρ = 7800 kg/m³ (thesis §2.2), E = 210 GPa, ν = 0.3.
    pub fn steel() -> Self {
        Self {
            name: "steel".into(),
            density: 7800.0,
            young_modulus: 210e9,
            poisson_ratio: 0.3,
        }
    }

    /// Glass: ρ = 2500 kg/m³ (thesis §2.2), E = 63 GPa, ν = 0.23.
    pub fn glass() -> Self {
        Self {
            name: "glass".into(),
            density: 2500.0,
            young_modulus: 63e9,
            poisson_ratio: 0.23,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`CoreError`] naming the first bad value.
    pub fn validate(&self) -> Result<(), CoreError> {
        crate::check_positive("material density (kg/m^3)", self.density)?;
        crate::check_positive("material Young's modulus (Pa)", self.young_modulus)?;
        // Open at both ends: an isotropic solid's shear modulus diverges at nu = -1, its bulk
        // modulus at nu = 0.5.
        crate::check_interval(
            "material Poisson ratio",
            self.poisson_ratio,
            Excluded(-1.0),
            Excluded(0.5),
        )?;
        Ok(())
    }

    /// Mass of a sphere of radius `r` (m) made of this material, kg.
    pub fn sphere_mass(&self, r: f64) -> f64 {
        self.density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }
}

/// Contact properties of a pair of materials.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairProps {
    /// Normal restitution e_n in (0, 1] (thesis (3.5); e_pg = 0.84, e_pp = 0.99 by default).
    pub restitution: f64,
    /// Tangential restitution e_t in [-1, 1] (thesis (3.6); −1 = smooth spheres).
    pub tangential_restitution: f64,
    /// Coulomb friction coefficient μ ≥ 0 (thesis (3.36)); 0 disables friction.
    pub friction: f64,
}

impl PairProps {
    /// Frictionless smooth pair with restitution `e`.
    pub fn smooth(e: f64) -> Self {
        Self {
            restitution: e,
            tangential_restitution: -1.0,
            friction: 0.0,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`CoreError`] naming the first bad value.
    pub fn validate(&self) -> Result<(), CoreError> {
        crate::check_interval(
            "pair restitution e_n",
            self.restitution,
            Excluded(0.0),
            Included(1.0),
        )?;
        crate::check_in_range(
            "pair tangential restitution e_t",
            self.tangential_restitution,
            -1.0,
            1.0,
        )?;
        crate::check_non_negative("pair friction mu", self.friction)?;
        Ok(())
    }
}

/// Materials and a symmetric table of pair properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialTable {
    materials: Vec<Material>,
    /// Row-major `n × n`, symmetric.
    pairs: Vec<PairProps>,
}

impl MaterialTable {
    /// A table of `materials` where every pair starts with `default_pair`.
    ///
    /// # Errors
    /// [`CoreError`] if a material or the pair properties are invalid, or the table is empty or
    /// has more than `u16::MAX` materials.
    pub fn new(materials: Vec<Material>, default_pair: PairProps) -> Result<Self, CoreError> {
        crate::check_count(
            "number of materials",
            materials.len(),
            1,
            MaterialId::MAX as usize,
        )?;
        for m in &materials {
            m.validate()?;
        }
        default_pair.validate()?;
        let n = materials.len();
        Ok(Self {
            materials,
            pairs: vec![default_pair; n * n],
        })
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Whether the table is empty (never true for a validated table).
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The material with id `id`.
    ///
    /// # Errors
    /// [`CoreError::UnknownMaterial`].
    pub fn material(&self, id: MaterialId) -> Result<&Material, CoreError> {
        self.materials
            .get(id as usize)
            .ok_or(CoreError::UnknownMaterial {
                id,
                len: self.len(),
            })
    }

    /// All materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Pair properties of `a` and `b` (symmetric). Ids must be valid (checked by
    /// [`MaterialTable::check_id`] when state is built); an invalid id panics in debug only.
    #[inline]
    pub fn pair(&self, a: MaterialId, b: MaterialId) -> &PairProps {
        &self.pairs[a as usize * self.len() + b as usize]
    }

    /// Sets the properties of the pair (a, b) and (b, a).
    ///
    /// # Errors
    /// [`CoreError`] if an id is unknown or the properties are invalid.
    pub fn set_pair(
        &mut self,
        a: MaterialId,
        b: MaterialId,
        props: PairProps,
    ) -> Result<(), CoreError> {
        self.check_id(a)?;
        self.check_id(b)?;
        props.validate()?;
        let n = self.len();
        self.pairs[a as usize * n + b as usize] = props;
        self.pairs[b as usize * n + a as usize] = props;
        Ok(())
    }

    /// Checks that `id` exists.
    ///
    /// # Errors
    /// [`CoreError::UnknownMaterial`].
    pub fn check_id(&self, id: MaterialId) -> Result<(), CoreError> {
        self.material(id).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_table_is_symmetric_and_validated() {
        let mut t = MaterialTable::new(
            vec![Material::steel(), Material::glass()],
            PairProps::smooth(0.9),
        )
        .unwrap();
        t.set_pair(0, 1, PairProps::smooth(0.84)).unwrap();
        assert_eq!(t.pair(1, 0).restitution, 0.84);
        assert_eq!(t.pair(0, 0).restitution, 0.9);
        assert!(t.set_pair(0, 2, PairProps::smooth(0.5)).is_err());
        let e = t.set_pair(0, 1, PairProps::smooth(1.5)).unwrap_err();
        assert!(e.to_string().contains("1.5"), "{e}");
    }

    #[test]
    fn material_validation_names_the_value() {
        let e = Material::new("x", -1.0, 1e9, 0.3).unwrap_err();
        assert!(e.to_string().contains("density"), "{e}");
        let e = Material::new("x", 1.0, 1e9, 0.5).unwrap_err().to_string();
        assert_eq!(e, "material Poisson ratio = 0.5 is outside (-1, 0.5)");
        let e = PairProps::smooth(0.0).validate().unwrap_err().to_string();
        assert_eq!(e, "pair restitution e_n = 0 is outside (0, 1]");
        let e = MaterialTable::new(vec![], PairProps::smooth(0.9)).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "number of materials = 0 is outside [1, {}]",
                MaterialId::MAX
            )
        );
        let steel = Material::steel();
        let m = steel.sphere_mass(0.5e-3);
        assert!((m - 4.084e-6).abs() < 1e-8, "{m}");
    }
}
