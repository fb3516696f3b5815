//! Scene builders shared by the integration tests.
#![allow(dead_code)]

use tamis_core::{
    Bed, DVec3, Domain, Material, MaterialTable, ObserverConfig, PairProps, Particles, StopRule,
    System,
};

/// Material 0 = particles, 1 = bed/plane. e_pp for 0–0, e_pg for 0–1.
pub fn materials(e_pp: f64, e_pg: f64) -> MaterialTable {
    let mut t = MaterialTable::new(
        vec![Material::steel(), Material::glass()],
        PairProps::smooth(e_pp),
    )
    .unwrap();
    t.set_pair(0, 1, PairProps::smooth(e_pg)).unwrap();
    t
}

pub fn system(lx: f64, lz: f64, mats: MaterialTable, bed: Bed, parts: Particles) -> System {
    System {
        domain: Domain::laterally_periodic(lx, lx, lz).unwrap(),
        materials: mats,
        bed,
        particles: parts,
        time: 0.0,
    }
}

pub fn particle(parts: &mut Particles, id: u32, pos: DVec3, vel: DVec3, r: f64) {
    let m = Material::steel().sphere_mass(r);
    parts.push(id, pos, vel, r, m, 0);
}

/// Observers that record exits below `exit_floor_z` (m) only: no samples, no passage plane.
pub fn exits_below(exit_floor_z: f64) -> ObserverConfig {
    ObserverConfig {
        exit_floor_z,
        ..ObserverConfig::none()
    }
}

/// The default stop rule with a time cap, s.
pub fn stop_at(time_cap: f64) -> StopRule {
    StopRule {
        time_cap,
        ..StopRule::default()
    }
}
