//! The event search of the impact integrators: where a quantity of the state changes
//! sign inside one RK4 step (the maximum overlap, the separation), found on the step
//! length so the located state is the integrator's own fourth-order solution.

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
