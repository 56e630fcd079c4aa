//! Joint draws of the emulated function: what the emulator's own uncertainty does to a
//! statistic over many points (the mean, the spread over the parameters), which the
//! marginal variances of [`Emulator::predict`] cannot tell.

use super::Emulator;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

impl Emulator {
    /// `k` draws of the latent function (noise-free replica mean, observable units) at
    /// the points `x`, from the Gaussian-process posterior: `mean + L z`, `L L^T` the
    /// posterior covariance `K** - K*^T K^-1 K*` (Rasmussen & Williams 2006, eq. 2.24)
    /// with a jitter of `1e-10 s2` (raised tenfold until it factorises, up to `1e-4 s2`),
    /// `z` standard normal from a Xoshiro256++ stream seeded by `seed`. Cost
    /// `O(m^3 + n m^2)` for `m` points: keep `m` to a few hundred.
    ///
    /// Errors: a point the emulator cannot take ([`Emulator::predict`] gives NaN there), or a
    /// covariance that does not factorise.
    pub fn draws(&self, x: &[Vec<f64>], k: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
        let t: Vec<Vec<f64>> = x
            .iter()
            .map(|r| self.input(r).ok_or_else(|| Error::Input(format!("emulator: cannot predict at {r:?}"))))
            .collect::<Result<_>>()?;
        let m = t.len();
        let ks = self.post.cross(&t);
        let mean = self.post.mean(&ks);
        let v = self.post.whiten(&ks);
        let kss = DMatrix::from_fn(m, m, |a, b| self.post.prior(&t[a], &t[b]));
        let post = kss - v.transpose() * v;
        let mut jitter = 1e-10 * self.s2;
        let l = loop {
            let mut p = post.clone();
            for a in 0..m {
                p[(a, a)] += jitter;
            }
            if let Some(ch) = p.cholesky() {
                break ch.unpack();
            }
            jitter *= 10.0;
            if jitter > 1e-4 * self.s2 {
                return Err(Error::Analysis("emulator: the posterior covariance does not factorise".into()));
            }
        };
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        Ok((0..k)
            .map(|_| {
                let z = DVector::from_fn(m, |_, _| StandardNormal.sample(&mut rng));
                let f = &mean + &l * z;
                f.iter().map(|v| self.y_mean + self.y_sd * v).collect()
            })
            .collect())
    }
}
