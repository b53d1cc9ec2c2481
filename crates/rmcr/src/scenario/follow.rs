//! A [`Follower`] standing at the end of a scenario: the start state of an inverse problem
//! taken "from" a scenario.

use super::{Action, Scenario};
use crate::models::{Controls, Follower, Model, Resolution, Setpoint};
use crate::{Error, Result};

/// Follows `scenario` with `model` in a [`Follower`] — frame 0's ramp from straight, then
/// every step as one move of the scenario's resolution — and returns the follower at its
/// end. The follower steps as a scenario does, so its end is the simulation's last frame.
/// Scenarios with driven sources, heat, coil or move steps are refused (their state is not
/// a uniform-field follower's).
pub fn follower_at_end(model: Model, scenario: &Scenario) -> Result<Follower> {
    if scenario.drive.is_some() {
        return Err(refused(scenario, "drives the robot with field sources"));
    }
    if let Some(o) = scenario.obstacles.first() {
        return Err(refused(scenario, &format!("has obstacle '{}'", o.name())));
    }
    let res = Resolution::new(scenario.resolution, scenario.resolution_magnitude)?;
    let mut f = Follower::new(model)?.with_resolution(res).with_label(&scenario.name);
    let psi = Controls::new(&scenario.robot).psi;
    let mut at = Setpoint::planar(scenario.field_magnitude, scenario.field_angle, psi);
    f.ramp_to_setpoint(&at)?;
    for step in &scenario.steps {
        match &step.action {
            Action::Reprogram { index, to, .. } => at.psi[*index] = *to,
            Action::Field { to_angle, to_magnitude } => {
                if let Some(a) = to_angle {
                    at.angle = *a;
                }
                if let Some(m) = to_magnitude {
                    at.magnitude = *m;
                }
            }
            _ => return Err(refused(scenario, &format!("has step '{}', not a reprogram or field step", step.name))),
        }
        f.follow_to(&at, &mut |_| {})?;
    }
    Ok(f)
}

fn refused(scenario: &Scenario, why: &str) -> Error {
    Error::Invalid {
        message: format!(
            "scenario '{}' {why}: a start state is taken from scenarios of reprogram and field steps only",
            scenario.name
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{ModelKind, ModelOptions};

    /// The follower ends where the simulation's last frame is, bit for bit.
    #[test]
    fn ends_at_the_simulations_last_frame() {
        let scenario = Scenario::builtin("paper-sequence").unwrap();
        for kind in [ModelKind::Pcc, ModelKind::Rod] {
            let options = ModelOptions::default().with_interaction_model(scenario.interaction);
            let model = Model::new(kind, &scenario.robot, &options).unwrap();
            let sim = super::super::simulate(&model, &scenario).unwrap();
            let f = follower_at_end(model, &scenario).unwrap();
            let last = sim.frames.last().unwrap();
            assert_eq!(f.equilibrium().tip, last.tip, "{kind:?}");
        }
        let heated = Scenario::builtin("paper-sequence-heated").unwrap();
        let model = Model::new(ModelKind::Rod, &heated.robot, &ModelOptions::default()).unwrap();
        let e = follower_at_end(model, &heated).unwrap_err().to_string();
        assert!(e.contains("reprogram and field steps only"), "{e}");
    }
}
