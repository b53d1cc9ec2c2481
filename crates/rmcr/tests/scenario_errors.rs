//! A simulation that fails says where: the scenario, the step, the control being ramped and
//! its value over the failing increment, then the model's own error.

use rmcr::models::pcc::{PccModel, PccOptions};
use rmcr::models::{Controls, Equilibrium, Event, ModelKind, PathModel};
use rmcr::robot::Robot;
use rmcr::scenario::{Scenario, file, simulate};
use rmcr::{Error, Result};

/// The pcc model, except that following to a state where module `index`'s psi is beyond
/// `limit_deg` (in magnitude) fails as a non-converged solve would.
struct Brittle {
    pcc: PccModel,
    index: usize,
    limit_deg: f64,
}

impl Brittle {
    fn new(index: usize, limit_deg: f64) -> Self {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        Brittle { pcc: PccModel::new(&robot, PccOptions::default()).unwrap(), index, limit_deg }
    }
}

impl PathModel for Brittle {
    type State = <PccModel as PathModel>::State;
    fn name(&self) -> &'static str {
        "brittle"
    }
    fn straight(&self) -> Self::State {
        PathModel::straight(&self.pcc)
    }
    fn follow(&self, state: &Self::State, path: &dyn Fn(f64) -> Controls) -> Result<(Self::State, Vec<Event>)> {
        if path(1.0).psi[self.index].to_degrees().abs() > self.limit_deg + 1e-9 {
            return Err(Error::NoConvergence {
                solver: "brittle Newton",
                residual: 1.0,
                iterations: 200,
                detail: "iteration limit reached".into(),
            });
        }
        PathModel::follow(&self.pcc, state, path)
    }
    fn report(&self, state: &Self::State, controls: &Controls) -> Result<Equilibrium> {
        PathModel::report(&self.pcc, state, controls)
    }
    fn robot(&self) -> &rmcr::robot::Robot {
        PathModel::robot(&self.pcc)
    }
    fn magnets(&self, state: &Self::State, controls: &Controls) -> Result<Vec<rmcr::models::MagnetPose>> {
        self.pcc.magnets(state, controls)
    }
    fn field_at_magnet(
        &self,
        state: &Self::State,
        controls: &Controls,
        module: usize,
    ) -> Result<rmcr::nalgebra::Vector3<f64>> {
        self.pcc.field_at_magnet(state, controls, module)
    }
}

#[test]
fn a_failing_reprogram_step_names_the_step_the_module_and_the_angle() {
    let scenario = Scenario::builtin("paper-sequence").unwrap();
    // MRM-2 (index 0) turns 0 → −45° in Step-2, in 1° increments: the 14th fails.
    let err = simulate::simulate(&Brittle::new(0, 13.0), &scenario).unwrap_err();
    let text = err.to_string();
    assert_eq!(
        text,
        "scenario 'paper-sequence', step 'Step-2' (psi MRM-2 at -14.0°, from -13.0°): brittle Newton did not \
         converge after 200 iterations (residual 1.000e0): iteration limit reached"
    );
    match err {
        Error::Step { scenario, step, control, from, to, unit, source } => {
            assert_eq!(
                (scenario.as_str(), step.as_str(), control.as_str(), unit),
                ("paper-sequence", "Step-2", "psi MRM-2", "deg")
            );
            assert!((from + 13.0).abs() < 1e-9 && (to + 14.0).abs() < 1e-9, "{from} → {to}");
            assert!(matches!(*source, Error::NoConvergence { solver: "brittle Newton", .. }));
        }
        other => panic!("expected a step error, got {other:?}"),
    }
}

#[test]
fn a_failing_heat_step_names_the_step_and_the_psi_reached() {
    // MRM-1 (index 1) turns clockwise by heating; the model fails beyond |psi| = 20°.
    let scenario = Scenario::builtin("mrm1-heat-cool").unwrap();
    let text = simulate::simulate(&Brittle::new(1, 20.0), &scenario).unwrap_err().to_string();
    assert!(text.starts_with("scenario 'mrm1-heat-cool', step 'Step-1' (psi MRM-1 at -2"), "{text}");
    assert!(
        text.ends_with(
            "brittle Newton did not converge after 200 iterations (residual 1.000e0): iteration limit reached"
        ),
        "{text}"
    );
}

#[test]
fn a_field_beyond_the_models_limit_names_the_magnitude_under_both_models() {
    let text = "name = \"too-strong\"\nrobot = \"paper-rmcr\"\nresolution_mt = 60000.0\n[field]\n\
                magnitude_mt = 4.0\nangle_deg = 90.0\n[[steps]]\nname = \"overdrive\"\n\
                field = { magnitude_mt = 200000.0 }\n";
    // A file is refused when it is read, at the step's key ...
    let e = file::from_toml_str(text, "t.toml", None).unwrap_err().to_string();
    assert!(e.starts_with("t.toml:9: steps[1].field.magnitude_mt: 200000 is out of range"), "{e}");
    // ... and a scenario built in code, when the step runs.
    let mut scenario = file::from_toml_str(&text.replace("200000.0", "1.0"), "t.toml", None).unwrap();
    scenario.steps[0].action = rmcr::scenario::Action::Field { to_angle: None, to_magnitude: Some(200.0) };
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let e = simulate::run(&scenario, kind).unwrap_err().to_string();
        assert!(
            e.starts_with("scenario 'too-strong', step 'overdrive' (field magnitude at 100002.0 mT, from 50003.0 mT): field magnitude (T) = 100.0"),
            "{kind:?}: {e}"
        );
        assert!(e.contains("≤ 100 T"), "{e}");
    }
}

#[test]
fn a_located_error_is_not_located_twice() {
    let inner = Error::Invalid { message: "x".into() };
    let once = inner.in_step("s", "a", "field direction", (1.0, 2.0), "deg");
    let twice = once.in_step("s", "b", "time", (0.0, 0.0), "s").to_string();
    assert_eq!(twice, "scenario 's', step 'a' (field direction at 2.0°, from 1.0°): invalid model: x");
    let same = Error::Invalid { message: "x".into() }.in_step("s", "h", "time", (3.25, 3.25), "s");
    assert_eq!(same.to_string(), "scenario 's', step 'h' (time at 3.2 s): invalid model: x");
}
