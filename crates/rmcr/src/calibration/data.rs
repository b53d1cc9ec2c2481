//! Calibration data: rows of controls and measurements taken in order along one path, read
//! from CSV with errors naming the line and the column.
//!
//! Header (docs/inverse.md): control columns `field_mt`, `field_deg` (required) and
//! `psi_deg:MODULE` (optional; a module without one keeps the robot file's psi); measurement
//! columns `tip_angle_deg`, `tip_x_mm`, `tip_y_mm`, `x_mm:MODULE`, `y_mm:MODULE` (module
//! centres as markers), at least one. An empty measurement cell means "not measured in this
//! row"; control cells must all be given, angles within ±3600°. Lines starting with `#` and
//! blank lines are skipped.

use crate::Result;
use crate::error::Readable;
use crate::input::bounds::ANGLE_DEG;
use crate::input::csv::CsvTable;
use crate::models::Setpoint;
use crate::robot::Robot;
use crate::sensitivity::Output;
use crate::units::MT;

/// What a measurement column measures.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The column's header name.
    pub column: String,
    /// The reported quantity.
    pub output: Output,
}

impl Measured {
    /// The file unit (`deg` or `mm`) and how many of it make one SI unit.
    pub fn unit(&self) -> (&'static str, f64) {
        self.output.file_unit()
    }
}

/// One row: the controls and the measured values (None: not measured).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// One-based line of the file (0 for rows made in memory).
    pub line: usize,
    /// The controls, as the path is linear in (field direction as written: unwrapped).
    pub setpoint: Setpoint,
    /// One value per [`CalibrationData::measured`] column, file units.
    pub values: Vec<Option<f64>>,
}

/// Rows of controls and measurements along one path.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationData {
    /// The file's name, for errors.
    pub file: String,
    /// The modules that have a psi column (index base to tip, name).
    pub psi_columns: Vec<(usize, String)>,
    /// The measurement columns.
    pub measured: Vec<Measured>,
    /// The rows, in path order.
    pub rows: Vec<Row>,
}

fn module_index(robot: &Robot, name: &str) -> Option<usize> {
    robot.modules().position(|m| m.name == name)
}

impl CalibrationData {
    /// Reads CSV `text` (named `file` in errors) against `robot`.
    pub fn from_csv(text: &str, file: &str, robot: &Robot) -> Result<CalibrationData> {
        let t = CsvTable::parse(text, file, "expected e.g. 'field_mt,field_deg,psi_deg:MRM-1,tip_angle_deg'")?;
        let modules: Vec<String> = robot.modules().map(|m| m.name.clone()).collect();
        let (mut field_mt, mut field_deg) = (None, None);
        let mut psi_columns = Vec::new();
        let mut psi_at = Vec::new();
        let mut measured = Vec::new();
        let mut measured_at = Vec::new();
        for (c, &name) in t.names.iter().enumerate() {
            let module = |m: &str| -> Result<usize> {
                module_index(robot, m)
                    .ok_or_else(|| t.header_error(c, format!("unknown module '{m}'; modules: {}", modules.join(", "))))
            };
            let (kind, arg) = match name.split_once(':') {
                Some((k, a)) => (k, Some(a.trim())),
                None => (name, None),
            };
            let output = match (kind, arg) {
                ("field_mt", None) => {
                    field_mt = Some(c);
                    continue;
                }
                ("field_deg", None) => {
                    field_deg = Some(c);
                    continue;
                }
                ("psi_deg", Some(m)) => {
                    let i = module(m)?;
                    if !robot.modules().nth(i).is_some_and(|m| m.reprogrammable) {
                        return Err(t.header_error(c, format!("module '{m}' is not reprogrammable")));
                    }
                    psi_columns.push((i, m.to_string()));
                    psi_at.push(c);
                    continue;
                }
                ("tip_angle_deg", None) => Output::TipAngle,
                ("tip_x_mm", None) => Output::TipX,
                ("tip_y_mm", None) => Output::TipY,
                ("x_mm", Some(m)) => Output::ModuleX(module(m)?),
                ("y_mm", Some(m)) => Output::ModuleY(module(m)?),
                _ => {
                    return Err(t.header_error(
                        c,
                        "unknown column; valid: field_mt, field_deg, psi_deg:MODULE, tip_angle_deg, tip_x_mm, tip_y_mm, x_mm:MODULE, y_mm:MODULE".into(),
                    ));
                }
            };
            measured.push(Measured { column: name.to_string(), output });
            measured_at.push(c);
        }
        let missing = |what: &str| t.header_message(format!("missing column '{what}' (a control every row needs)"));
        let field_mt = field_mt.ok_or_else(|| missing("field_mt"))?;
        let field_deg = field_deg.ok_or_else(|| missing("field_deg"))?;
        if measured.is_empty() {
            return Err(t.header_message(
                "no measurement column: give at least one of tip_angle_deg, tip_x_mm, tip_y_mm, x_mm:MODULE, y_mm:MODULE".into(),
            ));
        }
        let psi0: Vec<f64> = robot.modules().map(|m| m.psi).collect();
        let max_mt = crate::magnetics::MAX_FIELD_T / MT;
        const CONTROL: &str = "a control needs a value in every row";
        let mut rows = Vec::new();
        for &line in &t.lines {
            let row = t.row(line)?;
            let b = t.value(&row, field_mt, CONTROL)?;
            if !(0.0..=max_mt).contains(&b) {
                return Err(t.error(
                    Some(row.line),
                    t.column_key(field_mt),
                    format!("{} mT is outside 0 … {max_mt} mT", Readable(b)),
                ));
            }
            // angles within the bound of every angle (ten turns), so a path never asks for
            // an absurd number of increments
            let angle = |c: usize| -> Result<f64> {
                let v = t.value(&row, c, CONTROL)?;
                ANGLE_DEG.check(t.names[c], v).map_err(|m| t.error(Some(row.line), t.column_key(c), m))
            };
            let a = angle(field_deg)?;
            let mut psi = psi0.clone();
            for ((i, _), c) in psi_columns.iter().zip(&psi_at) {
                psi[*i] = angle(*c)?.to_radians();
            }
            let values = measured_at.iter().map(|&c| t.number(&row, c, None)).collect::<Result<Vec<_>>>()?;
            if values.iter().all(Option::is_none) {
                return Err(t.error(
                    Some(row.line),
                    String::new(),
                    "the row measures nothing (every measurement cell is empty)".into(),
                ));
            }
            rows.push(Row { line: row.line, setpoint: Setpoint::planar(b * MT, a.to_radians(), psi), values });
        }
        if rows.is_empty() {
            return Err(t.no_rows("no data rows after the header"));
        }
        Ok(CalibrationData { file: file.to_string(), psi_columns, measured, rows })
    }

    /// The CSV text of these data (controls with 4 decimals, measurements with 4).
    pub fn to_csv(&self) -> String {
        let mut header = vec!["field_mt".to_string(), "field_deg".to_string()];
        header.extend(self.psi_columns.iter().map(|(_, m)| format!("psi_deg:{m}")));
        header.extend(self.measured.iter().map(|m| m.column.clone()));
        let mut out = header.join(",") + "\n";
        for r in &self.rows {
            let mut cells =
                vec![format!("{:.4}", r.setpoint.magnitude / MT), format!("{:.4}", r.setpoint.angle.to_degrees())];
            cells.extend(self.psi_columns.iter().map(|(i, _)| format!("{:.4}", r.setpoint.psi[*i].to_degrees())));
            cells.extend(r.values.iter().map(|v| v.map(|v| format!("{v:.4}")).unwrap_or_default()));
            out += &(cells.join(",") + "\n");
        }
        out
    }
}
