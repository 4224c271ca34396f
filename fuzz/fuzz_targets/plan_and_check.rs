//! Plan and check small fuzzed worlds: the flight must be legal by the
//! independent checker, return, and read every sensor or warn about it.
//! The decoder and the property live in `plan_world.rs` (input layout
//! there), shared with the regression test that replays
//! `fuzz/regressions/plan_and_check/`.

#![no_main]

mod plan_world;

libfuzzer_sys::fuzz_target!(|data: &[u8]| plan_world::check(data));
