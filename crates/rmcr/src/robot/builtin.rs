//! The paper's robots (Table I; MODEL.md §2), built in code so that the shipped
//! `examples/robots/*.toml` can be tested against them.

use super::{Base, Magnet, Material, Module, Part, Robot, Segment};
use crate::magnetics::MagnetGeometry;
use crate::units::{GRAM, MM};

/// Built-in robot names.
pub(super) const NAMES: &[&str] = &["paper-rmcr", "paper-mcr"];

pub(super) fn robot(name: &str) -> Option<Robot> {
    match name {
        "paper-rmcr" => Some(paper(name, true)),
        "paper-mcr" => Some(paper(name, false)),
        _ => None,
    }
}

fn tube(name: &str, length_mm: f64, material: Material) -> Part {
    Part::Segment(Segment {
        name: name.into(),
        length: length_mm * MM,
        outer_diameter: 3.0 * MM,
        inner_diameter: 1.5 * MM,
        material,
        magnetization: None,
    })
}

fn mrm(name: &str, reprogrammable: bool) -> Part {
    // Axially magnetised NdFeB ring, OD 3 mm, ID 1 mm, h 3.3 mm, Br 1.3 T (paper §III-2).
    let ring = MagnetGeometry { outer_diameter: 3.0 * MM, inner_diameter: 1.0 * MM, height: 3.3 * MM, remanence: 1.3 };
    Part::Module(Module {
        name: name.into(),
        length: 15.0 * MM,
        diameter: 6.0 * MM,
        mass: 0.65 * GRAM,
        reprogrammable,
        psi: 0.0,
        magnet: Magnet::from_geometry(ring),
        reprogramming_axis: None,
    })
}

/// Table I, base to tip: Segment-3, MRM-2, Segment-2, MRM-1, Segment-1.
fn paper(name: &str, reprogrammable: bool) -> Robot {
    Robot {
        name: name.into(),
        base: Base::default(),
        parts: vec![
            tube("Segment-3", 12.0, Material::dragon_skin_30()),
            mrm("MRM-2", reprogrammable),
            tube("Segment-2", 26.0, Material::ecoflex_00_30()),
            mrm("MRM-1", reprogrammable),
            tube("Segment-1", 10.0, Material::dragon_skin_30()),
        ],
        loads: vec![],
    }
}
