//! The sensitivities as JSON in file units, units in the key names (docs/json.md,
//! "sensitivities"): the object `rmcr solve --json --sensitivities` prints and the Python
//! module's `Equilibrium.sensitivities`.

use super::{Input, Output, Sensitivities};
use crate::models::Equilibrium;
use serde_json::{Map, Value, json};

/// The `sensitivities` object of `rmcr solve --json --sensitivities` for the equilibrium `eq`
/// the sensitivities `s` were taken at (an entry without a value is `null`).
pub fn to_json(s: &Sensitivities, eq: &Equilibrium) -> Value {
    let c = &s.conditioning;
    let conditioning = json!({
        "min_eigenvalue_n_mm_per_rad2": c.min_eigenvalue * 1e3,
        "max_eigenvalue_n_mm_per_rad2": c.max_eigenvalue * 1e3,
        "condition_number": c.condition_number,
        "fold_margin": c.fold_margin,
        "near_fold": c.near_fold,
        "message": c.message,
    });
    let inputs: Vec<Value> = s.inputs.iter().map(|input| column(s, eq, input)).collect();
    json!({ "conditioning": conditioning, "inputs": inputs })
}

fn column(s: &Sensitivities, eq: &Equilibrium, input: &Input) -> Value {
    let (unit, _) = input.file_unit();
    let d = |o: &Output| s.get_in_file_units(o, input).unwrap_or(f64::NAN);
    let mut m = Map::new();
    let (kind, name) = match input {
        Input::FieldMagnitude => ("field_magnitude", None),
        Input::FieldDirection => ("field_direction", None),
        Input::Psi { module, .. } => ("psi", Some(("module", module.clone()))),
        Input::YoungsModulus { material } => ("youngs_modulus", Some(("material", material.clone()))),
        Input::Moment { module, .. } => ("moment", Some(("module", module.clone()))),
        Input::BaseAngle => ("base_angle", None),
        Input::CoilCurrent { pair } => {
            ("coil_current", Some(("pair", super::PAIRS.get(*pair).unwrap_or(&"?").to_string())))
        }
    };
    m.insert("input".into(), json!(kind));
    if let Some((k, v)) = name {
        m.insert(k.into(), json!(v));
    }
    m.insert("unit".into(), json!(unit));
    m.insert(format!("tip_position_mm_per_{unit}"), json!([d(&Output::TipX), d(&Output::TipY)]));
    m.insert(format!("tip_angle_deg_per_{unit}"), json!(d(&Output::TipAngle)));
    let modules: Vec<Value> = eq
        .modules
        .iter()
        .enumerate()
        .map(|(k, module)| {
            let mut e = Map::new();
            e.insert("name".into(), json!(module.name));
            e.insert(format!("center_mm_per_{unit}"), json!([d(&Output::ModuleX(k)), d(&Output::ModuleY(k))]));
            e.insert(format!("axis_angle_deg_per_{unit}"), json!(d(&Output::ModuleAxis(k))));
            e.insert(format!("moment_angle_deg_per_{unit}"), json!(d(&Output::ModuleMoment(k))));
            Value::Object(e)
        })
        .collect();
    m.insert("modules".into(), Value::Array(modules));
    let contacts: Vec<Value> = s
        .outputs
        .iter()
        .filter_map(|o| match o {
            Output::ContactForce { a, b } => {
                let mut e = Map::new();
                e.insert("a".into(), json!(a));
                e.insert("b".into(), json!(b));
                e.insert(format!("normal_force_mn_per_{unit}"), json!(d(o)));
                Some(Value::Object(e))
            }
            _ => None,
        })
        .collect();
    if !contacts.is_empty() {
        m.insert("contacts".into(), Value::Array(contacts));
    }
    Value::Object(m)
}
