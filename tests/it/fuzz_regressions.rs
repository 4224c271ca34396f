//! Replays every input the fuzzers found a bug with (committed under
//! `fuzz/regressions/<target>/`) through the same property as the fuzz
//! target, so a fixed crash stays fixed without a fuzzing toolchain.

#[path = "../../fuzz/fuzz_targets/plan_world.rs"]
mod plan_world;

use std::path::Path;

fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions").join(target);
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&path).unwrap())
        })
        .collect();
    out.sort();
    out
}

#[test]
fn plan_and_check_regressions_hold() {
    let cases = inputs("plan_and_check");
    assert!(!cases.is_empty(), "no committed regression inputs");
    for (name, data) in cases {
        let outcome = std::panic::catch_unwind(|| plan_world::check(&data));
        assert!(outcome.is_ok(), "fuzz regression {name} fails again");
    }
}

/// The first one: a world whose lower-bound graph could not connect a
/// read sensor to the start (an infinite leg cost, then an overflow). It
/// still decodes to a world with zones and a free start, so the replay
/// above really plans it (rather than stopping at a refused start).
#[test]
fn the_bound_overflow_input_is_not_vacuous() {
    let data = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fuzz/regressions/plan_and_check/bound-graph-disconnected-overflow"),
    )
    .unwrap();
    let (world, start, _) = plan_world::decode(&data);
    assert!(!world.zones().is_empty());
    assert!(world.position_is_free(start));
}
