//! The default scene does not change under refactoring: `Scene::thesis_default().build()` (and a
//! smaller variant) gives bit for bit the reference system, engine choices, run settings and
//! contact time recorded below from the scene builder before it was split into steps.

use tamis::scene::{BuiltScene, Scene};

/// FNV-1a, 64 bits: a dependency-free digest of the encoded system.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The bit-level fingerprint: digest of the bincode-encoded `System` (positions, velocities,
/// radii, masses, materials, the box), the Debug strings of the choices and settings (f64
/// Debug prints the shortest string that round-trips, so equal strings mean equal bits), and
/// the derived lengths and t_c as raw bits.
fn fingerprint(b: &BuiltScene) -> (u64, String, String, [u64; 6]) {
    let bytes = bincode::serde::encode_to_vec(&b.system, bincode::config::standard())
        .expect("a System encodes");
    (
        fnv1a(&bytes),
        format!("{:?}", b.choice),
        format!("{:?}", b.config),
        [
            b.t_c.to_bits(),
            b.bed_diameter.to_bits(),
            b.particle_diameter.to_bits(),
            b.bed_top.to_bits(),
            b.receptacle_centre[0].to_bits(),
            b.receptacle_centre[1].to_bits(),
        ],
    )
}

fn small() -> Scene {
    Scene::small(3.0, 5.0, 50)
}

/// Two blobs side by side (chapter 5), frictionless, on a smaller bed.
fn two_blobs() -> Scene {
    let mut s = small();
    let mut b = s.blobs[0].clone();
    b.count = 40;
    b.diameter = 0.0016 / 1.5;
    b.seed = 7;
    s.blobs.push(b);
    s.blob_separation = Some(0.008);
    s.effects.friction = false;
    s.dt = Some(1e-7);
    s
}

type Fingerprint = (u64, &'static str, &'static str, [u64; 6]);

fn assert_matches(name: &str, b: &BuiltScene, want: Fingerprint) {
    let (hash, choice, config, bits) = fingerprint(b);
    assert_eq!(choice, want.1, "{name}: engine choices");
    assert_eq!(config, want.2, "{name}: run settings");
    assert_eq!(
        bits, want.3,
        "{name}: t_c, D, d, bed top, receptacle centre (bits)"
    );
    assert_eq!(hash, want.0, "{name}: the encoded System");
}

/// The full default: 1542 bed spheres, 1000 particles; builds in well under a second.
const DEFAULT: Fingerprint = (
    14000057533076871053,
    "RunChoice { laws: LawChoice { normal: LsdNoAttraction, tangential: CundallStrack }, scheme: VelocityVerletHalf, rotation: None, particle_contacts: true, search: \"cell-verlet-strict\", pg: PairParams { k_n: 200000.0, e_n: 0.84, k_t: None, mu: 0.3, m_ij: 1.6728352561834775e-5 }, pp: PairParams { k_n: 500000.0, e_n: 0.99, k_t: None, mu: 0.3, m_ij: 8.364176280917387e-6 }, conventions: Conventions { lever_arm: Radius, spring: Rotate } }",
    "SoftConfig { dt: 1.2849276702819414e-7, skin: 0.0004, observers: ObserverConfig { sample_interval: 0.01, passage_z: Some(0.19160316584237264), exit_floor_z: 0.0 }, stop: StopRule { time_cap: 30.0, rest_speed: 0.001, rest_time: 0.5 }, threads: 1, rest_check_interval: 0.001, rest_radius: 0.00800483809889309, gravity: DVec3(0.0, 0.0, -9.81), track_dissipation: false, stepping: Plain }",
    [
        4533702499711162504,
        4580271696400978953,
        4565021520528425773,
        4597224870608999912,
        4590429028186199163,
        4590429028186199163,
    ],
);

const SMALL: Fingerprint = (
    7981662038999671931,
    "RunChoice { laws: LawChoice { normal: LsdNoAttraction, tangential: CundallStrack }, scheme: VelocityVerletHalf, rotation: None, particle_contacts: true, search: \"cell-verlet-strict\", pg: PairParams { k_n: 200000.0, e_n: 0.84, k_t: None, mu: 0.3, m_ij: 1.6728352561834927e-5 }, pp: PairParams { k_n: 500000.0, e_n: 0.99, k_t: None, mu: 0.3, m_ij: 8.364176280917464e-6 }, conventions: Conventions { lever_arm: Radius, spring: Rotate } }",
    "SoftConfig { dt: 1.2849276702819475e-7, skin: 0.0004, observers: ObserverConfig { sample_interval: 0.01, passage_z: Some(0.015100309056497126), exit_floor_z: 0.0 }, stop: StopRule { time_cap: 30.0, rest_speed: 0.001, rest_time: 0.5 }, threads: 1, rest_check_interval: 0.001, rest_radius: 0.007976705221286842, gravity: DVec3(0.0, 0.0, -9.81), track_dissipation: false, stepping: Plain }",
    [
        4533702499711162539,
        4580255478901189595,
        4565021520528425773,
        4586935262408240724,
        4585925428558828667,
        4585925428558828667,
    ],
);

const TWO_BLOBS: Fingerprint = (
    4764865963349003235,
    "RunChoice { laws: LawChoice { normal: LsdNoAttraction, tangential: Frictionless }, scheme: VelocityVerletHalf, rotation: None, particle_contacts: true, search: \"cell-verlet-strict\", pg: PairParams { k_n: 200000.0, e_n: 0.84, k_t: None, mu: 0.3, m_ij: 1.1496439826446237e-5 }, pp: PairParams { k_n: 500000.0, e_n: 0.99, k_t: None, mu: 0.3, m_ij: 5.748219913223119e-6 }, conventions: Conventions { lever_arm: Radius, spring: Rotate } }",
    "SoftConfig { dt: 1e-7, skin: 0.0002666666666666667, observers: ObserverConfig { sample_interval: 0.01, passage_z: Some(0.015100309056497126), exit_floor_z: 0.0 }, stop: StopRule { time_cap: 30.0, rest_speed: 0.001, rest_time: 0.5 }, threads: 1, rest_check_interval: 0.001, rest_radius: 0.007976705221286842, gravity: DVec3(0.0, 0.0, -9.81), track_dissipation: false, stepping: Plain }",
    [
        4532405494449258018,
        4580255478901189595,
        4562561954651931166,
        4586935262408240724,
        4585925428558828667,
        4585925428558828667,
    ],
);

#[test]
fn the_default_scene_builds_bit_for_bit_as_before() {
    let b = Scene::thesis_default().build().unwrap();
    assert_eq!((b.system.bed.len(), b.system.particles.len()), (1542, 1000));
    assert_matches("default", &b, DEFAULT);
}

#[test]
fn smaller_variants_build_bit_for_bit_as_before() {
    assert_matches("small", &small().build().unwrap(), SMALL);
    assert_matches("two blobs", &two_blobs().build().unwrap(), TWO_BLOBS);
}
