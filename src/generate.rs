//! Synthetic city worlds (`FLEET.md`) for tests and benchmarks of the fleet
//! planner: [`generate_city`] turns a sensor count and a seed
//! ([`CityParams`]) into a valid [`World`], the same world for the same
//! parameters.
//!
//! This module owns the recipe of a city: a concave area sized so that the
//! sensor density matches the example `city-400.geojson` (about 400 sensors
//! per 5.3e-4 square degrees of bounding box), no-fly zones of many shapes
//! at the example's density (about 92 per 400 sensors), clustered sensors
//! with What3Words-like names, batteries and readings in the example's
//! proportions, and depots spread so that every sensor is within
//! [`DEPOT_COVER`] of one. It does no I/O (the CLI writes the world with
//! `source::world_to_geojson`), plans nothing, and draws its randomness
//! only from a `ChaCha8Rng` seeded with the seed (no clocks, no hash-map
//! order). Results are identical on one platform; `sin`/`cos` come from
//! the platform's maths library, so another platform may round a vertex
//! differently.
//!
//! # What a generated world promises
//!
//! - Zones lie strictly inside the area, at least 0.0005 from its boundary,
//!   and never overlap: zones of different buildings are at least 0.00045
//!   apart. Only the blocks of one terrace are closer, with gaps some
//!   narrower than a move and some a little wider.
//! - Every sensor outside the zones is at a free position (strictly inside
//!   the area, in no zone, in no hole); about 1 % lie inside a zone, at most
//!   [`WALL_DEPTH`] from a long straight wall with open space outside it.
//!   No sensor or depot is in a hole.
//! - Every sensor is within [`DEPOT_COVER`] (0.012) of some depot, well
//!   inside the half-sortie reach of 0.02285.
//! - **No pockets**: every sensor can be read by some legal sortie. The
//!   argument, which the tests check with a real breadth-first search over
//!   drone moves on small worlds:
//!   1. The area and the zones are rasterised on cells of 0.0001; a cell is
//!      *free* when its centre is at least 0.00015 from every zone and from
//!      the area's boundary, so the free cells form corridors at least a
//!      move (0.0003) wide around every obstacle.
//!   2. Depots sit on free cells with at least 0.0004 of clearance in the
//!      largest 8-connected set of free cells (diagonal steps may not cut a
//!      corner), so the first move from a depot can go any way.
//!   3. A multi-source path search over that set, from the depots, with
//!      steps costing 1 along an axis and 1.5 on a diagonal (never less than
//!      the length), keeps the cells within 0.0118 of path. A sensor is kept
//!      only when such a cell lies within 0.00015 of it, so a drone that
//!      reaches the cell's neighbourhood reads it, and the sensor is within
//!      0.0118 + 0.00015 + 0.00005 < 0.012 of a depot in a straight line.
//!      A path of 0.0118 takes about 40 moves, far under the 75 a
//!      returning sortie has out and back.
//!   4. A sensor inside a zone sits at most 0.0001 behind the middle of a
//!      straight wall at least 0.0006 long, with the space outside the wall
//!      free for 0.0003 out and 0.00025 along it either way and a reached
//!      cell just beyond, so a drone can come within read range from
//!      outside.
//!   5. Space sealed off by zones (a cloister's court, a gap between
//!      terrace blocks narrower than a move) is never reached by the
//!      search, so no sensor or depot is put there; a zone that seals space
//!      is therefore harmless and is kept. Buildings are kept 0.00045 apart
//!      and 0.0005 from the boundary, and a courtyard's opening is at least
//!      0.0006 wide, so the only narrow passages are the terraces' gaps,
//!      and the space behind a terrace is always reachable around its ends.

mod shapes;
mod space;
#[cfg(test)]
mod tests;

use std::collections::HashSet;
use std::f64::consts::PI;

use rand::distributions::{Distribution, WeightedIndex};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::{ring_area2, Area, Point, Polygon, Rect};
use crate::world::{Depot, NoFlyZone, Reading, Rules, Sensor, World, WorldParts};
use shapes::{Kind, Rings, Shape};
use space::{bbox_of, in_ring, ring_edges, rings_closer_than, segment_gap, Buckets, Raster};

/// What city to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct CityParams {
    /// How many sensors (any number; the area never shrinks below the size
    /// for 40 sensors, so small worlds still have room for zones).
    pub sensors: usize,
    /// The random seed: the same parameters give the same world.
    pub seed: u64,
    /// How many depots; `None` for one per 100 sensors (rounded, at least
    /// 1). `Some(0)` is taken as 1. With few depots for many sensors the
    /// sensors crowd into the reach of the depots there are.
    pub depots: Option<usize>,
    /// The middle of the city (default: Edinburgh, as the example city).
    pub centre: Point,
}

impl CityParams {
    /// `sensors` sensors from `seed`, the default depots and centre.
    pub fn new(sensors: usize, seed: u64) -> CityParams {
        CityParams { sensors, seed, depots: None, centre: Point::new(-3.2146, 55.9442) }
    }
}

/// Every sensor of a generated world is within this distance (degrees) of
/// some depot.
pub const DEPOT_COVER: f64 = 0.012;

/// The sensors placed inside a zone are at most this far from its wall.
pub const WALL_DEPTH: f64 = 0.00015;

/// Area of the area polygon per sensor: the example city has 3.64e-4
/// square degrees (5.3e-4 of bounding box) for 400 sensors.
const AREA_PER_SENSOR: f64 = 3.64e-4 / 400.0;
/// The area is never smaller than for this many sensors.
const MIN_AREA_SENSORS: usize = 40;
/// No-fly zones (features) per sensor of area: 92 per 400 in the example.
const ZONES_PER_SENSOR: f64 = 92.0 / 400.0;

/// Zones of different buildings are at least this far apart.
const ZONE_GAP: f64 = 0.00045;
/// Zones are at least this far from the area's boundary.
const AREA_GAP: f64 = 0.0005;

/// Side of a raster cell.
const CELL: f64 = 0.0001;
/// A cell is free when its centre has this much clearance.
const FREE_CLEARANCE: f64 = 0.00015;
/// Depots sit on cells with this much clearance.
const DEPOT_CLEARANCE: f64 = 0.0004;
/// Clearances are computed up to this value.
const CLEARANCE_CAP: f64 = 0.0005;
/// A sensor needs a reached cell centre this close.
const SENSOR_NEAR: f64 = 0.00015;
/// Depots are moved off their cell centre by at most this much per axis.
const DEPOT_JITTER: f64 = 0.00003;
/// Reached cells are at most this far from a depot along a path, in
/// tenths of a cell (0.0118 degrees): see the module doc.
const PATH_LIMIT: u32 = 1180;

/// Shares of the sensors.
const CLUSTERED: f64 = 0.55;
const IN_WALL: f64 = 0.01;
const LOW_BATTERY: f64 = 0.07;
const NO_READING: f64 = 0.05;

/// The words of the sensors' three-word names.
const WORDS: [&str; 256] = [
    "acorn", "adobe", "agate", "alder", "almond", "amber", "anchor", "anvil", "apple", "apricot",
    "arbor", "arch", "aspen", "atlas", "attic", "autumn", "avocado", "badge", "bagel", "bamboo",
    "banjo", "barley", "barn", "basil", "basket", "beacon", "beaver", "bell", "berry", "birch",
    "biscuit", "bison", "blossom", "bonnet", "border", "boulder", "bramble", "brass", "breeze",
    "brick", "bridge", "brook", "bucket", "buckle", "bundle", "butter", "button", "cabin",
    "cactus", "camel", "candle", "canoe", "canyon", "carbon", "carrot", "castle", "cedar",
    "cellar", "chalk", "cherry", "chess", "chimney", "cider", "cinder", "circle", "citrus",
    "clover", "cobalt", "cocoa", "comet", "copper", "coral", "cotton", "cradle", "crane", "crayon",
    "creek", "cricket", "crystal", "cuckoo", "curtain", "daisy", "dawn", "delta", "denim",
    "desert", "dolphin", "donkey", "dove", "dragon", "drum", "dune", "eagle", "echo", "ember",
    "emerald", "engine", "falcon", "feather", "fern", "ferry", "fiddle", "field", "fig", "finch",
    "flint", "forest", "fossil", "fountain", "fox", "frost", "garden", "garnet", "ginger",
    "glacier", "globe", "goose", "granite", "grape", "gravel", "harbor", "harvest", "hazel",
    "heather", "hedge", "heron", "hickory", "hill", "honey", "horizon", "island", "ivory", "ivy",
    "jacket", "jade", "jasmine", "jelly", "jewel", "juniper", "kayak", "kettle", "kitten",
    "ladder", "lagoon", "lake", "lantern", "lark", "laurel", "lemon", "lentil", "lily", "linen",
    "lizard", "lobster", "locket", "lotus", "magnet", "maple", "marble", "meadow", "melon", "mill",
    "minnow", "mint", "mirror", "mitten", "moss", "mountain", "mulberry", "mustard", "nectar",
    "needle", "nest", "nickel", "noodle", "nutmeg", "oak", "oasis", "ocean", "olive", "onion",
    "orchard", "otter", "owl", "oyster", "paddle", "palace", "panda", "paper", "parrot", "peach",
    "pearl", "pebble", "pepper", "pigeon", "pillow", "pine", "plum", "pond", "poppy", "potato",
    "prairie", "puffin", "pumpkin", "quail", "quartz", "quill", "rabbit", "radish", "raven",
    "reef", "ribbon", "river", "robin", "rocket", "rose", "saddle", "saffron", "salmon",
    "sapphire", "scarf", "shell", "shore", "silver", "slate", "sparrow", "spindle", "spruce",
    "squirrel", "star", "stone", "straw", "stream", "sugar", "summit", "swan", "thistle",
    "thunder", "tiger", "timber", "toffee", "topaz", "tulip", "tundra", "turnip", "valley",
    "velvet", "violet", "walnut", "willow", "window", "winter", "wren", "yarrow", "zebra",
    "zephyr",
];

/// Rounds to 8 decimals (about a millimetre), as the example city's
/// coordinates: the double nearest to the decimal, which is what a world
/// file stores and reads back.
fn round8(v: f64) -> f64 {
    (v * 1e8).round() / 1e8
}

fn rounded(p: Point) -> Point {
    Point::new(round8(p.x), round8(p.y))
}

/// A key for "this exact position is taken".
fn key(p: Point) -> (i64, i64) {
    ((p.x * 1e8).round() as i64, (p.y * 1e8).round() as i64)
}

/// A zone as placed: its kind (for names and the in-wall sensors), its
/// rings and the exact polygon built from them.
struct Placed {
    kind: Kind,
    name: String,
    rings: Rings,
    polygon: Polygon,
}

/// Generates a city world: deterministic in `p`. See the module doc for
/// what the world promises.
///
/// # Examples
///
/// ```
/// use aqmaps::generate::{generate_city, CityParams};
/// let world = generate_city(&CityParams::new(50, 7));
/// assert_eq!(world.sensors().len(), 50);
/// assert_eq!(world.name(), Some("city-50-s7"));
/// ```
pub fn generate_city(p: &CityParams) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let scale_n = p.sensors.max(MIN_AREA_SENSORS) as f64;
    let (ring, area) = make_area(&mut rng, p.centre, scale_n);
    let target_zones = (ZONES_PER_SENSOR * scale_n).round() as usize;
    let zones = place_zones(&mut rng, &ring, &area, target_zones);

    let polygons: Vec<&Polygon> = zones.iter().map(|z| &z.polygon).collect();
    let raster = Raster::new(&ring, &polygons, CELL, CLEARANCE_CAP);
    let free: Vec<bool> = raster.clear.iter().map(|&c| f64::from(c) >= FREE_CLEARANCE).collect();
    let main = raster.largest_component(&free);

    let k = p.depots.unwrap_or(((p.sensors as f64) / 100.0).round() as usize).max(1);
    let depot_cells = place_depots(&mut rng, &raster, &main, k);
    let path = raster.geodesic(&main, &depot_cells, PATH_LIMIT);

    let mut site = Sites::new(&raster, &path, &area, &zones, bbox_of(&ring));
    let mut depots = Vec::with_capacity(k);
    let width = k.to_string().len().max(2);
    for (i, &c) in depot_cells.iter().enumerate() {
        let position = site.depot_position(&mut rng, c);
        depots.push(Depot { name: format!("depot-{:0width$}", i + 1), position });
    }
    site.index_depots(&depots);
    let positions = site.sensor_positions(&mut rng, p.sensors);
    let sensors = describe_sensors(&mut rng, positions);

    World::build(WorldParts {
        sensors,
        zones: zones.into_iter().map(|z| NoFlyZone { name: z.name, polygon: z.polygon }).collect(),
        area: Area::polygon(area),
        rules: Rules::campus(),
        depots,
        name: Some(format!("city-{}-s{}", p.sensors, p.seed)),
        date: None,
    })
    .expect("a generated world is valid by construction")
}

/// The area: a blob (see `shapes::area_outline`) stretched 1.1 to 1.45
/// times wider than high, scaled to the density of the example city and
/// rounded to 8 decimals.
fn make_area(rng: &mut ChaCha8Rng, centre: Point, scale_n: f64) -> (Vec<Point>, Polygon) {
    let target = AREA_PER_SENSOR * scale_n;
    let vertices = (30.0 + 1.4 * scale_n.sqrt()) as usize;
    loop {
        let aspect: f64 = rng.gen_range(1.1..1.45);
        let unit: Vec<Point> = shapes::area_outline(rng, vertices)
            .into_iter()
            .map(|q| Point::new(q.x * aspect.sqrt(), q.y / aspect.sqrt()))
            .collect();
        let s = (target / (ring_area2(&unit) / 2.0)).sqrt();
        let mut ring: Vec<Point> = unit
            .iter()
            .map(|q| rounded(Point::new(centre.x + s * q.x, centre.y + s * q.y)))
            .collect();
        ring.dedup();
        if let Ok(poly) = Polygon::new(&ring) {
            return (ring, poly);
        }
    }
}

/// Places zones until about `target` features (a terrace counts one per
/// block, a MultiPolygon once) or the area is full: first the rare large
/// and special kinds by quota, then buildings, L-blocks, wedges and towers.
fn place_zones(rng: &mut ChaCha8Rng, ring: &[Point], area: &Polygon, target: usize) -> Vec<Placed> {
    let bbox = bbox_of(ring);
    let mut edges = Buckets::new(bbox, 0.002);
    for (k, (a, b)) in ring_edges(ring).enumerate() {
        edges.insert(k as u32, bbox_of(&[a, b]));
    }
    let mut placer = Placer {
        ring,
        area,
        bbox,
        edges,
        buckets: Buckets::new(bbox, 0.002),
        zones: Vec::new(),
        features: 0,
        counters: Vec::new(),
        scratch: Vec::new(),
    };
    let quota = |per: f64, min: usize| ((target as f64 / per).round() as usize).max(min);
    let specials = [
        (Kind::Stadium, quota(100.0, 0)),
        (Kind::Park, quota(100.0, 0)),
        (Kind::Cloister, quota(45.0, 1)),
        (Kind::Campus, quota(60.0, 1)),
        (Kind::Terrace, quota(25.0, 1)),
        (Kind::Courtyard, quota(15.0, 0)),
        (Kind::Wall, quota(30.0, 0)),
    ];
    for (kind, count) in specials {
        for _ in 0..count {
            let shape = shapes::zone(rng, kind);
            placer.place(rng, &shape);
        }
    }
    let common = [Kind::Building, Kind::LBlock, Kind::Wedge, Kind::Tower];
    let weights = WeightedIndex::new([70, 13, 8, 9]).expect("positive weights");
    let mut failures = 0;
    while placer.features < target && failures < 300 {
        let kind = common[weights.sample(rng)];
        let shape = shapes::zone(rng, kind);
        if placer.place(rng, &shape) {
            failures = 0;
        } else {
            failures += 1;
        }
    }
    placer.zones
}

/// The state of zone placement: the area, its edges and the zones so far,
/// both indexed by box.
struct Placer<'a> {
    ring: &'a [Point],
    area: &'a Polygon,
    bbox: Rect,
    edges: Buckets,
    buckets: Buckets,
    zones: Vec<Placed>,
    features: usize,
    counters: Vec<(Kind, usize)>,
    scratch: Vec<u32>,
}

impl Placer<'_> {
    /// Tries up to 40 random positions and angles for `shape`; keeps the
    /// first that fits.
    fn place(&mut self, rng: &mut ChaCha8Rng, shape: &Shape) -> bool {
        let all: Vec<Point> = shape.polygons.iter().flat_map(|p| p[0].iter().copied()).collect();
        let b = bbox_of(&all);
        let (cx, cy) = ((b.min_x + b.max_x) / 2.0, (b.min_y + b.max_y) / 2.0);
        for _ in 0..40 {
            let at = Point::new(
                rng.gen_range(self.bbox.min_x..self.bbox.max_x),
                rng.gen_range(self.bbox.min_y..self.bbox.max_y),
            );
            let angle: f64 = if shape.rotate { rng.gen_range(0.0..PI) } else { 0.0 };
            if !self.area.contains_strictly(at) {
                continue;
            }
            let (sin, cos) = angle.sin_cos();
            let turn = |q: Point| {
                let (x, y) = (q.x - cx, q.y - cy);
                if angle == 0.0 {
                    rounded(Point::new(at.x + x, at.y + y))
                } else {
                    rounded(Point::new(at.x + x * cos - y * sin, at.y + x * sin + y * cos))
                }
            };
            let moved: Vec<Rings> = shape
                .polygons
                .iter()
                .map(|rings| rings.iter().map(|r| r.iter().map(|&q| turn(q)).collect()).collect())
                .collect();
            let built: Option<Vec<Polygon>> =
                moved.iter().map(|r| Polygon::with_holes(&r[0], &r[1..]).ok()).collect();
            let Some(built) = built else { continue };
            if !moved.iter().all(|r| self.fits(&r[0])) {
                continue;
            }
            self.keep(shape.kind, moved, built);
            return true;
        }
        false
    }

    /// Does an outer ring lie inside the area, `AREA_GAP` from its
    /// boundary, and `ZONE_GAP` from every zone placed so far?
    fn fits(&mut self, outer: &[Point]) -> bool {
        if !outer.iter().all(|&q| self.area.contains_strictly(q)) {
            return false;
        }
        let b = bbox_of(outer);
        self.edges.query(b.expanded(AREA_GAP), &mut self.scratch);
        for &k in &self.scratch {
            let (a, c) = (self.ring[k as usize], self.ring[(k as usize + 1) % self.ring.len()]);
            if ring_edges(outer).any(|(p, q)| segment_gap(p, q, a, c) < AREA_GAP) {
                return false;
            }
        }
        self.buckets.query(b.expanded(ZONE_GAP), &mut self.scratch);
        !self
            .scratch
            .iter()
            .any(|&z| rings_closer_than(outer, &self.zones[z as usize].rings[0], ZONE_GAP))
    }

    /// Adds the polygons of one placed shape with their names.
    fn keep(&mut self, kind: Kind, moved: Vec<Rings>, built: Vec<Polygon>) {
        let n = match self.counters.iter_mut().find(|c| c.0 == kind) {
            Some(c) => {
                c.1 += 1;
                c.1
            }
            None => {
                self.counters.push((kind, 1));
                1
            }
        };
        self.features += if kind == Kind::Campus { 1 } else { moved.len() };
        for (j, (rings, polygon)) in moved.into_iter().zip(built).enumerate() {
            let name = match kind {
                Kind::Terrace => format!("Terrace {n}/{}", j + 1),
                // Read back from a MultiPolygon feature, part j of "Campus n"
                // is called "Campus n [j]".
                Kind::Campus => format!("Campus {n} [{j}]"),
                _ => format!("{} {n}", kind.label()),
            };
            self.buckets.insert(self.zones.len() as u32, bbox_of(&rings[0]));
            self.zones.push(Placed { kind, name, rings, polygon });
        }
    }
}

/// Chooses `k` depot cells spread over the largest free region: on cells
/// with `DEPOT_CLEARANCE` (or the roomiest cells there are), by
/// farthest-point seeding and a few Lloyd (k-means) rounds over a sample of
/// those cells, each centre snapped to the sampled cell of its cluster
/// nearest its mean. Very many depots (over 1,500) are drawn at random
/// instead. Cells repeat only when `k` exceeds the candidate cells.
fn place_depots(rng: &mut ChaCha8Rng, raster: &Raster, main: &[bool], k: usize) -> Vec<usize> {
    let mut cands: Vec<usize> = (0..main.len())
        .filter(|&c| main[c] && f64::from(raster.clear[c]) >= DEPOT_CLEARANCE)
        .collect();
    if cands.is_empty() {
        let best =
            (0..main.len()).filter(|&c| main[c]).map(|c| raster.clear[c]).fold(0.0f32, f32::max);
        cands = (0..main.len()).filter(|&c| main[c] && raster.clear[c] >= best).collect();
    }
    assert!(!cands.is_empty(), "the generated area has no free space");
    if k >= cands.len() {
        return (0..k).map(|i| cands[i % cands.len()]).collect();
    }
    if k > 1500 {
        cands.shuffle(rng);
        cands.truncate(k);
        return cands;
    }
    let m = cands.len().min((32 * k).max(4096));
    let samples: Vec<usize> = (0..m).map(|_| cands[rng.gen_range(0..cands.len())]).collect();
    let pts: Vec<Point> = samples.iter().map(|&c| raster.centre(c)).collect();
    // Farthest-point seeding.
    let mut centres = vec![rng.gen_range(0..m)];
    let mut nearest: Vec<f64> = pts.iter().map(|q| q.dist2(pts[centres[0]])).collect();
    while centres.len() < k {
        let far = (0..m).fold(0, |best, i| if nearest[i] > nearest[best] { i } else { best });
        centres.push(far);
        for i in 0..m {
            nearest[i] = nearest[i].min(pts[i].dist2(pts[far]));
        }
    }
    // Lloyd rounds with medoid snapping.
    let mut owner = vec![0usize; m];
    for _ in 0..6 {
        for i in 0..m {
            owner[i] = (0..k)
                .min_by(|&a, &b| {
                    pts[i].dist2(pts[centres[a]]).total_cmp(&pts[i].dist2(pts[centres[b]]))
                })
                .expect("k >= 1");
        }
        let mut sums = vec![(0.0, 0.0, 0usize); k];
        for i in 0..m {
            let s = &mut sums[owner[i]];
            s.0 += pts[i].x;
            s.1 += pts[i].y;
            s.2 += 1;
        }
        let mut best = vec![(f64::INFINITY, usize::MAX); k];
        for i in 0..m {
            let (sx, sy, count) = sums[owner[i]];
            let mean = Point::new(sx / count as f64, sy / count as f64);
            let d = pts[i].dist2(mean);
            if d < best[owner[i]].0 {
                best[owner[i]] = (d, i);
            }
        }
        for (c, &(_, i)) in centres.iter_mut().zip(&best) {
            if i != usize::MAX {
                *c = i;
            }
        }
    }
    centres.into_iter().map(|i| samples[i]).collect()
}

/// Where sensors and depots may go: the raster with the path costs from the
/// depots, the exact area and zones, and the positions already taken.
struct Sites<'a> {
    raster: &'a Raster,
    path: &'a [u32],
    area: &'a Polygon,
    zones: &'a [Placed],
    buckets: Buckets,
    depots: Buckets,
    depot_points: Vec<Point>,
    /// Cells within the path limit: where the background sensors and the
    /// cluster centres are drawn.
    reached: Vec<usize>,
    /// The zones that may hold a sensor in a wall (not terrace blocks).
    walled: Vec<usize>,
    taken: HashSet<(i64, i64)>,
    scratch: Vec<u32>,
}

impl<'a> Sites<'a> {
    fn new(
        raster: &'a Raster,
        path: &'a [u32],
        area: &'a Polygon,
        zones: &'a [Placed],
        bbox: Rect,
    ) -> Sites<'a> {
        let mut buckets = Buckets::new(bbox, 0.002);
        for (k, z) in zones.iter().enumerate() {
            buckets.insert(k as u32, bbox_of(&z.rings[0]));
        }
        Sites {
            raster,
            path,
            area,
            zones,
            buckets,
            depots: Buckets::new(bbox, DEPOT_COVER),
            depot_points: Vec::new(),
            reached: (0..path.len()).filter(|&c| path[c] <= PATH_LIMIT).collect(),
            walled: (0..zones.len()).filter(|&z| zones[z].kind != Kind::Terrace).collect(),
            taken: HashSet::new(),
            scratch: Vec::new(),
        }
    }

    /// Is `q` strictly inside the area, in no zone (boundary included) and
    /// in no zone's hole?
    fn free(&mut self, q: Point) -> bool {
        if !self.area.contains_strictly(q) {
            return false;
        }
        let b = Rect { min_x: q.x, min_y: q.y, max_x: q.x, max_y: q.y };
        self.buckets.query(b, &mut self.scratch);
        !self.scratch.iter().any(|&z| {
            let z = &self.zones[z as usize];
            z.polygon.contains_closed(q) || z.rings[1..].iter().any(|h| in_ring(q, h))
        })
    }

    /// A depot position in cell `c`: its centre moved by a little jitter,
    /// rounded, free and not taken.
    fn depot_position(&mut self, rng: &mut ChaCha8Rng, c: usize) -> Point {
        let centre = self.raster.centre(c);
        loop {
            let q = rounded(Point::new(
                centre.x + rng.gen_range(-DEPOT_JITTER..DEPOT_JITTER),
                centre.y + rng.gen_range(-DEPOT_JITTER..DEPOT_JITTER),
            ));
            if self.free(q) && self.taken.insert(key(q)) {
                return q;
            }
        }
    }

    fn index_depots(&mut self, depots: &[Depot]) {
        for (k, d) in depots.iter().enumerate() {
            let q = d.position;
            self.depots.insert(k as u32, Rect { min_x: q.x, min_y: q.y, max_x: q.x, max_y: q.y });
            self.depot_points.push(q);
        }
    }

    /// Is some depot within `DEPOT_COVER` of `q` (with a hair to spare)?
    fn covered(&mut self, q: Point) -> bool {
        let b = Rect { min_x: q.x, min_y: q.y, max_x: q.x, max_y: q.y }.expanded(DEPOT_COVER);
        self.depots.query(b, &mut self.scratch);
        let limit = DEPOT_COVER * (1.0 - 1e-9);
        self.scratch.iter().any(|&k| self.depot_points[k as usize].dist(q) < limit)
    }

    /// Is there a reached cell whose centre lies within `near` of `q`, with
    /// `slack` (tenths of a cell) of path to spare?
    fn reachable(&self, q: Point, near: f64, slack: u32) -> bool {
        let limit = PATH_LIMIT.saturating_sub(slack);
        self.raster.cells_near(q, near).into_iter().any(|c| self.path[c] <= limit)
    }

    /// Keeps `q`, rounded, as an ordinary sensor position if it is free,
    /// near a reached cell, covered by a depot and not taken.
    fn try_sensor(&mut self, q: Point) -> Option<Point> {
        let q = rounded(q);
        let ok = self.reachable(q, SENSOR_NEAR, 0)
            && self.free(q)
            && self.covered(q)
            && self.taken.insert(key(q));
        ok.then_some(q)
    }

    /// A uniform position over the reached cells.
    fn background(&mut self, rng: &mut ChaCha8Rng) -> Point {
        loop {
            let c = self.reached[rng.gen_range(0..self.reached.len())];
            let centre = self.raster.centre(c);
            let h = self.raster.cell / 2.0;
            let q = Point::new(centre.x + rng.gen_range(-h..h), centre.y + rng.gen_range(-h..h));
            if let Some(q) = self.try_sensor(q) {
                return q;
            }
        }
    }

    /// A position inside a zone (not a terrace block), 0.00002 to 0.0001
    /// inside the middle fifth of a straight wall at least 0.0006 long, with
    /// free space outside the wall for 0.00025 along it either way and
    /// 0.0003 out, and a reached cell beyond; `None` after 200 tries.
    fn in_wall(&mut self, rng: &mut ChaCha8Rng) -> Option<Point> {
        if self.walled.is_empty() {
            return None;
        }
        for _ in 0..200 {
            let z = self.walled[rng.gen_range(0..self.walled.len())];
            let outer = &self.zones[z].rings[0];
            let long: Vec<(Point, Point)> =
                ring_edges(outer).filter(|(a, b)| a.dist(*b) >= 0.0006).collect();
            if long.is_empty() {
                continue;
            }
            let (a, b) = long[rng.gen_range(0..long.len())];
            let len = a.dist(b);
            let (ux, uy) = ((b.x - a.x) / len, (b.y - a.y) / len);
            // Counter-clockwise rings have their inside on the left.
            let side = if ring_area2(outer) > 0.0 { 1.0 } else { -1.0 };
            let (nx, ny) = (-uy * side, ux * side);
            let t = rng.gen_range(0.4..0.6) * len;
            let foot = Point::new(a.x + ux * t, a.y + uy * t);
            let depth = rng.gen_range(0.00002..0.0001);
            let q = rounded(Point::new(foot.x + nx * depth, foot.y + ny * depth));
            if !self.zones[z].polygon.contains_strictly(q) || self.taken.contains(&key(q)) {
                continue;
            }
            let open = [-0.00025, -0.000125, 0.0, 0.000125, 0.00025].iter().all(|&along| {
                [0.00002, 0.0001, 0.0002, 0.0003].iter().all(|&out| {
                    let o =
                        Point::new(foot.x + ux * along - nx * out, foot.y + uy * along - ny * out);
                    self.free(o)
                })
            });
            let beyond = Point::new(foot.x - nx * 0.0003, foot.y - ny * 0.0003);
            if open && self.reachable(beyond, SENSOR_NEAR, 60) && self.covered(q) {
                self.taken.insert(key(q));
                return Some(q);
            }
        }
        None
    }

    /// `n` sensor positions, in random order: about 55 % in Gaussian
    /// clusters (one per 45 sensors), 1 % in walls, the rest uniform.
    fn sensor_positions(&mut self, rng: &mut ChaCha8Rng, n: usize) -> Vec<Point> {
        let walls = (n as f64 * IN_WALL).round() as usize;
        let clustered = ((n as f64 * CLUSTERED).round() as usize).min(n - walls);
        let clusters: Vec<(Point, f64, f64)> = (0..((n as f64 / 45.0).round() as usize).max(1))
            .map(|_| {
                let c = self.raster.centre(self.reached[rng.gen_range(0..self.reached.len())]);
                let sigma = (rng.gen_range(0.0005f64.ln()..0.0015f64.ln())).exp();
                (c, sigma, rng.gen_range(0.3..1.0))
            })
            .collect();
        let weights = WeightedIndex::new(clusters.iter().map(|c| c.2)).expect("positive weights");
        let mut out = Vec::with_capacity(n);
        for _ in 0..walls {
            match self.in_wall(rng) {
                Some(q) => out.push(q),
                None => {
                    let q = self.background(rng);
                    out.push(q);
                }
            }
        }
        for _ in 0..clustered {
            let (c, sigma, _) = clusters[weights.sample(rng)];
            let kept = (0..30).find_map(|_| {
                let (gx, gy) = gaussian(rng);
                self.try_sensor(Point::new(c.x + sigma * gx, c.y + sigma * gy))
            });
            let q = kept.unwrap_or_else(|| self.background(rng));
            out.push(q);
        }
        while out.len() < n {
            let q = self.background(rng);
            out.push(q);
        }
        out.shuffle(rng);
        out
    }
}

/// Two independent standard normal numbers (Box–Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let u: f64 = 1.0 - rng.gen::<f64>();
    let v: f64 = rng.gen();
    let r = (-2.0 * u.ln()).sqrt();
    (r * (2.0 * PI * v).cos(), r * (2.0 * PI * v).sin())
}

/// Names, batteries and readings for sensors at `positions`: unique
/// three-word names; 7 % of batteries below 10 (six decimals); 5 % of
/// readings `"null"` or `"NaN"`, the rest `0 <= x < 256` with two decimals.
fn describe_sensors(rng: &mut ChaCha8Rng, positions: Vec<Point>) -> Vec<Sensor> {
    let n = positions.len();
    let pick = |rng: &mut ChaCha8Rng, share: f64| {
        let mut flags = vec![false; n];
        let count = (n as f64 * share).round() as usize;
        flags[..count].iter_mut().for_each(|f| *f = true);
        flags.shuffle(rng);
        flags
    };
    let low = pick(rng, LOW_BATTERY);
    let missing = pick(rng, NO_READING);
    let mut names = HashSet::with_capacity(n);
    positions
        .into_iter()
        .enumerate()
        .map(|(i, position)| {
            let location = loop {
                let w: [&str; 3] = std::array::from_fn(|_| WORDS[rng.gen_range(0..WORDS.len())]);
                let name = w.join(".");
                if names.insert(name.clone()) {
                    break name;
                }
            };
            let micro: u32 = if low[i] {
                rng.gen_range(0..10_000_000)
            } else {
                rng.gen_range(10_000_000..=100_000_000)
            };
            let reading = if missing[i] {
                Reading::Missing(if rng.gen_bool(0.5) { "null" } else { "NaN" }.to_string())
            } else {
                Reading::Value(f64::from(rng.gen_range(0u32..25_600)) / 100.0)
            };
            Sensor { location, position, battery: f64::from(micro) / 1e6, reading }
        })
        .collect()
}
