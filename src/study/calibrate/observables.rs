//! The observables a calibration can target: the bulk numbers of a packing's
//! `summary.json` `structure` section, by the same names.

use crate::scene::packing::PackingSummary;

/// The observables of a packing a target may name, in store-column order.
pub const OBSERVABLES: &[&str] = &[
    "packing_fraction",
    "packing_fraction_voronoi",
    "coordination_number",
    "coordination_number_no_rattlers",
    "coordination_number_gap",
    "rattler_fraction",
];

/// The index of `name` in [`OBSERVABLES`], if it is one.
///
/// ```
/// use jkrdem::study::calibrate::observables::index;
/// assert_eq!(index("packing_fraction"), Some(0));
/// assert_eq!(index("porosity"), None);
/// ```
pub fn index(name: &str) -> Option<usize> {
    OBSERVABLES.iter().position(|o| *o == name)
}

/// The values of [`OBSERVABLES`] for a finished packing (dimensionless: volume
/// fractions, contacts per particle, the fraction of rattlers).
pub fn of_summary(sum: &PackingSummary) -> Vec<f64> {
    let st = &sum.structure;
    vec![
        st.packing_fraction,
        st.packing_fraction_voronoi,
        st.coordination_number,
        st.coordination_number_no_rattlers,
        st.coordination_number_gap,
        st.rattler_fraction,
    ]
}
