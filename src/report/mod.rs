//! Reports: SVG charts drawn with plotters. [`chart`] draws lines, points, bands and
//! error bars with a legend panel; [`bars`] draws histograms and tornado charts;
//! [`ticks`] makes tick labels that differ from their neighbours.

mod axes;
pub mod bars;
pub mod chart;
pub mod ticks;
