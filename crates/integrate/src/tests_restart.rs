//! Unit tests of [`Integrator::save`] / [`Integrator::load`]: a run saved, encoded with bincode,
//! decoded, loaded into a fresh integrator and continued equals the uninterrupted run bit for bit.

use glam::DVec3;

use crate::*;

/// The engine-side columns of a small test system.
#[derive(Clone, Debug)]
struct Cols {
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    omega: Vec<DVec3>,
    acc: Vec<DVec3>,
    alpha: Vec<DVec3>,
}

impl Cols {
    fn new(rot: bool) -> Self {
        let mut c = Cols {
            pos: Vec::new(),
            vel: Vec::new(),
            omega: Vec::new(),
            acc: Vec::new(),
            alpha: Vec::new(),
        };
        for k in 0..6 {
            c.add(k, rot);
        }
        c
    }

    /// Appends particle `k` with distinct initial data and its force-time accelerations.
    fn add(&mut self, k: usize, rot: bool) {
        let f = k as f64;
        self.pos.push(DVec3::new(1.0 + 0.1 * f, -0.3 * f, 0.2));
        self.vel.push(DVec3::new(0.0, 0.5, -0.1 * f));
        if rot {
            self.omega.push(DVec3::new(0.3 * f, -1.0, 0.7));
        }
        let (a, al) = force(self.pos[k], self.vel[k], self.omega.get(k).copied(), k);
        self.acc.push(a);
        self.alpha.push(al);
    }

    fn swap_remove(&mut self, i: usize) {
        self.pos.swap_remove(i);
        self.vel.swap_remove(i);
        if !self.omega.is_empty() {
            self.omega.swap_remove(i);
        }
        self.acc.swap_remove(i);
        self.alpha.swap_remove(i);
    }

    fn bits(&self) -> Vec<u64> {
        [&self.pos, &self.vel, &self.omega, &self.acc, &self.alpha]
            .into_iter()
            .flat_map(|c| c.iter().flat_map(|v| v.to_array().map(f64::to_bits)))
            .collect()
    }
}

/// A nonlinear force coupling translation and rotation: an anharmonic spring with a dashpot, a
/// "contact" that switches on below z = 0, and a rolling-friction-like torque.
fn force(x: DVec3, v: DVec3, w: Option<DVec3>, k: usize) -> (DVec3, DVec3) {
    let mut a = -x * (1.0 + 0.2 * x.length_squared()) - 0.3 * v;
    if x.z < 0.0 {
        a.z -= 50.0 * x.z + 0.5 * v.z;
    }
    let al = match w {
        Some(w) => {
            a += 0.05 * w.cross(v);
            -0.4 * w + 0.1 * x.cross(v) + DVec3::splat(0.01 * k as f64)
        }
        None => DVec3::ZERO,
    };
    (a, al)
}

fn run<I: Integrator>(integ: &mut I, c: &mut Cols, steps: usize, dt: f64) {
    let tags: Vec<usize> = (0..c.acc.len()).collect();
    run_tagged(integ, c, &tags, steps, dt);
}

/// [`run`] where particle `i` is the one first created as `tags[i]` (for its force).
fn run_tagged<I: Integrator>(integ: &mut I, c: &mut Cols, tags: &[usize], steps: usize, dt: f64) {
    for _ in 0..steps {
        let mut st = State {
            pos: &mut c.pos,
            vel: &mut c.vel,
            omega: &mut c.omega,
        };
        integ.predict(&mut st, dt);
        for i in 0..c.acc.len() {
            let (a, al) = force(st.pos[i], st.vel[i], st.omega.get(i).copied(), tags[i]);
            c.acc[i] = a;
            c.alpha[i] = al;
        }
        integ.correct(&mut st, &c.acc, &c.alpha, dt);
    }
}

/// Runs 80 steps, replaces a particle and appends a fresh one (never stepped: Störmer's NaN
/// start-up marker must survive the round trip), then compares 120 more steps uninterrupted,
/// after save → bincode → load, and after a naive restart that pushes the last accelerations.
/// Returns whether the naive restart also matched.
fn restart_is_exact<I: Integrator + Default>() -> bool {
    let dt = 0.01;
    let mut c = Cols::new(I::ROTATION);
    let mut a = I::default();
    for i in 0..c.acc.len() {
        a.push(c.acc[i], c.alpha[i]);
    }
    run(&mut a, &mut c, 80, dt);
    a.swap_remove(1);
    c.swap_remove(1);
    let k = c.acc.len();
    c.add(k, I::ROTATION);
    a.push(c.acc[k], c.alpha[k]);

    let bytes = tamis_core::encode(&a.save()).unwrap();
    let saved_cols = c.clone();
    run(&mut a, &mut c, 120, dt);

    let mut b = I::default();
    b.load(tamis_core::decode(&bytes).unwrap()).unwrap();
    assert_eq!(b.len(), saved_cols.acc.len(), "{}", I::NAME);
    let mut cb = saved_cols.clone();
    run(&mut b, &mut cb, 120, dt);
    assert_eq!(
        c.bits(),
        cb.bits(),
        "{} rotation {}: restart differs",
        I::NAME,
        I::ROTATION
    );
    assert!(c.pos.iter().all(|p| p.is_finite()));

    let mut naive = I::default();
    for i in 0..saved_cols.acc.len() {
        naive.push(saved_cols.acc[i], saved_cols.alpha[i]);
    }
    let mut cn = saved_cols;
    run(&mut naive, &mut cn, 120, dt);
    c.bits() == cn.bits()
}

fn all_schemes<const ROT: bool>() {
    // Velocity Verlet's state is the last acceleration, so even a naive restart is exact, and
    // Gear 3's (a dt²/2) nearly so; the other schemes keep state the engine cannot see, which
    // only save/load carries over.
    assert!(restart_is_exact::<VelocityVerlet<HalfStep, ROT>>());
    assert!(restart_is_exact::<VelocityVerlet<FullStep, ROT>>());
    restart_is_exact::<Gear<3, ROT>>();
    assert!(!restart_is_exact::<Stormer<ROT>>());
    assert!(!restart_is_exact::<Gear<4, ROT>>());
    assert!(!restart_is_exact::<Gear<5, ROT>>());
    assert!(!restart_is_exact::<Gear<6, ROT>>());
}

#[test]
fn save_load_continues_bit_for_bit_without_rotation() {
    all_schemes::<false>();
}

#[test]
fn save_load_continues_bit_for_bit_with_rotation() {
    all_schemes::<true>();
}

/// An integrator of six particles, stepped ten times with dt = 0.01.
fn stepped<I: Integrator + Default>() -> I {
    let mut c = Cols::new(I::ROTATION);
    let mut integ = I::default();
    for i in 0..c.acc.len() {
        integ.push(c.acc[i], c.alpha[i]);
    }
    run(&mut integ, &mut c, 10, 0.01);
    integ
}

/// Decodes `from`'s saved state as `To`'s and tries to load it into a stepped `To`; on error the
/// target must be unchanged.
fn cross_load<From: Integrator + Default, To: Integrator + Default + PartialEq>()
-> Result<(), IntegrateError> {
    let bytes = tamis_core::encode(&stepped::<From>().save()).unwrap();
    let mut to = stepped::<To>();
    let before = to.clone();
    let r = to.load(tamis_core::decode(&bytes).unwrap());
    if r.is_err() {
        assert!(to == before, "a failed load changed the state");
    }
    r
}

#[test]
fn load_rejects_state_of_another_shape() {
    // Same scheme and shape: accepted.
    assert!(cross_load::<Gear<4, true>, Gear<4, true>>().is_ok());
    assert!(cross_load::<Stormer<false>, Stormer<false>>().is_ok());
    // Rotation columns that do not match ROT.
    for e in [
        cross_load::<Gear<4, false>, Gear<4, true>>().unwrap_err(),
        cross_load::<Stormer<true>, Stormer<false>>().unwrap_err(),
        cross_load::<VelocityVerlet<HalfStep, false>, VelocityVerlet<HalfStep, true>>()
            .unwrap_err(),
    ] {
        let msg = e.to_string();
        assert!(msg.contains("rotation column"), "{msg}");
        assert!(msg.contains("6 particles"), "{msg}");
    }
    // A higher-order Gear's derivatives do not fit a lower order.
    let msg = cross_load::<Gear<6, false>, Gear<4, false>>()
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with("gear4 integrator state") && msg.contains("beyond q_3"),
        "{msg}"
    );
    // A corrupt scale: bincode writes the struct's last field, the f64 scale, as its last 8 bytes.
    let mut bytes = tamis_core::encode(&stepped::<Gear<3, false>>().save()).unwrap();
    let at = bytes.len() - 8;
    assert_eq!(bytes[at..], 0.01f64.to_le_bytes());
    bytes[at..].copy_from_slice(&f64::NAN.to_le_bytes());
    let msg = Gear::<3, false>::new()
        .load(tamis_core::decode(&bytes).unwrap())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("scale dt = NaN s"), "{msg}");
}

/// Permuting the particles between steps (integrator and columns alike) and stepping on gives
/// the permuted uninterrupted run, bit for bit.
fn permute_commutes<I: Integrator + Default>() {
    let dt = 0.01;
    let mut c = Cols::new(I::ROTATION);
    let mut a = I::default();
    for i in 0..c.acc.len() {
        a.push(c.acc[i], c.alpha[i]);
    }
    run(&mut a, &mut c, 50, dt);
    let order = [3usize, 0, 5, 1, 4, 2];
    let pick = |v: &Vec<DVec3>| -> Vec<DVec3> {
        if v.is_empty() {
            Vec::new()
        } else {
            order.iter().map(|&i| v[i]).collect()
        }
    };
    let mut cb = Cols {
        pos: pick(&c.pos),
        vel: pick(&c.vel),
        omega: pick(&c.omega),
        acc: pick(&c.acc),
        alpha: pick(&c.alpha),
    };
    let mut b = a.clone();
    b.permute(&order);
    run(&mut a, &mut c, 60, dt);
    run_tagged(&mut b, &mut cb, &order, 60, dt);
    let expect = Cols {
        pos: pick(&c.pos),
        vel: pick(&c.vel),
        omega: pick(&c.omega),
        acc: pick(&c.acc),
        alpha: pick(&c.alpha),
    };
    assert_eq!(
        expect.bits(),
        cb.bits(),
        "{} rotation {}",
        I::NAME,
        I::ROTATION
    );
}

#[test]
fn permuting_between_steps_commutes_with_stepping() {
    permute_commutes::<Stormer<false>>();
    permute_commutes::<Stormer<true>>();
    permute_commutes::<VelocityVerlet<HalfStep, true>>();
    permute_commutes::<VelocityVerlet<FullStep, false>>();
    permute_commutes::<Gear<4, true>>();
    permute_commutes::<Gear<6, false>>();
}
