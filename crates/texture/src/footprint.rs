//! A pixel's footprint in a 2-D coordinate.

use glam::DVec2;

/// A pixel's footprint in a 2-D coordinate (a surface's `(u, v)`, its natural parameters,
/// or the texture square): how far the coordinate moves for one pixel step along image x
/// (`dx`) and along image y (`dy`). The pixel covers the parallelogram
/// `c + a dx + b dy`, `a, b` in `[-1/2, 1/2]`, around the point `c` it is looked up at.
/// [`Footprint::POINT`] (both zero) asks for a point lookup.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// Change of the coordinate for one pixel step along image x.
    pub dx: DVec2,
    /// Change of the coordinate for one pixel step along image y.
    pub dy: DVec2,
}

impl Footprint {
    /// No extent: a point lookup.
    pub const POINT: Self = Self {
        dx: DVec2::ZERO,
        dy: DVec2::ZERO,
    };

    /// The footprint with steps `dx` and `dy`.
    pub const fn new(dx: DVec2, dy: DVec2) -> Self {
        Self { dx, dy }
    }

    /// The footprint in a coordinate that is this one times `scale`, per component (the
    /// affine maps between `(u, v)`, parameters and texture space are such).
    #[inline]
    pub fn scaled(self, scale: DVec2) -> Self {
        Self {
            dx: self.dx * scale,
            dy: self.dy * scale,
        }
    }

    /// Whether the footprint has no extent, or an extent that is not a number (treated as
    /// none, so a lookup never turns NaN into a colour).
    #[inline]
    pub fn is_point(&self) -> bool {
        let finite = self.dx.is_finite() && self.dy.is_finite();
        !finite || (self.dx == DVec2::ZERO && self.dy == DVec2::ZERO)
    }

    /// Half the sides of the axis-aligned box a box-filtered lookup averages over:
    /// `sqrt(dx^2 + dy^2) / 2` per component. Along each axis the pixel's parallelogram
    /// spreads a pattern by two boxes, `|dx|` and `|dy|` wide, in turn; the box with the
    /// same variance, `(dx^2 + dy^2) / 12`, is this one. (The parallelogram's bounding
    /// box, `|dx| + |dy|` wide, blurs sheared footprints: measured on the minification
    /// figure, it put 22% of the grid strip's pixels over 8 codes from a 256-sample
    /// render.)
    #[inline]
    pub fn box_half_widths(&self) -> DVec2 {
        0.5 * (self.dx * self.dx + self.dy * self.dy).sqrt()
    }
}
