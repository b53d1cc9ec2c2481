//! Figures: a small SVG canvas in millimetre world coordinates, and the robot drawing.

pub mod chart;
pub mod robot;
pub mod svg;
