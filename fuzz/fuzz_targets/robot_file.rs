//! Fuzz target: `harness::robot_file` on every input (docs/testing.md).
#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::robot_file(data));
