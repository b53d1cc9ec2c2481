//! The recorder of a simulation: follows increments with the model (through the scenario's
//! sources when they are not uniform), locates the events in the scenario, and turns states
//! into frames — poses and capsule gaps from the model's SI magnet query.

use super::drive::{CoilSetting, Drive};
use super::simulate::{EventFold, FrameModule, PairState, ScenarioPoint, SimEvent, SimFrame};
use crate::Result;
use crate::geometry::segment_distance;
use crate::magnetics::FieldSource;
use crate::models::{Controls, Event, EventKind, FrameDetail, MagnetPose, PathModel, TipPose};
use crate::robot::Robot;
use crate::units::{MM, MT};
use nalgebra::Vector2;
use std::sync::Arc;

/// A point of an increment's path: the model's controls and, with non-uniform sources, the
/// source there.
pub(super) type PathPoint = (Controls, Option<Arc<dyn FieldSource>>);

pub(super) struct Recorder<'a, M: PathModel> {
    pub(super) model: &'a M,
    robot: &'a Robot,
    drive: Option<&'a Drive>,
    /// Scenario name, for errors.
    pub(super) scenario: &'a str,
    /// What the frames carry beyond the tip, poses, pairs and contacts.
    detail: FrameDetail,
    /// Where finished frames go, in order.
    sink: &'a mut dyn FnMut(SimFrame) -> Result<()>,
    /// The last frame recorded: held back until the next one (or the end), so a heat step
    /// can still add its mechanism state to it.
    last: Option<SimFrame>,
    /// Frames recorded so far.
    count: usize,
    /// The summary's statistics over the frames recorded so far.
    pub(super) stats: FrameStats,
    events: Vec<SimEvent>,
    /// Simulated time, s.
    pub(super) t: f64,
}

/// What the summary needs of every frame, accumulated as the frames pass.
#[derive(Debug, Clone)]
pub(super) struct FrameStats {
    /// Smallest and largest unwrapped tip angle, degrees.
    pub(super) angle: [f64; 2],
    /// Tip angle of frame 0 and of the last frame, degrees.
    pub(super) first_last: [f64; 2],
    /// Lower and upper corner of the tip positions, mm.
    pub(super) lo: [f64; 2],
    pub(super) hi: [f64; 2],
    /// Smallest module–module surface gap, mm.
    pub(super) min_gap: Option<f64>,
    /// Every frame converged and was stable.
    pub(super) all_converged_stable: bool,
}

impl FrameStats {
    fn new() -> Self {
        FrameStats {
            angle: [f64::INFINITY, f64::NEG_INFINITY],
            first_last: [f64::NAN; 2],
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
            min_gap: None,
            all_converged_stable: true,
        }
    }

    fn add(&mut self, f: &SimFrame, first: bool) {
        let a = f.tip.angle_deg;
        self.angle = [self.angle[0].min(a), self.angle[1].max(a)];
        if first {
            self.first_last[0] = a;
        }
        self.first_last[1] = a;
        for i in 0..2 {
            self.lo[i] = self.lo[i].min(f.tip.position_mm[i]);
            self.hi[i] = self.hi[i].max(f.tip.position_mm[i]);
        }
        for p in &f.pairs {
            self.min_gap = Some(self.min_gap.map_or(p.gap_mm, |g: f64| g.min(p.gap_mm)));
        }
        self.all_converged_stable &= f.converged && f.stable;
    }
}

impl<'a, M: PathModel> Recorder<'a, M> {
    pub(super) fn new(
        model: &'a M,
        robot: &'a Robot,
        drive: Option<&'a Drive>,
        scenario: &'a str,
        detail: FrameDetail,
        sink: &'a mut dyn FnMut(SimFrame) -> Result<()>,
    ) -> Self {
        Recorder {
            model,
            robot,
            drive,
            scenario,
            detail,
            sink,
            last: None,
            count: 0,
            stats: FrameStats::new(),
            events: Vec::new(),
            t: 0.0,
        }
    }

    /// Hands the last frame to the sink; then the events and the simulated time.
    pub(super) fn finish(mut self) -> Result<(Vec<SimEvent>, f64)> {
        if let Some(f) = self.last.take() {
            (self.sink)(f)?;
        }
        Ok((self.events, self.t))
    }

    /// Number of frames recorded so far (the index of the next one).
    pub(super) fn frame_count(&self) -> usize {
        self.count
    }

    /// The last frame recorded, while it is still held back.
    pub(super) fn last_frame_mut(&mut self) -> Option<&mut SimFrame> {
        self.last.as_mut()
    }

    /// The scenario's sources when they are not uniform (then the model follows through them).
    pub(super) fn nonuniform(&self) -> Option<&'a Drive> {
        self.drive.filter(|d| !d.is_uniform())
    }

    /// The model's controls at `st`: its uniform field plus a uniform source set's field.
    pub(super) fn controls(&self, st: &ScenarioPoint) -> Controls {
        let mut c = st.set.controls();
        if let (Some(d), Some(_)) = (self.drive, &st.drive)
            && d.is_uniform()
        {
            c.b += d.uniform_b();
        }
        c
    }

    /// The path from `a` to `b`: controls and, with non-uniform sources, the source.
    fn point(&self, a: &ScenarioPoint, b: &ScenarioPoint, s: f64) -> PathPoint {
        let st = a.lerp(b, s);
        let src = self.nonuniform().zip(st.drive.as_ref()).map(|(d, ds)| d.source(ds));
        (self.controls(&st), src)
    }

    /// Follows `point(0)` → `point(1)` from `state` and records the events (at the next
    /// frame), not the state; `value` maps the path parameter to the control's value.
    pub(super) fn follow_path(
        &mut self,
        state: &M::State,
        point: &dyn Fn(f64) -> PathPoint,
        step: &str,
        control: &str,
        unit: &'static str,
        value: &dyn Fn(f64) -> f64,
    ) -> Result<M::State> {
        let (next, events) = self.follow_events(state, point)?;
        let fold = self.snap_fold(&events, state, &point(0.0).0, &point(1.0).0, value);
        self.push_events(events, step, control, unit, value, fold);
        Ok(next)
    }

    /// The fold the first snap of `events` fell from, on the path `from` → `to` from `state`
    /// (uniform fields only: along sources the path is not one of the model's controls).
    fn snap_fold(
        &self,
        events: &[Event],
        state: &M::State,
        from: &Controls,
        to: &Controls,
        value: &dyn Fn(f64) -> f64,
    ) -> Option<EventFold> {
        if self.nonuniform().is_some() || !events.iter().any(|e| e.kind == EventKind::Snap) {
            return None;
        }
        let f = self.model.snap_fold(state, from, to)?;
        Some(EventFold { value: value(f.at), tip_angle_deg: f.tip_angle_deg })
    }

    fn follow_events(&self, state: &M::State, point: &dyn Fn(f64) -> PathPoint) -> Result<(M::State, Vec<Event>)> {
        match self.nonuniform() {
            Some(d) => self.model.follow_in(state, &|s: f64| {
                let (c, src) = point(s);
                (c, src.unwrap_or_else(|| d.source(&d.initial())))
            }),
            None => self.model.follow(state, &|s: f64| point(s).0),
        }
    }

    fn push_events(
        &mut self,
        events: Vec<Event>,
        step: &str,
        control: &str,
        unit: &'static str,
        value: &dyn Fn(f64) -> f64,
        fold: Option<EventFold>,
    ) {
        let frame = self.count;
        let mut fold = fold;
        for e in events {
            self.events.push(SimEvent {
                fold: if e.kind == EventKind::Snap { fold.take() } else { None },
                kind: e.kind,
                step: step.to_string(),
                control: control.to_string(),
                value: value(e.at),
                unit,
                frame,
                tip_before: e.tip_before,
                tip_after: e.tip_after,
                modules: e.modules,
                module_distance_mm: e.module_distance_mm,
            });
        }
    }

    /// Follows from `a` to `b` without recording anything.
    pub(super) fn follow_quiet(&self, state: &M::State, a: &ScenarioPoint, b: &ScenarioPoint) -> Result<M::State> {
        Ok(self.follow_events(state, &|s| self.point(a, b, s))?.0)
    }

    /// Follows from `a` to `b` and records the events (at the next frame), not the state.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn follow_only(
        &mut self,
        state: &M::State,
        a: &ScenarioPoint,
        b: &ScenarioPoint,
        step: &str,
        control: &str,
        unit: &'static str,
        value: &dyn Fn(f64) -> f64,
    ) -> Result<M::State> {
        let at = |e: crate::Error| e.in_step(self.scenario, step, control, (value(0.0), value(1.0)), unit);
        let followed = self.follow_events(state, &|s| self.point(a, b, s)).map_err(at);
        let (next, events) = followed?;
        let fold = self.snap_fold(&events, state, &self.point(a, b, 0.0).0, &self.point(a, b, 1.0).0, value);
        self.push_events(events, step, control, unit, value, fold);
        Ok(next)
    }

    /// Follows from `a` to `b`, records the events and the state at `b` as a frame.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn increment_mapped(
        &mut self,
        state: &M::State,
        a: &ScenarioPoint,
        b: &ScenarioPoint,
        step: &str,
        control: &str,
        unit: &'static str,
        value: &dyn Fn(f64) -> f64,
    ) -> Result<M::State> {
        let next = self.follow_only(state, a, b, step, control, unit, value)?;
        let scenario = self.scenario;
        self.record(&next, b, step).map_err(|e| e.in_step(scenario, step, control, (value(1.0), value(1.0)), unit))?;
        Ok(next)
    }

    /// Records the state `next` at the point `b` as a frame, at the present time.
    pub(super) fn record(&mut self, next: &M::State, b: &ScenarioPoint, step: &str) -> Result<()> {
        let index = self.count;
        let controls = self.controls(b);
        let source = self.nonuniform().zip(b.drive.as_ref()).map(|(d, ds)| d.source(ds));
        let (eq, space) = self.model.frame_reports(next, &controls, self.detail, source.as_deref())?;
        let magnets = self.model.magnets(next, &controls)?;
        let (field_t, field_angle) = match (self.drive, &b.drive) {
            (Some(d), Some(ds)) => match ds.coils {
                Some(c) => {
                    let coil = d.centre_field(&c);
                    let total = Vector2::new(coil.x, coil.y) + controls.b.xy();
                    match c {
                        // A ramped coil direction stays unwrapped, as the uniform one.
                        CoilSetting::Field { magnitude, angle } if b.set.magnitude == 0.0 => (magnitude, angle),
                        _ => (total.norm(), total.y.atan2(total.x)),
                    }
                }
                None => (b.set.magnitude, planar_angle(&b.set)),
            },
            _ => (b.set.magnitude, planar_angle(&b.set)),
        };
        let prev_angle = self.last.as_ref().map(|f| f.tip.angle_deg);
        let angle = match prev_angle {
            Some(p) => p + wrap_deg(eq.tip.angle_deg - p),
            None => eq.tip.angle_deg,
        };
        let modules: Vec<FrameModule> = eq
            .modules
            .iter()
            .zip(b.psi())
            .map(|(m, psi)| FrameModule {
                name: m.name.clone(),
                psi_deg: psi.to_degrees(),
                center_mm: m.center_mm,
                axis_angle_deg: m.axis_angle_deg,
                moment_angle_deg: m.moment_angle_deg,
            })
            .collect();
        let module_names: Vec<&str> = self.robot.modules().map(|m| m.name.as_str()).collect();
        let in_contact =
            eq.contacts.iter().any(|c| module_names.contains(&c.a.as_str()) && module_names.contains(&c.b.as_str()));
        let frame = SimFrame {
            index,
            step: step.to_string(),
            t_s: self.t,
            field_mt: field_t / MT,
            field_deg: field_angle.to_degrees(),
            tip: TipPose { position_mm: eq.tip.position_mm, angle_deg: angle },
            pairs: pairs(self.robot, &magnets),
            modules,
            contacts: eq.contacts,
            in_contact,
            converged: eq.converged,
            stable: eq.stable,
            heat: None,
            centerline_mm: eq.centerline_mm,
            drive: self.drive.zip(b.drive.as_ref()).map(|(d, ds)| d.frame(ds)),
            space,
        };
        self.stats.add(&frame, self.count == 0);
        self.count += 1;
        if let Some(done) = self.last.replace(frame) {
            (self.sink)(done)?;
        }
        Ok(())
    }
}

/// The field direction of a frame, rad CCW from +x: the setpoint's unwrapped angle while the
/// field turns in the x–y plane, else the direction of its projection on x–y (the field in
/// 3D is the frame's `space.field_mt`).
fn planar_angle(set: &crate::models::Setpoint) -> f64 {
    if super::simulate::is_planar(set) {
        set.angle
    } else {
        let b = set.controls().b;
        b.y.atan2(b.x)
    }
}

/// The angle `d` (degrees) wrapped into (−180, 180].
fn wrap_deg(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// Centre distance and capsule surface gap of every module pair. A module body is a
/// capsule of radius r = diameter/2 and total length L around its axis: a core segment of
/// length L − 2r centred on the magnet.
fn pairs(robot: &Robot, magnets: &[MagnetPose]) -> Vec<PairState> {
    // (core segment, radius) of every module's capsule, m
    let capsules: Vec<_> = robot
        .modules()
        .zip(magnets)
        .map(|(m, pose)| {
            let radius = m.diameter / 2.0;
            let half = pose.axis * (0.5 * m.length - radius).max(0.0);
            ([pose.position - half, pose.position + half], radius)
        })
        .collect();
    let mut out = Vec::new();
    for (i, (a, ra)) in capsules.iter().enumerate() {
        for (j, (b, rb)) in capsules.iter().enumerate().skip(i + 1) {
            out.push(PairState {
                a: magnets[i].name.clone(),
                b: magnets[j].name.clone(),
                center_distance_mm: (magnets[i].position - magnets[j].position).norm() / MM,
                gap_mm: (segment_distance(a[0], a[1], b[0], b[1]) - ra - rb) / MM,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn wrap_is_into_half_open_interval() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(180.0), 180.0);
    }

    /// Two modules of the paper's robot side by side, axes parallel 7 mm apart: the gap is
    /// the distance less both radii (1 mm), the centre distance 7 mm.
    #[test]
    fn capsule_gaps_from_the_magnet_poses() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let pose = |name: &str, x: f64| MagnetPose {
            name: name.into(),
            position: Vector3::new(x, 0.01, 0.0),
            axis: Vector3::y(),
            moment: Vector3::zeros(),
        };
        let p = pairs(&robot, &[pose("MRM-2", 0.0), pose("MRM-1", 7e-3)]);
        assert_eq!(p.len(), 1);
        assert!((p[0].gap_mm - 1.0).abs() < 1e-12 && (p[0].center_distance_mm - 7.0).abs() < 1e-12, "{:?}", p[0]);
    }
}
