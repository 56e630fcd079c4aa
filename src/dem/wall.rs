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
