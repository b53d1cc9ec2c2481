//! `magnet-steering` under rod3d (docs/rod3d.md, "Where the planar and the 3D rod part"):
//! rod3d follows the planar rod in the plane until the planar branch turns unstable out of
//! the plane, then snaps; the planar rod, confined to its plane, does not see it.

use rmcr::magnetics::FieldSource;
use rmcr::models::{Controls, Equilibrium, Event, FrameDetail, MagnetPose, ModelKind, PathModel, SourcePath};
use rmcr::robot::Robot;
use rmcr::scenario::{file, simulate};
use std::cell::RefCell;

/// A model whose frames record the smallest Hessian eigenvalue of the full report.
struct Probe<M: PathModel> {
    inner: M,
    min_eigenvalues: RefCell<Vec<f64>>,
}

impl<M: PathModel> PathModel for Probe<M> {
    type State = M::State;
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn robot(&self) -> &Robot {
        self.inner.robot()
    }
    fn straight(&self) -> M::State {
        self.inner.straight()
    }
    fn follow(&self, s: &M::State, path: &dyn Fn(f64) -> Controls) -> rmcr::Result<(M::State, Vec<Event>)> {
        self.inner.follow(s, path)
    }
    fn follow_in(&self, s: &M::State, path: &SourcePath) -> rmcr::Result<(M::State, Vec<Event>)> {
        self.inner.follow_in(s, path)
    }
    fn report(&self, s: &M::State, c: &Controls) -> rmcr::Result<Equilibrium> {
        self.inner.report(s, c)
    }
    fn report_in(&self, s: &M::State, c: &Controls, source: &dyn FieldSource) -> rmcr::Result<Equilibrium> {
        let eq = self.inner.report_in(s, c, source)?;
        self.min_eigenvalues.borrow_mut().push(eq.min_eigenvalue.unwrap_or(f64::NAN));
        Ok(eq)
    }
    fn frame_reports(
        &self,
        s: &M::State,
        c: &Controls,
        _detail: FrameDetail,
        source: Option<&dyn FieldSource>,
    ) -> rmcr::Result<(Equilibrium, Option<rmcr::models::rod3d::Frame3>)> {
        let eq = self.report_in(s, c, source.expect("the scenario's magnet"))?;
        Ok((eq, None))
    }
    fn magnets(&self, s: &M::State, c: &Controls) -> rmcr::Result<Vec<MagnetPose>> {
        self.inner.magnets(s, c)
    }
    fn field_at_magnet(&self, s: &M::State, c: &Controls, m: usize) -> rmcr::Result<nalgebra::Vector3<f64>> {
        self.inner.field_at_magnet(s, c, m)
    }
}

#[test]
fn magnet_steering_parts_from_the_planar_rod_where_the_plane_turns_unstable() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/magnet-steering.toml");
    let scenario = file::from_path(std::path::Path::new(path)).unwrap();
    let run = |kind: ModelKind| {
        let probe =
            Probe { inner: simulate::model(&scenario, kind).unwrap(), min_eigenvalues: RefCell::new(Vec::new()) };
        let sim = simulate::simulate(&probe, &scenario).unwrap();
        (sim, probe.min_eigenvalues.into_inner())
    };
    let (rod, lam) = run(ModelKind::Rod);
    let (rod3d, lam3) = run(ModelKind::Rod3d);
    let first_snap = |s: &rmcr::scenario::Simulation| {
        s.events.iter().find(|e| e.kind == rmcr::models::EventKind::Snap).map(|e| e.frame)
    };
    let parted = first_snap(&rod3d).expect("rod3d snaps");
    eprintln!("rod first snap {:?}, rod3d first snap {parted}", first_snap(&rod));
    for k in parted.saturating_sub(15)..=parted {
        eprintln!(
            "frame {k}: lambda rod {:.4e} rod3d {:.4e}; tip rod {:?} rod3d {:?}",
            lam[k], lam3[k], rod.frames[k].tip.position_mm, rod3d.frames[k].tip.position_mm
        );
    }
    // the same path in the plane up to the frame before the snap
    for k in 0..parted {
        for i in 0..2 {
            let d = (rod.frames[k].tip.position_mm[i] - rod3d.frames[k].tip.position_mm[i]).abs();
            assert!(d < 1e-6, "frame {k}: {d}");
        }
    }
    assert!(first_snap(&rod).is_none_or(|f| f > parted), "the planar rod snaps later or not at all");
    // before the snap the planar rod's Hessian stays positive definite while rod3d's, at
    // the same states, falls to zero: the mode that turns unstable is out of the plane
    let before = parted - 1;
    assert!(lam[before] > 0.0 && lam3[before] < 0.5 * lam[before], "{} {}", lam[before], lam3[before]);
}
