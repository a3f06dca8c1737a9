//! MIP pyramids over texel grids: box downsampling, level selection, trilinear and EWA
//! lookups.
//!
//! Every weighted sum here is written as a reference value plus weighted differences
//! from it (`v0 + sum w_k (v_k - v0) / sum w_k`), so an image whose texels are all equal
//! gives back exactly that value at every level and through every filter.

use std::ops::{Add, Mul, Sub};

use glam::{DVec2, DVec3};

use crate::grid::Texels;
use crate::polygon::Polygon;
use crate::{Footprint, Wrap};

/// What a texel can hold: linear colours and heights.
pub(crate) trait Texel:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self>
{
    /// Nothing: what sums start from.
    const ZERO: Self;
}

impl Texel for f64 {
    const ZERO: Self = 0.0;
}

impl Texel for DVec3 {
    const ZERO: Self = DVec3::ZERO;
}

/// The longest ratio of an EWA ellipse's axes; a longer ellipse is widened across (as in
/// pbrt-v4), which bounds the texels one lookup reads at about `2 * 8 * 2` across.
pub const MAX_ANISOTROPY: f64 = 32.0;

/// The Gaussian falloff `alpha` of the EWA weights `exp(-alpha r^2) - exp(-alpha)`, `r`
/// the ellipse's radius (Heckbert 1989 tabulates the same form).
const EWA_ALPHA: f64 = 2.0;

/// How many levels finer than the one where the ellipse's minor semi-axis is a texel EWA
/// reads.
const EWA_FINER: f64 = 1.0;

/// The EWA ellipse's radius in pixel steps: these weights spread a unit-radius disk with
/// a variance of 0.1361 per axis, so a radius of 0.783 steps gives the pixel's own box
/// variance, 1/12 (the box a supersampled pixel averages over). A radius of one step
/// blurs by 1.6 times that variance.
const EWA_RADIUS: f64 = 0.783;

/// The most texels a box lookup's parallelogram covers: it reads the finest level where
/// the footprint's area is at most this many texels.
const BOX_TEXELS: f64 = 64.0;

/// A MIP pyramid: level 0 is the texture itself, each next level half as wide and as high
/// (rounded up, at least one texel), down to one texel.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pyramid<T> {
    levels: Vec<Texels<T>>,
}

impl<T: Texel> Pyramid<T> {
    /// Builds the levels above `base` by box filtering in the texels' own units (linear
    /// light for colours): each texel of a level is the area-weighted mean of the texels of
    /// the level below that its square overlaps, so odd sizes are averaged exactly too.
    pub(crate) fn build(base: &Texels<T>) -> Self {
        let mut levels = vec![base.clone()];
        loop {
            let last = levels.last().expect("level 0");
            if last.width == 1 && last.height == 1 {
                break;
            }
            let next = downsample(last);
            levels.push(next);
        }
        Self { levels }
    }

    /// The number of levels.
    pub(crate) fn len(&self) -> usize {
        self.levels.len()
    }

    /// Level `k` (clamped to the top).
    pub(crate) fn level(&self, k: usize) -> &Texels<T> {
        &self.levels[k.min(self.levels.len() - 1)]
    }

    /// The continuous level whose texels are as wide as the footprint's longer step:
    /// `log2` of that step's length in level-0 texels, clamped to the pyramid.
    pub(crate) fn level_for(&self, fp: &Footprint) -> f64 {
        let base = &self.levels[0];
        let texels = DVec2::new(base.width as f64, base.height as f64);
        let longest = (fp.dx * texels).length().max((fp.dy * texels).length());
        longest
            .max(1.0)
            .log2()
            .clamp(0.0, (self.levels.len() - 1) as f64)
    }

    /// Trilinear lookup: `lookup` (a bilinear read of one level) at the two levels around
    /// [`Pyramid::level_for`], blended by the fraction between them.
    pub(crate) fn trilinear<R: Texel>(
        &self,
        fp: &Footprint,
        lookup: impl Fn(&Texels<T>) -> R,
    ) -> R {
        let level = self.level_for(fp);
        let k = level.floor();
        let below = lookup(self.level(k as usize));
        let frac = level - k;
        if frac == 0.0 {
            return below;
        }
        let above = lookup(self.level(k as usize + 1));
        below + (above - below) * frac
    }

    /// Elliptically weighted average (Heckbert 1989) at texture point `st` over the
    /// ellipse `st + EWA_RADIUS (a dx + b dy)`, `a^2 + b^2 <= 1`, of the footprint `fp`,
    /// Gaussian-weighted. The ellipse is widened to at most [`MAX_ANISOTROPY`] and to at
    /// least one level-0 texel across; its minor axis picks the two levels (where it is a
    /// texel or two across) whose averages are blended.
    pub(crate) fn ewa(&self, st: DVec2, fp: &Footprint, wrap: Wrap) -> T {
        let base = &self.levels[0];
        let texels = DVec2::new(base.width as f64, base.height as f64);
        let ellipse = Ellipse::of(fp.dx * texels * EWA_RADIUS, fp.dy * texels * EWA_RADIUS);
        let level = (ellipse.minor.log2() - EWA_FINER).clamp(0.0, (self.levels.len() - 1) as f64);
        let k = level.floor();
        let below = self.ewa_at(k as usize, st, &ellipse, wrap);
        let frac = level - k;
        if frac == 0.0 {
            return below;
        }
        let above = self.ewa_at(k as usize + 1, st, &ellipse, wrap);
        below + (above - below) * frac
    }

    /// The exact mean over the footprint's parallelogram around `st` of the bilinear
    /// interpolant of the finest level on which the parallelogram covers at most
    /// [`BOX_TEXELS`] texels ([`Pyramid::box_cells`]). On level 0 this is exactly what a
    /// pixel sampled many times over bilinear point lookups converges to.
    pub(crate) fn box_filter(&self, st: DVec2, fp: &Footprint, wrap: Wrap) -> T {
        let (mut sum, mut reference) = (T::ZERO, None);
        // Cells come row by row, left to right: a cell's left texels are the right ones
        // of the cell before it, kept instead of fetched again.
        let mut right: Option<((i64, i64), [T; 2])> = None;
        let walked = self.box_cells(st, fp, |level, (i, j), w| {
            let r = *reference.get_or_insert_with(|| level.at(i, j, wrap));
            let texel = |di: i64, dj: i64| level.at(i + di, j + dj, wrap) - r;
            let left = match right {
                Some((at, v)) if at == (i, j) => v,
                _ => [texel(0, 0), texel(0, 1)],
            };
            let next = [texel(1, 0), texel(1, 1)];
            sum = sum + left[0] * w[0] + next[0] * w[1] + left[1] * w[2] + next[1] * w[3];
            right = Some(((i + 1, j), next));
        });
        match (walked, reference) {
            (Some((_, area)), Some(r)) if area > 0.0 => r + sum * (1.0 / area),
            _ => self.levels[0].bilinear(st, wrap, |a: T, b: T, f: f64| a + (b - a) * f),
        }
    }

    /// Walks the cells (between four texel centres) that the footprint's parallelogram
    /// around `st` meets, on the finest level where its area is at most [`BOX_TEXELS`]
    /// texels, calling `visit(level, (i, j), w)` with the cell's lower texel `(i, j)` and
    /// the integrals over the parallelogram's part in the cell of the cell's four bilinear
    /// basis functions, for texels `(i, j)`, `(i + 1, j)`, `(i, j + 1)`, `(i + 1, j + 1)`.
    /// Parts are cut by clipping (whole cells need none) and integrated from their moments
    /// `(integral 1, u, v, u v)`. Returns the level read and the area walked, or `None`
    /// for a footprint without area.
    pub(crate) fn box_cells(
        &self,
        st: DVec2,
        fp: &Footprint,
        mut visit: impl FnMut(&Texels<T>, (i64, i64), [f64; 4]),
    ) -> Option<(usize, f64)> {
        let size0 = texel_size(&self.levels[0]);
        let area0 = (fp.dx * size0).perp_dot(fp.dy * size0).abs();
        let k = if area0 > BOX_TEXELS {
            ((0.5 * (area0 / BOX_TEXELS).log2()).ceil() as usize).min(self.levels.len() - 1)
        } else {
            0
        };
        let level = self.level(k);
        let size = texel_size(level);
        let (dx, dy) = (fp.dx * size, fp.dy * size);
        // Texel (i, j) is centred on the point (i, j).
        let c = st * size - 0.5;
        let det = dx.perp_dot(dy);
        if det.is_nan() || det.abs() <= 1e-9 {
            return None;
        }
        let corners = [
            c - 0.5 * dx - 0.5 * dy,
            c + 0.5 * dx - 0.5 * dy,
            c + 0.5 * dx + 0.5 * dy,
            c - 0.5 * dx + 0.5 * dy,
        ];
        let poly = Polygon::new(&corners);
        // Parallelogram coordinates: p = c + a dx + b dy is inside for |a|, |b| <= 1/2.
        let (ga, gb) = (DVec2::new(dy.y, -dy.x) / det, DVec2::new(-dx.y, dx.x) / det);
        let lo = corners.iter().copied().fold(corners[0], DVec2::min);
        let hi = corners.iter().copied().fold(corners[0], DVec2::max);
        let mut area = 0.0;
        for j in lo.y.floor() as i64..hi.y.ceil() as i64 {
            let jf = j as f64;
            let strip = poly.clipped_y(jf, jf + 1.0);
            let Some((x0, x1)) = strip.x_range() else {
                continue;
            };
            // Cells wholly inside: `a` and `b` of a cell's centre are linear in i, so
            // those cells form one run, found without cutting each.
            let run = |g: DVec2| {
                let reach = 0.5 - 0.5 * (g.x.abs() + g.y.abs());
                let at_zero = (DVec2::new(0.5, jf + 0.5) - c).dot(g);
                interval_where(at_zero, g.x, reach)
            };
            let (ra, rb) = (run(ga), run(gb));
            let whole = ra.0.max(rb.0)..=ra.1.min(rb.1);
            for i in x0.floor() as i64..x1.ceil() as i64 {
                let if_ = i as f64;
                // (integral 1, u, v, u v) with u = x - i, v = y - j.
                let [a, mu, mv, muv] = if whole.contains(&if_) {
                    [1.0, 0.5, 0.5, 0.25]
                } else {
                    let [a, mx, my, mxy] = strip.clipped_x(if_, if_ + 1.0).moments();
                    [
                        a,
                        mx - if_ * a,
                        my - jf * a,
                        mxy - jf * mx - if_ * my + if_ * jf * a,
                    ]
                };
                if a <= 0.0 {
                    continue;
                }
                visit(level, (i, j), [a - mu - mv + muv, mu - muv, mv - muv, muv]);
                area += a;
            }
        }
        Some((k, area))
    }

    /// The EWA sum on level `k`, the ellipse given in level-0 texels.
    fn ewa_at(&self, k: usize, st: DVec2, ellipse: &Ellipse, wrap: Wrap) -> T {
        let level = self.level(k);
        let base = &self.levels[0];
        // Level-k texels per level-0 texel, per axis.
        let ratio = DVec2::new(
            level.width as f64 / base.width as f64,
            level.height as f64 / base.height as f64,
        );
        // Never thinner than one texel of this level, so some texel centre is inside.
        let e = ellipse.scaled(ratio).at_least(1.0);
        let centre = st * DVec2::new(level.width as f64, level.height as f64) - 0.5;
        let (lo, hi) = (centre - e.half_box(), centre + e.half_box());
        let (i0, i1) = (lo.x.ceil() as i64, hi.x.floor() as i64);
        let (j0, j1) = (lo.y.ceil() as i64, hi.y.floor() as i64);
        let reference = level.at(centre.x.round() as i64, centre.y.round() as i64, wrap);
        let mut sum = T::ZERO;
        let mut weights = 0.0;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let d = DVec2::new(i as f64, j as f64) - centre;
                let r2 = e.radius2(d);
                if r2 < 1.0 {
                    let w = (-EWA_ALPHA * r2).exp() - (-EWA_ALPHA).exp();
                    sum = sum + (level.at(i, j, wrap) - reference) * w;
                    weights += w;
                }
            }
        }
        if weights > 0.0 {
            reference + sum * (1.0 / weights)
        } else {
            reference
        }
    }
}

/// An ellipse centred on the origin, `x^T M^-1 x <= 1`, by its axes.
#[derive(Clone, Copy, Debug)]
struct Ellipse {
    /// Unit direction of the major axis.
    major_dir: DVec2,
    /// Semi-axis lengths, `major >= minor > 0`.
    major: f64,
    minor: f64,
}

impl Ellipse {
    /// The ellipse `a cos(phi) + b sin(phi)` spans, widened across to at most
    /// [`MAX_ANISOTROPY`] and to at least one unit.
    fn of(a: DVec2, b: DVec2) -> Self {
        let e = Self::spanned(a, b);
        let major = e.major.max(1.0);
        Self {
            major,
            minor: e.minor.max(major / MAX_ANISOTROPY).max(1.0),
            ..e
        }
    }

    /// The ellipse with its axes' components multiplied by `ratio` (a change of texel
    /// units that may differ between the axes).
    fn scaled(&self, ratio: DVec2) -> Self {
        let a = self.major_dir * self.major * ratio;
        let b = self.major_dir.perp() * self.minor * ratio;
        Self::spanned(a, b)
    }

    /// The ellipse `a cos(phi) + b sin(phi)` spans: the eigenvalues of `a a^T + b b^T` are
    /// its squared semi-axes.
    fn spanned(a: DVec2, b: DVec2) -> Self {
        let (m11, m12, m22) = (
            a.x * a.x + b.x * b.x,
            a.x * a.y + b.x * b.y,
            a.y * a.y + b.y * b.y,
        );
        let mean = 0.5 * (m11 + m22);
        let spread = (0.25 * (m11 - m22) * (m11 - m22) + m12 * m12).sqrt();
        let (l1, l2) = (mean + spread, (mean - spread).max(0.0));
        let dir = if m12 != 0.0 {
            DVec2::new(l1 - m22, m12).normalize()
        } else if m11 >= m22 {
            DVec2::X
        } else {
            DVec2::Y
        };
        Self {
            major_dir: if dir.is_finite() { dir } else { DVec2::X },
            major: l1.sqrt(),
            minor: l2.sqrt(),
        }
    }

    /// The same ellipse with neither semi-axis under `min`.
    fn at_least(self, min: f64) -> Self {
        Self {
            major: self.major.max(min),
            minor: self.minor.max(min),
            ..self
        }
    }

    /// `x^T M^-1 x`: 1 on the ellipse.
    fn radius2(&self, x: DVec2) -> f64 {
        let along = x.dot(self.major_dir) / self.major;
        let across = x.perp_dot(self.major_dir) / self.minor;
        along * along + across * across
    }

    /// Half the sides of the ellipse's axis-aligned bounding box.
    fn half_box(&self) -> DVec2 {
        let (c, s) = (self.major_dir.x, self.major_dir.y);
        DVec2::new(
            ((self.major * c).powi(2) + (self.minor * s).powi(2)).sqrt(),
            ((self.major * s).powi(2) + (self.minor * c).powi(2)).sqrt(),
        )
    }
}

/// The interval of `i` where `|v0 + slope i| <= reach` (empty, as `lo > hi`, when
/// `reach < 0`).
fn interval_where(v0: f64, slope: f64, reach: f64) -> (f64, f64) {
    if reach < 0.0 {
        return (f64::INFINITY, f64::NEG_INFINITY);
    }
    if slope == 0.0 {
        return if v0.abs() <= reach {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
    }
    let (a, b) = ((-reach - v0) / slope, (reach - v0) / slope);
    (a.min(b), a.max(b))
}

/// A level's width and height in texels.
fn texel_size<T>(t: &Texels<T>) -> DVec2 {
    DVec2::new(t.width as f64, t.height as f64)
}

/// The next level up: box-filtered along x, then along y.
fn downsample<T: Texel>(t: &Texels<T>) -> Texels<T> {
    let w = t.width.div_ceil(2).max(1);
    let h = t.height.div_ceil(2).max(1);
    let (wx, wy) = (box_weights(t.width, w), box_weights(t.height, h));
    let values = t.values();
    let rows: Vec<T> = (0..t.height)
        .flat_map(|j| {
            let row = &values[j * t.width..(j + 1) * t.width];
            wx.iter().map(move |taps| weighted(row, taps, 1))
        })
        .collect();
    let out: Vec<T> = (0..h)
        .flat_map(|_| 0..w)
        .enumerate()
        .map(|(k, i)| {
            let column = &rows[i..];
            weighted(column, &wy[k / w], w)
        })
        .collect();
    Texels::new(w, h, out, "MIP level").expect("a level of a valid texture is valid")
}

/// For each of `to` output texels spanning the same length as `from` input texels, the
/// input texels it overlaps and their shares of it (summing to 1).
fn box_weights(from: usize, to: usize) -> Vec<Vec<(usize, f64)>> {
    let span = from as f64 / to as f64;
    (0..to)
        .map(|i| {
            let (a, b) = (i as f64 * span, (i + 1) as f64 * span);
            (a.floor() as usize..(b.ceil() as usize).min(from))
                .map(|j| {
                    let overlap = b.min((j + 1) as f64) - a.max(j as f64);
                    (j, overlap / span)
                })
                .filter(|&(_, w)| w > 0.0)
                .collect()
        })
        .collect()
}

/// `sum w v[j * stride]` over `taps`, as the first tap's value plus weighted differences.
fn weighted<T: Texel>(v: &[T], taps: &[(usize, f64)], stride: usize) -> T {
    let first = v[taps[0].0 * stride];
    taps[1..]
        .iter()
        .fold(first, |acc, &(j, w)| acc + (v[j * stride] - first) * w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texels(w: usize, h: usize, f: impl Fn(usize, usize) -> f64) -> Texels<f64> {
        let v = (0..h)
            .flat_map(|j| (0..w).map(move |i| (i, j)))
            .map(|(i, j)| f(i, j));
        Texels::new(w, h, v.collect(), "test").unwrap()
    }

    #[test]
    fn levels_halve_down_to_one_texel_and_keep_the_mean() {
        let t = texels(6, 3, |i, j| (i * 3 + j) as f64);
        let p = Pyramid::build(&t);
        let sizes: Vec<_> = (0..p.len())
            .map(|k| (p.level(k).width, p.level(k).height))
            .collect();
        assert_eq!(sizes, [(6, 3), (3, 2), (2, 1), (1, 1)]);
        let mean = t.values().iter().sum::<f64>() / 18.0;
        for k in 0..p.len() {
            let l = p.level(k);
            let m = l.values().iter().sum::<f64>() / (l.width * l.height) as f64;
            assert!((m - mean).abs() < 1e-12, "level {k}: {m} vs {mean}");
        }
    }

    #[test]
    fn box_weights_cover_each_output_texel_once() {
        assert_eq!(
            box_weights(4, 2),
            [vec![(0, 0.5), (1, 0.5)], vec![(2, 0.5), (3, 0.5)]]
        );
        let odd = box_weights(3, 2);
        assert_eq!(odd[0].len(), 2);
        assert!((odd[0][0].1 - 2.0 / 3.0).abs() < 1e-15 && (odd[0][1].1 - 1.0 / 3.0).abs() < 1e-15);
        for taps in box_weights(7, 4) {
            assert!((taps.iter().map(|t| t.1).sum::<f64>() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn ellipse_axes_of_known_footprints() {
        let e = Ellipse::of(DVec2::new(3.0, 0.0), DVec2::new(0.0, 2.0));
        assert!((e.major - 3.0).abs() < 1e-12 && (e.minor - 2.0).abs() < 1e-12);
        assert!((e.radius2(DVec2::new(3.0, 0.0)) - 1.0).abs() < 1e-12);
        assert!((e.radius2(DVec2::new(0.0, 2.0)) - 1.0).abs() < 1e-12);
        // A 45-degree sheared footprint: the axes of a a^T + b b^T.
        let e = Ellipse::of(DVec2::new(4.0, 4.0), DVec2::new(-1.0, 1.0));
        assert!((e.major - 32f64.sqrt()).abs() < 1e-12 && (e.minor - 2f64.sqrt()).abs() < 1e-12);
        // Widened to the anisotropy limit.
        let thin = Ellipse::of(DVec2::new(100.0, 0.0), DVec2::new(0.0, 1.0));
        assert!((thin.minor - 100.0 / MAX_ANISOTROPY).abs() < 1e-12);
    }
}
