//! The flat wall at `z = 0`: one contact slot per particle, with the particle-wall
//! laws (one per radius) and the step of one wall contact.

use crate::contact::full::evaluate;
use crate::contact::{ContactHistory, ContactLaw, ContactLoad, Kinematics};
use nalgebra::Vector3;

/// The loads of a wall contact on its particle.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct WallLoad {
    /// Force \[N\].
    pub(super) force: Vector3<f64>,
    /// Torque \[N m\].
    pub(super) torque_i: Vector3<f64>,
}

impl From<ContactLoad> for WallLoad {
    fn from(l: ContactLoad) -> Self {
        Self { force: l.force, torque_i: l.torque_i }
    }
}

/// The wall contact of one particle (its activity is kept apart, in
/// [`Walls::active`]: the every-step check of a particle off the wall reads one byte).
#[derive(Debug, Clone, Copy)]
pub(super) struct WallSlot {
    /// Index into [`Walls::laws`] (0: the monodisperse law).
    pub(super) law: u32,
    /// History of the contact (meaningful while active).
    pub(super) hist: ContactHistory,
    /// Force and torque on the particle (meaningful while active).
    pub(super) load: WallLoad,
}

/// The wall contacts of all particles (index `i` in `slots` and `active`).
#[derive(Debug)]
pub(super) struct Walls {
    /// One slot per particle.
    pub(super) slots: Vec<WallSlot>,
    /// Whether particle `i` touches the wall.
    pub(super) active: Vec<bool>,
    /// Particle-wall laws (0: the monodisperse law; one more per other radius).
    pub(super) laws: Vec<ContactLaw>,
}

impl Walls {
    /// No particles yet; `mono`: the law of the reference radius.
    pub(super) fn new(mono: ContactLaw) -> Self {
        Self { slots: Vec::new(), active: Vec::new(), laws: vec![mono] }
    }

    /// The slot of a new particle, off the wall, with law `law` (`None`: the
    /// monodisperse law).
    pub(super) fn push(&mut self, law: Option<ContactLaw>) {
        let law = match law {
            None => 0,
            Some(l) => {
                self.laws.push(l);
                (self.laws.len() - 1) as u32
            }
        };
        self.slots.push(WallSlot { law, hist: ContactHistory::default(), load: WallLoad::default() });
        self.active.push(false);
    }
}

/// Advance the wall contact of one particle (at `x` \[m\], velocity `v` \[m/s\], spin
/// `w` \[rad/s\], radius `r` \[m\]) by `dt` \[s\]; its load is left in the slot.
/// Returns (1 if it broke, overlap / radius).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn wall_step(
    laws: &[ContactLaw],
    s: &mut WallSlot,
    active: &mut bool,
    x: Vector3<f64>,
    v: Vector3<f64>,
    w: Vector3<f64>,
    r: f64,
    frozen: bool,
    dt: f64,
) -> (u64, f64) {
    if frozen {
        s.load = WallLoad::default();
        return (0, 0.0);
    }
    let delta = r - x.z;
    if !*active {
        if delta >= 0.0 {
            *active = true;
            s.hist = ContactHistory::default();
        } else {
            return (0, 0.0);
        }
    }
    let k =
        Kinematics { n: -Vector3::z(), delta, dv: v, w_i: w, w_j: Vector3::zeros(), lever_i: r - delta, lever_j: 0.0 };
    match evaluate(&laws[s.law as usize], &mut s.hist, &k, dt) {
        Some(l) => {
            s.load = l.into();
            (0, delta / r)
        }
        None => {
            *active = false;
            s.hist = ContactHistory::default();
            s.load = WallLoad::default();
            (1, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::jkr::{scaled_force, scaled_overlap};
    use crate::contact::{BreakRule, Pair, Particle, Partner, Resistance};

    const R: f64 = 5e-6;

    fn law(gamma: f64) -> (Pair, ContactLaw) {
        let p = Particle::new(R, 2500.0, 1e7, 0.2).unwrap();
        let pair = Pair::new(&p, &Partner::RigidWall, gamma).unwrap();
        (pair, ContactLaw::new(&pair, 0.4 * p.mass() * R * R, 0.0, BreakRule::Marshall, &Resistance::default()))
    }

    fn step(laws: &[ContactLaw], s: &mut WallSlot, active: &mut bool, z: f64, v: Vector3<f64>) -> (u64, f64) {
        wall_step(laws, s, active, Vector3::new(0.0, 0.0, z), v, Vector3::zeros(), R, false, 1e-9)
    }

    fn slot() -> WallSlot {
        WallSlot { law: 0, hist: ContactHistory::default(), load: WallLoad::default() }
    }

    /// One sphere pressed on the wall: Hertz `(4/3) E R^(1/2) delta^(3/2)` up along z at
    /// surface energy 0, JKR `F_C f(x)` with adhesion; no torque without tangential
    /// motion; the contact forms at `delta >= 0` (relative 1e-12: the closed forms).
    #[test]
    fn the_wall_force_on_one_sphere_is_the_normal_law() {
        let (pair, hertz) = law(0.0);
        let laws = [hertz];
        let (mut s, mut active) = (slot(), false);
        assert_eq!(step(&laws, &mut s, &mut active, R * 1.001, Vector3::zeros()), (0, 0.0));
        assert!(!active);
        let delta = 1e-3 * R;
        let (b, ratio) = step(&laws, &mut s, &mut active, R - delta, Vector3::zeros());
        assert!(active && b == 0 && (ratio - 1e-3).abs() < 1e-15);
        let f = 4.0 / 3.0 * pair.youngs * R.sqrt() * delta.powf(1.5);
        assert!((s.load.force.z / f - 1.0).abs() < 1e-12 && s.load.force.x == 0.0 && s.load.force.y == 0.0);
        assert_eq!(s.load.torque_i, Vector3::zeros());
        // Lifted off: Hertz breaks at once.
        assert_eq!(step(&laws, &mut s, &mut active, R * 1.0001, Vector3::zeros()), (1, 0.0));
        assert!(!active && s.load.force == Vector3::zeros());
        let (pair, jkr) = law(0.05);
        let laws = [jkr];
        let (mut s, mut active) = (slot(), false);
        let scale = jkr.normal().overlap_scale();
        for x in [1.3, 1.0, 0.8, 0.6] {
            let d = scale * scaled_overlap(x);
            step(&laws, &mut s, &mut active, R - d, Vector3::zeros());
            assert!(active, "x = {x}");
            let f = pair.pull_off_force() * scaled_force(x);
            assert!((s.load.force.z - f).abs() < 1e-12 * pair.pull_off_force(), "x = {x}");
        }
        // Beyond the break overlap -delta_C: lost, counted once.
        let beyond = R + 1.001 * pair.critical_overlap();
        assert_eq!(step(&laws, &mut s, &mut active, beyond, Vector3::zeros()), (1, 0.0));
        assert_eq!(step(&laws, &mut s, &mut active, beyond, Vector3::zeros()), (0, 0.0));
        // A frozen sphere carries no wall load.
        let (mut s, mut active) = (slot(), false);
        let out = wall_step(
            &laws,
            &mut s,
            &mut active,
            Vector3::new(0.0, 0.0, 0.9 * R),
            Vector3::zeros(),
            Vector3::zeros(),
            R,
            true,
            1e-9,
        );
        assert!(out == (0, 0.0) && !active && s.load.force == Vector3::zeros());
    }

    /// A sphere sliding fast on the wall meets the Coulomb limit `mu |F_ne|` (no adhesion),
    /// against its motion, and the torque `l n x F_t` of that force about its centre.
    #[test]
    fn a_sliding_sphere_meets_coulomb_friction() {
        let (pair, hertz) = law(0.0);
        let laws = [hertz];
        let (mut s, mut active) = (slot(), false);
        let delta = 2e-3 * R;
        step(&laws, &mut s, &mut active, R - delta, Vector3::new(5.0, 0.0, 0.0));
        let fn_ = 4.0 / 3.0 * pair.youngs * R.sqrt() * delta.powf(1.5);
        assert!((s.load.force.z / fn_ - 1.0).abs() < 1e-12);
        assert!((-s.load.force.x / (0.3 * fn_) - 1.0).abs() < 1e-12 && s.load.force.y == 0.0);
        // Lever r - delta from the centre to the contact plane, n = -z: the torque spins
        // the sphere towards rolling along +x (spin along +y).
        let t = (R - delta) * (-Vector3::z()).cross(&Vector3::new(s.load.force.x, 0.0, 0.0));
        assert!((s.load.torque_i - t).norm() < 1e-12 * t.norm() && t.y > 0.0);
    }
}
