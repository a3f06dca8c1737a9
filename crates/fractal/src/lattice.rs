//! The world lattice that keys every terrain vertex's random number.
//!
//! A terrain covers an unbounded plane of **root squares**, each one unit of the lattice
//! wide: root `(rx, rz)` spans `[rx, rx + 1] x [rz, rz + 1]`. A vertex created `l` levels
//! below the roots sits on the level-`l` grid, at integer indices `(i, j)` (so at
//! `(i, j) / 2^l`), and its lattice coordinates are those indices in units of
//! `2^-LATTICE_BITS`: `(i << (LATTICE_BITS - l), j << (LATTICE_BITS - l))`. The
//! coordinates of a point do not depend on the level it is looked at, so an edge shared by
//! two triangles, two tiles or two root squares gets one key, and one displacement.

use crate::schedule::keyed_gaussian;

/// Bits of a lattice coordinate below one root square's side: the deepest level a terrain
/// can reach.
pub const LATTICE_BITS: u32 = 32;

/// Root squares are indexed in `[-MAX_ROOT, MAX_ROOT)` along each axis, so every lattice
/// coordinate fits an `i64` with room to spare.
pub const MAX_ROOT: i64 = 1 << 30;

/// The resolution of the unit-square keys that terrains had before the world lattice:
/// `2^16` units a side. Edges of root `(0, 0)` whose ends lie on that grid keep those keys
/// (and so their heights, bit for bit).
const UNIT_KEY_BITS: u32 = 16;

/// A word in the keys of edges off the unit-square grid, so they cannot be read as a
/// unit-square key.
const WORLD_KEY_TAG: u64 = 0x776f_726c_645f_6b79;

/// A point of the lattice: `(x, z)` in units of `2^-LATTICE_BITS` of a root side.
pub(crate) type LatticePoint = (i64, i64);

/// The lattice point of vertex `(i, j)` of the level-`level` grid.
#[inline]
pub(crate) fn lattice_point(level: u32, i: i64, j: i64) -> LatticePoint {
    let shift = LATTICE_BITS - level;
    (i << shift, j << shift)
}

/// The unit-square key of a point of root `(0, 0)` on the `2^16` grid: x in the high word,
/// z in the low one.
#[inline]
fn unit_key((x, z): LatticePoint) -> Option<u64> {
    let fine = (1i64 << (LATTICE_BITS - UNIT_KEY_BITS)) - 1;
    let side = 1i64 << LATTICE_BITS;
    let inside = (0..=side).contains(&x) && (0..=side).contains(&z);
    (inside && x & fine == 0 && z & fine == 0).then(|| {
        let shift = LATTICE_BITS - UNIT_KEY_BITS;
        ((x >> shift) as u64) << 32 | (z >> shift) as u64
    })
}

/// The standard Gaussian of the midpoint created at `level` on the edge from `a` to `b`
/// (for a root corner, `level` 0 and `a == b`). Symmetric in the ends.
#[inline]
pub(crate) fn edge_gaussian(seed: u64, level: u32, a: LatticePoint, b: LatticePoint) -> f64 {
    let level = u64::from(level);
    if let (Some(ka), Some(kb)) = (unit_key(a), unit_key(b)) {
        return keyed_gaussian(seed, &[level, ka.min(kb), ka.max(kb)]);
    }
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    keyed_gaussian(
        seed,
        &[
            level,
            WORLD_KEY_TAG,
            lo.0 as u64,
            lo.1 as u64,
            hi.0 as u64,
            hi.1 as u64,
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_square_points_keep_their_keys() {
        // Vertex (3, 5) of a level-4 terrain: the old key put 3 << 12 over 5 << 12.
        let p = lattice_point(4, 3, 5);
        assert_eq!(unit_key(p), Some((3u64 << 12) << 32 | 5 << 12));
        assert_eq!(unit_key(lattice_point(0, 1, 1)), Some(1 << 48 | 1 << 16));
        // Off the 2^16 grid, or outside root (0, 0): world keys.
        assert_eq!(unit_key(lattice_point(17, 1, 0)), None);
        assert_eq!(unit_key(lattice_point(0, -1, 0)), None);
        assert_eq!(unit_key(lattice_point(1, 3, 0)), None);
    }

    #[test]
    fn edge_keys_are_symmetric_and_level_free() {
        let (a, b) = (lattice_point(3, -9, 4), lattice_point(3, -7, 6));
        assert_eq!(edge_gaussian(5, 3, a, b), edge_gaussian(5, 3, b, a));
        // The same edge named from a finer grid's indices.
        let (fa, fb) = (lattice_point(5, -36, 16), lattice_point(5, -28, 24));
        assert_eq!(edge_gaussian(5, 3, a, b), edge_gaussian(5, 3, fa, fb));
        assert_ne!(edge_gaussian(5, 3, a, b), edge_gaussian(5, 4, a, b));
    }
}
