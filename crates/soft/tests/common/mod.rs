//! Scene set-up shared by the engine's integration tests.

#![allow(dead_code)]

use tamis_contact::{CundallStrack, LsdNoAttraction, PairLaw, derive::Targeting};
use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use tamis_soft::ClassLaws;

/// Bed-grain diameter, m.
pub const D: f64 = 0.016;
/// Particle radius, m.
pub const R: f64 = 0.0008;

/// Mass of one steel particle, kg.
pub fn mass() -> f64 {
    Material::steel().sphere_mass(R)
}

/// How the particles of [`lattice_scene`] are laid out and launched.
pub struct Lattice {
    /// Lattice spacing over the particle radius.
    pub spacing_over_r: f64,
    /// Clearance kept from every bed grain, m.
    pub clearance: f64,
    /// Initial velocity of the k-th particle, m/s.
    pub velocity: fn(usize) -> DVec3,
    /// Initial spin of the k-th particle, rad/s (with rotation).
    pub spin: fn(usize) -> DVec3,
}

/// A 5 D × 5 D Powell bed two grains deep in a laterally periodic box reaching `above` over its
/// top.
pub fn powell_bed(above: f64) -> (Domain, Bed) {
    let l = 5.0 * D;
    let pk = tamis_packing::generate(
        &tamis_packing::PowellParams::new(300, D, (l, l))
            .with_seed(3)
            .with_max_height(2.0 * D),
    )
    .unwrap();
    let bed: Bed = pk.to_bed(0);
    let top = bed.top().unwrap();
    (Domain::laterally_periodic(l, l, top + above).unwrap(), bed)
}

/// The bed of [`powell_bed`], and `n` particles on a lattice centred above it and reaching
/// into its top (sites overlapping a grain are skipped).
pub fn lattice_scene(n: usize, rotation: bool, lat: &Lattice) -> System {
    let l = 5.0 * D;
    let (domain, bed) = powell_bed(4.0 * D);
    let top = bed.top().unwrap();
    let materials = MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap();
    let mut p = Particles::new(rotation);
    let side = (n as f64).cbrt().ceil() as usize + 2;
    let a = lat.spacing_over_r * R;
    let mut k = 0;
    'fill: for z in 0..4 * side {
        for y in 0..side {
            for x in 0..side {
                if k == n {
                    break 'fill;
                }
                let c = DVec3::new(
                    0.5 * l + (x as f64 - 0.5 * side as f64) * a + 0.05 * R * (k % 3) as f64,
                    0.5 * l + (y as f64 - 0.5 * side as f64) * a,
                    top - 0.4 * D + z as f64 * a,
                );
                let clear = (0..bed.len()).all(|g| {
                    domain.delta(c, bed.pos[g]).length() > bed.radius[g] + R + lat.clearance
                });
                if clear {
                    p.push(k as u32, c, (lat.velocity)(k), R, mass(), 1);
                    if let Some(w) = p.omega.as_mut() {
                        w[k] = (lat.spin)(k);
                    }
                    k += 1;
                }
            }
        }
    }
    assert_eq!(k, n);
    System {
        domain,
        materials,
        bed,
        particles: p,
        time: 0.0,
    }
}

/// LSD without attraction + Cundall–Strack (k_t = 2/7 k_n, μ = 0.3): k_npg = 2e5 N/m with
/// e_pg = 0.84, k_npp = 5e5 N/m with e_pp = 0.99.
pub fn friction_laws() -> ClassLaws<LsdNoAttraction, CundallStrack> {
    let m = mass();
    let law = |k: f64, e: f64, m_ij: f64| {
        PairLaw::new(
            LsdNoAttraction::from_restitution(e, k, m_ij, Targeting::Exact).unwrap(),
            CundallStrack::new(2.0 / 7.0 * k, 0.3).unwrap(),
        )
    };
    ClassLaws {
        pg: law(2e5, 0.84, m),
        pp: law(5e5, 0.99, 0.5 * m),
    }
}
