//! Space-filling-curve (Morton, Z-order) ordering of particles, so that particles close in space
//! sit close in memory: the force loops' partner loads are their cache misses.

use glam::DVec3;

use crate::Domain;

/// Indices of `pos` sorted along a Morton (Z-order) curve over cells of side `cell` (m) of the
/// positions wrapped into `domain`; ties keep index order, so the order is deterministic. A
/// non-positive or non-finite `cell` is taken as 1 m.
pub fn morton_order(domain: &Domain, pos: &[DVec3], cell: f64) -> Vec<usize> {
    // Spreads the low 21 bits of x so that two zero bits separate consecutive ones.
    fn spread(x: u64) -> u64 {
        let mut x = x & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    }
    let lo = domain.lo();
    let cell = if cell > 0.0 && cell.is_finite() {
        cell
    } else {
        1.0
    };
    let key = |p: DVec3| -> u64 {
        let w = domain.wrap(p) - lo;
        let c = |x: f64| (x / cell).clamp(0.0, 2_097_151.0) as u64;
        spread(c(w.x)) | spread(c(w.y)) << 1 | spread(c(w.z)) << 2
    };
    let mut keyed: Vec<(u64, usize)> = pos.iter().enumerate().map(|(i, &p)| (key(p), i)).collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// `v` reordered so that element `k` is `v[order[k]]`.
///
/// # Panics
/// If an index of `order` is out of range of `v` (an order from [`morton_order`] over the same
/// particles never is).
pub fn permuted<T: Copy>(v: &[T], order: &[usize]) -> Vec<T> {
    order.iter().map(|&i| v[i]).collect()
}

/// Whether `order` is the identity.
pub fn is_identity(order: &[usize]) -> bool {
    order.iter().enumerate().all(|(k, &i)| k == i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_a_permutation_that_groups_neighbours_and_is_deterministic() {
        let d = Domain::laterally_periodic(1.0, 1.0, 1.0).unwrap();
        // Two clusters interleaved in index order.
        let pos: Vec<DVec3> = (0..64)
            .map(|i| {
                let base = if i % 2 == 0 { 0.1 } else { 0.8 };
                DVec3::new(base + 0.001 * f64::from(i), base, 0.5)
            })
            .collect();
        let o = morton_order(&d, &pos, 0.05);
        let mut sorted = o.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..64).collect::<Vec<_>>());
        // Each cluster is contiguous in the new order.
        let first: Vec<bool> = o.iter().map(|&i| i % 2 == 0).collect();
        assert_eq!(first.windows(2).filter(|w| w[0] != w[1]).count(), 1);
        assert_eq!(o, morton_order(&d, &pos, 0.05));
        assert!(!is_identity(&o));
        assert_eq!(permuted(&pos, &o)[0], pos[o[0]]);
        // Unwrapped images land in the same cell as their wrapped positions.
        let shifted: Vec<DVec3> = pos
            .iter()
            .map(|p| *p + DVec3::new(3.0, -2.0, 0.0))
            .collect();
        assert_eq!(morton_order(&d, &shifted, 0.05), o);
    }
}
