//! The checker on an arbitrary readings GeoJSON for the sample world's
//! 2020-01-01, next to the flightpath of a real flight: never a panic.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let f = &*common::FIXTURE;
    let report = aqmaps::check::check_files(&f.flightpath, Some(text), &f.world, common::START);
    assert!(report.readings_checked);
    let _ = report.to_json().to_string();
});
