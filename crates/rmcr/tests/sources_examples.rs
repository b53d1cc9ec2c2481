//! The shipped sources files (every one parses: `examples_parse.rs`) make the fields they say.

use nalgebra::Vector3;
use rmcr::magnetics::{FieldSource, SourceSet};
use std::path::Path;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/sources");

#[test]
fn shipped_magnet_over_coil_parses_and_is_not_uniform() {
    let set = SourceSet::from_path(&Path::new(EXAMPLES).join("magnet-over-coil.toml")).unwrap();
    assert_eq!(set.sources.len(), 3);
    assert!(!set.is_uniform());
    let s = set.sample(&Vector3::new(0.0, 0.0, 0.01));
    assert!(s.b.iter().chain(s.gradient.iter()).all(|x| x.is_finite()));
}
