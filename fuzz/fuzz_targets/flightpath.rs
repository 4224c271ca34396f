//! The checker on an arbitrary flightpath file for the sample world's
//! 2020-01-01 (with the readings file of a real flight): never a panic, and
//! its counts stay consistent.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let f = &*common::FIXTURE;
    let report = aqmaps::check::check_files(text, Some(&f.readings), &f.world, common::START);
    assert!(report.sensors_read <= report.sensors_total);
    let _ = report.to_json().to_string();
});
