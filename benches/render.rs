//! How long one map takes to draw: `render::svg` alone, and SVG + PNG at
//! the default width (what `fly --render` does per flight). The bar is
//! 100 ms per map in release mode.
//!
//! Run with `cargo bench --bench render`.

use std::time::{Duration, Instant};

use aqmaps::geometry::Point;
use aqmaps::plan::Effort;
use aqmaps::render::{self, MapData, RenderOptions};
use aqmaps::run::job::{self, Job};
use aqmaps::source::SampleSource;
use chrono::NaiveDate;
use criterion::{criterion_group, criterion_main, Criterion};

fn sample_map() -> MapData {
    let job = Job {
        date: NaiveDate::from_ymd_opt(2020, 1, 1).unwrap(),
        start: Point::new(-3.188396, 55.944425),
        seed: 5678,
        effort: Effort::Fast,
        bound: Default::default(),
    };
    let outcome = job::run(&SampleSource::new(), job).expect("the sample day flies");
    outcome.map().expect("a map")
}

fn bench(c: &mut Criterion) {
    let map = sample_map();
    let opts = RenderOptions::default();
    // The first picture also builds the font database (once per process).
    let t0 = Instant::now();
    let first = render::png(&render::svg(&map, &opts), render::DEFAULT_WIDTH).unwrap();
    eprintln!(
        "first map (including loading fonts): {:.1} ms, {} KiB",
        t0.elapsed().as_secs_f64() * 1e3,
        first.len() / 1024
    );
    let mut g = c.benchmark_group("render");
    g.measurement_time(Duration::from_secs(8));
    g.bench_function("svg", |b| b.iter(|| render::svg(&map, &opts)));
    g.bench_function("svg+png 1520px", |b| {
        b.iter(|| render::png(&render::svg(&map, &opts), render::DEFAULT_WIDTH).unwrap())
    });
    g.bench_function("svg+png 3040px", |b| {
        b.iter(|| render::png(&render::svg(&map, &opts), 2 * render::DEFAULT_WIDTH).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
