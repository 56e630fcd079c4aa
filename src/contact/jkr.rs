//! The JKR normal law in scaled form (model.md §2).
//!
//! Scales: overlaps in units of `a0^2 / R`, forces in units of `F_C`, energies in
//! units of `F_C a0^2 / R`. With `x = ah^(1/2) = (a/a0)^(1/2)` every quantity of
//! the attached branch is a polynomial in `x`:
//!
//! - scaled overlap  `g(x) = x^4 - (2/3) x`            (`delta = (a0^2/R) g`)
//! - scaled force    `f(x) = 4 (x^6 - x^3)`            (`F_ne = F_C f`, repulsive > 0)
//! - scaled energy   `u(x) = 4 (P(x) - P(x0))`, `P = (2/5) x^10 - (2/3) x^7 + (1/6) x^4`,
//!   the work stored from the snap-in point `x0 = (2/3)^(1/3)` (`delta = 0`).
//!
//! The inverse, `x(delta)`, is [`branch_x`]: a closed-form quartic solve polished
//! by Newton steps in a form free of cancellation near the branch end.

use super::lane::Lane;
use serde::{Deserialize, Serialize};

/// `x` at snap-in (`delta = 0`): `(2/3)^(1/3)`, i.e. `ah = (2/3)^(2/3)`.
pub const X_SNAP: f64 = 0.873_580_464_736_298_9;
/// `x` at the end of the attached branch (Marshall break, `delta = -delta_C`): `6^(-1/3)`.
pub const X_END: f64 = 0.550_321_208_149_104_5;
/// Low-order part of `X_END` (double-double), so that `X_END + X_END_LO` is `6^(-1/3)` to ~1e-32.
const X_END_LO: f64 = -9.851_067_964_905_209e-18;
/// `x` at the force minimum `-F_C` (LAMMPS break): `2^(-1/3)`, i.e. `ah = 2^(-2/3)`.
pub const X_FMIN: f64 = 0.793_700_525_984_099_8;

/// Scaled overlap `g(x) = x^4 - (2/3) x`, i.e. `delta R / a0^2` (model.md §2).
///
/// ```
/// use jkrdem::contact::jkr::{scaled_overlap, X_SNAP};
/// assert!(scaled_overlap(X_SNAP).abs() < 1e-15);
/// ```
#[inline]
pub fn scaled_overlap(x: f64) -> f64 {
    x * (x * x * x - 2.0 / 3.0)
}

/// Derivative `g'(x) = 4 x^3 - 2/3` of the scaled overlap.
#[inline]
pub fn scaled_overlap_dx(x: f64) -> f64 {
    4.0 * x * x * x - 2.0 / 3.0
}

/// Scaled elastic force `F_ne / F_C = 4 (ah^3 - ah^(3/2)) = 4 (x^6 - x^3)` (model.md §2, seed Eq. 1a).
///
/// ```
/// use jkrdem::contact::jkr::{scaled_force, X_FMIN, X_SNAP};
/// assert!((scaled_force(X_FMIN) + 1.0).abs() < 1e-14);        // -F_C at ah = 2^(-2/3)
/// assert!((scaled_force(X_SNAP) + 8.0 / 9.0).abs() < 1e-14);  // snap-in at -8/9 F_C
/// assert_eq!(scaled_force(1.0), 0.0);                         // zero at ah = 1
/// ```
#[inline]
pub fn scaled_force(x: f64) -> f64 {
    scaled_force_of(x * x * x, 1.0)
}

/// Scaled elastic force `F_ne / F_u = 4 x^3 (x^3 - c)` from `x3 = ah^(3/2)` and the
/// adhesion number `c` (seed Eq. 1a with `c = 1`, `4 (ah^3 - ah^(3/2))`; Hertz with
/// `c = 0`), over a lane type: the one form [`scaled_force`] and the crate's contact
/// kernels (one contact or four) evaluate.
#[inline(always)]
pub(crate) fn scaled_force_of<L: Lane>(x3: L, c: L) -> L {
    L::splat(4.0) * x3 * (x3 - c)
}

/// Antiderivative `P(x)` with `dP/dx = f(x) g'(x) / 4`.
#[inline]
fn p_energy(x: f64) -> f64 {
    let x3 = x * x * x;
    let x4 = x3 * x;
    x4 * (x3 * (0.4 * x3 - 2.0 / 3.0) + 1.0 / 6.0)
}

/// Scaled stored energy `U / (F_C a0^2 / R) = int_0^delta F_ne d delta`, zero at snap-in
/// (`delta = 0`). Positive in the neck (`delta < 0`), where the force is attractive.
#[inline]
pub fn scaled_energy(x: f64) -> f64 {
    4.0 * (p_energy(x) - p_energy(X_SNAP))
}

/// How a contact that exists at negative overlap is lost (model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BreakRule {
    /// Lost at `delta = -delta_C`, the end of the attached branch (displacement
    /// controlled; Marshall 2009). The default.
    #[default]
    Marshall,
    /// Lost where the tensile force peaks at `-F_C` (`ah = 2^(-2/3)`), as LAMMPS's
    /// `pair_style granular jkr` does (load controlled).
    Lammps,
}

impl BreakRule {
    /// `x = ah^(1/2)` at which the contact is lost.
    #[inline]
    pub fn x_break(self) -> f64 {
        match self {
            BreakRule::Marshall => X_END,
            BreakRule::Lammps => X_FMIN,
        }
    }

    /// Scaled overlap at break, `delta_break R / a0^2` (negative).
    pub fn scaled_break_overlap(self) -> f64 {
        scaled_overlap(self.x_break())
    }

    /// Scaled pull-off work `W / (F_C a0^2 / R)`: the energy lost per impact by an
    /// undamped contact (model.md §6).
    ///
    /// ```
    /// use jkrdem::contact::jkr::BreakRule;
    /// // W = 0.9355 F_C delta_C with delta_C = a0^2 / (2 6^(1/3) R)
    /// let w = BreakRule::Marshall.scaled_pull_off_work() * 2.0 * 6f64.cbrt();
    /// assert!((w - 0.9355).abs() < 1e-4);
    /// ```
    pub fn scaled_pull_off_work(self) -> f64 {
        scaled_energy(self.x_break())
    }

    /// The name used in study files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BreakRule::Marshall => "marshall",
            BreakRule::Lammps => "lammps",
        }
    }
}

impl std::str::FromStr for BreakRule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "marshall" => Ok(BreakRule::Marshall),
            "lammps" => Ok(BreakRule::Lammps),
            _ => Err(format!("'{s}' (allowed: marshall, lammps)")),
        }
    }
}

/// Smallest scaled overlap on the attached branch, `g(6^(-1/3)) = -6^(-1/3)/2`.
pub const G_END: f64 = -0.275_160_604_074_552_23;
const G_END_LO: f64 = 4.925_533_982_452_604e-18;

/// The attached-branch solve: `x = ah^(1/2)` for scaled overlap `d = delta R / a0^2`,
/// the largest real root of `x^4 - (2/3) x - d = 0` (model.md §2).
///
/// Returns `None` below the end of the branch (`d < -6^(-1/3)/2`, i.e.
/// `delta < -delta_C`), where no attached contact exists. Relative error <= 1e-12
/// everywhere on the branch (tests compare with a double-double bisection).
///
/// Method: Ferrari's resolvent cubic `m^3 + d m - 1/18 = 0` solved by Cardano in a
/// cancellation-free form, then `x = (sqrt(2m) + sqrt(4/(3 sqrt(2m)) - 2m)) / 2`;
/// then Newton steps on `y = x - 6^(-1/3)`, where the quartic reads
/// `y^2 (6 xe^2 + 4 xe y + y^2) = d - g_end`, accurate near the double root at the
/// branch end.
///
/// ```
/// use jkrdem::contact::jkr::{branch_x, scaled_overlap};
/// let x = branch_x(0.3).unwrap();
/// assert!((scaled_overlap(x) - 0.3).abs() < 1e-15);
/// assert!(branch_x(-0.3).is_none());
/// ```
#[inline]
pub fn branch_x(d: f64) -> Option<f64> {
    // eps = d - g_end, computed with the double-double constant.
    let eps = (d - G_END) - G_END_LO;
    if eps.is_nan() || eps < 0.0 {
        return None;
    }
    // Closed form (Ferrari + Cardano).
    let disc = (1.0 / 1296.0 + (d / 3.0).powi(3)).max(0.0);
    let u = (1.0 / 36.0 + disc.sqrt()).cbrt();
    let b = -d / (3.0 * u);
    let m = if d > 0.0 {
        // u + b cancels for d > 0: use (u^3 + b^3) / (u^2 - u b + b^2).
        (1.0 / 18.0) / (u * u - u * b + b * b)
    } else {
        u + b
    };
    let r = (2.0 * m).sqrt();
    let inner = (4.0 / (3.0 * r) - r * r).max(0.0);
    let x_closed = 0.5 * (r + inner.sqrt());
    // Newton polish in y = x - x_end (h convex and increasing for y > 0).
    let xe = X_END;
    let mut y = (x_closed - xe) - X_END_LO;
    let y_small = (eps / (6.0 * xe * xe)).sqrt(); // an upper bound of the root
    if y.is_nan() || y <= 0.0 || y > y_small {
        y = y_small;
    }
    let polish = |mut y: f64| {
        for _ in 0..3 {
            let q = 6.0 * xe * xe + y * (4.0 * xe + y);
            let h = y * y * q - eps;
            let dh = 4.0 * y * (3.0 * xe * xe + y * (3.0 * xe + y));
            if dh <= 0.0 {
                break;
            }
            let step = h / dh;
            y -= step;
            if step.abs() <= 1e-17 * y.abs() {
                break;
            }
        }
        y
    };
    y = polish(y);
    // A start far below the root (the closed form rounded onto the branch end, one ulp
    // of `d` above it) sends the first step far past it, and three steps do not come
    // back: restart from the upper bound, from where Newton descends onto the root.
    // Taken only where the result is off by more than the root itself.
    if y > 2.0 * y_small {
        y = polish(y_small);
    }
    Some(xe + (X_END_LO + y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The special points of the attached branch (model.md §2), in `x = ah^(1/2)`.
    #[test]
    fn branch_points_are_the_roots_of_their_defining_equations() {
        // Snap-in: g(x) = 0, x^3 = 2/3; end (Marshall): g'(x) = 0, x^3 = 1/6; force
        // minimum (LAMMPS): f'(x) = 0, x^3 = 1/2. Constants to the last bit or two.
        assert!((X_SNAP.powi(3) - 2.0 / 3.0).abs() < 4e-16);
        assert!((X_END.powi(3) - 1.0 / 6.0).abs() < 1e-16);
        assert!((X_FMIN.powi(3) - 0.5).abs() < 2e-16);
        assert!(scaled_overlap(X_SNAP).abs() < 4e-16 && scaled_overlap_dx(X_END).abs() < 4e-16);
        assert!((scaled_overlap(X_END) - G_END).abs() < 1e-16);
        assert!((G_END + 0.5 * 6f64.powf(-1.0 / 3.0)).abs() < 1e-16);
        // Forces in units of F_C: -8/9 at snap-in, -1 at the minimum, -5/9 at the
        // branch end, 0 at ah = 1 (a = a0, the zero-load radius).
        assert!((scaled_force(X_SNAP) + 8.0 / 9.0).abs() < 1e-15);
        assert!((scaled_force(X_FMIN) + 1.0).abs() < 1e-15);
        assert!((scaled_force(X_END) + 5.0 / 9.0).abs() < 1e-15);
        assert_eq!(scaled_force(1.0), 0.0);
        // X_FMIN is the minimum: neighbours on both sides pull less.
        for h in [1e-3, 1e-2] {
            assert!(scaled_force(X_FMIN - h) > -1.0 && scaled_force(X_FMIN + h) > -1.0);
        }
        assert_eq!(BreakRule::Marshall.x_break(), X_END);
        assert_eq!(BreakRule::Lammps.x_break(), X_FMIN);
        // delta_C in units of a0^2 / R is 1 / (2 6^(1/3)) = -G_END.
        assert!((BreakRule::Marshall.scaled_break_overlap() + 1.0 / (2.0 * 6f64.cbrt())).abs() < 1e-16);
    }

    /// The branch solve inverts `g` on the whole branch, returns the largest root
    /// (`x >= X_END`), grows with the overlap and refuses overlaps below the end.
    #[test]
    fn branch_x_inverts_the_scaled_overlap_on_the_whole_branch() {
        let mut last = 0.0;
        let n = 2000;
        for k in 1..=n {
            // From just above the branch end to deep overlaps (d up to ~e^5).
            let d = G_END + (G_END.abs() + 150.0) * (k as f64 / n as f64).powi(4);
            let x = branch_x(d).unwrap();
            assert!(x >= X_END && x > last, "d = {d}: x = {x}");
            // Forward error: |g(x) - d| within a few roundings of the terms of g.
            let scale = x.powi(4) + 2.0 / 3.0 * x;
            assert!((scaled_overlap(x) - d).abs() <= 2e-15 * scale, "d = {d}");
            last = x;
        }
        // The end of the branch is G_END + G_END_LO: the double G_END lies just below it,
        // the next double above it just inside.
        assert!(branch_x(G_END).is_none() && branch_x(f64::NAN).is_none());
        // Within a few ulps of the end the root is X_END + (eps / (6 X_END^2))^(1/2),
        // eps = d - (G_END + G_END_LO) (the quartic near its double root; the next term
        // is smaller by y / X_END ~ 1e-8). One ulp above the end once gave x = 1.159.
        for k in 1..=8 {
            let d = G_END + k as f64 * f64::EPSILON * G_END.abs() / 1.1;
            let eps = (d - G_END) - 4.925_533_982_452_604e-18;
            let want = X_END + (eps / (6.0 * X_END * X_END)).sqrt();
            let x = branch_x(d).unwrap();
            assert!((x - want).abs() < 1e-15, "d = G_END + {k} ulp: {x} vs {want}");
        }
        // d = 0 is snap-in, and the largest root: the other root of x^4 = (2/3) x is 0.
        assert!((branch_x(0.0).unwrap() - X_SNAP).abs() < 1e-15);
        // Deep in: Hertz, x^4 ~ d.
        let d = 1e8;
        assert!((branch_x(d).unwrap() / d.powf(0.25) - 1.0).abs() < 1e-5);
    }

    /// `u(x)` is the work of the force along the overlap: `du/dx = f(x) g'(x)`, zero at
    /// snap-in (checked by central differences: truncation `h^2 u''' / 6` below 1e-10,
    /// rounding `eps u / h` below 1e-9 relative to the largest term).
    #[test]
    fn scaled_energy_is_the_integral_of_the_force_over_the_overlap() {
        assert_eq!(scaled_energy(X_SNAP), 0.0);
        let h = 1e-6;
        for x in [0.6, X_FMIN, 0.9, 1.0, 1.3, 2.0] {
            let du = (scaled_energy(x + h) - scaled_energy(x - h)) / (2.0 * h);
            let want = scaled_force(x) * scaled_overlap_dx(x);
            assert!((du - want).abs() < 1e-8 * (1.0 + want.abs()), "x = {x}: {du} vs {want}");
        }
        // In the neck the force is attractive: pulling out costs work, so u > 0.
        assert!(scaled_energy(X_END) > scaled_energy(X_FMIN) && scaled_energy(X_FMIN) > 0.0);
        // model.md §6: W = 0.9355 F_C delta_C (0.935 502 783 271 93: the polynomial
        // evaluated independently, in Python).
        let w = BreakRule::Marshall.scaled_pull_off_work() / (-G_END);
        assert!((w - 0.935_502_783_271_93).abs() < 1e-12, "{w}");
        assert!(BreakRule::Lammps.scaled_pull_off_work() < BreakRule::Marshall.scaled_pull_off_work());
    }

    #[test]
    fn break_rules_read_and_write_their_names() {
        for r in [BreakRule::Marshall, BreakRule::Lammps] {
            assert_eq!(r.name().parse::<BreakRule>().unwrap(), r);
        }
        assert_eq!(BreakRule::default(), BreakRule::Marshall);
        assert!("hertz".parse::<BreakRule>().unwrap_err().contains("allowed: marshall, lammps"));
    }
}
