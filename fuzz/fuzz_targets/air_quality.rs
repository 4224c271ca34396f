//! `air-quality-data.json`: the day's records (address, battery, reading).
//! Any bytes must give `Ok` or a one-line reason, never a panic; accepted
//! records must be valid three-word addresses.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match aqmaps::source::parse_air_quality_bytes(data) {
        Ok(locations) => {
            for l in &locations {
                assert!(aqmaps::source::valid_location(l), "accepted {l:?}");
            }
        }
        Err(reason) => assert!(!reason.is_empty()),
    }
});
