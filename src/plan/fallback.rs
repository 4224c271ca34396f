//! The safety net: a breadth-first search over discrete moves, used when
//! the beam search cannot finish (odd worlds: courtyards, walls of
//! buildings, sensors that cannot be reached).
//!
//! [`reachable`] finds which sensors can be read at all from the start;
//! [`greedy`] flies to the nearest unread sensor (fewest moves, by BFS),
//! over and over, and then home, keeping enough moves in hand to return.
//! Positions are merged per small cell, so the search is bounded by the
//! area's size, not by the number of paths.

use std::collections::{HashSet, VecDeque};

use super::beam::Step;
use crate::flight::{in_read_range, in_return_range, Heading};
use crate::geometry::Point;
use crate::world::{World, MAX_MOVES, MOVE_LENGTH};

/// Side of the merge cell for the BFS, in degrees.
const CELL: f64 = 4e-5;

fn key(p: Point) -> (i64, i64) {
    ((p.x / CELL).floor() as i64, (p.y / CELL).floor() as i64)
}

/// BFS from `from` until `goal` holds for a position reached after at least
/// one move; returns the headings and the goal position.
fn bfs(
    world: &World,
    from: Point,
    max_depth: usize,
    goal: impl Fn(Point) -> bool,
) -> Option<(Vec<Heading>, Point)> {
    let mut nodes: Vec<(Point, u32, u8)> = vec![(from, u32::MAX, 0)];
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    seen.insert(key(from));
    let mut queue = VecDeque::from([(0usize, 0usize)]);
    while let Some((idx, depth)) = queue.pop_front() {
        if depth >= max_depth {
            continue;
        }
        let p = nodes[idx].0;
        for h in Heading::ALL {
            let q = h.apply(p);
            if !world.move_is_legal(p, q) {
                continue;
            }
            if goal(q) {
                let mut path = vec![h];
                let mut i = idx;
                while nodes[i].1 != u32::MAX {
                    path.push(Heading::ALL[usize::from(nodes[i].2)]);
                    i = nodes[i].1 as usize;
                }
                path.reverse();
                return Some((path, q));
            }
            if seen.insert(key(q)) {
                nodes.push((q, idx as u32, h.index() as u8));
                queue.push_back((nodes.len() - 1, depth + 1));
            }
        }
    }
    None
}

/// Which sensors can be read from `start` at all (a read position is
/// reachable by legal moves). Conservative in one direction only: a sensor
/// marked reachable really is.
pub fn reachable(world: &World, start: Point) -> Vec<bool> {
    let sensors = world.sensors();
    let mut found = vec![false; sensors.len()];
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    let mut queue = VecDeque::from([start]);
    seen.insert(key(start));
    while let Some(p) = queue.pop_front() {
        for h in Heading::ALL {
            let q = h.apply(p);
            if !world.move_is_legal(p, q) {
                continue;
            }
            for (i, s) in sensors.iter().enumerate() {
                if !found[i] && in_read_range(q, s.position) {
                    found[i] = true;
                }
            }
            if seen.insert(key(q)) {
                queue.push_back(q);
            }
        }
    }
    found
}

/// Flies to the nearest unread sensor among `wanted`, again and again, then
/// home, never planning past [`MAX_MOVES`]. Returns the steps; sensors it
/// could not fit in are simply not read.
pub fn greedy(world: &World, start: Point, wanted: &[usize]) -> Option<Vec<Step>> {
    let sensors = world.sensors();
    let mut todo: Vec<usize> = wanted.to_vec();
    let mut steps: Vec<Step> = Vec::new();
    let mut pos = start;
    // Moves kept in hand for the way home from anywhere (a generous
    // estimate; the final BFS decides).
    let home_reserve = |p: Point| (p.dist(start) / MOVE_LENGTH * 1.6).ceil() as usize + 6;
    while !todo.is_empty() {
        let budget = MAX_MOVES.saturating_sub(steps.len());
        let Some((path, end)) = bfs(world, pos, budget, |q| {
            todo.iter().any(|&s| in_read_range(q, sensors[s].position))
        }) else {
            break;
        };
        if steps.len() + path.len() + home_reserve(end) > MAX_MOVES {
            break;
        }
        let Some(k) = todo.iter().position(|&s| in_read_range(end, sensors[s].position)) else {
            break;
        };
        let sensor = todo.remove(k);
        let n = path.len();
        for (i, h) in path.into_iter().enumerate() {
            steps.push((h, (i + 1 == n).then_some(sensor)));
        }
        pos = end;
    }
    let budget = MAX_MOVES.saturating_sub(steps.len());
    let (path, _) = bfs(world, pos, budget, |q| in_return_range(q, start))?;
    steps.extend(path.into_iter().map(|h| (h, None)));
    Some(steps)
}
