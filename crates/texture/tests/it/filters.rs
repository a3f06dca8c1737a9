//! The filtered lookups against exact oracles: the grid's and the checker's box filter
//! against a numerical integral of the point-sampled pattern, MIP level selection for
//! known footprints, EWA on constant images, and the point lookups unchanged.

use std::sync::Arc;

use proptest::prelude::*;
use texfrac_texture::glam::{DVec2, DVec3};
use texfrac_texture::{
    Bump, Filter, Footprint, HeightTable, ImageTexture, LinearMap, SineFilter, TableFilter,
    Texture, Wrap,
};

const WRAPS: [Wrap; 3] = [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror];

thread_local! {
    /// Evaluations the adaptive integrators below have spent on this thread.
    static EVALUATIONS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Most evaluations the adaptive integrators spend on one integral (each test resets the
/// count before it integrates) before they stop halving: an integrand that is not what
/// they assume (jagged where it should be linear) then costs an inaccurate answer, which
/// the comparison reports, instead of an exponential search.
const BUDGET: u64 = 50_000_000;

/// The same for the piecewise-linear integrator, each of whose evaluations is a whole
/// inner integral.
const LINEAR_BUDGET: u64 = 100_000;

/// `integral_lo^hi f`, for an `f` that is piecewise constant with pieces longer than
/// `step`: sampled every `step`, and each change of value between two samples located by
/// bisection to the last bit (two changes between the same samples, from edges of two
/// different lines, are found one after the other), so every piece is measured exactly up
/// to rounding.
fn piecewise_integral(f: &dyn Fn(f64) -> DVec3, lo: f64, hi: f64, step: f64) -> DVec3 {
    /// `integral_x0^x1 f` where `f(x0) = v0` and `f(x1) = v1`, between two samples.
    fn between(f: &dyn Fn(f64) -> DVec3, (x0, v0): (f64, DVec3), (x1, v1): (f64, DVec3)) -> DVec3 {
        if v0 == v1 {
            return v0 * (x1 - x0);
        }
        // The first point after x0 where f is no longer v0.
        let (mut a, mut b) = (x0, x1);
        for _ in 0..64 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if f(m) == v0 { a = m } else { b = m }
        }
        v0 * (b - x0) + between(f, (b, f(b)), (x1, v1))
    }
    let n = ((hi - lo) / step).ceil().max(1.0) as usize;
    let at = |k: usize| {
        if k == n {
            hi
        } else {
            lo + (hi - lo) * k as f64 / n as f64
        }
    };
    (0..n)
        .map(|k| {
            let (x0, x1) = (at(k), at(k + 1));
            between(f, (x0, f(x0)), (x1, f(x1)))
        })
        .sum()
}

/// `integral_a^b g` for a `g` that is piecewise linear (the inner integral of a piecewise
/// constant function across a sheared footprint): each interval is halved until `g` is
/// linear on it (checked at its midpoint and quarter points), where the trapezoid rule is
/// exact; kinks and jumps end up in intervals of width `2^-50`.
fn piecewise_linear_integral(g: &dyn Fn(f64) -> DVec3, a: f64, b: f64) -> DVec3 {
    fn go(
        g: &dyn Fn(f64) -> DVec3,
        (a, b): (f64, f64),
        (ga, gb): (DVec3, DVec3),
        depth: u32,
    ) -> DVec3 {
        EVALUATIONS.with(|n| n.set(n.get() + 3));
        let m = 0.5 * (a + b);
        let gm = g(m);
        let (q1, q3) = (g(0.5 * (a + m)), g(0.5 * (m + b)));
        // Linear to 1e-10: the sampled inner integral is itself that close (it misses
        // gaps under its step), and a tighter test would halve without end on its jitter.
        let linear =
            |x: DVec3, y: DVec3, z: DVec3| (y - 0.5 * (x + z)).abs().max_element() <= 1e-10;
        let spent = EVALUATIONS.with(|n| n.get()) > LINEAR_BUDGET;
        if depth == 0 || spent || (linear(ga, gm, gb) && linear(ga, q1, gm) && linear(gm, q3, gb)) {
            return 0.5 * (ga + gb) * (b - a);
        }
        go(g, (a, m), (ga, gm), depth - 1) + go(g, (m, b), (gm, gb), depth - 1)
    }
    // 256 starting pieces: an interval holding a kink can pass the halves test by chance
    // (from 32 pieces, one case ended 1.7e-9 off).
    let n = 256;
    (0..n)
        .map(|k| {
            let x0 = a + (b - a) * k as f64 / n as f64;
            let x1 = a + (b - a) * (k + 1) as f64 / n as f64;
            go(g, (x0, x1), (g(x0), g(x1)), 50)
        })
        .sum()
}

/// The mean of the point-sampled texture over the box `centre +- half`: the integral over
/// `t` of the integral over `s` (each piecewise constant: patterns of lines and cells).
fn numerical_box_mean(tex: &Texture, wrap: Wrap, centre: DVec2, half: DVec2, step: f64) -> DVec3 {
    let row = |t: f64| {
        let along = |s: f64| tex.sample(DVec2::new(s, t), wrap);
        piecewise_integral(&along, centre.x - half.x, centre.x + half.x, step)
    };
    piecewise_integral(&row, centre.y - half.y, centre.y + half.y, step) / (4.0 * half.x * half.y)
}

fn colour(r: f64, g: f64, b: f64) -> DVec3 {
    DVec3::new(r, g, b)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The grid's and the checker's box filter equal the numerical integral of their point
    /// samples over random boxes (any wrap, boxes reaching outside the square), to 1e-9.
    #[test]
    fn box_filters_equal_the_integral_of_the_pattern(
        cx in 1.0f64..6.0, cy in 1.0f64..6.0, width in 0.1f64..0.5,
        centre in (-1.5f64..2.5, -1.5f64..2.5),
        half in (0.002f64..0.8, 0.002f64..0.8),
        wrap in 0usize..3,
    ) {
        let wrap = WRAPS[wrap];
        let (centre, half) = (DVec2::new(centre.0, centre.1), DVec2::new(half.0, half.1));
        // Whole cells when the pattern tiles: a part cell at a seam could be shorter than
        // the integral's step. Clamped patterns hold their edge, so any count will do.
        let cells = if wrap == Wrap::Clamp { DVec2::new(cx, cy) } else { DVec2::new(cx, cy).round() };
        let grid = Texture::grid(cells, width, colour(0.8, 0.05, 0.05), colour(1.0, 0.9, 0.7)).unwrap();
        let checker = Texture::checker(cells, colour(0.9, 0.8, 0.1), colour(0.1, 0.2, 0.3)).unwrap();
        // Pieces are at least a line, a gap or a cell long: 0.1 / 6 of the square.
        let step = width.min(1.0 - width) / cells.max_element() / 3.0;
        // The footprint whose box is `half`: steps along the axes, twice the half-widths.
        let fp = Footprint::new(DVec2::new(2.0 * half.x, 0.0), DVec2::new(0.0, 2.0 * half.y));
        for tex in [&grid, &checker] {
            let exact = tex.filtered(centre, &fp, wrap);
            let numeric = numerical_box_mean(tex, wrap, centre, half, step);
            prop_assert!((exact - numeric).abs().max_element() < 1e-9,
                "{tex:?} {wrap:?} at {centre} +- {half}: {exact} vs {numeric}");
        }
    }

    /// EWA and trilinear on an image of one colour return that colour exactly, for every
    /// footprint, wrap and image size (odd sizes too).
    #[test]
    fn filters_on_a_constant_image_return_the_constant_exactly(
        w in 1usize..40, h in 1usize..40,
        c in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0),
        st in (-2.0f64..3.0, -2.0f64..3.0),
        dx in (-0.5f64..0.5, -0.5f64..0.5), dy in (-0.5f64..0.5, -0.5f64..0.5),
        wrap in 0usize..3,
    ) {
        let c = colour(c.0, c.1, c.2);
        let img = ImageTexture::new(w, h, vec![c; w * h]).unwrap();
        let fp = Footprint::new(DVec2::new(dx.0, dx.1), DVec2::new(dy.0, dy.1));
        let st = DVec2::new(st.0, st.1);
        prop_assume!(!fp.is_point());
        for filter in [Filter::Box, Filter::Ewa, Filter::Trilinear] {
            let got = img.filtered(st, &fp, filter, WRAPS[wrap]);
            prop_assert_eq!(got, c, "{:?} {}x{} at {} over {:?}", filter, w, h, st, fp);
        }
    }

    /// The point lookups ignore the footprint: the bits of `sample`, for images, patterns
    /// and bumps alike.
    #[test]
    fn point_lookups_ignore_the_footprint(
        st in (-2.0f64..3.0, -2.0f64..3.0),
        dx in (-0.5f64..0.5, -0.5f64..0.5), dy in (-0.5f64..0.5, -0.5f64..0.5),
        wrap in 0usize..3,
    ) {
        let (st, wrap) = (DVec2::new(st.0, st.1), WRAPS[wrap]);
        let fp = Footprint::new(DVec2::new(dx.0, dx.1), DVec2::new(dy.0, dy.1));
        let img = Arc::new(ramp_image(7, 5));
        for filter in [Filter::Nearest, Filter::Bilinear] {
            let tex = Texture::Image { image: img.clone(), filter };
            prop_assert_eq!(tex.filtered(st, &fp, wrap), tex.sample(st, wrap));
        }
        let grid = Texture::grid(DVec2::splat(4.0), 0.2, DVec3::X, DVec3::ONE).unwrap().point_sampled();
        prop_assert_eq!(grid.filtered(st, &fp, wrap), grid.sample(st, wrap));
        let map = LinearMap::from_corners(0.0, 1.0, 0.0, 1.0).unwrap();
        let sine = Bump::Sine { k1: 0.1, k2: 9.0, filter: SineFilter::None };
        prop_assert_eq!(sine.eval_filtered(st, &fp, &map), sine.eval(st, &map));
        let table = Bump::Table {
            table: Arc::new(HeightTable::new(4, 4, (0..16).map(f64::from).collect()).unwrap()),
            amplitude: 0.1, wrap, filter: TableFilter::Bilinear,
        };
        prop_assert_eq!(table.eval_filtered(st, &fp, &map), table.eval(st, &map));
    }
}

/// One sheared-footprint case as the strategies below draw it: cells, grid line width,
/// centre, the footprint's two axes and the wrap.
type ShearCase = ((f64, f64), f64, (f64, f64), (f64, f64), (f64, f64), usize);

/// The sheared-footprint cases: a few cells, a line width, a centre, two axes of up to
/// 0.4 each and one of the three wraps.
fn shear_cases() -> impl Strategy<Value = ShearCase> {
    let axis = || (-0.4f64..0.4, -0.4f64..0.4);
    let centre = (-1.5f64..2.5, -1.5f64..2.5);
    (
        (1.0f64..5.0, 1.0f64..5.0),
        0.15f64..0.5,
        centre,
        axis(),
        axis(),
        0usize..3,
    )
}

/// The check of the two sheared-footprint tests below, one texture each (so the harness
/// runs the two, some 8 s each, side by side): the texture `make` builds for the case's
/// cells and line width, filtered over the parallelogram, against the numerical integral.
fn sheared_filter_is_the_integral(
    case: ShearCase,
    make: fn(DVec2, f64) -> Texture,
) -> Result<(), TestCaseError> {
    let (c, width, centre, dx, dy, wrap) = case;
    let wrap = WRAPS[wrap];
    let cells = if wrap == Wrap::Clamp {
        DVec2::new(c.0, c.1)
    } else {
        DVec2::new(c.0, c.1).round()
    };
    let (dx, dy) = (DVec2::new(dx.0, dx.1), DVec2::new(dy.0, dy.1));
    prop_assume!(dx.perp_dot(dy).abs() > 1e-3);
    let centre = DVec2::new(centre.0, centre.1);
    let fp = Footprint::new(dx, dy);
    let tex = make(cells, width);
    let shortest = width.min(1.0 - width) / cells.max_element();
    let row = |b: f64| {
        let along = |a: f64| tex.sample(centre + a * dx + b * dy, wrap);
        // Where a line of one axis ends near a line of the other, a gap between them
        // can be shorter than any step and go unseen; such gaps lie within a step's
        // width in b of the lines' crossing, so the error falls as the step squared
        // (measured on one case: 3.5e-8 at a step of 1e-3, 2e-11 at 1e-4).
        piecewise_integral(
            &along,
            -0.5,
            0.5,
            (shortest / dx.length().max(1e-9) / 3.0).min(1e-4),
        )
    };
    EVALUATIONS.with(|n| n.set(0));
    let numeric = piecewise_linear_integral(&row, -0.5, 0.5);
    let exact = tex.filtered(centre, &fp, wrap);
    prop_assert!(
        (exact - numeric).abs().max_element() < 1e-7,
        "{tex:?} {wrap:?} at {centre} over {fp:?}: {exact} vs {numeric}"
    );
    Ok(())
}

proptest! {
    // Each case integrates a texture over some 5 x 10^6 point samples (some 2 s; the
    // regression file's cases run first). The two tests draw the same cases.
    #![proptest_config(ProptestConfig::with_cases(super::slow::or_quick(
        "filters: sheared-footprint cases", 6, 1,
    )))]

    /// Over a sheared footprint (a parallelogram of no special orientation, a few cells
    /// wide) the filters still give the mean of the point samples: the numerical integral
    /// in the parallelogram's own coordinates `(a, b)`, piece by piece along `a` and then
    /// along `b` (where the inner integral is piecewise linear). The sampled inner
    /// integral misses gaps shorter than its step near line crossings, about 5e-9 at
    /// most in these cases (seen converging to the closed form as the step shrinks), so
    /// the comparison is to 1e-7; the axis-aligned boxes above are held to 1e-9. The
    /// grid here; the checker below.
    #[test]
    fn filters_of_sheared_footprints_equal_the_integral_over_the_parallelogram(
        case in shear_cases()
    ) {
        sheared_filter_is_the_integral(case, |cells, width| {
            Texture::grid(cells, width, colour(0.8, 0.05, 0.05), colour(1.0, 0.9, 0.7)).unwrap()
        })?;
    }

    /// The checker over the same sheared footprints.
    #[test]
    fn checker_filters_of_sheared_footprints_equal_the_integral(case in shear_cases()) {
        sheared_filter_is_the_integral(case, |cells, _| {
            Texture::checker(cells, colour(0.9, 0.8, 0.1), colour(0.1, 0.2, 0.3)).unwrap()
        })?;
    }
}

/// `integral_a^b f` by adaptive Simpson: exact on quadratics and cubics, so halving
/// until the halves agree with the whole to the last bits isolates the kinks of a
/// piecewise polynomial.
fn adaptive_simpson(f: &dyn Fn(f64) -> DVec3, a: f64, b: f64) -> DVec3 {
    fn go(
        f: &dyn Fn(f64) -> DVec3,
        (a, b): (f64, f64),
        (fa, fm, fb): (DVec3, DVec3, DVec3),
        depth: u32,
    ) -> DVec3 {
        EVALUATIONS.with(|n| n.set(n.get() + 2));
        let m = 0.5 * (a + b);
        let (l, r) = (f(0.5 * (a + m)), f(0.5 * (m + b)));
        let whole = (fa + 4.0 * fm + fb) * (b - a) / 6.0;
        let halves = (fa + 4.0 * l + fm) * (m - a) / 6.0 + (fm + 4.0 * r + fb) * (b - m) / 6.0;
        let spent = EVALUATIONS.with(|n| n.get()) > BUDGET;
        if depth == 0 || spent || (halves - whole).abs().max_element() <= 1e-15 {
            return halves;
        }
        go(f, (a, m), (fa, l, fm), depth - 1) + go(f, (m, b), (fm, r, fb), depth - 1)
    }
    // 256 starting pieces: an interval holding a kink can pass the halves test by chance
    // (from 32 pieces, one case ended 1.7e-9 off).
    let n = 256;
    (0..n)
        .map(|k| {
            let x0 = a + (b - a) * k as f64 / n as f64;
            let x1 = a + (b - a) * (k + 1) as f64 / n as f64;
            go(f, (x0, x1), (f(x0), f(0.5 * (x0 + x1)), f(x1)), 40)
        })
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The image box filter over a footprint of at most 64 texels (read on the image
    /// itself) is the mean of the bilinear point lookups over the parallelogram: the
    /// numerical integral in the parallelogram's coordinates, by adaptive Simpson both
    /// ways (the integrand is a polynomial of degree 2 along each, between kinks), to 1e-9.
    #[test]
    fn the_image_box_filter_is_the_mean_of_the_bilinear_image(
        seed in 0u64..1000,
        st in (-1.5f64..2.5, -1.5f64..2.5),
        dx in (-0.5f64..0.5, -0.5f64..0.5), dy in (-0.5f64..0.5, -0.5f64..0.5),
        wrap in 0usize..3,
    ) {
        let (w, h) = (9, 7);
        let texels = (0..w * h)
            .map(|k| {
                let x = ((seed + 7) * (k as u64 * 2654435761 + 1)) % 1000;
                colour(x as f64 / 1000.0, (x % 97) as f64 / 97.0, 0.5)
            })
            .collect();
        let img = ImageTexture::new(w, h, texels).unwrap();
        let wrap = WRAPS[wrap];
        let (dx, dy) = (DVec2::new(dx.0, dx.1), DVec2::new(dy.0, dy.1));
        // At most 64 texels of area, so the box filter reads level 0.
        prop_assume!((dx * DVec2::new(9.0, 7.0)).perp_dot(dy * DVec2::new(9.0, 7.0)).abs() <= 64.0);
        prop_assume!(dx.perp_dot(dy).abs() > 1e-3);
        let st = DVec2::new(st.0, st.1);
        let exact = img.filtered(st, &Footprint::new(dx, dy), Filter::Box, wrap);
        let row = |b: f64| {
            let along = |a: f64| img.sample(st + a * dx + b * dy, Filter::Bilinear, wrap);
            adaptive_simpson(&along, -0.5, 0.5)
        };
        EVALUATIONS.with(|n| n.set(0));
        let numeric = adaptive_simpson(&row, -0.5, 0.5);
        prop_assert!((exact - numeric).abs().max_element() < 1e-9, "{exact} vs {numeric}");
    }
}

/// A smooth colour ramp image, for lookups whose value matters.
fn ramp_image(w: usize, h: usize) -> ImageTexture {
    let texels = (0..h)
        .flat_map(|j| (0..w).map(move |i| colour(i as f64 / w as f64, j as f64 / h as f64, 0.5)))
        .collect();
    ImageTexture::new(w, h, texels).unwrap()
}

/// The level a trilinear lookup reads for footprints whose size is known in texels, in
/// the manner of OpenImageIO's level-selection test: a footprint `2^k` texels long reads
/// level `k`, between powers of two the level is the `log2` of the longer step, and it is
/// clamped to the pyramid.
#[test]
fn the_mip_level_matches_the_footprint_size() {
    let img = ramp_image(256, 64);
    assert_eq!(img.mip_levels(), 9, "256 x 64 halves to 1 x 1 in 8 steps");
    let texel = DVec2::new(1.0 / 256.0, 1.0 / 64.0);
    let level = |dx: DVec2, dy: DVec2| img.mip_level(&Footprint::new(dx * texel, dy * texel));
    for k in 0..=8 {
        let s = f64::from(1u32 << k);
        assert_eq!(
            level(DVec2::new(s, 0.0), DVec2::new(0.0, 1.0)),
            f64::from(k),
            "2^{k} along s"
        );
        assert_eq!(
            level(DVec2::new(1.0, 0.0), DVec2::new(0.0, s)),
            f64::from(k),
            "2^{k} along t"
        );
    }
    // A step of (3, 4) texels is 5 long.
    assert!((level(DVec2::new(3.0, 4.0), DVec2::ZERO) - 5f64.log2()).abs() < 1e-15);
    // Magnified (under a texel): level 0; wider than the image: the top level.
    assert_eq!(level(DVec2::new(0.25, 0.0), DVec2::new(0.0, 0.25)), 0.0);
    assert_eq!(level(DVec2::new(4096.0, 0.0), DVec2::ZERO), 8.0);
    // The table pyramid chooses the same way.
    let table = HeightTable::new(64, 64, vec![0.5; 64 * 64]).unwrap();
    let fp = Footprint::new(DVec2::new(8.0 / 64.0, 0.0), DVec2::new(0.0, 2.0 / 64.0));
    assert_eq!(table.mip_level(&fp), 3.0);
}

/// Footprints many times the whole square read the top level: the image's mean colour,
/// the grid's line coverage, the checker's even mix; a small footprint on a magnified
/// image reads about what bilinear reads.
#[test]
fn wide_footprints_read_the_mean_and_small_ones_the_point() {
    let img = ramp_image(16, 16);
    let mean = (0..16 * 16)
        .map(|k| colour((k % 16) as f64 / 16.0, (k / 16) as f64 / 16.0, 0.5))
        .sum::<DVec3>()
        / 256.0;
    let wide = Footprint::new(DVec2::new(8.0, 0.0), DVec2::new(0.0, 8.0));
    for filter in [Filter::Trilinear, Filter::Ewa, Filter::Box] {
        let got = img.filtered(DVec2::splat(0.37), &wide, filter, Wrap::Repeat);
        assert!(
            (got - mean).abs().max_element() < 1e-12,
            "{filter:?}: {got} vs {mean}"
        );
    }
    let grid = Texture::grid(DVec2::splat(8.0), 0.25, DVec3::ONE, DVec3::ZERO).unwrap();
    let whole = Footprint::new(DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0));
    let coverage = 1.0 - 0.75 * 0.75;
    let got = grid.filtered(DVec2::new(0.3, 0.6), &whole, Wrap::Repeat);
    assert!(
        (got - DVec3::splat(coverage)).abs().max_element() < 1e-14,
        "{got}"
    );
    let checker = Texture::checker(DVec2::splat(8.0), DVec3::ONE, DVec3::ZERO).unwrap();
    let got = checker.filtered(DVec2::new(0.3, 0.6), &whole, Wrap::Repeat);
    assert!(
        (got - DVec3::splat(0.5)).abs().max_element() < 1e-14,
        "{got}"
    );
    // Magnified 8 times: a footprint of an eighth of a texel.
    let small = Footprint::new(DVec2::new(1.0 / 128.0, 0.0), DVec2::new(0.0, 1.0 / 128.0));
    let st = DVec2::new(0.4, 0.55);
    let bilinear = img.sample(st, Filter::Bilinear, Wrap::Repeat);
    let trilinear = img.filtered(st, &small, Filter::Trilinear, Wrap::Repeat);
    assert_eq!(trilinear, bilinear, "level 0 exactly");
    let ewa = img.filtered(st, &small, Filter::Ewa, Wrap::Repeat);
    assert!(
        (ewa - bilinear).abs().max_element() < 0.02,
        "{ewa} vs {bilinear}"
    );
}

/// The sine bump's fade is the mean of each sine factor over the footprint's box: checked
/// against a numerical mean (adaptive Simpson) below the first zero, and zero at and past
/// it.
#[test]
fn the_sine_fade_is_the_box_mean_of_the_sine() {
    let (k1, k2) = (0.05, 12.0);
    let bump = Bump::Sine {
        k1,
        k2,
        filter: SineFilter::Fade,
    };
    let map = LinearMap::from_corners(0.0, 1.0, 0.0, 1.0).unwrap();
    let at = DVec2::new(0.3, -0.2);
    let point_f = |p: DVec2| bump.eval(p, &map).0;
    for half in [0.01, 0.05, 0.2] {
        let fp = Footprint::new(DVec2::new(2.0 * half, 0.0), DVec2::ZERO);
        let (f, _) = bump.eval_filtered(at, &fp, &map);
        let along = |x: f64| DVec3::splat(point_f(at + DVec2::new(x, 0.0)));
        let simpson = adaptive_simpson(&along, -half, half).x / (2.0 * half);
        assert!((f - simpson).abs() < 1e-12, "half {half}: {f} vs {simpson}");
    }
    let past = Footprint::new(
        DVec2::new(2.0 * std::f64::consts::PI / k2, 0.0),
        DVec2::ZERO,
    );
    let (f, g) = bump.eval_filtered(at, &past, &map);
    assert_eq!(
        (f, g),
        (0.0, DVec2::ZERO),
        "a whole period in the box: flat"
    );
}

/// A table read over a footprint: trilinear at a footprint of a texel reads the table
/// itself; over the whole square both filters give the mean height and no gradient.
#[test]
fn table_filters_fade_the_bump_toward_the_mean() {
    let values: Vec<f64> = (0..64)
        .map(|k| if (k % 8 + k / 8) % 2 == 0 { 1.0 } else { 0.0 })
        .collect();
    let table = HeightTable::new(8, 8, values).unwrap();
    let st = DVec2::new(0.3, 0.45);
    let texel = Footprint::new(DVec2::new(1.0 / 8.0, 0.0), DVec2::new(0.0, 1.0 / 8.0));
    assert_eq!(
        table.filtered_with_gradient(st, &texel, TableFilter::Trilinear, Wrap::Repeat),
        table.sample_with_gradient(st, Wrap::Repeat)
    );
    let whole = Footprint::new(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0));
    for filter in [TableFilter::Trilinear, TableFilter::Box] {
        let (f, g) = table.filtered_with_gradient(st, &whole, filter, Wrap::Repeat);
        assert!(
            (f - 0.5).abs() < 1e-14 && g.length() < 1e-12,
            "{filter:?}: {f} {g}"
        );
    }
}

/// The box-filtered table's gradient is the mean, over the footprint's parallelogram, of
/// the point lookup's gradient (central differences one texel wide): the derivative of
/// the filtered height is the filtered derivative.
#[test]
fn the_box_filtered_gradient_is_the_mean_point_gradient() {
    let values: Vec<f64> = (0..80).map(|k| ((k * 37) % 11) as f64 / 10.0).collect();
    let table = HeightTable::new(10, 8, values).unwrap();
    let (st, dx, dy) = (
        DVec2::new(0.41, 0.63),
        DVec2::new(0.23, 0.07),
        DVec2::new(-0.05, 0.31),
    );
    for wrap in WRAPS {
        let (f, g) =
            table.filtered_with_gradient(st, &Footprint::new(dx, dy), TableFilter::Box, wrap);
        let point = |p: DVec2| {
            let (f, g) = table.sample_with_gradient(p, wrap);
            DVec3::new(f, g.x, g.y)
        };
        let row = |b: f64| adaptive_simpson(&|a: f64| point(st + a * dx + b * dy), -0.5, 0.5);
        EVALUATIONS.with(|n| n.set(0));
        let mean = adaptive_simpson(&row, -0.5, 0.5);
        let got = DVec3::new(f, g.x, g.y);
        assert!(
            (got - mean).abs().max_element() < 1e-9,
            "{wrap:?}: {got} vs {mean}"
        );
    }
}
