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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn wrap_lands_in_the_box_and_is_rem_euclid() {
        let w = 6e-5;
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        for _ in 0..2000 {
            let c = (rng.random::<f64>() - 0.5) * 10.0 * w;
            let got = wrap(c, w);
            assert!((0.0..w).contains(&got), "{c}: {got}");
            let want = c.rem_euclid(w);
            assert!(got == want || (want == w && got == 0.0), "{c}: {got} vs {want}");
        }
        // rem_euclid rounding up to the width (a tiny negative coordinate) wraps to 0.
        assert_eq!(wrap(-1e-30, w), 0.0);
        assert_eq!((wrap(0.0, w), wrap(w, w), wrap(2.0 * w, w)), (0.0, 0.0, 0.0));
    }

    /// The minimum image is the shortest of the periodic copies (brute force over
    /// shifts of -3..=3 widths), changes x and y by whole widths and leaves z alone.
    #[test]
    fn min_image_is_the_nearest_periodic_copy() {
        let w = 1.0;
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        for _ in 0..2000 {
            let d = Vector3::new(
                (rng.random::<f64>() - 0.5) * 5.0 * w,
                (rng.random::<f64>() - 0.5) * 2.0 * w,
                rng.random::<f64>() * 7.0,
            );
            let m = min_image(d, w);
            assert_eq!(m.z, d.z);
            let mut best = f64::INFINITY;
            for kx in -3..=3 {
                for ky in -3..=3 {
                    best = best.min((d + Vector3::new(kx as f64 * w, ky as f64 * w, 0.0)).norm());
                }
            }
            assert!(m.norm() <= best + 1e-12, "{d:?}");
            assert!(m.x.abs() <= 0.5 * w + 1e-15 && m.y.abs() <= 0.5 * w + 1e-15);
            for (a, b) in [(m.x, d.x), (m.y, d.y)] {
                let k = (a - b) / w;
                assert!((k - k.round()).abs() < 1e-12);
            }
        }
    }
}
