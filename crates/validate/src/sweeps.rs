//! The shared run sets of the campaign (`shared/validation/plan.md` §2–§3: M1–M6 for soft
//! spheres, E1–E5 event-driven), per mode. Figures that plot different observables of the same
//! runs take their scenes from here, so the runs have the same keys and run once.
//!
//! Fidelity per mode:
//! - smoke: H/D 3, a 6 D base, tens of particles, one seed: the pipeline only;
//! - quick: ED at the thesis's heights; MD at H/D 8 with contacts 16× softer (t_c × 4) and
//!   dt = t_c/50 (dt × 8, the plan's §3 shortcut). Its cost in accuracy is measured by
//!   variant `k/16 dt/50` of `cargo xtask accuracy --scene` (`docs/accuracy/scene.md`): on
//!   both scenes there ⟨t⟩ stays within the t_c/200 reference's ensemble resolution for a
//!   fourteenth to a twentieth of its CPU time, which is why quick keeps it; D_∥ deviates
//!   significantly on the dilute scene, as it does for most other variants, so quick
//!   verdicts on the dispersion coefficients are screening, and figure X3 (`figures::engines`)
//!   reruns one scene at thesis stiffness and t_c/100 beside them;
//! - full: the thesis's scenes (MD at H/D 14, thesis stiffness, dt = t_c/100, the scene
//!   default that `docs/accuracy/scene.md` finds indistinguishable from t_c/200 in ⟨t⟩).

use tamis::scene::EngineKind;

use crate::registry::{Mode, Size};
use crate::scenes::Percolation;

/// The MD scene of a mode at N particles (D/d 10, thesis restitutions).
pub fn md(mode: &Mode, n: usize) -> Percolation {
    let base = Percolation::md(n, mode.base_seed);
    match mode.size {
        Size::Smoke => Percolation {
            h_over_d: 3.0,
            lateral_over_d: 6.0,
            stiffness: 1.0 / 16.0,
            dt_divisor: 50.0,
            time_cap: 4.0,
            ..base
        },
        Size::Quick => Percolation {
            h_over_d: 8.0,
            stiffness: 1.0 / 16.0,
            dt_divisor: 50.0,
            time_cap: 12.0,
            ..base
        },
        Size::Full => Percolation {
            time_cap: 20.0,
            ..base
        },
    }
}

/// The ED scene of a mode at N particles (D/d 10, thesis restitutions, H/D 14 outside smoke).
pub fn ed(mode: &Mode, n: usize) -> Percolation {
    let base = Percolation::ed(n, mode.base_seed);
    match mode.size {
        Size::Smoke => Percolation {
            h_over_d: 3.0,
            lateral_over_d: 6.0,
            time_cap: 4.0,
            ..base
        },
        _ => base,
    }
}

/// The engine-appropriate scene of a mode.
pub fn on(engine: EngineKind, mode: &Mode, n: usize) -> Percolation {
    match engine {
        EngineKind::Soft => md(mode, n),
        EngineKind::Event => ed(mode, n),
    }
}

/// M1: the N_p sweep at D/d 10 (Figs 4.4–4.6, 4.13, 4.27–4.29): crowding numbers.
pub fn m1_np(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![5.0, 20.0, 40.0],
        vec![5.0, 20.0, 40.0, 75.0, 150.0],
        vec![
            5.0, 10.0, 16.0, 20.0, 30.0, 40.0, 50.0, 60.0, 75.0, 100.0, 125.0, 157.0, 200.0, 252.0,
            300.0,
        ],
    )
}

/// M3/E3: the D/d list (Figs 4.7, 4.8, 4.14–4.17, 4.20, 4.31, 4.32).
pub fn ratios(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![7.0, 10.0, 14.0],
        vec![7.0, 10.0, 14.0, 20.0],
        vec![6.5, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0],
    )
}

/// The particle counts of the D/d and restitution sweeps (the thesis's "several N").
pub fn sweep_ns(mode: &Mode) -> Vec<usize> {
    mode.pick(vec![30], vec![1000], vec![1000, 2000])
}

/// M4/E4: the e_pg list (Figs 4.9, 4.18–4.21, 4.33, 4.34).
pub fn e_pg_list(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![0.5, 0.84, 0.95],
        vec![0.5, 0.7, 0.84, 0.95],
        vec![0.5, 0.6, 0.7, 0.8, 0.84, 0.9, 0.95],
    )
}

/// M5/E4: the e_pp list (Figs 4.10, 4.22, 4.23, 4.35, 4.36).
pub fn e_pp_list(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![0.5, 0.8, 0.99],
        vec![0.5, 0.8, 0.99],
        vec![0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99],
    )
}

/// E1: the ED N_p sweep at H/D 14 (Figs 4.12, J9).
pub fn e1_np(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![5.0, 20.0, 40.0],
        vec![5.0, 20.0, 60.0, 120.0, 175.0],
        vec![
            5.0, 10.0, 20.0, 40.0, 60.0, 80.0, 100.0, 125.0, 150.0, 175.0,
        ],
    )
}

/// The scenes of a sweep point at every seed of the round.
pub fn at_seeds(p: Percolation, mode: &Mode) -> Vec<crate::campaign::RunSpec> {
    p.seeds(&mode.seed_list())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_points_have_shared_keys() {
        let m = Mode::of(Size::Quick);
        let a = at_seeds(md(&m, 1000), &m);
        let b = at_seeds(md(&m, 1000), &m);
        assert_eq!(a[0].key(), b[0].key());
        assert_ne!(a[0].key(), a[1].key());
    }
}
