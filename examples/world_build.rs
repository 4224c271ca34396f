//! Builds a world from city files and prints the figures (the library
//! behind `aqmaps world build`, timed step by step):
//!
//!     cargo run --release --example world_build -- --buildings ../shared/osm/helsinki-centre.osm.pbf \
//!         --sensors ../shared/osm/helsinki-sensors.csv --zones ../shared/osm/helsinki-zones.ed269.json \
//!         --depot rautatientori=60.1712,24.9445 --depot esplanadi=60.1677,24.9470 --date 2021-06-15 \
//!         [--margin M] [--simplify M] [--max-zones N] [--snap M] [--out W.geojson]
use std::path::PathBuf;
use std::time::Instant;

use aqmaps::city::Options;
use aqmaps::source::citybuild::{build, load, render, Spec};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut spec = Spec::default();
    let mut options = Options::default();
    let mut out: Option<PathBuf> = None;
    let mut i = 0;
    while i + 1 < args.len() {
        let v = args[i + 1].clone();
        match args[i].as_str() {
            "--buildings" => spec.buildings.push(v.into()),
            "--sensors" => spec.sensors.push(v.into()),
            "--zones" => spec.zones.push(v.into()),
            "--depot" => spec.depots.push(v),
            "--date" => spec.date = Some(v.parse().expect("a date")),
            "--area" => spec.area = Some(v),
            "--margin" => options.margin_m = v.parse().expect("metres"),
            "--simplify" => options.simplify_m = v.parse().expect("metres"),
            "--max-zones" => options.max_zones = Some(v.parse().expect("a count")),
            "--snap" => options.snap_m = Some(v.parse().expect("metres")),
            "--min-height" => options.min_height_m = Some(v.parse().expect("metres")),
            "--out" => out = Some(v.into()),
            other => panic!("unknown option {other}"),
        }
        i += 2;
    }
    let t = Instant::now();
    let loaded =
        load(&spec, aqmaps::world::Rules::campus(), options).unwrap_or_else(|e| panic!("{e}"));
    let t_load = t.elapsed().as_secs_f64();
    let cw = build(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let t_build = t.elapsed().as_secs_f64() - t_load;
    let text = render(&cw, loaded.osm);
    let r = &cw.report;
    println!(
        "read {:.3} s, build {:.3} s; footprints {} used {} (below height {}, outside {}); zones {} ({} vertices; exact {} / {}); closing {:?}; uas applied {:?} ignored {:?}; sensors inside {:?} outside {:?} snapped {:?}; {} bytes",
        t_load, t_build, r.footprints, r.used, r.below_height.len(), r.outside_area.len(), r.zones, r.vertices, r.zones_exact, r.vertices_exact,
        r.closing_m, r.uas_applied, r.uas_ignored, r.inside_zone, r.outside_area_sensors, r.snapped, text.len()
    );
    if let Some(p) = out {
        std::fs::write(p, text).expect("written");
    }
}
