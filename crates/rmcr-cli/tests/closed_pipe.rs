//! No command panics when the reader of its output has gone (`rmcr … | head -1`): each
//! command's text and JSON output is written into a pipe whose read end is closed before
//! the program starts, and the program must end without a panic (exit 0, nothing on
//! stderr about stdout).

use std::process::{Command, Stdio};

fn with_closed_reader(args: &[&str]) {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .expect("run rmcr");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "rmcr {}: {stderr}", args.join(" "));
    assert_eq!(out.status.code(), Some(0), "rmcr {}: {stderr}", args.join(" "));
    assert!(!stderr.contains("stdout"), "rmcr {}: {stderr}", args.join(" "));
}

/// Every command, text output and (where it has one) `--json`.
const COMMANDS: &[&str] = &[
    "solve --psi MRM-1=-90",
    "solve --model pcc --psi MRM-1=-90 --json",
    "robots",
    "robots --json",
    "check examples/robots/paper-rmcr.toml",
    "check examples/robots/paper-rmcr.toml --json",
    "design spring",
    "design spring --json",
    "sma response",
    "sma response --json",
    "sma sweep",
    "sma sweep --json",
    "mrm simulate --current-profile 130:8,0:12",
    "mrm simulate --current-profile 130:8,0:12 --json",
    "fit examples/data/sws_stiffness_synthetic.csv --model inverse",
    "fit examples/data/sws_stiffness_synthetic.csv --model inverse --json",
    "simulate paper-sequence",
    "simulate paper-mcr-sequence --json",
    "simulate paper-sequence --json --centerlines",
    "workspace --no-sweep",
    "workspace --no-sweep --json",
    "workspace --grid-deg 90",
    "workspace --grid-deg 90 --json",
    "field --sources paper-hcs --field-mt 4 --at 0,0,0 --at 10,0,0",
    "field --sources paper-hcs --field-mt 4 --at 0,0,0 --json",
    "field map --field-mt 4 --resolution 9 --json",
    "coils currents --field-mt 4 --field-deg 90",
    "coils currents --field-mt 4 --field-deg 90 --json",
    "--help",
    "--version",
];

/// The commands that write figures, with their text and JSON output (each into its own
/// temporary folder, so nothing lands in the repository).
const WRITERS: &[&str] = &[
    "solve --psi MRM-1=-90 --svg {dir}/robot.svg",
    "design spring --svg {dir}/design.svg",
    "field map --field-mt 4 --resolution 9 --svg {dir}/map.svg --png {dir}/map.png",
    "simulate paper-sequence --out {dir}/sim",
    "reproduce --sweep-grid-deg 90 --out {dir}/reproduce",
    "reproduce --sweep-grid-deg 90 --out {dir}/reproduce-json --json",
];

#[test]
fn no_command_panics_on_a_closed_reader() {
    for c in COMMANDS {
        with_closed_reader(&c.split_whitespace().collect::<Vec<_>>());
    }
}

#[test]
fn no_command_that_writes_files_panics_on_a_closed_reader() {
    for (i, c) in WRITERS.iter().enumerate() {
        let dir = std::env::temp_dir().join(format!("rmcr-closed-pipe-{}-{i}", std::process::id()));
        let c = c.replace("{dir}", &dir.display().to_string());
        with_closed_reader(&c.split_whitespace().collect::<Vec<_>>());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
