//! Tiles of the world lattice: the same bits as the in-core terrain, shared edges between
//! tiles and root squares, and coarser levels as exact subsamples.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use texfrac_fractal::{FractalError, Schedule, Terrain, TerrainParams, Tile, TileWindow};

fn params(levels: u32, schedule: Schedule) -> TerrainParams {
    TerrainParams {
        levels,
        h: 0.75,
        sigma: 0.4,
        schedule,
        seed: 31,
    }
}

#[test]
fn tiles_equal_the_in_core_terrain_bit_for_bit() {
    let mut rng = Pcg64::seed_from_u64(4);
    for levels in 1..=12 {
        for schedule in [Schedule::Paper, Schedule::Exact] {
            let p = params(levels, schedule);
            let whole = Terrain::generate(&p).unwrap();
            let n = 1usize << levels;
            for _ in 0..6 {
                let nx = rng.random_range(1..=n.min(300));
                let nz = rng.random_range(1..=n.min(300));
                let x0 = rng.random_range(0..=n - nx);
                let z0 = rng.random_range(0..=n - nz);
                let w = TileWindow {
                    x0: x0 as i64,
                    z0: z0 as i64,
                    nx,
                    nz,
                };
                let tile = Tile::generate(&p, w).unwrap();
                for j in 0..=nz {
                    for i in 0..=nx {
                        let expected = whole.heights()[(z0 + j) * (n + 1) + x0 + i];
                        assert_eq!(
                            tile.height(i, j).to_bits(),
                            expected.to_bits(),
                            "level {levels} {w:?} vertex ({i}, {j})"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn neighbouring_root_squares_share_their_edges_and_corners() {
    let level = 7;
    let n = 1usize << level;
    let p = params(level, Schedule::Exact);
    let root = |rx: i64, rz: i64| {
        Tile::generate(&p, TileWindow::square(rx << level, rz << level, n)).unwrap()
    };
    let (a, east, north) = (root(-1, 3), root(0, 3), root(-1, 4));
    for k in 0..=n {
        assert_eq!(a.height(n, k).to_bits(), east.height(0, k).to_bits());
        assert_eq!(a.height(k, n).to_bits(), north.height(k, 0).to_bits());
    }
    // Root squares are independent of each other inside.
    assert_ne!(a.height(n / 2, n / 2), east.height(n / 2, n / 2));
}

#[test]
fn a_window_across_root_squares_is_the_union_of_its_parts() {
    let p = params(9, Schedule::Paper);
    let big = Tile::generate(&p, TileWindow::square(-300, 200, 600)).unwrap();
    for (x0, z0) in [(-300, 200), (-1, 499), (0, 512), (211, 777)] {
        let part = Tile::generate(&p, TileWindow::square(x0, z0, 23)).unwrap();
        for j in 0..=23 {
            for i in 0..=23 {
                let (bi, bj) = ((x0 + 300) as usize + i, (z0 - 200) as usize + j);
                assert_eq!(part.height(i, j).to_bits(), big.height(bi, bj).to_bits());
            }
        }
    }
}

/// Consistent levels of detail: a coarser tile is every second vertex of the finer one.
#[test]
fn a_coarser_level_is_an_exact_subsample() {
    for (x0, z0) in [(0i64, 0i64), (-40, 18), (1 << 22, -(5 << 20))] {
        let coarse_p = params(21, Schedule::Exact);
        let fine_p = params(23, Schedule::Exact);
        let coarse = Tile::generate(&coarse_p, TileWindow::square(x0, z0, 16)).unwrap();
        let fine = Tile::generate(&fine_p, TileWindow::square(4 * x0, 4 * z0, 64)).unwrap();
        for j in 0..=16 {
            for i in 0..=16 {
                assert_eq!(
                    coarse.height(i, j).to_bits(),
                    fine.height(4 * i, 4 * j).to_bits()
                );
            }
        }
    }
}

#[test]
fn deep_tiles_far_away_are_finite_and_deterministic() {
    let p = params(30, Schedule::Paper);
    let w = TileWindow::square((1i64 << 29) << 30, -(1i64 << 29) << 30, 32);
    let a = Tile::generate(&p, w).unwrap();
    assert!(a.heights().iter().all(|h| h.is_finite()));
    assert_eq!(a, Tile::generate(&p, w).unwrap());
}

#[test]
fn bad_windows_are_errors() {
    let p = params(4, Schedule::Paper);
    for w in [
        TileWindow::square(0, 0, 0),
        TileWindow::square(1 << 40, 0, 4),
        TileWindow::square(0, 0, 1 << 20),
    ] {
        let e = Tile::generate(&p, w).unwrap_err();
        assert!(matches!(e, FractalError::Window { .. }), "{e}");
        assert_eq!(e.field(), "window");
    }
    assert!(Tile::generate(&params(33, Schedule::Paper), TileWindow::square(0, 0, 1)).is_err());
}

/// `Tile::height_sd_bound` bounds the spread of heights across seeds at every vertex of a
/// window (corners, edges, centres) on either schedule, and is not loose by more than 2x
/// where the heights spread most.
#[test]
fn the_height_sd_bound_holds_across_seeds() {
    for schedule in [Schedule::Paper, Schedule::Exact] {
        let p = params(5, schedule);
        let bound = Tile::height_sd_bound(&p);
        let window = TileWindow::square(-8, 16, 40);
        let n = window.width() * window.depth();
        let (mut sum, mut squares) = (vec![0.0; n], vec![0.0; n]);
        let seeds = 400;
        for seed in 0..seeds {
            let t = Tile::generate(&TerrainParams { seed, ..p }, window).unwrap();
            for (k, h) in t.heights().iter().enumerate() {
                sum[k] += h;
                squares[k] += h * h;
            }
        }
        let sd = |k: usize| {
            let m = sum[k] / seeds as f64;
            (squares[k] / seeds as f64 - m * m).sqrt()
        };
        let widest = (0..n).map(sd).fold(0.0, f64::max);
        // 400 samples estimate an sd to about 3.5%: allow 15% over the bound.
        assert!(
            widest <= 1.15 * bound,
            "{schedule:?}: sd {widest} over {bound}"
        );
        assert!(
            widest >= 0.5 * bound,
            "{schedule:?}: sd {widest}, bound {bound}"
        );
    }
}
