//! rstar against aqmaps' own uniform grid (`fleet::grid::PointGrid`) for
//! the candidate lists the fleet router uses: the k nearest sensors of
//! every sensor, on generated cities.
//!
//!     cargo run --release --bin knn -- [N ...]
//!
//! Prints, per size, the build and query times of both and checks that
//! they return the same neighbours (ties by index, as the grid breaks them).

use std::time::Instant;

use aqmaps::fleet::costs::NEIGHBOURS;
use aqmaps::fleet::grid::PointGrid;
use aqmaps::generate::{generate_city, CityParams};
use aqmaps::geometry::Point;
use rstar::primitives::GeomWithData;
use rstar::RTree;

fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(v);
    }
    (best, out.expect("one repetition"))
}

fn main() {
    let mut sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    if sizes.is_empty() {
        sizes = vec![1000, 10000, 30000];
    }
    let k = NEIGHBOURS;
    println!("k = {k}; best of 5 runs, one thread");
    println!(
        "| sensors | grid build ms | grid kNN ms | rstar build ms | rstar kNN ms | same lists |"
    );
    println!("|---|---|---|---|---|---|");
    for n in sizes {
        let world = generate_city(&CityParams::new(n, 1));
        let pts: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
        let (gb, grid) = best_of(5, || PointGrid::new(&pts));
        let (gq, lists_g) = best_of(5, || {
            (0..pts.len()).map(|i| grid.nearest(&pts, pts[i], k, Some(i))).collect::<Vec<_>>()
        });
        let (rb, tree) = best_of(5, || {
            RTree::bulk_load(
                pts.iter()
                    .enumerate()
                    .map(|(i, p)| GeomWithData::new([p.x, p.y], i as u32))
                    .collect(),
            )
        });
        let (rq, lists_r) = best_of(5, || {
            (0..pts.len())
                .map(|i| {
                    let p = [pts[i].x, pts[i].y];
                    // One more than k (the point itself), then the grid's tie rule.
                    let mut near: Vec<(f64, u32)> = tree
                        .nearest_neighbor_iter(&p)
                        .filter(|g| g.data as usize != i)
                        .take(k + 4)
                        .map(|g| (pts[g.data as usize].dist(pts[i]), g.data))
                        .collect();
                    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    near.truncate(k);
                    near.into_iter().map(|(_, q)| q).collect::<Vec<u32>>()
                })
                .collect::<Vec<_>>()
        });
        println!(
            "| {n} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
            gb * 1e3,
            gq * 1e3,
            rb * 1e3,
            rq * 1e3,
            if lists_g == lists_r { "yes" } else { "no" }
        );
    }
}
