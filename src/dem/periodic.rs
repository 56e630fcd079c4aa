//! The box of the engine: periodic in x and y with width `width` \[m\], open in z.
//! Positions are kept wrapped into `[0, width)` in x and y; separations are taken as
//! their minimum image.

use nalgebra::Vector3;

/// Wrap a coordinate \[m\] into `[0, width)` (also when `rem_euclid` rounds up to `width`).
#[inline]
pub fn wrap(c: f64, width: f64) -> f64 {
    // Fast paths, bitwise equal to `rem_euclid` (Sterbenz: `c - width` is exact there).
    if (0.0..width).contains(&c) {
        return c;
    }
    if (width..2.0 * width).contains(&c) {
        return c - width;
    }
    let w = c.rem_euclid(width);
    if w >= width {
        0.0
    } else {
        w
    }
}

/// Minimum image of a separation `d` \[m\] in a box periodic in x and y of width
/// `width` \[m\].
#[inline]
pub fn min_image(mut d: Vector3<f64>, width: f64) -> Vector3<f64> {
    d.x = shift(d.x, width);
    d.y = shift(d.y, width);
    d
}

/// Minimum image of one periodic component: positions are wrapped into
/// `[0, width)`, so one conditional shift suffices there.
#[inline]
fn shift(c: f64, width: f64) -> f64 {
    let h = 0.5 * width;
    if c.abs() > width {
        c - width * (c / width).round()
    } else if c > h {
        c - width
    } else if c < -h {
        c + width
    } else {
        c
    }
}
