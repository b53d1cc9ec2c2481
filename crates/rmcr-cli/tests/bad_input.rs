//! One case per kind of bad input that a stress run found (crashes, hangs and runaway
//! memory, absurd values, unclear messages): every one ends within seconds with exit
//! status 1 or 2, no panic, a message that names the file, line and key or the flag, the
//! value and the bound, and no number printed with dozens of digits.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const ROBOT_HEAD: &str = "name = \"r\"\n[[parts]]\nkind = \"segment\"\nname = \"S\"\nlength_mm = 10.0\nouter_diameter_mm = 3.0\nmaterial = \"dragon-skin-30\"\n";
const MODULE: &str = "[[parts]]\nkind = \"module\"\nname = \"M\"\nlength_mm = 15.0\ndiameter_mm = 6.0\nreprogrammable = true\nmoment_a_m2 = 0.02\n";
const SCENARIO_HEAD: &str = "robot = \"paper-rmcr\"\n[field]\nmagnitude_mt = 4.0\n";

/// A case: command-line arguments (`{dir}` is the case's folder), files written there
/// first, and what stderr must say.
struct Case {
    what: &'static str,
    args: Vec<String>,
    files: Vec<(&'static str, String)>,
    says: Vec<&'static str>,
}

fn case(what: &'static str, args: &str, files: &[(&'static str, String)], says: &[&'static str]) -> Case {
    Case {
        what,
        args: args.split_whitespace().map(str::to_string).collect(),
        files: files.to_vec(),
        says: says.to_vec(),
    }
}

fn robot(extra_module_keys: &str) -> String {
    format!("{ROBOT_HEAD}{MODULE}{extra_module_keys}")
}

fn scenario(top: &str, step: &str) -> String {
    format!("{top}{SCENARIO_HEAD}[[steps]]\nname = \"a\"\n{step}\n")
}

fn many_parts(n: usize) -> String {
    let mut s = String::from("name = \"long\"\n");
    for i in 0..n {
        s += &format!(
            "[[parts]]\nkind = \"segment\"\nname = \"S{i}\"\nlength_mm = 1.0\nouter_diameter_mm = 1.0\nmaterial = \"ecoflex-00-30\"\n"
        );
    }
    s
}

fn cases() -> Vec<Case> {
    let long_segment = ROBOT_HEAD.replace("length_mm = 10.0", "length_mm = 9000.0");
    vec![
        // 10.2: crashes
        case("mrm dt", "mrm simulate --dt-s 1e-9 --json", &[], &["--dt-s 1e-9", "limit of 1000000", "smallest --dt-s that fits is 2.1e-5 s"]),
        case("workspace psi 1e308", "workspace --psi-max-deg 1e308 --json", &[], &["'--psi-max-deg", "1e308", "|angle| ≤ 3600°"]),
        case("workspace psi 1e12 pcc", "workspace --psi-max-deg 1e12 --model pcc --json", &[], &["'--psi-max-deg", "|angle| ≤ 3600°"]),
        // 10.3: hangs and runaway memory
        case("workspace grid", "workspace --grid-deg 0.01", &[], &["--grid-deg 0.01:", "limit of 100000", "use --grid-deg 7.9 or more"]),
        case("segment 1e308 mm (check)", "check {dir}/r.toml", &[("r.toml", ROBOT_HEAD.replace("length_mm = 10.0", "length_mm = 1e308"))], &["r.toml:5: parts[1].length_mm: 1e308", "10000 mm"]),
        case("segment 1e308 mm (solve)", "solve --robot {dir}/r.toml", &[("r.toml", ROBOT_HEAD.replace("length_mm = 10.0", "length_mm = 1e308"))], &["r.toml:5: parts[1].length_mm"]),
        case("resolution_deg 1e-9", "simulate {dir}/s.toml", &[("s.toml", scenario("resolution_deg = 1e-9\n", "reprogram = { module = \"MRM-1\", to_deg = -90.0 }"))], &["s.toml:1: resolution_deg: 1e-9", "0.001 ≤ resolution ≤ 90°"]),
        case("scenario work", "simulate {dir}/s.toml", &[("s.toml", scenario("resolution_deg = 0.001\n", "reprogram = { module = \"MRM-1\", to_deg = -900.0 }"))], &["s.toml:1: resolution_deg", "limit of 100000", "use resolution_deg ≥ 0.00901°"]),
        case("step magnitude 1e6", "simulate {dir}/s.toml", &[("s.toml", scenario("", "field = { magnitude_mt = 1e6 }"))], &["s.toml:6: steps[1].field.magnitude_mt", "100000 mT"]),
        case("step to_deg 1e12", "simulate {dir}/s.toml", &[("s.toml", scenario("", "field = { to_deg = 1e12 }"))], &["s.toml:6: steps[1].field.to_deg: 1e12", "3600°"]),
        case("step to_deg 1e308", "simulate {dir}/s.toml", &[("s.toml", scenario("", "reprogram = { module = \"MRM-2\", to_deg = 1e308 }"))], &["s.toml:6: steps[1].reprogram.to_deg: 1e308", "3600°"]),
        case("resolution_mt 1e-300", "simulate {dir}/s.toml", &[("s.toml", scenario("resolution_mt = 1e-300\n", "field = { to_deg = 0.0 }"))], &["s.toml:1: resolution_mt: 1e-300", "0.0001 ≤ resolution"]),
        case("solve psi 1e12", "solve --psi MRM-1=1e12", &[], &["--psi MRM-1=1e12", "|psi| ≤ 3600°"]),
        case("many parts", "check {dir}/r.toml", &[("r.toml", many_parts(1001))], &["r.toml: parts: the file has 1001 parts; at most 1000"]),
        case("many rod elements", "solve --robot {dir}/r.toml --elements-per-mm 50", &[("r.toml", format!("{long_segment}{MODULE}"))], &["rod elements", "at most 10000", "--elements-per-mm) to at most 1.11"]),
        case("heat time", "simulate {dir}/s.toml", &[("s.toml", format!("{SCENARIO_HEAD}[[steps]]\nname = \"h\"\nheat = {{ module = \"MRM-1\", current_ma = 100.0, duration_s = 3600.0, cool_s = 3600.0 }}\n"))], &["s.toml:6: steps[1].heat", "at most 5000 s"]),
        // 10.6: absurd values
        case("moment_angle_deg 1e308", "check {dir}/r.toml", &[("r.toml", robot("moment_angle_deg = 1e308\n"))], &["r.toml:15: parts[2].moment_angle_deg: 1e308", "3600°"]),
        case("solve field-deg 1e308", "solve --field-deg 1e308", &[], &["'--field-deg", "1e308", "3600°"]),
        case("length 1e-300", "check {dir}/r.toml", &[("r.toml", ROBOT_HEAD.replace("length_mm = 10.0", "length_mm = 1e-300"))], &["r.toml:5: parts[1].length_mm: 1e-300", "0.01 ≤ length"]),
        case("magnetization 1e308", "check {dir}/r.toml", &[("r.toml", format!("{ROBOT_HEAD}magnetization_ka_per_m = 1e308\n"))], &["r.toml:8: parts[1].magnetization_ka_per_m: 1e308", "2400 kA/m"]),
        case("polarization -1e308", "field --sources {dir}/s.toml --at 0,0,10", &[("s.toml", "[[sources]]\nkind = \"cylinder\"\ndiameter_mm = 3.0\nheight_mm = 1.0\npolarization_t = [-1e308, 0.0, 0.0]\n".into())], &["s.toml:5: sources[1].polarization_t", "3 T"]),
        case("preload 1e308", "sma response --preload-mn 1e308", &[], &["'--preload-mn", "1e308", "10000 mN"]),
        case("preload beyond the wire", "sma response --preload-mn 600", &[], &["--preload-mn 600", "NiTi", "at most 462 mN"]),
        // 10.7: messages
        case("module wider than long", "check {dir}/r.toml", &[("r.toml", robot("").replace("length_mm = 15.0", "length_mm = 3.0"))], &["r.toml:12: parts[2].diameter_mm: 6", "module's length 3 mm", "capsule"]),
        case("negative grid", "workspace --grid-deg -15", &[], &["'--grid-deg", "-15", "0.01 ≤ grid step ≤ 90°"]),
        case("negative current", "sma response --current-ma -5", &[], &["'--current-ma", "-5", "0 ≤ current ≤ 2000 mA"]),
        case("negative mrm field", "mrm simulate --field-mt -3", &[], &["'--field-mt", "-3", "0 ≤ field"]),
        case("reprogrammable = 1", "check {dir}/r.toml", &[("r.toml", robot("").replace("reprogrammable = true", "reprogrammable = 1"))], &["r.toml:13: parts[2].reprogrammable:", "true or false"]),
        case("parts = 5", "check {dir}/r.toml", &[("r.toml", "parts = 5\n".into())], &["r.toml:1: parts:", "array"]),
        case("duplicate key", "check {dir}/r.toml", &[("r.toml", format!("{ROBOT_HEAD}length_mm = 3.0\n"))], &["r.toml:8: parts[1].length_mm:", "duplicate"]),
        case("sma flag names", "sma response --on-s 30", &[], &["--on-s 30:", "--cycle-s 20"]),
        case("sma cycles", "sma response --cycles 0", &[], &["'--cycles", "1 to 100"]),
        case("workspace one flag", "workspace --psi-max-deg 3000", &[], &["--psi-max-deg 3000:", "use --psi-max-deg at most 780"]),
        case("workspace range order", "workspace --psi-max-deg -200", &[], &["--psi-max-deg -200:", "--psi-min-deg -180"]),
        case("force nan", "check {dir}/r.toml", &[("r.toml", format!("{ROBOT_HEAD}[[loads]]\nat = \"tip\"\nforce_mn = [nan, -5]\n"))], &["r.toml:10: loads[1].force_mn:", "NaN is not a finite number"]),
        case("scenario directory", "simulate {dir}", &[], &["is a directory, not a scenario file"]),
        case("robot directory", "check {dir}", &[], &["is a directory, not a robot file"]),
        case("out at a file", "simulate paper-sequence --out {dir}/taken", &[("taken", "x".into())], &["--out", "taken: is an existing file, not a folder"]),
        case("mrm profile too long", "mrm simulate --current-profile 100:3600,0:3600", &[], &["--dt-s 0.005", "7200 s", "smallest --dt-s that fits is 0.0072 s"]),
        case("design scan", "design spring --config {dir}/d.toml", &[("d.toml", "outer_diameter_mm = { min = 0.4, max = 1.6, steps = 2000 }\nturns = { min = 2, max = 60, steps = 2000 }\n".into())], &["d.toml:2: turns:", "16000000 springs", "more than 1000000"]),
        case("field map work", "field map --sources {dir}/s.toml --resolution 1001 --json", &[("s.toml", "[[sources]]\nkind = \"uniform\"\nb_mt = [0.0, 0.0, 1.0]\n".repeat(30))], &["--resolution 1001:", "3.006003e7 field samples", "use --resolution 816 or less"]),
        case("coil field", "field --sources {dir}/s.toml --at 0,0,1", &[("s.toml", "[[sources]]\nkind = \"coil\"\nradius_mm = 1.0\nturns = 1000\ncurrent_a = 1e4\n".into())], &["s.toml:5: sources[1].current_a", "100 T limit", "at most 159.2 A"]),
    ]
}

/// Runs the binary in `dir` with a deadline; (status, stderr).
fn run(dir: &Path, args: &[String]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            return (status.code(), err);
        }
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("rmcr {} did not end within 30 s", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn longest_digit_run(s: &str) -> usize {
    s.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0)
}

#[test]
fn every_kind_of_bad_input_ends_quickly_with_a_clear_error() {
    let root = std::env::temp_dir().join(format!("rmcr-bad-input-{}", std::process::id()));
    let mut failures = Vec::new();
    for (i, c) in cases().iter().enumerate() {
        let dir: PathBuf = root.join(format!("case-{i}"));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in &c.files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        let args: Vec<String> = c.args.iter().map(|a| a.replace("{dir}", &dir.display().to_string())).collect();
        let (code, err) = run(&dir, &args);
        let ok = matches!(code, Some(1) | Some(2))
            && err.starts_with("error: ")
            && !err.contains("panicked")
            && longest_digit_run(&err) < 20
            && c.says.iter().all(|s| err.contains(s));
        if !ok {
            failures.push(format!("{}: rmcr {} → {code:?}\n{err}", c.what, args.join(" ")));
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(failures.is_empty(), "{} case(s) failed:\n{}", failures.len(), failures.join("\n"));
}
