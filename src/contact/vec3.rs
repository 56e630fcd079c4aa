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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::lane::{F4, LANES};

    fn vecs() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(1.0, -2.0, 0.5),
            Vector3::new(1e-7, 3e-9, -4e-8),
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(-0.3, 0.1, 2.0f64.sqrt()),
            Vector3::new(1.0, 2.0, -2.0) / 3.0,
        ]
    }

    fn bits(v: Vector3<f64>) -> [u64; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    /// `V3<f64>` gives nalgebra's bits (the claim the law's bit-equality rests on).
    #[test]
    fn scalar_vectors_give_the_bits_of_nalgebra() {
        for a in vecs() {
            for b in vecs() {
                let (p, q) = (V3::from(a), V3::from(b));
                assert_eq!(p.dot(q).to_bits(), a.dot(&b).to_bits());
                assert_eq!(bits(p.cross(q).into()), bits(a.cross(&b)));
                assert_eq!(bits(p.add(q).into()), bits(a + b));
                assert_eq!(bits(p.sub(q).into()), bits(a - b));
                assert_eq!(bits(p.scale(b.x).into()), bits(a * b.x));
                assert_eq!(bits(p.neg().into()), bits(-a));
                if b.y != 0.0 {
                    assert_eq!(bits(p.unscale(b.y).into()), bits(a / b.y));
                }
            }
        }
        assert_eq!(Vector3::from(V3::<f64>::zero()), Vector3::zeros());
    }

    /// `V3<F4>` is `V3<f64>` lane by lane, to the bit, the tangent-plane rotation included.
    #[test]
    fn four_lane_vectors_are_the_scalar_vectors_lane_by_lane() {
        let v = vecs();
        let pick = |k: usize| -> [Vector3<f64>; LANES] { std::array::from_fn(|l| v[(k + l) % v.len()]) };
        let pack = |a: [Vector3<f64>; LANES]| V3 {
            x: F4(std::array::from_fn(|l| a[l].x)),
            y: F4(std::array::from_fn(|l| a[l].y)),
            z: F4(std::array::from_fn(|l| a[l].z)),
        };
        let lane = |p: V3<F4>, l: usize| Vector3::new(p.x.0[l], p.y.0[l], p.z.0[l]);
        for k in 0..v.len() {
            let (a, b) = (pick(k), pick(k + 2));
            let (p, q) = (pack(a), pack(b));
            let n = b.map(|x| if x.norm() > 0.0 { x.normalize() } else { Vector3::z() });
            let nn = pack(n);
            for l in 0..LANES {
                let (s, t) = (V3::from(a[l]), V3::from(b[l]));
                assert_eq!(p.dot(q).0[l].to_bits(), s.dot(t).to_bits());
                assert_eq!(bits(lane(p.cross(q), l)), bits(s.cross(t).into()));
                assert_eq!(bits(lane(p.scale(q.z), l)), bits(s.scale(t.z).into()));
                assert_eq!(bits(lane(p.sub(q).neg(), l)), bits(s.sub(t).neg().into()));
                let want: Vector3<f64> = s.to_tangent_plane(V3::from(n[l])).into();
                assert_eq!(bits(lane(p.to_tangent_plane(nn), l)), bits(want));
            }
        }
    }
}
