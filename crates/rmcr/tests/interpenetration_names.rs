//! A rod state whose bodies overlap is refused with the names of two bodies that overlap.

use rmcr::models::rod::{RodModel, RodOptions};
use rmcr::models::{Controls, PathModel};
use rmcr::robot::file::from_toml_str;

#[test]
fn an_interpenetrating_state_names_the_bodies() {
    let text = "[[parts]]\nkind = \"segment\"\nname = \"Base\"\nlength_mm = 5.0\nouter_diameter_mm = 2.0\nmaterial = \"ecoflex-00-30\"\n\
                [[parts]]\nkind = \"module\"\nname = \"A\"\nlength_mm = 6.0\ndiameter_mm = 6.0\nmoment_a_m2 = 0.01\n\
                [[parts]]\nkind = \"segment\"\nname = \"Fold\"\nlength_mm = 20.0\nouter_diameter_mm = 2.0\nmaterial = \"ecoflex-00-30\"\n\
                [[parts]]\nkind = \"module\"\nname = \"B\"\nlength_mm = 6.0\ndiameter_mm = 6.0\nmoment_a_m2 = 0.01\n";
    let robot = from_toml_str(text, "fold.toml").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let mut state = model.straight();
    // Turn everything beyond the middle of the fold back on itself: B lands on A.
    let n = state.theta.len();
    for t in &mut state.theta[n / 2 + 1..] {
        *t += std::f64::consts::PI;
    }
    let controls = Controls::from_parts(nalgebra::Vector3::zeros(), vec![0.0, 0.0]);
    let e = model.equilibrium_in(&state, &controls, None).unwrap_err().to_string();
    assert!(e.contains("interpenetrates (") && e.contains(" overlap by "), "{e}");
    let named: Vec<&str> = ["Base", "A", "Fold", "B"]
        .into_iter()
        .filter(|p| e.contains(&format!("{p} and")) || e.contains(&format!("and {p} ")))
        .collect();
    assert_eq!(named.len(), 2, "{e}");
}
