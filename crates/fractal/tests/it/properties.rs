//! Properties of the generators for arbitrary parameters (proptest).

use proptest::prelude::*;
use texfrac_fractal::{
    Schedule, Terrain, TerrainParams, exact_fbm_1d, hurst_variogram, midpoint_1d, midpoint_2d,
};

fn schedule() -> impl Strategy<Value = Schedule> {
    prop_oneof![Just(Schedule::Paper), Just(Schedule::Exact)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The parallel grid fill is the paper's triangle recursion, bit for bit, and a
    /// deeper terrain keeps the shallower one's heights at its vertices.
    #[test]
    fn terrain_is_the_recursion_and_refines(
        levels in 1u32..=5, h in 0.01f64..0.99, sigma in 0.0f64..10.0,
        s in schedule(), seed in any::<u64>(),
    ) {
        let p = TerrainParams { levels, h, sigma, schedule: s, seed };
        let t = Terrain::generate(&p).unwrap();
        prop_assert_eq!(&t, &Terrain::by_recursion(&p).unwrap());
        let deeper = Terrain::generate(&TerrainParams { levels: levels + 1, ..p }).unwrap();
        let (w, w2) = (t.side(), deeper.side());
        for j in 0..w {
            for i in 0..w {
                prop_assert_eq!(t.heights()[j * w + i], deeper.heights()[2 * j * w2 + 2 * i]);
            }
        }
        prop_assert!(t.heights().iter().all(|v| v.is_finite()));
    }

    /// Every generator is linear in sigma (same seed, same Gaussians).
    #[test]
    fn generators_scale_with_sigma(
        levels in 1u32..=8, h in 0.01f64..0.99, sigma in 0.001f64..100.0,
        s in schedule(), seed in any::<u64>(),
    ) {
        let close = |a: &[f64], b: &[f64]| {
            a.iter().zip(b).all(|(x, y)| (x - sigma * y).abs() <= 1e-12 * (1.0 + x.abs()) * 10.0)
        };
        prop_assert!(close(
            &midpoint_1d(levels, h, sigma, s, seed).unwrap(),
            &midpoint_1d(levels, h, 1.0, s, seed).unwrap()
        ));
        prop_assert!(close(
            &exact_fbm_1d(levels, h, sigma, seed).unwrap(),
            &exact_fbm_1d(levels, h, 1.0, seed).unwrap()
        ));
        let l2 = levels.min(5);
        prop_assert!(close(
            &midpoint_2d(l2, h, sigma, s, seed).unwrap(),
            &midpoint_2d(l2, h, 1.0, s, seed).unwrap()
        ));
    }

    /// Shape and determinism: 2^L + 1 finite samples, the exact generator starts at 0, and
    /// the same arguments give the same bits.
    #[test]
    fn traces_are_well_formed(levels in 1u32..=10, h in 0.01f64..0.99, seed in any::<u64>()) {
        let a = exact_fbm_1d(levels, h, 1.0, seed).unwrap();
        prop_assert_eq!(a.len(), (1 << levels) + 1);
        prop_assert_eq!(a[0], 0.0);
        prop_assert!(a.iter().all(|v| v.is_finite()));
        prop_assert_eq!(&a, &exact_fbm_1d(levels, h, 1.0, seed).unwrap());
        let m = midpoint_1d(levels, h, 1.0, Schedule::Paper, seed).unwrap();
        prop_assert_eq!(&m, &midpoint_1d(levels, h, 1.0, Schedule::Paper, seed).unwrap());
    }

    /// The variogram estimate does not depend on offset or scale.
    #[test]
    fn estimator_is_affine_invariant(seed in any::<u64>(), a in 0.01f64..100.0, b in -100.0f64..100.0) {
        let x = exact_fbm_1d(8, 0.4, 1.0, seed).unwrap();
        let y: Vec<f64> = x.iter().map(|v| a * v + b).collect();
        prop_assert!((hurst_variogram(&x) - hurst_variogram(&y)).abs() < 1e-9);
    }

    /// Bad parameters are refused, never a panic.
    #[test]
    fn bad_parameters_are_errors(h in prop_oneof![Just(0.0), Just(1.0), Just(f64::NAN), -5.0f64..0.0, 1.0f64..5.0],
                                 levels in 0u32..40) {
        prop_assert!(midpoint_1d(levels.max(1), h, 1.0, Schedule::Exact, 0).is_err());
        prop_assert!(exact_fbm_1d(levels.max(1), h, 1.0, 0).is_err());
        let p = TerrainParams { levels: levels.max(1), h, sigma: 1.0, schedule: Schedule::Paper, seed: 0 };
        prop_assert!(Terrain::generate(&p).is_err());
        if levels == 0 || levels > 24 {
            prop_assert!(midpoint_1d(levels, 0.5, 1.0, Schedule::Exact, 0).is_err());
        }
        prop_assert!(midpoint_1d(3, 0.5, -1.0, Schedule::Exact, 0).is_err());
    }
}
