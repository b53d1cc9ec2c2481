//! Figures: a small SVG canvas in millimetre world coordinates, and the robot drawing.

pub mod field_map;
pub mod robot;
pub mod svg;
