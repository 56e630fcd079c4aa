//! What the impact integrators (JKR and Hertz) share: the classical RK4 step of the
//! state `(x, v, t)` in the scaled time, and the event search: where a quantity of the
//! state changes sign inside one step (the maximum overlap, the separation), found on
//! the step length so the located state is the integrator's own fourth-order solution.

/// One classical RK4 step of length `h` from `(x, v, t)`, where `rhs(x, v)` returns
/// `(dx/ds, dv/ds, dt/ds)` (the right-hand side does not depend on `t`).
///
/// ```
/// use jkrdem::scene::impact::root::rk4_step;
/// // x' = v, v' = -x, t' = 1: a quarter period of the harmonic oscillator.
/// let n = 1000;
/// let h = std::f64::consts::FRAC_PI_2 / n as f64;
/// let mut y = (1.0, 0.0, 0.0);
/// for _ in 0..n {
///     y = rk4_step(|x, v| (v, -x, 1.0), y, h);
/// }
/// assert!(y.0.abs() < 1e-12 && (y.1 + 1.0).abs() < 1e-12);
/// ```
#[inline(always)]
pub fn rk4_step(rhs: impl Fn(f64, f64) -> (f64, f64, f64), (x, v, t): (f64, f64, f64), h: f64) -> (f64, f64, f64) {
    let (k1x, k1v, k1t) = rhs(x, v);
    let (k2x, k2v, k2t) = rhs(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    let (k3x, k3v, k3t) = rhs(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    let (k4x, k4v, k4t) = rhs(x + h * k3x, v + h * k3v);
    let w = h / 6.0;
    (
        x + w * (k1x + 2.0 * (k2x + k3x) + k4x),
        v + w * (k1v + 2.0 * (k2v + k3v) + k4v),
        t + w * (k1t + 2.0 * (k2t + k3t) + k4t),
    )
}

/// Zero of `z(state(s))` for the step length `s` in `(0, h]`, `z` going from `z0` (at
/// 0) to `z1` (at `h`) with a sign change: the Illinois method (regula falsi that halves
/// the stale end's value when one end is kept twice). `at(s)` returns the state after
/// a step `s` and its `z`. Stops after `iters` steps, when the bracket is below
/// `rel_tol * h`, at an exact zero, or when `done(state, z)`. Returns the last step
/// length tried and its state (the step `h` and its state if none was tried).
///
/// ```
/// use jkrdem::scene::impact::root::illinois;
/// // The step s at which the "state" s^2 - 2 crosses zero, on (0, 2].
/// let (s, y) = illinois(2.0, -2.0, 2.0, 60, 1e-15, |s| (s * s - 2.0, s * s - 2.0), |_, z| z.abs() < 1e-14);
/// assert!((s - 2f64.sqrt()).abs() < 1e-12 && y.abs() < 1e-12);
/// ```
pub fn illinois<T: Copy>(
    h: f64,
    z0: f64,
    z1: f64,
    iters: usize,
    rel_tol: f64,
    at: impl Fn(f64) -> (T, f64),
    done: impl Fn(&T, f64) -> bool,
) -> (f64, T) {
    let (mut lo, mut flo) = (0.0, z0);
    let (mut hi, mut fhi) = (h, z1);
    let mut side = 0i8;
    let mut best = (h, at(h).0);
    for _ in 0..iters {
        if flo == fhi {
            break;
        }
        let s = (lo * fhi - hi * flo) / (fhi - flo);
        let (y, fs) = at(s);
        best = (s, y);
        if fs == 0.0 || (hi - lo) <= rel_tol * h {
            break;
        }
        if (fs > 0.0) == (flo > 0.0) {
            lo = s;
            flo = fs;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        } else {
            hi = s;
            fhi = fs;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        }
        if done(&y, fs) {
            break;
        }
    }
    best
}
