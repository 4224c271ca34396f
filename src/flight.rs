//! A flight as a sequence of legal moves, and the only way to build one.
//!
//! [`FlightBuilder`] checks every step as it is added (heading on the
//! 10° grid, exact length, the move strictly inside the world's area, no
//! contact with a no-fly zone, reads strictly in range, at most the world's
//! move limit), so a [`Flight`] value is legal by construction. The
//! same holds for every sortie of a fleet plan: a sortie is a flight from a
//! depot. The independent whole-flight referee is `check`; this module does
//! not plan, parse or write anything.

use crate::geometry::{Heading, Point};
use crate::world::World;

/// One move of the drone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Move {
    /// Position before the move.
    pub from: Point,
    /// The heading flown.
    pub heading: Heading,
    /// Position after the move.
    pub to: Point,
    /// The sensor (index into the world's sensors) read after this move.
    pub read: Option<usize>,
}

/// A legal flight: a start and a sequence of legal moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    start: Point,
    moves: Vec<Move>,
    read: Vec<bool>,
    /// The world's return range, for [`Flight::returned`].
    return_range: f64,
}

impl Flight {
    /// Where the drone started.
    pub fn start(&self) -> Point {
        self.start
    }

    /// The moves, in order.
    pub fn moves(&self) -> &[Move] {
        &self.moves
    }

    /// The start followed by the position after every move.
    pub fn positions(&self) -> Vec<Point> {
        std::iter::once(self.start).chain(self.moves.iter().map(|m| m.to)).collect()
    }

    /// Where the drone is at the end.
    pub fn end(&self) -> Point {
        self.moves.last().map_or(self.start, |m| m.to)
    }

    /// Was sensor `i` read?
    pub fn was_read(&self, i: usize) -> bool {
        self.read.get(i).copied().unwrap_or(false)
    }

    /// The sensors read, in the order they were read.
    pub fn read_order(&self) -> Vec<usize> {
        self.moves.iter().filter_map(|m| m.read).collect()
    }

    /// How many sensors were read.
    pub fn reads(&self) -> usize {
        self.read.iter().filter(|&&r| r).count()
    }

    /// Did the flight end strictly within the return range (0.0003 on the
    /// campus) of its start, after at least one move?
    pub fn returned(&self) -> bool {
        !self.moves.is_empty() && self.end().dist(self.start) < self.return_range
    }
}

/// Why a step was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IllegalMove {
    /// The start is outside the area or inside/on a no-fly zone.
    #[error("the start ({lat}, {lng}) is outside the confinement area or in a no-fly zone")]
    BadStart {
        /// Latitude of the start.
        lat: f64,
        /// Longitude of the start.
        lng: f64,
    },
    /// The move would leave the area or touch a zone.
    #[error("move {n} with heading {heading} would leave the area or touch a no-fly zone")]
    Blocked {
        /// The 1-based move number.
        n: usize,
        /// Its heading in degrees.
        heading: u16,
    },
    /// The sensor is not strictly within range after the move.
    #[error("move {n}: sensor {sensor} is not within range")]
    OutOfRange {
        /// The 1-based move number.
        n: usize,
        /// The sensor index.
        sensor: usize,
    },
    /// The sensor was read before.
    #[error("move {n}: sensor {sensor} was already read")]
    AlreadyRead {
        /// The 1-based move number.
        n: usize,
        /// The sensor index.
        sensor: usize,
    },
    /// No such sensor.
    #[error("move {n}: no sensor {sensor}")]
    NoSensor {
        /// The 1-based move number.
        n: usize,
        /// The sensor index.
        sensor: usize,
    },
    /// The flight would exceed the move limit.
    #[error("a flight has at most {0} moves")]
    TooLong(usize),
}

/// Builds a [`Flight`] one checked step at a time.
#[derive(Clone, Debug)]
pub struct FlightBuilder<'w> {
    world: &'w World,
    flight: Flight,
}

impl<'w> FlightBuilder<'w> {
    /// Starts a flight at `start`, which must be a free position.
    pub fn new(world: &'w World, start: Point) -> Result<FlightBuilder<'w>, IllegalMove> {
        if !world.position_is_free(start) {
            return Err(IllegalMove::BadStart { lat: start.y, lng: start.x });
        }
        let read = vec![false; world.sensors().len()];
        let return_range = world.rules().return_range();
        Ok(FlightBuilder { world, flight: Flight { start, moves: Vec::new(), read, return_range } })
    }

    /// The current position.
    pub fn position(&self) -> Point {
        self.flight.end()
    }

    /// Moves made so far.
    pub fn len(&self) -> usize {
        self.flight.moves.len()
    }

    /// True before the first move.
    pub fn is_empty(&self) -> bool {
        self.flight.moves.is_empty()
    }

    /// Adds a move, then reads `read` if given. Nothing changes on error.
    pub fn step(&mut self, heading: Heading, read: Option<usize>) -> Result<(), IllegalMove> {
        let n = self.flight.moves.len() + 1;
        let rules = self.world.rules();
        if n > rules.max_moves() {
            return Err(IllegalMove::TooLong(rules.max_moves()));
        }
        let from = self.position();
        let to = rules.apply(heading, from);
        if !self.world.move_is_legal(from, to) {
            return Err(IllegalMove::Blocked { n, heading: heading.degrees() });
        }
        if let Some(sensor) = read {
            let Some(s) = self.world.sensors().get(sensor) else {
                return Err(IllegalMove::NoSensor { n, sensor });
            };
            if self.flight.read[sensor] {
                return Err(IllegalMove::AlreadyRead { n, sensor });
            }
            if !rules.in_read_range(to, s.position) {
                return Err(IllegalMove::OutOfRange { n, sensor });
            }
            self.flight.read[sensor] = true;
        }
        self.flight.moves.push(Move { from, heading, to, read });
        Ok(())
    }

    /// The flight built so far.
    pub fn finish(self) -> Flight {
        self.flight
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Reading, Rules, Sensor, CONFINEMENT, MOVE_LENGTH};

    fn world() -> World {
        let s = Sensor {
            location: "a.b.c".into(),
            position: Point::new(-3.1878, 55.9446),
            battery: 50.0,
            reading: Reading::Value(1.0),
        };
        World::new(vec![s], vec![], CONFINEMENT).unwrap()
    }

    #[test]
    fn moves_have_the_exact_length_and_direction() {
        let p = Point::new(-3.1878, 55.9444);
        let rules = Rules::campus();
        let q = rules.apply(Heading::new(90).unwrap(), p);
        assert!((q.y - p.y - 0.0003).abs() < 1e-13 && (q.x - p.x).abs() < 1e-15);
        for h in Heading::ALL {
            assert!((rules.apply(h, p).dist(p) - MOVE_LENGTH).abs() < 1e-12);
        }
    }

    #[test]
    fn builder_refuses_illegal_steps_and_reads() {
        let w = world();
        let mut b = FlightBuilder::new(&w, Point::new(-3.1878, 55.9444)).unwrap();
        assert!(matches!(
            b.step(Heading::new(0).unwrap(), Some(0)),
            Err(IllegalMove::OutOfRange { .. })
        ));
        assert_eq!(b.len(), 0);
        b.step(Heading::new(90).unwrap(), Some(0)).unwrap();
        assert!(matches!(
            b.step(Heading::new(270).unwrap(), Some(0)),
            Err(IllegalMove::AlreadyRead { .. })
        ));
        b.step(Heading::new(270).unwrap(), None).unwrap();
        let f = b.finish();
        assert!(f.returned());
        assert_eq!(f.reads(), 1);
        assert!(FlightBuilder::new(&w, Point::new(-3.1878, 55.946233)).is_err());
    }

    #[test]
    fn builder_refuses_leaving_the_area() {
        let w = world();
        let mut b = FlightBuilder::new(&w, Point::new(-3.1878, 55.9461)).unwrap();
        assert!(matches!(
            b.step(Heading::new(90).unwrap(), None),
            Err(IllegalMove::Blocked { .. })
        ));
    }
}
