//! A simulation as JSON (docs/json.md, "simulate"), written while it runs: each frame is
//! serialised into the writer as soon as it is final, with no intermediate JSON value and
//! no whole-run string, so memory stays flat as the frame count grows and the first frame
//! is out before the last is solved. [`SimulationJson`] writes a simulation already in
//! memory in exactly the same form.
//!
//! The object's keys come in the order frames, events, steps, heat, summary (the events are
//! known only once the frames are written), and within each object in the order of the
//! Rust types' fields.

use super::Scenario;
use super::simulate::{SimFrame, Simulation, SimulationEnd, stream};
use crate::models::{FrameDetail, PathModel};
use serde::ser::{Error as _, SerializeSeq, SerializeStruct};
use serde::{Serialize, Serializer};
use std::cell::RefCell;
use std::io::Write;

/// What stopped a simulation written as JSON.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The simulation failed (the output ends where it stopped: not valid JSON).
    #[error(transparent)]
    Simulation(#[from] crate::Error),
    /// The writer failed (e.g. a closed pipe).
    #[error("writing the JSON output: {0}")]
    Output(std::io::Error),
}

/// How the JSON looks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JsonOptions {
    /// Each frame carries `centerline_mm`.
    pub centerlines: bool,
    /// Indented (as `rmcr simulate --json` prints), or compact.
    pub pretty: bool,
}

/// Follows `scenario` with `model` and writes it as JSON into `out` as it goes (no newline
/// at the end); returns what the run produced besides its frames.
pub fn write_json<M: PathModel, W: Write>(
    model: &M,
    scenario: &Scenario,
    options: JsonOptions,
    out: W,
) -> Result<SimulationEnd, WriteError> {
    let run = Streamed { model, scenario, centerlines: options.centerlines, outcome: RefCell::new(None) };
    let written = match options.pretty {
        true => run.serialize(&mut serde_json::Serializer::with_formatter(out, Indented::default())),
        false => run.serialize(&mut serde_json::Serializer::new(out)),
    };
    match (run.outcome.into_inner(), written) {
        (Some(Err(e)), _) => Err(WriteError::Simulation(e)),
        (_, Err(e)) => Err(WriteError::Output(e.into())),
        (Some(Ok(end)), Ok(())) => Ok(end),
        (None, Ok(())) => unreachable!("the frames are serialised before the object ends"),
    }
}

/// serde_json's pretty layout (two spaces per level), byte for byte, with each line break
/// and its indentation written in one piece: its own formatter writes the indentation two
/// spaces at a time, and those small writes were most of the cost of pretty output.
#[derive(Default)]
struct Indented {
    level: usize,
    has_value: bool,
}

impl Indented {
    /// `,` (unless `first`), a line break and the indentation of the current level.
    fn line<W: ?Sized + Write>(&self, out: &mut W, first: bool) -> std::io::Result<()> {
        const LINE: &[u8] = b",\n                                                                ";
        let (start, end) = (usize::from(first), 2 + 2 * self.level);
        if end <= LINE.len() {
            return out.write_all(&LINE[start..end]);
        }
        out.write_all(&LINE[start..2])?;
        (0..self.level).try_for_each(|_| out.write_all(b"  "))
    }

    fn open<W: ?Sized + Write>(&mut self, out: &mut W, bracket: &[u8]) -> std::io::Result<()> {
        self.level += 1;
        self.has_value = false;
        out.write_all(bracket)
    }

    fn close<W: ?Sized + Write>(&mut self, out: &mut W, bracket: &[u8]) -> std::io::Result<()> {
        self.level -= 1;
        if self.has_value {
            self.line(out, true)?;
        }
        out.write_all(bracket)
    }
}

impl serde_json::ser::Formatter for Indented {
    fn begin_array<W: ?Sized + Write>(&mut self, out: &mut W) -> std::io::Result<()> {
        self.open(out, b"[")
    }
    fn end_array<W: ?Sized + Write>(&mut self, out: &mut W) -> std::io::Result<()> {
        self.close(out, b"]")
    }
    fn begin_array_value<W: ?Sized + Write>(&mut self, out: &mut W, first: bool) -> std::io::Result<()> {
        self.line(out, first)
    }
    fn end_array_value<W: ?Sized + Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }
    fn begin_object<W: ?Sized + Write>(&mut self, out: &mut W) -> std::io::Result<()> {
        self.open(out, b"{")
    }
    fn end_object<W: ?Sized + Write>(&mut self, out: &mut W) -> std::io::Result<()> {
        self.close(out, b"}")
    }
    fn begin_object_key<W: ?Sized + Write>(&mut self, out: &mut W, first: bool) -> std::io::Result<()> {
        self.line(out, first)
    }
    fn begin_object_value<W: ?Sized + Write>(&mut self, out: &mut W) -> std::io::Result<()> {
        out.write_all(b": ")
    }
    fn end_object_value<W: ?Sized + Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }
}

/// A simulation in memory in the JSON form of [`write_json`], byte for byte.
pub struct SimulationJson<'a> {
    /// The simulation.
    pub sim: &'a Simulation,
    /// Each frame carries `centerline_mm` (the frames must have been made with it).
    pub centerlines: bool,
}

impl Serialize for SimulationJson<'_> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut frames = ser.serialize_struct("Simulation", 5)?;
        frames.serialize_field("frames", &FrameList { frames: &self.sim.frames, centerlines: self.centerlines })?;
        let s = self.sim;
        tail(frames, &s.events, &s.steps, &s.heat, &s.summary)
    }
}

fn tail<S: SerializeStruct>(
    mut st: S,
    events: &impl Serialize,
    steps: &impl Serialize,
    heat: &impl Serialize,
    summary: &impl Serialize,
) -> Result<S::Ok, S::Error> {
    st.serialize_field("events", events)?;
    st.serialize_field("steps", steps)?;
    st.serialize_field("heat", heat)?;
    st.serialize_field("summary", summary)?;
    st.end()
}

struct FrameList<'a> {
    frames: &'a [SimFrame],
    centerlines: bool,
}

impl Serialize for FrameList<'_> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut seq = ser.serialize_seq(Some(self.frames.len()))?;
        for f in self.frames {
            seq.serialize_element(&FrameOut { frame: f, centerline: self.centerlines })?;
        }
        seq.end()
    }
}

/// A frame with or without its centreline.
struct FrameOut<'a> {
    frame: &'a SimFrame,
    centerline: bool,
}

impl Serialize for FrameOut<'_> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct WithCenterline<'a> {
            #[serde(flatten)]
            frame: &'a SimFrame,
            centerline_mm: &'a [[f64; 2]],
        }
        match self.centerline {
            true => WithCenterline { frame: self.frame, centerline_mm: &self.frame.centerline_mm }.serialize(ser),
            false => match &self.frame.space {
                // a frame made with its centreline, written without: the 3D block's too
                Some(space) if !(space.centerline_mm.is_empty() && space.frames.is_empty()) => {
                    let mut lean = self.frame.clone();
                    if let Some(s) = lean.space.as_mut() {
                        s.centerline_mm = Vec::new();
                        s.frames = Vec::new();
                    }
                    lean.serialize(ser)
                }
                _ => self.frame.serialize(ser),
            },
        }
    }
}

/// A run that serialises itself: the frames as the simulation makes them, then the rest.
struct Streamed<'a, M: PathModel> {
    model: &'a M,
    scenario: &'a Scenario,
    centerlines: bool,
    /// What the run ended with, once the frames are written.
    outcome: RefCell<Option<crate::Result<SimulationEnd>>>,
}

impl<M: PathModel> Serialize for Streamed<'_, M> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut st = ser.serialize_struct("Simulation", 5)?;
        st.serialize_field("frames", &StreamedFrames(self))?;
        let outcome = self.outcome.borrow();
        let Some(Ok(end)) = &*outcome else {
            return Err(S::Error::custom("the simulation stopped"));
        };
        tail(st, &end.events, &end.steps, &end.heat, &end.summary)
    }
}

struct StreamedFrames<'s, 'a, M: PathModel>(&'s Streamed<'a, M>);

impl<M: PathModel> Serialize for StreamedFrames<'_, '_, M> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let run = self.0;
        let mut seq = ser.serialize_seq(None)?;
        let mut failed = None;
        let detail = FrameDetail { centerline: run.centerlines };
        let outcome = stream(run.model, run.scenario, detail, &mut |f| {
            seq.serialize_element(&FrameOut { frame: &f, centerline: run.centerlines }).map_err(|e| {
                failed = Some(e);
                crate::Error::Invalid { message: "the JSON output stopped".into() }
            })
        });
        if let Some(e) = failed {
            return Err(e);
        }
        let stopped = outcome.is_err();
        *run.outcome.borrow_mut() = Some(outcome);
        if stopped {
            return Err(S::Error::custom("the simulation stopped"));
        }
        seq.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ModelKind;
    use crate::scenario::simulate;

    fn written(scenario: &Scenario, kind: ModelKind, options: JsonOptions) -> (Vec<u8>, SimulationEnd) {
        let model = simulate::model(scenario, kind).unwrap();
        let mut out = Vec::new();
        let end = write_json(&model, scenario, options, &mut out).unwrap();
        (out, end)
    }

    /// The indented layout is serde_json's pretty one byte for byte, empty and nested arrays
    /// and objects included, deeper than its one-piece indentation reaches (32 levels).
    #[test]
    fn indented_is_serde_jsons_pretty_layout() {
        let mut deep = serde_json::json!({"leaf": [1.5, -2e-300, "x\"y"], "empty": [], "none": {}});
        for level in 0..40 {
            deep = serde_json::json!({"level": level, "inner": [deep, [], {}], "t": true});
        }
        let mut ours = Vec::new();
        deep.serialize(&mut serde_json::Serializer::with_formatter(&mut ours, Indented::default())).unwrap();
        assert!(ours == serde_json::to_vec_pretty(&deep).unwrap());
    }

    /// The streamed JSON is the in-memory simulation's, byte for byte, with and without
    /// centrelines, pretty and compact, for both models; and it holds the same values as
    /// the simulation serialised as a whole (the form of earlier versions, whose keys were
    /// sorted).
    #[test]
    fn streamed_json_is_the_simulation_in_memory() {
        let mut scenario = Scenario::builtin("paper-sequence").unwrap();
        scenario.resolution = 5f64.to_radians();
        for kind in [ModelKind::Pcc, ModelKind::Rod] {
            let sim = simulate::run(&scenario, kind).unwrap();
            for centerlines in [false, true] {
                for pretty in [false, true] {
                    let (bytes, end) = written(&scenario, kind, JsonOptions { centerlines, pretty });
                    let whole = SimulationJson { sim: &sim, centerlines };
                    let expected =
                        if pretty { serde_json::to_vec_pretty(&whole) } else { serde_json::to_vec(&whole) }.unwrap();
                    assert!(bytes == expected, "{kind:?} centerlines {centerlines} pretty {pretty}");
                    assert_eq!(end.summary, sim.summary);
                }
            }
            let (bytes, _) = written(&scenario, kind, JsonOptions::default());
            let streamed: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            assert_eq!(streamed, serde_json::to_value(&sim).unwrap(), "{kind:?}");
            let (bytes, _) = written(&scenario, kind, JsonOptions { centerlines: true, pretty: false });
            let streamed: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            let frames = streamed["frames"].as_array().unwrap();
            assert_eq!(frames.len(), sim.frames.len());
            for (f, g) in frames.iter().zip(&sim.frames) {
                assert_eq!(f["centerline_mm"], serde_json::json!(g.centerline_mm));
                assert!(g.centerline_mm.len() > 10);
            }
        }
    }

    /// A failed write stops the run with the writer's error.
    #[test]
    fn errors_name_what_stopped() {
        struct Broken;
        impl Write for Broken {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::new(std::io::ErrorKind::BrokenPipe, "closed"))
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let scenario = Scenario::builtin("paper-sequence").unwrap();
        let model = simulate::model(&scenario, ModelKind::Pcc).unwrap();
        match write_json(&model, &scenario, JsonOptions::default(), Broken) {
            Err(WriteError::Output(e)) => assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe),
            other => panic!("{other:?}"),
        }
    }
}
