//! Per-contact history of the tangential springs (model.md §3).

use super::vec3::V3;
use nalgebra::Vector3;

/// The stretched springs of one contact: created zero when the contact forms, kept
/// while it exists (also at negative overlap) and dropped when it breaks.
///
/// Eight `f64`, aligned to a 64-byte cache line: the packing engine reads and writes
/// one per active contact and step, and an unaligned one would straddle two lines.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(align(64))]
pub struct ContactHistory {
    /// Sliding displacement `xi` \[m\]: integral of the tangential relative velocity,
    /// in the tangent plane.
    pub slide: Vector3<f64>,
    /// Twisting angle `phi` \[rad\]: integral of `(omega_i - omega_j) . n`.
    pub twist: f64,
    /// Rolling displacement `zeta` \[m\]: integral of the rolling velocity, in the
    /// tangent plane.
    pub roll: Vector3<f64>,
    /// `x = ah^(1/2)` at the last evaluation (0 before the first): the warm start of
    /// the attached-branch solve.
    pub x: f64,
}

/// Project `s` onto the plane normal to the unit vector `n` and rescale it to its
/// former length (model.md §3: springs stay in the tangent plane as `n` turns); zero
/// where the projection vanishes (`|p|^2 <= 1e-300`), `s` itself where `s` is zero.
///
/// ```
/// use nalgebra::Vector3;
/// use jkrdem::contact::history::to_tangent_plane;
/// let s = to_tangent_plane(Vector3::new(1.0, 0.0, 1.0), &Vector3::z());
/// assert!((s - Vector3::new(2f64.sqrt(), 0.0, 0.0)).norm() < 1e-15);
/// ```
#[inline]
pub fn to_tangent_plane(s: Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    V3::from(s).to_tangent_plane(V3::from(*n)).into()
}

#[cfg(test)]
mod tests {
    use crate::contact::history::to_tangent_plane;
    use crate::contact::ContactHistory;
    use nalgebra::Vector3;

    #[test]
    fn a_history_is_one_zeroed_cache_line() {
        assert_eq!((std::mem::size_of::<ContactHistory>(), std::mem::align_of::<ContactHistory>()), (64, 64));
        let h = ContactHistory::default();
        assert_eq!((h.slide, h.twist, h.roll, h.x), (Vector3::zeros(), 0.0, Vector3::zeros(), 0.0));
    }

    /// The spring ends in the tangent plane with its former length, turned the short
    /// way (its component along its own projection is positive); zero stays zero and a
    /// spring along the normal is dropped.
    #[test]
    fn springs_are_projected_into_the_tangent_plane_and_rescaled() {
        let n = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        for s in [Vector3::new(1e-9, 0.0, 0.0), Vector3::new(-3.0, 5.0, 0.5), Vector3::new(0.0, 0.0, 1e-20)] {
            let t = to_tangent_plane(s, &n);
            assert!(t.dot(&n).abs() < 1e-15 * s.norm(), "{t:?}");
            assert!((t.norm() / s.norm() - 1.0).abs() < 1e-15);
            assert!(t.dot(&(s - n * s.dot(&n))) > 0.0);
        }
        // Already in the plane: unchanged up to rounding.
        let s = Vector3::new(2.0, -1.0, 0.0);
        assert!((to_tangent_plane(s, &Vector3::z()) - s).norm() < 1e-15);
        assert_eq!(to_tangent_plane(Vector3::zeros(), &n), Vector3::zeros());
        assert_eq!(to_tangent_plane(Vector3::new(0.0, 0.0, 3.0), &Vector3::z()), Vector3::zeros());
    }
}
