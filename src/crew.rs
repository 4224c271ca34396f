//! The crew sheet (`crew.md`): what the people at each depot do, in what
//! order, and when the day ends. `plan.json` is for programs; this is for
//! people.
//!
//! For every depot: its sorties in take-off order with the drone that flies
//! each, take-off and landing times, moves, metres, minutes in the air at
//! the given speed, sensors read and whether a battery swap comes first;
//! each drone's timeline; and the sensors whose batteries need replacing
//! on each sortie, with their positions.
//!
//! # Assignment
//!
//! Each depot has the same number of drones (`drones`, default 1), all
//! ready at the start of the day. The depot's sorties are taken longest
//! first (ties by sortie number) and each goes to the drone that is free
//! earliest (ties to the lower drone number): the classic
//! longest-processing-time rule, whose finishing time is at most 4/3 − 1/(3N)
//! of the best possible for N drones (Graham, 1969). A drone's sorties fly
//! one after the other; between two of them it lands, its battery is
//! swapped, and it waits `turnaround` seconds. So no drone flies two
//! sorties at once, and the day ends when the last drone lands.
//!
//! Lengths and minutes are as `stats` measures them (a local
//! equirectangular projection at the area's middle latitude; horizontal
//! length over cruise speed, without climb, descent or hovering).
//!
//! Pure computation and text; no I/O.

use std::fmt::Write as _;

use crate::dayplan::DayPlan;
use crate::stats::{self, Projection};
use crate::world::World;

/// The sheet's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrewOptions {
    /// Cruise speed in m/s (> 0).
    pub speed_m_s: f64,
    /// Drones per depot (≥ 1).
    pub drones: usize,
    /// Seconds on the ground between two sorties of one drone (battery
    /// swap and checks), ≥ 0.
    pub turnaround_s: f64,
}

/// Default time on the ground between two sorties of a drone, in seconds.
pub const DEFAULT_TURNAROUND_S: f64 = 120.0;

impl Default for CrewOptions {
    fn default() -> CrewOptions {
        CrewOptions {
            speed_m_s: stats::DEFAULT_SPEED_M_S,
            drones: 1,
            turnaround_s: DEFAULT_TURNAROUND_S,
        }
    }
}

impl CrewOptions {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.speed_m_s.is_finite() && self.speed_m_s > 0.0) {
            return Err(format!("speed {} m/s is not a positive number", self.speed_m_s));
        }
        if self.drones == 0 {
            return Err("at least one drone per depot is needed".into());
        }
        if !(self.turnaround_s.is_finite() && self.turnaround_s >= 0.0) {
            return Err(format!("turnaround {} s is not a number ≥ 0", self.turnaround_s));
        }
        Ok(())
    }
}

/// One sortie on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct CrewSortie {
    /// Sortie number (`sortie-K.txt`).
    pub number: usize,
    /// Moves flown.
    pub moves: usize,
    /// Horizontal length in metres.
    pub metres: f64,
    /// Seconds in the air.
    pub seconds: f64,
    /// Sensors read.
    pub sensors_read: usize,
    /// Sensors read on it whose battery is below 10 % (world indices).
    pub low_batteries: Vec<usize>,
    /// The drone (1-based, per depot) that flies it.
    pub drone: usize,
    /// Take-off, in seconds from the start of the day.
    pub takeoff_s: f64,
    /// Landing, in seconds from the start of the day.
    pub landing_s: f64,
    /// Does the drone need a battery swap before it (not its first sortie)?
    pub swap_before: bool,
}

/// One depot on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct CrewDepot {
    /// Index of the depot in the world.
    pub depot: usize,
    /// Its sorties in take-off order (by take-off time, then drone).
    pub sorties: Vec<CrewSortie>,
    /// For each drone (index 0 is drone 1): its sorties' positions in
    /// `sorties`, in flying order.
    pub drones: Vec<Vec<usize>>,
}

impl CrewDepot {
    /// When drone `d` (0-based) lands for the last time (0 if it does not fly).
    pub fn drone_finish_s(&self, d: usize) -> f64 {
        self.drones[d].iter().map(|&k| self.sorties[k].landing_s).fold(0.0, f64::max)
    }

    /// When the depot's last drone lands.
    pub fn finish_s(&self) -> f64 {
        (0..self.drones.len()).map(|d| self.drone_finish_s(d)).fold(0.0, f64::max)
    }

    /// Battery swaps in all (a drone's sorties after its first).
    pub fn swaps(&self) -> usize {
        self.sorties.iter().filter(|s| s.swap_before).count()
    }
}

/// The whole sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct CrewSheet {
    /// Depots with at least one sortie, in world order.
    pub depots: Vec<CrewDepot>,
    /// The settings.
    pub options: CrewOptions,
}

impl CrewSheet {
    /// The sheet for `day` over `world`.
    pub fn build(day: &DayPlan, world: &World, options: CrewOptions) -> CrewSheet {
        let projection = Projection::for_area(world.area().bbox());
        let drones = options.drones.max(1);
        let mut depots = Vec::new();
        for depot in 0..world.depots().len() {
            let mut sorties: Vec<CrewSortie> = day
                .sorties
                .iter()
                .filter(|s| s.depot == depot)
                .map(|s| {
                    let metres = stats::path_length_m(&s.route.positions(), projection);
                    let reads = s.reads();
                    CrewSortie {
                        number: s.number,
                        moves: s.moves(),
                        metres,
                        seconds: stats::duration_s(metres, options.speed_m_s),
                        sensors_read: reads.len(),
                        low_batteries: reads
                            .into_iter()
                            .filter(|&i| world.sensors()[i].low_battery())
                            .collect(),
                        drone: 0,
                        takeoff_s: 0.0,
                        landing_s: 0.0,
                        swap_before: false,
                    }
                })
                .collect();
            if sorties.is_empty() {
                continue;
            }
            // Longest first, each to the drone free earliest.
            let mut order: Vec<usize> = (0..sorties.len()).collect();
            order.sort_by(|&a, &b| {
                sorties[b]
                    .seconds
                    .total_cmp(&sorties[a].seconds)
                    .then(sorties[a].number.cmp(&sorties[b].number))
            });
            let mut free = vec![0.0f64; drones];
            let mut flown = vec![0usize; drones];
            for k in order {
                let d = (0..drones).min_by(|&a, &b| free[a].total_cmp(&free[b])).unwrap_or(0);
                let s = &mut sorties[k];
                s.drone = d + 1;
                s.swap_before = flown[d] > 0;
                s.takeoff_s = if flown[d] > 0 { free[d] + options.turnaround_s } else { 0.0 };
                s.landing_s = s.takeoff_s + s.seconds;
                free[d] = s.landing_s;
                flown[d] += 1;
            }
            sorties.sort_by(|a, b| a.takeoff_s.total_cmp(&b.takeoff_s).then(a.drone.cmp(&b.drone)));
            let mut lists = vec![Vec::new(); drones];
            for (k, s) in sorties.iter().enumerate() {
                lists[s.drone - 1].push(k);
            }
            depots.push(CrewDepot { depot, sorties, drones: lists });
        }
        CrewSheet { depots, options }
    }

    /// When the day's last drone lands, in seconds from the start, and at
    /// which depot (index into [`CrewSheet::depots`]) and drone (1-based).
    pub fn finish(&self) -> (f64, Option<(usize, usize)>) {
        let mut best = (0.0, None);
        for (k, d) in self.depots.iter().enumerate() {
            for drone in 0..d.drones.len() {
                let t = d.drone_finish_s(drone);
                if best.1.is_none() || t > best.0 {
                    best = (t, Some((k, drone + 1)));
                }
            }
        }
        best
    }

    /// Every sortie on the sheet.
    pub fn sorties(&self) -> impl Iterator<Item = &CrewSortie> {
        self.depots.iter().flat_map(|d| &d.sorties)
    }

    /// Total moves.
    pub fn total_moves(&self) -> usize {
        self.sorties().map(|s| s.moves).sum()
    }

    /// Total sensors read.
    pub fn sensors_read(&self) -> usize {
        self.sorties().map(|s| s.sensors_read).sum()
    }

    /// The sheet as Markdown.
    pub fn to_markdown(&self, day: &DayPlan, world: &World) -> String {
        let mut s = String::new();
        let o = &self.options;
        let title = match (world.name(), world.date()) {
            (Some(n), Some(d)) => format!("{n}, {d}"),
            (Some(n), None) => n.to_string(),
            (None, Some(d)) => d.to_string(),
            (None, None) => "fleet day".to_string(),
        };
        let _ = writeln!(s, "# Crew sheet: {}\n", md(&title));
        let sorties = self.sorties().count();
        let metres: f64 = self.sorties().map(|x| x.metres).sum();
        let air: f64 = self.sorties().map(|x| x.seconds).sum();
        let low: usize = self.sorties().map(|x| x.low_batteries.len()).sum();
        let _ = writeln!(
            s,
            "Day: {sorties} sorties from {} depots, {} moves, {:.0} m, {} in the air, {} of {} sensors read, {} unreachable, {} sensor batteries to replace; lower bound {} moves.\n",
            self.depots.len(),
            self.total_moves(),
            metres,
            stats::format_duration(air),
            self.sensors_read(),
            world.sensors().len(),
            day.unreachable.len(),
            low,
            day.lower_bound.map_or("unknown".to_string(), |b| b.to_string()),
        );
        let (finish, at) = self.finish();
        let _ = writeln!(
            s,
            "Finish: the last drone lands at {}{}.\n",
            clock(finish),
            at.map_or(String::new(), |(k, d)| format!(
                " ({}, drone {d})",
                md(&world.depots()[self.depots[k].depot].name)
            ))
        );
        let _ = writeln!(
            s,
            "How this was worked out: {} drone{} per depot, all ready at T+0:00:00. Each depot's sorties are given longest first to the drone that is free earliest (longest-processing-time rule); a drone's sorties fly one after the other, with a battery swap and {} on the ground between two. Minutes are horizontal length at {} m/s, without climb, descent or hovering; times are from the start of the day.\n",
            o.drones,
            if o.drones == 1 { "" } else { "s" },
            stats::format_duration(o.turnaround_s),
            o.speed_m_s
        );
        for d in &self.depots {
            let depot = &world.depots()[d.depot];
            let _ = writeln!(
                s,
                "## {} ({:.6}, {:.6})\n",
                md(&depot.name),
                depot.position.y,
                depot.position.x
            );
            let _ = writeln!(
                s,
                "| Order | Sortie | Drone | Take-off | Landing | Moves | Metres | Minutes | Sensors read | Battery swap first |"
            );
            let _ = writeln!(s, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---|");
            for (k, x) in d.sorties.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {:.0} | {:.1} | {} | {} |",
                    k + 1,
                    x.number,
                    x.drone,
                    clock(x.takeoff_s),
                    clock(x.landing_s),
                    x.moves,
                    x.metres,
                    x.seconds / 60.0,
                    x.sensors_read,
                    if x.swap_before { "yes" } else { "no" }
                );
            }
            let m: f64 = d.sorties.iter().map(|x| x.metres).sum();
            let _ = writeln!(
                s,
                "\nDepot total: {}, {} moves, {:.0} m, {} sensors read, {}; last landing {}.\n",
                plural(d.sorties.len(), "sortie"),
                d.sorties.iter().map(|x| x.moves).sum::<usize>(),
                m,
                d.sorties.iter().map(|x| x.sensors_read).sum::<usize>(),
                plural(d.swaps(), "battery swap"),
                clock(d.finish_s())
            );
            let _ = writeln!(s, "Drone timelines:\n");
            for (k, list) in d.drones.iter().enumerate() {
                if list.is_empty() {
                    let _ = writeln!(s, "- Drone {}: no sortie", k + 1);
                    continue;
                }
                let parts: Vec<String> = list
                    .iter()
                    .map(|&i| {
                        let x = &d.sorties[i];
                        format!("sortie {} {}–{}", x.number, clock(x.takeoff_s), clock(x.landing_s))
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "- Drone {}: {}; done {}",
                    k + 1,
                    parts.join(", swap, "),
                    clock(d.drone_finish_s(k))
                );
            }
            let low: Vec<(&CrewSortie, usize)> = d
                .sorties
                .iter()
                .flat_map(|x| x.low_batteries.iter().map(move |&i| (x, i)))
                .collect();
            s.push('\n');
            if low.is_empty() {
                let _ = writeln!(s, "Sensor batteries to replace: none.\n");
            } else {
                let _ = writeln!(s, "Sensor batteries to replace:\n");
                let _ = writeln!(s, "| Sortie | Sensor | Latitude | Longitude | Battery |");
                let _ = writeln!(s, "|---:|:---|---:|---:|---:|");
                for (x, i) in low {
                    let sensor = &world.sensors()[i];
                    let _ = writeln!(
                        s,
                        "| {} | {} | {:.6} | {:.6} | {:.1} % |",
                        x.number,
                        md(&sensor.location),
                        sensor.position.y,
                        sensor.position.x,
                        sensor.battery
                    );
                }
                s.push('\n');
            }
        }
        if !day.unreachable.is_empty() {
            let _ = writeln!(s, "## Unreachable sensors (no sortie reads them)\n");
            for &i in &day.unreachable {
                let sensor = &world.sensors()[i];
                let _ = writeln!(
                    s,
                    "- {} ({:.6}, {:.6})",
                    md(&sensor.location),
                    sensor.position.y,
                    sensor.position.x
                );
            }
            s.push('\n');
        }
        while s.ends_with("\n\n") {
            s.pop();
        }
        s
    }
}

/// `1 sortie`, `2 sorties`: `what` and an `s` unless there is one.
fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// `T+h:mm:ss` for seconds from the start of the day (rounded).
pub fn clock(seconds: f64) -> String {
    let t = seconds.round().max(0.0) as u64;
    format!("T+{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
}

/// Text from data, safe in a Markdown table cell or heading.
fn md(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '|' | '*' | '_' | '`' | '[' | ']' | '<' | '>' | '#' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dayplan::DaySortie;
    use crate::dayplan::{Leg, Route};
    use crate::generate::{generate_city, CityParams};
    use crate::geometry::Point;

    /// A day over a generated world whose sorties are made-up straight
    /// routes of the given lengths (the sheet does not check legality).
    fn day(world: &World, lengths: &[(usize, usize)]) -> DayPlan {
        let step = world.rules().move_length();
        let sorties = lengths
            .iter()
            .enumerate()
            .map(|(k, &(depot, moves))| {
                let start = world.depots()[depot].position;
                let legs = (1..=moves)
                    .map(|m| {
                        let sign = if m * 2 <= moves { m as f64 } else { (moves - m) as f64 };
                        Leg { to: Point::new(start.x + sign * step, start.y), read: None }
                    })
                    .collect();
                DaySortie { number: k + 1, depot, route: Route { start, legs } }
            })
            .collect();
        DayPlan { sorties, unreachable: vec![], lower_bound: None, complete: true }
    }

    #[test]
    fn longest_first_keeps_each_drone_busy_with_one_sortie_at_a_time() {
        let world = generate_city(&CityParams { depots: Some(2), ..CityParams::new(40, 2) });
        let lengths = [(0, 100), (0, 40), (0, 80), (0, 60), (0, 20), (1, 30)];
        let d = day(&world, &lengths);
        for drones in 1..=4 {
            let opts = CrewOptions { drones, ..CrewOptions::default() };
            let sheet = CrewSheet::build(&d, &world, opts);
            assert_eq!(sheet.total_moves(), d.total_moves());
            assert_eq!(sheet.sorties().count(), lengths.len());
            let mut longest: f64 = 0.0;
            for dep in &sheet.depots {
                for (k, list) in dep.drones.iter().enumerate() {
                    let mut spans: Vec<(f64, f64)> = list
                        .iter()
                        .map(|&i| (dep.sorties[i].takeoff_s, dep.sorties[i].landing_s))
                        .collect();
                    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
                    for w in spans.windows(2) {
                        assert!(w[1].0 >= w[0].1 + opts.turnaround_s - 1e-9, "drone {k} overlaps");
                    }
                    let busy: f64 = list.iter().map(|&i| dep.sorties[i].seconds).sum::<f64>()
                        + opts.turnaround_s * list.len().saturating_sub(1) as f64;
                    assert!((dep.drone_finish_s(k) - busy).abs() < 1e-6);
                    longest = longest.max(busy);
                }
                assert_eq!(
                    dep.swaps(),
                    dep.sorties.len() - dep.drones.iter().filter(|l| !l.is_empty()).count()
                );
            }
            assert!((sheet.finish().0 - longest).abs() < 1e-6);
        }
        // One drone: the depot's sorties back to back, longest first.
        let sheet = CrewSheet::build(&d, &world, CrewOptions::default());
        let order: Vec<usize> = sheet.depots[0].sorties.iter().map(|s| s.number).collect();
        assert_eq!(order, vec![1, 3, 4, 2, 5]);
        // Enough drones: every sortie takes off at once.
        let sheet =
            CrewSheet::build(&d, &world, CrewOptions { drones: 5, ..CrewOptions::default() });
        assert!(sheet.sorties().all(|s| s.takeoff_s == 0.0 && !s.swap_before));
        let longest = sheet.sorties().map(|s| s.seconds).fold(0.0, f64::max);
        assert_eq!(sheet.finish().0, longest);
    }

    #[test]
    fn the_markdown_sheet_has_every_sortie_and_the_finish() {
        let world = generate_city(&CityParams { depots: Some(2), ..CityParams::new(40, 2) });
        let d = day(&world, &[(0, 10), (1, 12), (0, 8)]);
        let sheet = CrewSheet::build(&d, &world, CrewOptions::default());
        let text = sheet.to_markdown(&d, &world);
        assert!(text.starts_with("# Crew sheet: "));
        assert!(text.contains("Day: 3 sorties from 2 depots, 30 moves"), "{text}");
        assert!(text.contains(&format!("last drone lands at {}", clock(sheet.finish().0))));
        for s in &d.sorties {
            assert!(text.contains(&format!("sortie {} T+", s.number)), "{text}");
        }
        assert!(!text.ends_with("\n\n") && text.ends_with('\n'));
        assert_eq!(md("a|b_c"), "a\\|b\\_c");
        assert_eq!(clock(3725.4), "T+1:02:05");
        assert_eq!(
            (plural(1, "sortie"), plural(2, "battery swap")),
            ("1 sortie".into(), "2 battery swaps".into())
        );
        assert!(CrewOptions { drones: 0, ..CrewOptions::default() }.validate().is_err());
        assert!(CrewOptions { speed_m_s: 0.0, ..CrewOptions::default() }.validate().is_err());
    }
}
