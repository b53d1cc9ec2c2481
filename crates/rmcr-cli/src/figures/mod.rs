//! Figures: a small SVG canvas in millimetre world coordinates, and the robot drawing;
//! plotters figures (SVG + PNG + GIF) of sequences and workspaces.

pub mod branches;
pub mod chart;
pub mod charts;
pub mod field_map;
pub mod plot;
pub mod robot;
pub mod rod3d;
pub mod sequence;
pub mod size;
pub mod sources;
pub mod style;
pub mod svg;
