//! A What3Words `details.json`: accepted coordinates are finite and on the
//! globe; anything else is a one-line reason, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(p) = aqmaps::source::parse_details_bytes(data) {
        assert!(p.is_finite() && p.x.abs() <= 180.0 && p.y.abs() <= 90.0, "accepted {p:?}");
    }
});
