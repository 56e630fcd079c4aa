//! A calibration's free parameter ([`Parameter`]: a dotted key of the scene file and
//! its range) and how its range maps to the unit interval ([`Scale`]). A leaf: the
//! file check, the prior and the charts all use it.

/// How a parameter's range maps to the unit interval (and its prior: uniform in that
/// coordinate).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `x = low + u (high - low)`.
    Linear,
    /// `x = low (high / low)^u`: a log-uniform prior.
    Log,
}

/// A checked free parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The dotted key of the scene file.
    pub name: String,
    /// Lower bound, the key's units.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// The scale of the unit coordinate.
    pub scale: Scale,
}

impl Parameter {
    /// The physical value at unit coordinate `u` in [0, 1].
    ///
    /// ```
    /// use jkrdem::study::calibrate::parameter::{Parameter, Scale};
    /// let p = Parameter { name: "g".into(), low: 1e-4, high: 1e-2, scale: Scale::Log };
    /// assert!((p.physical(0.5) - 1e-3).abs() < 1e-15 && (p.unit(1e-3) - 0.5).abs() < 1e-12);
    /// ```
    pub fn physical(&self, u: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.low + u * (self.high - self.low),
            Scale::Log => self.low * (self.high / self.low).powf(u),
        }
    }

    /// The unit coordinate of the physical value `x` (inverse of [`physical`](Self::physical)).
    pub fn unit(&self, x: f64) -> f64 {
        match self.scale {
            Scale::Linear => (x - self.low) / (self.high - self.low),
            Scale::Log => (x / self.low).ln() / (self.high / self.low).ln(),
        }
    }
}
