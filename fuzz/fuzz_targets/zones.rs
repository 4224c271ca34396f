//! `no-fly-zones.geojson`: accepted zones are valid polygons (finite, at
//! least three vertices, non-zero area); never a panic or a hang (the
//! vertex cap bounds the quadratic validation).
#![no_main]

use aqmaps::geometry::Point;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(zones) = aqmaps::source::parse_zones_bytes(data) {
        let total: usize = zones.iter().map(|z| z.polygon.vertices().len()).sum();
        assert!(total <= aqmaps::source::MAX_ZONE_VERTICES);
        for z in &zones {
            let v = z.polygon.vertices();
            assert!(v.len() >= 3 && v.iter().all(|p| p.is_finite()));
            assert!(z.polygon.signed_area2() != 0.0);
            // The predicates the planner and the checker use must not panic.
            let c = z.polygon.vertex_centroid();
            let _ = z.polygon.contains_closed(c);
            let _ = z.polygon.touches_segment(c, Point::new(c.x + 3e-4, c.y));
        }
    }
});
