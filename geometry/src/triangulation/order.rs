//! Insertion order: biased randomized insertion order (BRIO) with Hilbert sorting in each round.
//!
//! Amenta, Choi and Rote's BRIO keeps randomized incremental construction's expected bounds while Hilbert order
//! inside each round keeps consecutive points close, so the point-location walk from the previous insertion is
//! short (CGAL's `spatial_sort` does the same: a multiscale split with ratio 1/8, Hilbert order in each part).

use rayon::prelude::*;

/// SplitMix64, for a deterministic shuffle.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// Bits per axis of the Hilbert grid.
const BITS: u32 = 21;

/// The index of a grid cell along the 3D Hilbert curve of order `BITS` (Skilling, "Programming the Hilbert curve",
/// AIP Conf. Proc. 707, 2004: axes to transposed index, then bit interleaving).
///
/// Written without branches: the bit tests of Skilling's loops are coin tosses for scattered points, and their
/// mispredictions cost more than the arithmetic. The tests check it against the branching form.
fn hilbert_key(mut x: [u32; 3]) -> u64 {
    let m = 1u32 << (BITS - 1);
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            // Bit set: invert the low bits of x[0]; clear: exchange the low bits of x[0] and x[i].
            let set = 0u32.wrapping_sub(u32::from(x[i] & q != 0));
            let t = (x[0] ^ x[i]) & p & !set;
            let x0 = x[0];
            x[i] ^= t;
            x[0] = x0 ^ (p & set) ^ t;
        }
        q >>= 1;
    }
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0;
    let mut q = m;
    while q > 1 {
        t ^= (q - 1) & 0u32.wrapping_sub(u32::from(x[2] & q != 0));
        q >>= 1;
    }
    // Interleave, most significant bit first, x[0]'s bit before x[1]'s before x[2]'s.
    let [a, b, c] = x.map(|v| spread_bits(v ^ t));
    (a << 2) | (b << 1) | c
}

/// The low 21 bits of `v` moved to every third bit (bit k to bit 3k).
fn spread_bits(v: u32) -> u64 {
    let mut x = u64::from(v) & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// Hilbert keys of the points of `subset` on a grid over their bounding box, indexed by point (others get 0).
///
/// One key per point, computed in input order: the parts of the multiscale split are random subsets of the same
/// points, so one grid serves them all, and reading the points in order (not in shuffled order) keeps the pass
/// out of the memory latency it otherwise spends most of its time on.
fn keys(points: &[[f64; 3]], subset: &[u32]) -> Vec<u64> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in subset {
        for c in 0..3 {
            lo[c] = lo[c].min(points[i as usize][c]);
            hi[c] = hi[c].max(points[i as usize][c]);
        }
    }
    let cells = f64::from((1u32 << BITS) - 1);
    let scale: [f64; 3] = std::array::from_fn(|c| {
        let extent = hi[c] - lo[c];
        if extent > 0.0 && extent.is_finite() {
            cells / extent
        } else {
            0.0
        }
    });
    points
        .par_iter()
        .with_min_len(4096)
        .map(|p| {
            // Points outside the subset's box (duplicates lost to an equal point, so inside it too) are clamped.
            let q: [u32; 3] = std::array::from_fn(|c| ((p[c] - lo[c]) * scale[c]).clamp(0.0, cells) as u32);
            hilbert_key(q)
        })
        .collect()
}

fn hilbert_sort(keys: &[u64], part: &mut [u32]) {
    let mut tagged: Vec<(u64, u32)> = part.iter().map(|&i| (keys[i as usize], i)).collect();
    // The pairs are distinct (indices are), so the parallel sort gives the sequential order exactly.
    if tagged.len() > 1 << 15 {
        tagged.par_sort_unstable();
    } else {
        tagged.sort_unstable();
    }
    for (slot, (_, i)) in part.iter_mut().zip(tagged) {
        *slot = i;
    }
}

/// Multiscale split: the first eighth recursively, the rest in Hilbert order.
fn multiscale(keys: &[u64], part: &mut [u32]) {
    const SMALL: usize = 64;
    if part.len() <= SMALL {
        hilbert_sort(keys, part);
        return;
    }
    let m = part.len() / 8;
    multiscale(keys, &mut part[..m]);
    hilbert_sort(keys, &mut part[m..]);
}

/// The insertion order of the given point indices: shuffled with a fixed seed, then BRIO rounds in Hilbert order.
pub(crate) fn brio_order(points: &[[f64; 3]], mut subset: Vec<u32>, seed: u64) -> Vec<u32> {
    let mut rng = Rng(seed);
    for i in (1..subset.len()).rev() {
        let j = (rng.next() % (i as u64 + 1)) as usize;
        subset.swap(i, j);
    }
    let keys = keys(points, &subset);
    multiscale(&keys, &mut subset);
    subset
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_keys_of_a_small_grid_are_a_permutation_along_unit_steps() {
        // On the 2^BITS grid restricted to its first 4x4x4 corner the curve visits each cell once, and consecutive
        // keys of the full curve are adjacent cells: check the first 512 cells of the curve are a connected walk.
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        for x in 0..8 {
            for y in 0..8 {
                for z in 0..8 {
                    cells.push((hilbert_key([x, y, z]), [x, y, z]));
                }
            }
        }
        cells.sort_unstable();
        let distinct: std::collections::HashSet<u64> = cells.iter().map(|c| c.0).collect();
        assert_eq!(distinct.len(), 512);
        // The first octant at this scale is exactly the first 512 keys.
        assert_eq!(cells.last().unwrap().0, 511);
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|c| w[0].1[c].abs_diff(w[1].1[c])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0], w[1]);
        }
    }

    /// Skilling's algorithm as he writes it, with branches and a bit loop: the oracle for [`hilbert_key`].
    fn branching_hilbert_key(mut x: [u32; 3]) -> u64 {
        let m = 1u32 << (BITS - 1);
        let mut q = m;
        while q > 1 {
            let p = q - 1;
            for i in 0..3 {
                if x[i] & q != 0 {
                    x[0] ^= p;
                } else {
                    let t = (x[0] ^ x[i]) & p;
                    x[0] ^= t;
                    x[i] ^= t;
                }
            }
            q >>= 1;
        }
        for i in 1..3 {
            x[i] ^= x[i - 1];
        }
        let mut t = 0;
        let mut q = m;
        while q > 1 {
            if x[2] & q != 0 {
                t ^= q - 1;
            }
            q >>= 1;
        }
        for v in x.iter_mut() {
            *v ^= t;
        }
        let mut key = 0u64;
        for b in (0..BITS).rev() {
            for v in x {
                key = (key << 1) | u64::from((v >> b) & 1);
            }
        }
        key
    }

    #[test]
    fn branch_free_keys_equal_the_branching_form() {
        let mut r = Rng(7);
        for _ in 0..100_000 {
            let x = [0, 1, 2].map(|_| (r.next() as u32) & ((1 << BITS) - 1));
            assert_eq!(hilbert_key(x), branching_hilbert_key(x), "{x:?}");
        }
        for x in [[0, 0, 0], [(1 << BITS) - 1; 3], [1, 0, (1 << BITS) - 1]] {
            assert_eq!(hilbert_key(x), branching_hilbert_key(x), "{x:?}");
        }
    }

    #[test]
    fn brio_order_is_a_deterministic_permutation() {
        let points: Vec<[f64; 3]> =
            (0..1000).map(|i| [(i % 10) as f64, (i / 10 % 10) as f64, (i / 100) as f64]).collect();
        let a = brio_order(&points, (0..1000).collect(), 1);
        let b = brio_order(&points, (0..1000).collect(), 1);
        assert_eq!(a, b);
        let mut s = a.clone();
        s.sort_unstable();
        assert_eq!(s, (0..1000).collect::<Vec<u32>>());
    }
}
