//! `aqmaps world build` end to end on a small made-up OSM XML block
//! (`tests/fixtures/city/block.osm`): the file and its summary, and every
//! bad input refused with one line, exit 2 and no output file.

use std::path::{Path, PathBuf};

use crate::util::{aqmaps, code, shared, stderr};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/city").join(name)
}

fn build(dir: &Path, extra: &[&str]) -> std::process::Output {
    let block = fixture("block.osm");
    let sensors = fixture("block-sensors.csv");
    let mut args: Vec<String> = vec![
        "world".into(),
        "build".into(),
        "--out".into(),
        dir.join("w.geojson").display().to_string(),
        "--buildings".into(),
        block.display().to_string(),
        "--sensors".into(),
        sensors.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    aqmaps().args(&args).output().expect("the binary runs")
}

#[test]
fn a_block_becomes_a_world_with_its_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = build(
        dir.path(),
        &["--depot", "d=60.1695,24.9410", "--date", "2021-06-15", "--name", "Block"],
    );
    let err = stderr(&out);
    assert_eq!(code(&out), 0, "{err}");
    assert!(err.contains("4 of 6 buildings (3 of 5 ways, 1 of 1 multipolygons); dropped 1 unclosed way, 1 missing nodes at the extract's edge"), "{err}");
    assert!(
        err.contains("sensors inside a no-fly zone (--snap METRES moves them out): block.in.court"),
        "{err}"
    );
    let text = std::fs::read_to_string(dir.path().join("w.geojson")).unwrap();
    let w = aqmaps::source::parse_world(&text).unwrap();
    assert_eq!((w.zones().len(), w.sensors().len(), w.depots().len()), (4, 3, 1));
    assert_eq!((w.name(), w.date()), (Some("Block"), Some("2021-06-15")));
    // The courtyard of the multipolygon is filled: the zone has no hole.
    assert!(w.zones().iter().all(|z| z.polygon.holes().is_empty()));
    assert!(text.contains("\"osm\":[\"relation/900\"]") && text.contains("\"osm_count\":1"));
    assert!(text.contains("\"attribution\":\"© OpenStreetMap contributors\""));
    // --json on stdout; the same bytes again.
    let out2 = build(
        dir.path(),
        &["--depot", "d=60.1695,24.9410", "--date", "2021-06-15", "--name", "Block", "--json"],
    );
    assert_eq!(code(&out2), 0);
    let j: serde_json::Value = serde_json::from_slice(&out2.stdout).unwrap();
    assert_eq!(j["zones"], 4);
    assert_eq!(j["buildings"][0]["dropped"]["unclosed_way"], 1);
    assert_eq!(std::fs::read_to_string(dir.path().join("w.geojson")).unwrap(), text);
    // --min-height drops the 3 m shed; --snap moves the court's sensor out.
    let out3 = build(
        dir.path(),
        &["--depot", "d=60.1695,24.9410", "--min-height", "5", "--snap", "60", "--json"],
    );
    assert_eq!(code(&out3), 0, "{}", stderr(&out3));
    let j: serde_json::Value = serde_json::from_slice(&out3.stdout).unwrap();
    assert_eq!((j["below_min_height"].as_u64(), j["zones"].as_u64()), (Some(1), Some(3)));
    assert_eq!(j["sensors_snapped"][0]["location"], "block.in.court");
    // Today's uses of `aqmaps world` still work.
    let g = aqmaps()
        .args(["world", "--generate", "--sensors", "20", "-o"])
        .arg(dir.path().join("g.geojson"))
        .output()
        .unwrap();
    assert_eq!(code(&g), 0, "{}", stderr(&g));
}

#[test]
fn every_bad_input_is_one_line_exit_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, text: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let cut_pbf = shared("osm/helsinki-centre.osm.pbf").map(|p| {
        let bytes = std::fs::read(p).unwrap();
        write("cut.osm.pbf", &bytes[..bytes.len() * 2 / 3])
    });
    let not_pbf = write("junk.osm.pbf", b"\x00\x00\x00\x0dnot a pbf file, just bytes");
    let no_column = write("nocol.csv", b"location,lat,lon,battery\na.b.c,60.17,24.94,50\n");
    let bad_number =
        write("badnum.csv", b"location,lat,lon,battery,reading\na.b.c,60.17,east,50,12\n");
    let twice = write(
        "twice.csv",
        b"location,lat,lon,battery,reading\na.b.c,60.17,24.94,50,12\na.b.c,60.171,24.941,50,12\n",
    );
    let depots_twice = write("depots.csv", b"name,lat,lon\nd,60.1695,24.9410\nd,60.1696,24.9411\n");
    let not_ed269 = write(
        "zones.json",
        br#"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":null}]}"#,
    );
    let ok_depot = "d=60.1695,24.9410";
    let mut cases: Vec<(&str, Vec<String>)> = vec![
        (
            "a file that is not PBF",
            vec!["--buildings".into(), not_pbf.clone(), "--depot".into(), ok_depot.into()],
        ),
        (
            "a CSV without a needed column",
            vec!["--sensors".into(), no_column, "--depot".into(), ok_depot.into()],
        ),
        (
            "a CSV with a bad number",
            vec!["--sensors".into(), bad_number, "--depot".into(), ok_depot.into()],
        ),
        ("a duplicate sensor", vec!["--sensors".into(), twice, "--depot".into(), ok_depot.into()]),
        ("a duplicate depot name", vec!["--depots".into(), depots_twice]),
        (
            "a duplicate depot on the command line",
            vec!["--depot".into(), ok_depot.into(), "--depot".into(), "d=60.1696,24.9411".into()],
        ),
        ("a depot inside a zone", vec!["--depot".into(), "d=60.1701,24.9422".into()]),
        ("a depot outside the area", vec!["--depot".into(), "d=60.1800,24.9410".into()]),
        (
            "an ED-269 file of another shape",
            vec!["--zones".into(), not_ed269, "--depot".into(), ok_depot.into()],
        ),
        ("no depot", vec![]),
        (
            "a missing file",
            vec![
                "--zones".into(),
                d.join("nothing.json").display().to_string(),
                "--depot".into(),
                ok_depot.into(),
            ],
        ),
        (
            "a bad area",
            vec![
                "--area".into(),
                "24.95,60.1,24.94,60.2".into(),
                "--depot".into(),
                ok_depot.into(),
            ],
        ),
    ];
    if let Some(cut) = cut_pbf {
        cases.push((
            "a truncated PBF",
            vec!["--buildings".into(), cut, "--depot".into(), ok_depot.into()],
        ));
    }
    for (what, extra) in cases {
        let refs: Vec<&str> = extra.iter().map(String::as_str).collect();
        let out = build(d, &refs);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{what}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
        assert!(!err.trim_end().ends_with('.'), "{what}: {err}");
        assert!(!d.join("w.geojson").exists(), "{what}: a world was written");
        let hidden: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(hidden.is_empty(), "{what}: a temporary file was left");
    }
}
