//! Geometry of a monodisperse bed (Lominé 2007 §1.3): the trapping thresholds Φ_a, Φ_b and the
//! tetrahedral pore volume V_p that defines the crowding number N_p.

use tamis_core::{check_non_negative, check_positive};

use crate::error::AnalysisError;

/// Random close packing compacity used in the pore volume, C_RCP = 0.64 (§1.3.2).
pub const C_RCP: f64 = 0.64;

/// Geometric trapping threshold Φ_a = (2/√3 − 1)⁻¹ ≈ 6.46 (thesis (1.9)).
///
/// A sphere of diameter d just passes through the neck of three mutually touching spheres of
/// diameter D when D/d = Φ_a; above it particles can cross the whole bed.
pub fn phi_a() -> f64 {
    1.0 / (2.0 / 3f64.sqrt() - 1.0)
}

/// Φ_b = (√(3/2) − 1)⁻¹ ≈ 4.45 (thesis (1.10)): d just fits inside the tetrahedral cavity of
/// four touching spheres.
pub fn phi_b() -> f64 {
    1.0 / ((1.5f64).sqrt() - 1.0)
}

/// Solid angle at a vertex of a regular tetrahedron, Ω = 3 arccos(1/3) − π ≈ 0.551286 sr
/// (§1.3.2).
pub fn omega() -> f64 {
    3.0 * (1.0f64 / 3.0).acos() - std::f64::consts::PI
}

/// Pore volume V_p = C_RCP (D³/12)(√2 − 2Ω), m³ (unnumbered, §1.3.2): the part of the regular
/// tetrahedron of four touching bed spheres not occupied by them, times C_RCP.
/// `0.0166209 D³`.
///
/// # Errors
/// `bed_diameter` not finite and positive.
pub fn pore_volume(bed_diameter: f64) -> Result<f64, AnalysisError> {
    let d = check_positive("bed diameter D (m)", bed_diameter)?;
    Ok(C_RCP * d.powi(3) / 12.0 * (2f64.sqrt() - 2.0 * omega()))
}

/// The crowding number N_p = V / V_p with V = N π d³/6 (§1.3.2): how many tetrahedral pores the
/// N particles of diameter `d` would fill in a bed of spheres of diameter `bed_d`.
/// N_p/N = 0.0315024 at D/d = 10.
///
/// # Errors
/// A diameter not finite and positive, or `n` negative/non-finite.
pub fn crowding_number(n: f64, d: f64, bed_d: f64) -> Result<f64, AnalysisError> {
    check_non_negative("particle count N", n)?;
    let d = check_positive("particle diameter d (m)", d)?;
    Ok(n * std::f64::consts::PI * d.powi(3) / 6.0 / pore_volume(bed_d)?)
}

/// Inverse of [`crowding_number`]: the (real) number of particles N giving crowding `n_p`.
/// Round it as the experiment requires.
///
/// # Errors
/// As [`crowding_number`].
pub fn particles_for_crowding(n_p: f64, d: f64, bed_d: f64) -> Result<f64, AnalysisError> {
    let per_particle = crowding_number(1.0, d, bed_d)?;
    check_non_negative("crowding number N_p", n_p)?;
    Ok(n_p / per_particle)
}

/// Whether particles of diameter `d` can cross a bed of spheres of diameter `bed_d` without
/// geometric trapping: D/d > Φ_a (1.9).
pub fn crosses_bed(d: f64, bed_d: f64) -> bool {
    bed_d / d > phi_a()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_check_values() {
        assert!((omega() - 0.551286).abs() < 5e-7);
        assert!((pore_volume(1.0).unwrap() - 0.0166209).abs() < 5e-8);
        assert!((crowding_number(1.0, 0.1, 1.0).unwrap() - 0.0315024).abs() < 5e-8);
        assert!((crowding_number(1.0, 1.0, 16.0).unwrap() - 0.00769101).abs() < 5e-9);
        assert!((phi_a() - 6.4641).abs() < 1e-4);
        assert!((phi_b() - 4.4495).abs() < 1e-4);
    }

    #[test]
    fn table_5_1_total_volume() {
        // Lominé 2007 Table 5.1 counts both species: 400 type-1 particles at D/d = 10 give
        // 12.6; twice that is the tabulated N_p = 25.
        let np = crowding_number(400.0, 0.001, 0.01).unwrap();
        assert!((np - 12.6).abs() < 0.01, "{np}");
    }

    #[test]
    fn round_trip_and_errors() {
        for &n in &[1.0, 37.0, 1e4, 1e6] {
            let np = crowding_number(n, 1e-3, 16e-3).unwrap();
            let back = particles_for_crowding(np, 1e-3, 16e-3).unwrap();
            assert!((back - n).abs() <= 1e-12 * n, "{n} -> {np} -> {back}");
        }
        assert!(pore_volume(0.0).is_err());
        assert!(crowding_number(-1.0, 1.0, 1.0).is_err());
        assert!(crowding_number(1.0, f64::NAN, 1.0).is_err());
        assert!(crosses_bed(1.0, 10.0) && !crosses_bed(1.0, 6.0));
    }
}
