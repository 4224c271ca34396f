//! The pipelines, end to end, with their file writes: one flight
//! ([`job`]), one fleet day ([`day`]), many flights ([`batch`]) or fleet
//! days ([`worlds`]), a share of either for one machine ([`shard`], which
//! also merges the shares back), the figures over a batch ([`summary`]) and
//! the atomic writes they all use ([`files`]), and their progress bars and
//! worker pools ([`progress`]).
//!
//! Inside, the order is one way: `files`, `progress` and `summary` know
//! nothing of the rest; `shard` uses them; `job` and `day` use `files`; `batch` and
//! `worlds` drive `job` and `day` over many items. Nothing here parses a
//! command line, prints or picks an exit code (that is `cli`), and nothing
//! below this layer imports it.

pub mod batch;
pub mod day;
pub mod files;
pub mod job;
pub mod progress;
pub mod shard;
pub mod summary;
pub mod worlds;
