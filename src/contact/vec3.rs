//! A 3-vector of [`Lane`]s (structure of arrays for [`super::lane::F4`]) with the
//! operations of nalgebra's `Vector3<f64>` in nalgebra's order, so that the law gives
//! the bits of its nalgebra form.

use super::lane::Lane;
use nalgebra::Vector3;

/// One 3-vector per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct V3<L> {
    /// x components.
    pub(crate) x: L,
    /// y components.
    pub(crate) y: L,
    /// z components.
    pub(crate) z: L,
}

impl<L: Lane> V3<L> {
    /// The zero vector.
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        let z = L::splat(0.0);
        V3 { x: z, y: z, z }
    }
    /// nalgebra's `dot` (and `norm_squared`): `(a.x b.x + a.y b.y) + a.z b.z`.
    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// nalgebra's `cross`.
    #[inline(always)]
    pub(crate) fn cross(self, o: Self) -> Self {
        V3 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
    /// `self * s`, component by component.
    #[inline(always)]
    pub(crate) fn scale(self, s: L) -> Self {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// `self / s`, component by component.
    #[inline(always)]
    pub(crate) fn unscale(self, s: L) -> Self {
        V3 { x: self.x / s, y: self.y / s, z: self.z / s }
    }
    /// `self + o`.
    #[inline(always)]
    pub(crate) fn add(self, o: Self) -> Self {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
    /// `self - o`.
    #[inline(always)]
    pub(crate) fn sub(self, o: Self) -> Self {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
    /// `-self`.
    #[inline(always)]
    pub(crate) fn neg(self) -> Self {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }
    /// Per lane: `a` where `m` is set, else `b`.
    #[inline(always)]
    pub(crate) fn select(m: L::Mask, a: Self, b: Self) -> Self {
        V3 { x: L::select(m, a.x, b.x), y: L::select(m, a.y, b.y), z: L::select(m, a.z, b.z) }
    }
    /// Project `self` onto the plane normal to the unit vector `n` and rescale it to
    /// its former length (model.md §3); zero where the projection vanishes
    /// (`|p|^2 <= 1e-300`), unchanged where `self` is zero.
    #[inline(always)]
    pub(crate) fn to_tangent_plane(self, n: Self) -> Self {
        let len2 = self.dot(self);
        let p = self.sub(n.scale(self.dot(n)));
        let p2 = p.dot(p);
        let rotated = p.scale((len2 / p2).sqrt());
        let kept = len2.equal(L::splat(0.0));
        let dropped = p2.less_eq(L::splat(1e-300));
        Self::select(kept, self, Self::select(dropped, Self::zero(), rotated))
    }
}

impl From<Vector3<f64>> for V3<f64> {
    #[inline(always)]
    fn from(v: Vector3<f64>) -> Self {
        V3 { x: v.x, y: v.y, z: v.z }
    }
}

impl From<V3<f64>> for Vector3<f64> {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        Vector3::new(v.x, v.y, v.z)
    }
}
