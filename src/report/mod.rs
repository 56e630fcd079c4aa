//! Reports: SVG charts (plotters).

pub mod chart;
