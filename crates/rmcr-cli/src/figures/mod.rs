//! Figures: a small SVG canvas in millimetre world coordinates, and the robot drawing;
//! plotters figures (SVG + PNG + GIF) of sequences and workspaces.

pub mod chart;
pub mod charts;
pub mod field_map;
pub mod plot;
pub mod robot;
pub mod sequence;
pub mod svg;
