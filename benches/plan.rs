//! Criterion benches: planning one real day, and the whole
//! load → plan → check → render pipeline on the built-in sample world.
//!
//! `cargo bench --bench plan`. The real-day bench reads
//! `../shared/webserver` and is skipped (with a note) if it is missing.

use std::path::Path;

use aqmaps::geometry::Point;
use aqmaps::plan::{plan, Effort, PlanConfig};
use aqmaps::run::job::{self, Job};
use aqmaps::source::{load_day, DirSource, SampleSource};
use chrono::NaiveDate;
use criterion::{criterion_group, criterion_main, Criterion};

const START: Point = Point::new(-3.188396, 55.944425);

fn real_day(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/webserver");
    let Ok(src) = DirSource::new(&dir) else {
        eprintln!("note: {} missing; skipping the real-day bench", dir.display());
        return;
    };
    let date = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
    let world = load_day(&src, date).expect("the day loads").world;
    let mut group = c.benchmark_group("plan real 2020-01-01");
    group.sample_size(10);
    for (name, effort) in [("fast", Effort::Fast), ("default", Effort::Default)] {
        group.bench_function(name, |b| {
            b.iter(|| plan(&world, START, &PlanConfig { seed: 5678, effort }).expect("plans"))
        });
    }
    group.finish();
}

fn sample_pipeline(c: &mut Criterion) {
    let src = SampleSource::new();
    let date = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
    let mut group = c.benchmark_group("pipeline sample 2020-01-01");
    group.sample_size(10);
    group.bench_function("load+plan+check+render", |b| {
        b.iter(|| {
            let job = Job {
                date,
                start: START,
                seed: 5678,
                effort: Effort::Default,
                bound: Default::default(),
            };
            let outcome = job::run(&src, job).expect("the sample day flies");
            assert!(outcome.complete());
            outcome.flightpath.len() + outcome.readings.len()
        })
    });
    group.finish();
}

criterion_group!(benches, real_day, sample_pipeline);
criterion_main!(benches);
