//! The safety net: a breadth-first search over discrete moves, used when
//! the beam search cannot finish (odd worlds: courtyards, walls of
//! buildings, sensors that cannot be reached).
//!
//! [`reachable`] finds which sensors can be read at all from the start;
//! [`greedy`] flies to the nearest unread sensor (fewest moves, by BFS),
//! over and over, and then home, keeping enough moves in hand to return;
//! [`detour`] finds the shortest way from any of a flight's positions to a
//! sensor's read range (the fleet splices it in there and back), and
//! [`out_and_back`] flies a one-sensor order that way (the order search
//! weighs it against its beams).
//! Positions are merged per small cell, so the search is bounded by the
//! area's size, not by the number of paths, and a position too far from
//! every target to reach one in the moves left is dropped. Merging can miss a read
//! position in a sliver narrower than a cell (a sensor just outside the
//! area, or hugging a wall) or a narrow corridor, so a goal the merged
//! search does not find is tried with exact short tails of moves from the
//! positions it did reach (see `tail`), then again with a finer cell.
//! Sensors whose whole reading disk is provably out of bounds skip that.

use std::collections::{HashSet, VecDeque};

use super::beam::Step;
use crate::geometry::Heading;
use crate::geometry::{point_segment_dist, Point};
use crate::world::World;

/// Side of the merge cell for the BFS, in degrees.
const CELL: f64 = 4e-5;

/// The finer cell of the second try, for goals the first one misses
/// (narrow corridors, courtyards).
const FINE: f64 = 1e-5;

/// Moves in an exact tail (see `tail`).
const TAIL: usize = 2;

fn key(p: Point, cell: f64) -> (i64, i64) {
    ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64)
}

/// Depth-first search over every sequence of at most `left` moves from
/// `p`, with exact positions, for one that ends where `goal` holds; moves
/// that end too far from every target to get within `radius` of one in
/// the moves left are pruned. Pushes the headings onto `path`.
fn tail(
    world: &World,
    p: Point,
    left: usize,
    targets: &[Point],
    radius: f64,
    goal: &impl Fn(Point) -> bool,
    path: &mut Vec<Heading>,
) -> Option<Point> {
    let rules = world.rules();
    let reach = radius + (left - 1) as f64 * rules.move_length();
    for h in Heading::ALL {
        let q = rules.apply(h, p);
        if !targets.iter().any(|t| q.dist(*t) < reach) || !world.move_is_legal(p, q) {
            continue;
        }
        path.push(h);
        if goal(q) {
            return Some(q);
        }
        if left > 1 {
            if let Some(end) = tail(world, q, left - 1, targets, radius, goal, path) {
                return Some(end);
            }
        }
        path.pop();
    }
    None
}

/// BFS from `from` until `goal` holds for a position reached after at least
/// one move; returns the headings and the goal position. `goal` must only
/// hold within `radius` of one of `targets`. Positions are merged per
/// [`CELL`], then, if that fails, per `FINE` cell.
fn bfs(
    world: &World,
    from: Point,
    max_depth: usize,
    targets: &[Point],
    radius: f64,
    goal: impl Fn(Point) -> bool,
) -> Option<(Vec<Heading>, Point)> {
    bfs_from(world, &[from], max_depth, targets, radius, goal).map(|(_, path, end)| (path, end))
}

/// [`bfs`] from several starts at once: the way found starts at
/// `starts[k]`, returned first. Starts in one merge cell count as the
/// first of them.
fn bfs_from(
    world: &World,
    starts: &[Point],
    max_depth: usize,
    targets: &[Point],
    radius: f64,
    goal: impl Fn(Point) -> bool,
) -> Option<(usize, Vec<Heading>, Point)> {
    let scale = world.rules().scale();
    let first = |cell: f64| {
        bfs_cell(world, starts, max_depth, targets, radius, &goal, cell * scale, false)
            .into_iter()
            .next()
    };
    first(CELL).or_else(|| first(FINE))
}

/// A position the search reached: where, from which node (`u32::MAX` for
/// a start, whose index in the starts `start` then holds), by which
/// heading, after how many moves.
struct Node {
    at: Point,
    from: u32,
    start: u32,
    heading: u8,
    depth: u32,
}

/// [`bfs_from`] with one merge cell: the first goal position found, or
/// with `all` every goal position reached in as few moves as the first
/// (each once, by the first way found to it), in the order found. If the
/// merged search finds no goal, exact tails of up to [`TAIL`] moves from
/// every position reached near a target are tried, nearest to a start
/// first, and the first that ends at a goal is the answer.
#[allow(clippy::too_many_arguments)]
fn bfs_cell(
    world: &World,
    starts: &[Point],
    max_depth: usize,
    targets: &[Point],
    radius: f64,
    goal: &impl Fn(Point) -> bool,
    cell: f64,
    all: bool,
) -> Vec<(usize, Vec<Heading>, Point)> {
    let mut nodes: Vec<Node> = Vec::new();
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    let mut queue = VecDeque::new();
    for (k, &p) in starts.iter().enumerate() {
        if seen.insert(key(p, cell)) {
            nodes.push(Node { at: p, from: u32::MAX, start: k as u32, heading: 0, depth: 0 });
            queue.push_back((nodes.len() - 1, 0usize));
        }
    }
    // The start and the headings of the way to node `i`.
    let path_to = |nodes: &[Node], mut i: usize| {
        let mut path = Vec::new();
        while nodes[i].from != u32::MAX {
            path.push(Heading::ALL[usize::from(nodes[i].heading)]);
            i = nodes[i].from as usize;
        }
        path.reverse();
        (nodes[i].start as usize, path)
    };
    let mut found: Vec<(usize, Vec<Heading>, Point)> = Vec::new();
    while let Some((idx, depth)) = queue.pop_front() {
        // Every goal is one move beyond a node of the first goal's depth.
        if depth >= max_depth || found.first().is_some_and(|f| depth >= f.1.len()) {
            continue;
        }
        let p = nodes[idx].at;
        for h in Heading::ALL {
            let q = world.rules().apply(h, p);
            if !world.move_is_legal(p, q) {
                continue;
            }
            if goal(q) {
                if found.iter().any(|f| f.2 == q) {
                    continue;
                }
                let (start, mut path) = path_to(&nodes, idx);
                path.push(h);
                found.push((start, path, q));
                if !all {
                    return found;
                }
                continue;
            }
            // A position too far from every target to reach one in the
            // moves left is no way to the goal.
            let reach = radius + (max_depth - depth - 1) as f64 * world.rules().move_length();
            if !targets.iter().any(|t| q.dist(*t) < reach) {
                continue;
            }
            if seen.insert(key(q, cell)) {
                let node = Node {
                    at: q,
                    from: idx as u32,
                    start: 0,
                    heading: h.index() as u8,
                    depth: depth as u32 + 1,
                };
                nodes.push(node);
                queue.push_back((nodes.len() - 1, depth + 1));
            }
        }
    }
    if !found.is_empty() {
        return found;
    }
    let near = radius + TAIL as f64 * world.rules().move_length();
    for (i, node) in nodes.iter().enumerate() {
        let left = TAIL.min(max_depth.saturating_sub(node.depth as usize));
        if left == 0 || !targets.iter().any(|t| node.at.dist(*t) < near) {
            continue;
        }
        let mut end_path = Vec::new();
        if let Some(end) = tail(world, node.at, left, targets, radius, goal, &mut end_path) {
            let (start, mut path) = path_to(&nodes, i);
            path.extend(end_path);
            return vec![(start, path, end)];
        }
    }
    Vec::new()
}

/// The shortest way the search finds from one of `starts` (positions of a
/// flight) to a position within read range of sensor `sensor`, in at most
/// `max_depth` moves: the index of the start it leaves from and the
/// headings. Flown there and back again (each heading reversed, in reverse
/// order), it is a detour that reads the sensor on the way (see
/// `fleet::splice`).
pub fn detour(
    world: &World,
    starts: &[Point],
    sensor: usize,
    max_depth: usize,
) -> Option<(usize, Vec<Heading>)> {
    let rules = world.rules();
    let s = world.sensors().get(sensor)?.position;
    bfs_from(world, starts, max_depth, &[s], rules.read_range(), |q| rules.in_read_range(q, s))
        .map(|(k, path, _)| (k, path))
}

/// A flight that reads only `sensor`: out by a shortest way the search
/// finds from `start` to its read range in at most `max_out` moves, back
/// by the shortest way the search finds from any of the read positions
/// those ways reach within return range of `start`, or the first way out
/// reversed where the search finds none shorter. `None` when no way out
/// is found. With `fine`, a way out the search does not find is searched
/// again with the finer cell (16 times the positions: a caller deepening
/// `max_out` asks for it only at the last depth). Each heading is checked
/// from the exact position it leaves, so the steps are legal moves.
pub fn out_and_back(
    world: &World,
    start: Point,
    sensor: usize,
    max_out: usize,
    fine: bool,
) -> Option<Vec<Step>> {
    let rules = world.rules();
    let s = world.sensors().get(sensor)?.position;
    let reads = |q: Point| rules.in_read_range(q, s);
    let (r, scale) = (rules.read_range(), rules.scale());
    let mut outs = bfs_cell(world, &[start], max_out, &[s], r, &reads, CELL * scale, true);
    if outs.is_empty() && fine {
        outs = bfs_cell(world, &[start], max_out, &[s], r, &reads, FINE * scale, true);
    }
    let first = outs.first()?;
    let ends: Vec<Point> = outs.iter().map(|o| o.2).collect();
    let home = |q: Point| rules.in_return_range(q, start);
    let (out, back) =
        match bfs_from(world, &ends, first.1.len(), &[start], rules.return_range(), home) {
            Some((k, back, _)) if back.len() < first.1.len() => (outs[k].1.clone(), back),
            _ => (first.1.clone(), first.1.iter().rev().map(|h| h.opposite()).collect()),
        };
    let n = out.len();
    let mut steps: Vec<Step> =
        out.into_iter().enumerate().map(|(i, h)| (h, (i + 1 == n).then_some(sensor))).collect();
    steps.extend(back.into_iter().map(|h| (h, None)));
    Some(steps)
}

/// Which sensors can be read from `start` at all (a read position is
/// reachable by legal moves). Conservative in one direction only: a sensor
/// marked reachable really is. A flood merged per `CELL` first, then,
/// for the sensors it misses, one merged per `FINE` cell.
pub fn reachable(world: &World, start: Point) -> Vec<bool> {
    let mut found = vec![false; world.sensors().len()];
    // Sensors whose whole reading disk is outside the area or inside one
    // zone are not worth the finer flood (most unreachable sensors are).
    let area = world.area();
    let r = world.rules().read_range();
    let hopeless = |s: Point| {
        area.distance_outside(s) > r
            || world.zones().iter().any(|z| {
                z.polygon.contains_closed(s)
                    && z.polygon.edges().all(|(a, b)| point_segment_dist(s, a, b) > r)
            })
    };
    let hopeless: Vec<bool> = world.sensors().iter().map(|s| hopeless(s.position)).collect();
    let scale = world.rules().scale();
    for cell in [CELL * scale, FINE * scale] {
        let todo: Vec<usize> = (0..found.len()).filter(|&i| !found[i] && !hopeless[i]).collect();
        if todo.is_empty() {
            break;
        }
        for i in flood(world, start, cell, &todo) {
            found[i] = true;
        }
    }
    found
}

/// The sensors among `todo` that a flood from `start`, merged per `cell`,
/// reaches (with exact tails from the positions it reached for the rest).
fn flood(world: &World, start: Point, cell: f64, todo: &[usize]) -> Vec<usize> {
    let sensors = world.sensors();
    let rules = world.rules();
    let mut left: Vec<usize> = todo.to_vec();
    let mut found = Vec::new();
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    let mut nodes = vec![start];
    let mut next = 0;
    seen.insert(key(start, cell));
    while let Some(&p) = nodes.get(next) {
        if left.is_empty() {
            return found;
        }
        next += 1;
        for h in Heading::ALL {
            let q = rules.apply(h, p);
            if !world.move_is_legal(p, q) {
                continue;
            }
            left.retain(|&i| {
                let hit = rules.in_read_range(q, sensors[i].position);
                if hit {
                    found.push(i);
                }
                !hit
            });
            if seen.insert(key(q, cell)) {
                nodes.push(q);
            }
        }
    }
    // A read position in a sliver between cells: try exact tails.
    let near = rules.read_range() + TAIL as f64 * rules.move_length();
    for i in left {
        let s = sensors[i].position;
        let goal = |q: Point| rules.in_read_range(q, s);
        let hit = nodes.iter().filter(|p| p.dist(s) < near).any(|&p| {
            tail(world, p, TAIL, &[s], rules.read_range(), &goal, &mut Vec::new()).is_some()
        });
        if hit {
            found.push(i);
        }
    }
    found
}

/// Flies to the nearest unread sensor among `wanted`, again and again, then
/// home, never planning past the move limit. Returns the steps; sensors it
/// could not fit in are simply not read.
pub fn greedy(world: &World, start: Point, wanted: &[usize]) -> Option<Vec<Step>> {
    let sensors = world.sensors();
    let rules = world.rules();
    let max_moves = rules.max_moves();
    let mut todo: Vec<usize> = wanted.to_vec();
    let mut steps: Vec<Step> = Vec::new();
    let mut pos = start;
    // Moves kept in hand for the way home from anywhere (a generous
    // estimate; the final BFS decides).
    let home_reserve = |p: Point| (p.dist(start) / rules.move_length() * 1.6).ceil() as usize + 6;
    while !todo.is_empty() {
        let budget = max_moves.saturating_sub(steps.len());
        let targets: Vec<Point> = todo.iter().map(|&s| sensors[s].position).collect();
        let Some((path, end)) = bfs(world, pos, budget, &targets, rules.read_range(), |q| {
            todo.iter().any(|&s| rules.in_read_range(q, sensors[s].position))
        }) else {
            break;
        };
        if steps.len() + path.len() + home_reserve(end) > max_moves {
            break;
        }
        let Some(k) = todo.iter().position(|&s| rules.in_read_range(end, sensors[s].position))
        else {
            break;
        };
        let sensor = todo.remove(k);
        let n = path.len();
        for (i, h) in path.into_iter().enumerate() {
            steps.push((h, (i + 1 == n).then_some(sensor)));
        }
        pos = end;
    }
    let budget = max_moves.saturating_sub(steps.len());
    let (path, _) = bfs(world, pos, budget, &[start], rules.return_range(), |q| {
        rules.in_return_range(q, start)
    })?;
    steps.extend(path.into_iter().map(|h| (h, None)));
    Some(steps)
}
