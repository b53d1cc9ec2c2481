//! The reachable workspace over a grid of controls (beyond the paper's single sequence):
//! field direction over a full turn × every reprogrammable module's psi over a range.
//!
//! Each grid point's equilibrium is the one connected to the straight robot, reached by the
//! ramp `rmcr solve` takes ([`crate::models::solve`]: field and every other load raised from
//! zero together at fixed direction and psi), so the result of a point does not depend on
//! the order of the sweep, and a parallel sweep is bit-identical to a serial one.

use crate::models::{Controls, Model, ModelKind, ModelOptions, PathModel, planar_field};
use crate::robot::Robot;
use crate::units::MT;
use crate::{Error, Result};
use rayon::prelude::*;
use serde::Serialize;

/// The grid of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepGrid {
    /// Field magnitude, mT.
    pub field_mt: f64,
    /// Grid spacing of the field direction and of every psi, degrees.
    pub step_deg: f64,
    /// Psi range of every reprogrammable module, degrees: [lo, hi).
    pub psi_range_deg: [f64; 2],
    /// Cell size of the reachable-area estimate, mm.
    pub cell_mm: f64,
}

impl SweepGrid {
    /// A grid, validated: 0 < step ≤ 90°, lo < hi, magnitude ≥ 0, cell > 0.
    pub fn new(field_mt: f64, step_deg: f64, psi_range_deg: [f64; 2], cell_mm: f64) -> Result<Self> {
        if !(field_mt.is_finite() && field_mt >= 0.0) {
            return Err(Error::out_of_range("field magnitude (mT)", field_mt, "a finite number ≥ 0"));
        }
        if !(step_deg > 0.0 && step_deg <= 90.0) {
            return Err(Error::out_of_range("grid step (deg)", step_deg, "0 < step ≤ 90"));
        }
        if !(psi_range_deg[0].is_finite() && psi_range_deg[1].is_finite() && psi_range_deg[0] < psi_range_deg[1]) {
            return Err(Error::out_of_range("psi range start (deg)", psi_range_deg[0], "finite, below the range end"));
        }
        if !(cell_mm > 0.0 && cell_mm.is_finite()) {
            return Err(Error::out_of_range("cell size (mm)", cell_mm, "> 0"));
        }
        Ok(SweepGrid { field_mt, step_deg, psi_range_deg, cell_mm })
    }

    fn axis(lo: f64, hi: f64, step: f64) -> Vec<f64> {
        let n = ((hi - lo) / step - 1e-9).ceil().max(1.0) as usize;
        (0..n).map(|i| lo + step * i as f64).collect()
    }

    /// Every grid point of `robot`, in grid order. Fixed modules keep their psi.
    pub fn points(&self, robot: &Robot) -> Vec<GridPoint> {
        let dirs = Self::axis(0.0, 360.0, self.step_deg);
        let psi_axis = Self::axis(self.psi_range_deg[0], self.psi_range_deg[1], self.step_deg);
        let mut combos: Vec<Vec<f64>> = vec![Vec::new()];
        for m in robot.modules() {
            let values = if m.reprogrammable { psi_axis.clone() } else { vec![m.psi.to_degrees()] };
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push(*v);
                        c
                    })
                })
                .collect();
        }
        dirs.iter().flat_map(|d| combos.iter().map(move |c| GridPoint { field_deg: *d, psi_deg: c.clone() })).collect()
    }
}

/// One point of a [`SweepGrid`].
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Field direction, degrees CCW from +x.
    pub field_deg: f64,
    /// psi of every module, base to tip, degrees.
    pub psi_deg: Vec<f64>,
}

/// One reached pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Field direction, degrees.
    pub field_deg: f64,
    /// Psi of every module, degrees.
    pub psi_deg: Vec<f64>,
    /// Tip position, mm (None when the solve failed).
    pub tip_mm: Option<[f64; 2]>,
    /// Tip angle, degrees (as the model reports it: the winding from the base angle).
    pub tip_angle_deg: Option<f64>,
    /// Converged and stable (only such points count as reached).
    pub ok: bool,
}

/// Numbers that sum a sweep up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepStats {
    /// Grid points tried.
    pub points: usize,
    /// Grid points that gave a converged, stable equilibrium.
    pub reached: usize,
    /// Area of the cells holding a reached tip position, mm².
    pub reachable_area_mm2: f64,
    /// Smallest and largest tip angle, degrees.
    pub tip_angle_min_deg: f64,
    /// See `tip_angle_min_deg`.
    pub tip_angle_max_deg: f64,
    /// max − min, degrees.
    pub tip_angle_range_deg: f64,
    /// Fraction of a full turn of tip directions hit, in bins as wide as the grid step
    /// (finer bins would count the grid's own sparsity).
    pub direction_coverage: f64,
    /// Bounding box of the tip positions: [x_min, y_min, x_max, y_max], mm.
    pub tip_bbox_mm: [f64; 4],
}

/// A sweep's points and numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// Robot name.
    pub robot: String,
    /// Model name.
    pub model: String,
    /// The module of each entry of a sample's `psi_deg`, base to tip.
    pub modules: Vec<String>,
    /// The grid.
    pub grid: SweepGrid,
    /// Summary numbers.
    pub stats: SweepStats,
    /// Every grid point in grid order.
    pub samples: Vec<SweepPoint>,
}

/// Sweeps `robot` over `grid` with model `kind`; `parallel` uses rayon. `progress` is called
/// once per finished point (from any thread).
pub fn run(
    robot: &Robot,
    kind: ModelKind,
    grid: &SweepGrid,
    parallel: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep> {
    sweep(&Model::new(kind, robot, &ModelOptions::default())?, grid, parallel, progress)
}

/// The sweep with a given model (see the module docs for the branch each point is on).
pub fn sweep<M: PathModel + Sync>(
    model: &M,
    grid: &SweepGrid,
    parallel: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep> {
    let robot = model.robot();
    let points = grid.points(robot);
    let solve = |p: &GridPoint| -> SweepPoint {
        let psi = p.psi_deg.iter().map(|p| p.to_radians()).collect();
        let controls = Controls::from_parts(planar_field(grid.field_mt * MT, p.field_deg.to_radians()), psi);
        let eq = crate::models::solve(model, &controls).ok();
        progress();
        SweepPoint {
            field_deg: p.field_deg,
            psi_deg: p.psi_deg.clone(),
            tip_mm: eq.as_ref().map(|e| e.tip.position_mm),
            tip_angle_deg: eq.as_ref().map(|e| e.tip.angle_deg),
            ok: eq.is_some_and(|e| e.converged && e.stable),
        }
    };
    let samples: Vec<SweepPoint> =
        if parallel { points.par_iter().map(solve).collect() } else { points.iter().map(solve).collect() };
    let stats = stats(&samples, grid.cell_mm, grid.step_deg);
    Ok(Sweep {
        robot: robot.name.clone(),
        model: model.name().to_string(),
        modules: robot.modules().map(|m| m.name.clone()).collect(),
        grid: grid.clone(),
        stats,
        samples,
    })
}

/// A reached pose.
struct Reached {
    /// Tip position, mm.
    tip_mm: [f64; 2],
    /// Tip angle, degrees.
    angle_deg: f64,
}

fn stats(samples: &[SweepPoint], cell: f64, step_deg: f64) -> SweepStats {
    let ok: Vec<Reached> = samples
        .iter()
        .filter(|p| p.ok)
        .filter_map(|p| Some(Reached { tip_mm: p.tip_mm?, angle_deg: p.tip_angle_deg? }))
        .collect();
    let mut cells: Vec<(i64, i64)> =
        ok.iter().map(|r| ((r.tip_mm[0] / cell).floor() as i64, (r.tip_mm[1] / cell).floor() as i64)).collect();
    cells.sort_unstable();
    cells.dedup();
    let width = step_deg.max(1.0);
    let n_bins = (360.0 / width).ceil() as usize;
    let mut bins = vec![false; n_bins];
    for p in &ok {
        bins[((p.angle_deg.rem_euclid(360.0) / width).floor() as usize).min(n_bins - 1)] = true;
    }
    let fold = |f: fn(f64, f64) -> f64, init: f64, g: &dyn Fn(&Reached) -> f64| ok.iter().map(g).fold(init, f);
    let angle = |p: &Reached| p.angle_deg;
    let (amin, amax) = (fold(f64::min, f64::INFINITY, &angle), fold(f64::max, f64::NEG_INFINITY, &angle));
    SweepStats {
        points: samples.len(),
        reached: ok.len(),
        reachable_area_mm2: cells.len() as f64 * cell * cell,
        tip_angle_min_deg: amin,
        tip_angle_max_deg: amax,
        tip_angle_range_deg: amax - amin,
        direction_coverage: bins.iter().filter(|b| **b).count() as f64 / n_bins as f64,
        tip_bbox_mm: [
            fold(f64::min, f64::INFINITY, &|p| p.tip_mm[0]),
            fold(f64::min, f64::INFINITY, &|p| p.tip_mm[1]),
            fold(f64::max, f64::NEG_INFINITY, &|p| p.tip_mm[0]),
            fold(f64::max, f64::NEG_INFINITY, &|p| p.tip_mm[1]),
        ],
    }
}
