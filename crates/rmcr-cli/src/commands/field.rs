//! `rmcr field`: B and ∇B of a source set at given points; `rmcr field map`: |B| and the
//! deviation from the centre field over a plane (SVG/PNG).

use super::{CliError, CliResult, args as bounds, print_json};
use crate::figures::field_map::{self, MapData, Plane};
use crate::figures::plot::{write_png, write_svg};
use nalgebra::Vector3;
use rmcr::magnetics::{FieldSource, SourceSet};
use rmcr::units::{MM, MT};
use std::path::PathBuf;

/// Flags of `rmcr field`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<FieldCommand>,
    #[command(flatten)]
    points: PointArgs,
}

#[derive(clap::Subcommand)]
enum FieldCommand {
    /// Plot |B| over a plane with the deviation from the centre field (coils) or log10 |B|
    /// and the field direction (magnets), on equal axes (SVG or PNG).
    Map(MapArgs),
}

/// Which sources, and optionally a centre field for its coil system.
#[derive(clap::Args, Clone)]
pub struct SourceArgs {
    /// Built-in source set (paper-hcs) or a sources file (TOML).
    #[arg(long, default_value = "paper-hcs")]
    pub sources: String,
    /// Drive the set's helmholtz-system to this centre field magnitude, mT.
    #[arg(long, value_parser = bounds::field_mt, allow_negative_numbers = true)]
    pub field_mt: Option<f64>,
    /// Direction of that field in the x–y plane, degrees CCW from +x.
    #[arg(long, default_value_t = 90.0, value_parser = bounds::angle_deg, allow_negative_numbers = true)]
    pub field_deg: f64,
    /// Elevation of that field out of the x–y plane, degrees toward +z.
    #[arg(long, default_value_t = 0.0, value_parser = bounds::angle_deg, allow_negative_numbers = true)]
    pub elevation_deg: f64,
}

#[derive(clap::Args)]
struct PointArgs {
    #[command(flatten)]
    src: SourceArgs,
    /// A point X,Y,Z in mm (repeatable).
    #[arg(long = "at", value_name = "X,Y,Z", allow_hyphen_values = true)]
    at: Vec<String>,
    /// A CSV file of points, one `x,y,z` (mm) per line (a header line and `#` comments are skipped).
    #[arg(long, value_name = "FILE.csv")]
    points: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write the points' field and gradient to this CSV file (x_mm, y_mm, z_mm, bx_mt, …, dbz_dz).
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
}

/// The points of a `--points` file: `x,y,z` per line; a first line that is not numbers is a
/// header; blank lines and `#` comments are skipped. Errors name the file and the line.
fn read_points(path: &std::path::Path) -> Result<Vec<Vector3<f64>>, CliError> {
    let text = rmcr::input::read_text(path)?;
    let mut out = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let header_allowed = std::mem::replace(&mut first, false);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let numbers: Option<Vec<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
        let at = |what: String| CliError::Other(format!("{}:{}: {what}", path.display(), i + 1));
        match numbers {
            None if header_allowed => continue, // a header
            None => return Err(at(format!("expected three numbers x,y,z in mm, found '{line}'"))),
            Some(xs) if xs.len() != 3 => return Err(at(format!("expected three numbers x,y,z, found {}", xs.len()))),
            Some(xs) => {
                for x in &xs {
                    rmcr::input::bounds::POSITION_MM.check("coordinate", *x).map_err(at)?;
                }
                out.push(Vector3::new(xs[0], xs[1], xs[2]));
            }
        }
    }
    if out.is_empty() {
        return Err(CliError::Other(format!("{}: no points (one x,y,z per line, mm)", path.display())));
    }
    Ok(out)
}

#[derive(clap::Args)]
struct MapArgs {
    #[command(flatten)]
    src: SourceArgs,
    /// Plane of the map.
    #[arg(long, value_enum, default_value_t = Plane::Xy)]
    plane: Plane,
    /// Offset of the plane along its normal, mm (from the workspace centre).
    #[arg(long, default_value_t = 0.0, value_parser = bounds::position_mm, allow_negative_numbers = true)]
    offset_mm: f64,
    /// Half-width of the square map, mm (paper-hcs workspace: 40).
    #[arg(long, default_value_t = 40.0, value_parser = bounds::half_width_mm, allow_negative_numbers = true)]
    half_width_mm: f64,
    /// Grid points per side.
    #[arg(long, default_value_t = 81)]
    resolution: usize,
    /// Write an SVG figure here.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Write a PNG figure here.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    figure: super::args::FigureArgs,
}

/// Most field samples (grid points × sources) of one `field map`.
const MAX_MAP_SAMPLES: f64 = 2e7;

/// Direction (unit vector) from azimuth and elevation in degrees.
pub fn direction(field_deg: f64, elevation_deg: f64) -> Vector3<f64> {
    let (a, e) = (field_deg.to_radians(), elevation_deg.to_radians());
    Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())
}

/// Loads the set and applies the coil-field flags.
pub fn load_sources(a: &SourceArgs) -> Result<SourceSet, CliError> {
    let mut set = SourceSet::load(&a.sources).map_err(|e| match e {
        rmcr::Error::UnknownName { .. } => CliError::Flag(format!("--sources {}", a.sources), e.to_string()),
        e => CliError::Lib(e),
    })?;
    if let Some(b) = a.field_mt {
        set.set_coil_field(&(direction(a.field_deg, a.elevation_deg) * b * MT))?;
    } else if let Ok(sys) = set.coil_system()
        && sys.currents().iter().all(|i| *i == 0.0)
    {
        eprintln!(
            "warning: the coil system of '{}' carries no current (its currents start at zero), so it adds no \
             field; set them with --field-mt B [--field-deg A] [--elevation-deg E] (or current_a in a sources file)",
            set.name
        );
    }
    Ok(set)
}

fn parse_point(s: &str) -> Result<Vector3<f64>, CliError> {
    let bad = || CliError::Flag(format!("--at {s}"), "expected three numbers X,Y,Z in mm, e.g. --at 0,0,10".into());
    let xs: Vec<f64> = s.split(',').map(|t| t.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    if xs.len() != 3 {
        return Err(bad());
    }
    for x in &xs {
        rmcr::input::bounds::POSITION_MM.check("coordinate", *x).map_err(|e| CliError::Flag(format!("--at {s}"), e))?;
    }
    Ok(Vector3::new(xs[0], xs[1], xs[2]))
}

#[derive(serde::Serialize)]
struct PointOut {
    at_mm: [f64; 3],
    b_mt: [f64; 3],
    gradient_mt_per_mm: [[f64; 3]; 3],
}

#[derive(serde::Serialize)]
struct FieldOut {
    sources: String,
    points: Vec<PointOut>,
}

pub fn run(args: Args) -> CliResult {
    match args.command {
        Some(FieldCommand::Map(m)) => map(m),
        None => points(args.points),
    }
}

fn points(a: PointArgs) -> CliResult {
    if a.at.is_empty() && a.points.is_none() {
        return Err(CliError::Flag(
            "--at".into(),
            "give at least one point, e.g. --at 0,0,0 (mm), or --points FILE.csv".into(),
        ));
    }
    let mut at = a.at.iter().map(|s| parse_point(s)).collect::<Result<Vec<_>, _>>()?;
    if let Some(f) = &a.points {
        at.extend(read_points(f)?);
    }
    let set = load_sources(&a.src)?;
    let points: Vec<PointOut> = at
        .iter()
        .map(|p| {
            let s = set.sample(&(p * MM));
            // T/m equals mT/mm, so the gradient needs no conversion.
            PointOut {
                at_mm: [p.x, p.y, p.z],
                b_mt: [s.b.x / MT, s.b.y / MT, s.b.z / MT],
                gradient_mt_per_mm: [0, 1, 2].map(|i| [0, 1, 2].map(|j| s.gradient[(i, j)])),
            }
        })
        .collect();
    let out = FieldOut { sources: set.name.clone(), points };
    if let Some(path) = &a.csv {
        let mut csv = String::from(
            "x_mm,y_mm,z_mm,bx_mt,by_mt,bz_mt,dbx_dx,dbx_dy,dbx_dz,dby_dx,dby_dy,dby_dz,dbz_dx,dbz_dy,dbz_dz\n",
        );
        for p in &out.points {
            let g = p.gradient_mt_per_mm.iter().flatten().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(",");
            csv.push_str(&format!(
                "{:?},{:?},{:?},{:?},{:?},{:?},{g}\n",
                p.at_mm[0], p.at_mm[1], p.at_mm[2], p.b_mt[0], p.b_mt[1], p.b_mt[2]
            ));
        }
        super::write_file(path, &csv)?;
        eprintln!("wrote {}", path.display());
    }
    if a.json {
        return print_json(&out);
    }
    outln!("sources: {}", out.sources);
    for p in &out.points {
        let b = Vector3::from(p.b_mt);
        outln!(
            "at ({:.3}, {:.3}, {:.3}) mm: B = ({:.6}, {:.6}, {:.6}) mT, |B| = {:.6} mT",
            p.at_mm[0],
            p.at_mm[1],
            p.at_mm[2],
            b.x,
            b.y,
            b.z,
            b.norm()
        );
        for (row, name) in p.gradient_mt_per_mm.iter().zip(["dBx", "dBy", "dBz"]) {
            outln!("  {name}/d(x,y,z) = ({:+.6e}, {:+.6e}, {:+.6e}) mT/mm", row[0], row[1], row[2]);
        }
    }
    Ok(())
}

fn map(a: MapArgs) -> CliResult {
    if !(3..=1001).contains(&a.resolution) {
        return Err(CliError::Flag(
            format!("--resolution {}", a.resolution),
            "expected 3 to 1001 points per side".into(),
        ));
    }
    if a.svg.is_none() && a.png.is_none() && !a.json {
        return Err(CliError::Flag("field map".into(), "give --svg FILE, --png FILE and/or --json".into()));
    }
    let set = load_sources(&a.src)?;
    // Work: one field sample of every source at every grid point.
    let samples = (a.resolution * a.resolution * set.sources.len()) as f64;
    if samples > MAX_MAP_SAMPLES {
        let fits = (MAX_MAP_SAMPLES / set.sources.len() as f64).sqrt().floor();
        return Err(CliError::Flag(
            format!("--resolution {}", a.resolution),
            format!(
                "{}² points × {} sources is {samples:e} field samples, more than {MAX_MAP_SAMPLES:e}; use --resolution {fits} or less",
                a.resolution,
                set.sources.len()
            ),
        ));
    }
    let data = MapData::compute(&set, a.plane, a.offset_mm, a.half_width_mm, a.resolution);
    if !(data.centre_b_mt.norm() > 0.0) {
        eprintln!("note: the field at the centre is zero; deviations are given relative to max |B| instead");
    }
    let mut files = Vec::new();
    for (path, png) in [(&a.svg, false), (&a.png, true)] {
        if let Some(path) = path {
            let fig = field_map::FieldMap { data: &data, name: &set.name };
            if png {
                write_png(&fig, path, &a.figure.size())?;
            } else {
                write_svg(&fig, path, &a.figure.size())?;
            }
            eprintln!("wrote {}", path.display());
            files.push(path.display().to_string());
        }
    }
    let summary = serde_json::json!({
        "sources": set.name,
        "plane": a.plane.name(),
        "offset_mm": a.offset_mm,
        "half_width_mm": a.half_width_mm,
        "resolution": a.resolution,
        "centre_mm": data.centre_mm,
        "centre_b_mt": [data.centre_b_mt.x, data.centre_b_mt.y, data.centre_b_mt.z],
        "b_min_mt": data.b_min_mt(),
        "b_max_mt": data.b_max_mt(),
        "max_deviation_percent": data.max_deviation_percent(),
        "files": files,
        "u_mm": data.u_mm,
        "v_mm": data.v_mm,
        "b_mt_grid": data.b_mt.chunks(data.u_mm.len()).collect::<Vec<_>>(),
        "deviation_percent_grid": data.deviation_percent.chunks(data.u_mm.len()).collect::<Vec<_>>(),
    });
    if a.json {
        return print_json(&summary);
    }
    outln!(
        "{} over the {} plane (±{} mm): |B| {:.4}–{:.4} mT, largest deviation from the centre field {:.3} %",
        set.name,
        a.plane.name(),
        a.half_width_mm,
        data.b_min_mt(),
        data.b_max_mt(),
        data.max_deviation_percent()
    );
    Ok(())
}
