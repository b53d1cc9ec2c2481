//! Fuzz target: `harness::scenario_file` on every input (docs/testing.md).
#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::scenario_file(data));
