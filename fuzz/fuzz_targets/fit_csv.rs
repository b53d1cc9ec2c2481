//! Fuzz target: `harness::fit_csv` on every input (docs/testing.md).
#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::fit_csv(data));
