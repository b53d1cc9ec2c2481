//! `rmcr solve --sensitivities`: the library's sensitivities printed in file units, with the
//! units in the key names (docs/json.md, "sensitivities").

pub use rmcr::sensitivity::json::to_json;
use rmcr::sensitivity::{Output, Sensitivities};

/// The sensitivities as text: the tip's per input, then the conditioning.
pub fn print(s: &Sensitivities) {
    outln!("sensitivities of the tip (file units):");
    for input in &s.inputs {
        let (unit, _) = input.file_unit();
        let d = |o: &Output| s.get_in_file_units(o, input).unwrap_or(f64::NAN);
        outln!(
            "  {:<30} tip angle {:+.4e} deg/{unit}   tip position ({:+.4e}, {:+.4e}) mm/{unit}",
            input.name(),
            d(&Output::TipAngle),
            d(&Output::TipX),
            d(&Output::TipY)
        );
    }
    let c = &s.conditioning;
    outln!(
        "Hessian eigenvalues {:.3e} … {:.3e} N·mm/rad² (condition number {:.2e}), fold margin {:.2e}",
        c.min_eigenvalue * 1e3,
        c.max_eigenvalue * 1e3,
        c.condition_number,
        c.fold_margin
    );
    if let Some(m) = &c.message {
        outln!("WARNING: {m}");
    }
}
