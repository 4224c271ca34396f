//! aqmaps plans and simulates the daily flight of an air-quality drone.
//!
//! Data flows one way: a [`source::DataSource`] loads a day into a
//! [`world::World`]; [`plan::plan`] computes a [`flight::Flight`] (pure
//! computation, no I/O); [`check`] verifies it independently; [`report`]
//! renders the move log and the GeoJSON map into bytes, which the binary
//! writes. A fleet day takes the same road: a world file is a
//! [`world::World`] with depots; [`fleet::plan_fleet`] plans its sorties
//! (each a flight of the same planner), [`check::check_plan`] referees the
//! plan directory, and [`day`] writes it. [`generate`] makes synthetic city
//! worlds for tests and benchmarks. [`batch`] and [`fleet_batch`] run many
//! flights or fleet days, [`shard`] splits them over machines and merges
//! the shards back. See ARCHITECTURE.md for the map of the code.
#![warn(missing_docs)]

pub mod archive;
pub mod check;
pub mod city;
pub mod cli;
pub mod crew;
pub mod dayplan;
pub mod error;
pub mod export;
pub mod fleet;
pub mod flight;
pub mod generate;
pub mod geometry;
pub mod json;
pub mod plan;
pub mod render;
pub mod report;
pub mod run;
pub mod serve;
pub mod source;
pub mod stats;
pub mod view;
pub mod world;

pub use error::{Error, ExitCode};
