//! One fleet day end to end, shared by `aqmaps fleet`, `batch --worlds`
//! and the benchmarks: plan a world's sorties, render the whole plan
//! directory into memory, check it with the independent referee, and add
//! the crew sheet (and the map and mission files when asked for); the
//! caller writes it all as one unit with `run::files::write_plan_dir`.
//! Also [`load_plan_dir`], which reads a written plan directory back
//! (refereed) for `render`, `view`, `export` and `crew`.
//!
//! Nothing is returned for writing unless the check passed: a broken rule
//! is an internal error. This module does not parse command lines, print
//! or write files.

use std::path::Path;
use std::time::Instant;

use crate::check;
use crate::crew::{CrewOptions, CrewSheet};
use crate::dayplan::DayPlan;
use crate::error::Error;
use crate::export;
use crate::fleet::{self, FleetConfig, FleetPlan};
use crate::render;
use crate::report;
use crate::world::{Marker, World};

/// A planned, rendered and checked day.
pub struct DayOutcome {
    /// The plan.
    pub plan: FleetPlan,
    /// The plan directory's files (name, bytes), in writing order.
    pub files: Vec<(String, Vec<u8>)>,
    /// The referee's verdict.
    pub report: check::PlanReport,
    /// Seconds spent planning (costs, routing, flying, bound).
    pub plan_seconds: f64,
    /// Seconds spent rendering and checking.
    pub check_seconds: f64,
    /// Seconds spent on the crew sheet, the map and the mission files.
    pub output_seconds: f64,
}

impl DayOutcome {
    /// Visited sensors with a good battery and no usable reading (bad
    /// data: the spec's marker table has no row for them).
    pub fn no_reading(&self, world: &World) -> Vec<usize> {
        (0..world.sensors().len())
            .filter(|&i| world.sensors()[i].marker(self.plan.was_read(i)) == Marker::NoReading)
            .collect()
    }

    /// Visited sensors whose battery is below 10 %.
    pub fn low_battery(&self, world: &World) -> Vec<usize> {
        (0..world.sensors().len())
            .filter(|&i| self.plan.was_read(i) && world.sensors()[i].low_battery())
            .collect()
    }
}

/// What a plan directory holds besides the plan itself: the crew sheet
/// (always), the day's map and mission files (when asked for).
#[derive(Clone, Debug, Default)]
pub struct DayOutputs {
    /// The crew sheet's settings (`crew.md`).
    pub crew: CrewOptions,
    /// Also draw the day's map as `day.png`.
    pub render: bool,
    /// Mission files per sortie in these formats, plus `day.kml`.
    pub export: Vec<export::Format>,
    /// Altitude, speed and waypoints of the mission files.
    pub export_options: export::ExportOptions,
}

/// The name of the crew sheet in a plan directory.
pub const CREW_FILE: &str = "crew.md";
/// The name of the day's map in a plan directory.
pub const MAP_FILE: &str = "day.png";

/// The files `outputs` adds to the plan directory of `day`: `crew.md`,
/// then `day.png` and the mission files if asked for.
pub fn output_files(
    day: &DayPlan,
    world: &World,
    outputs: &DayOutputs,
) -> Result<Vec<(String, Vec<u8>)>, Error> {
    outputs.crew.validate().map_err(Error::Usage)?;
    let mut files = Vec::new();
    let sheet = CrewSheet::build(day, world, outputs.crew);
    files.push((CREW_FILE.to_string(), sheet.to_markdown(day, world).into_bytes()));
    if outputs.render {
        let map = render::DayMap::new(day, world, outputs.crew.speed_m_s);
        let svg = render::day_svg(&map);
        let width = map.layout().layout.width as u32;
        files.push((MAP_FILE.to_string(), render::png(&svg, width)?));
    }
    if !outputs.export.is_empty() {
        let more = export::day_files(day, world, &outputs.export, &outputs.export_options)
            .map_err(|e| Error::IllegalFlight(format!("export failed: {e}")))?;
        files.extend(more);
    }
    Ok(files)
}

/// Reads the plan directory `dir` and refuses it unless the referee
/// ([`check::check_plan`]) finds it legal for `world` (a missing directory
/// is a usage error, an illegal plan bad data, each one line).
pub fn load_plan_dir(dir: &Path, world: &World) -> Result<DayPlan, Error> {
    let mut files = check::PlanFiles::new();
    for (name, contents) in crate::source::read_dir_files(dir, check::PlanFiles::is_relevant)? {
        match contents {
            Ok(bytes) => files.insert(name, bytes),
            Err(reason) => files.insert_unreadable(name, reason),
        }
    }
    DayPlan::from_files(&files, world)
        .map_err(|reason| Error::BadData { location: dir.display().to_string(), reason })
}

/// Plans, renders and checks a day, with the default crew sheet.
/// `progress(done, total)` is called as sorties are flown.
pub fn run(
    world: &World,
    cfg: &FleetConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<DayOutcome, Error> {
    run_with(world, cfg, &DayOutputs::default(), progress)
}

/// Plans, renders and checks a day, and adds the files of `outputs` (the
/// crew sheet, and the map and mission files when asked for) to the plan
/// directory's files, so that all are written together.
pub fn run_with(
    world: &World,
    cfg: &FleetConfig,
    outputs: &DayOutputs,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<DayOutcome, Error> {
    let t = Instant::now();
    let plan =
        fleet::plan_fleet(world, cfg, progress).map_err(|e| Error::IllegalFlight(e.to_string()))?;
    let plan_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let files =
        render(&plan, world).map_err(|e| Error::IllegalFlight(format!("rendering failed: {e}")))?;
    let mut view = check::PlanFiles::new();
    for (name, bytes) in &files {
        view.insert(name.clone(), bytes.clone());
    }
    let report = check::check_plan(&view, world);
    if let Some(first) = report.issues.iter().find(|i| i.rule != "incomplete") {
        return Err(Error::IllegalFlight(first.to_string()));
    }
    // Incomplete only by sensors the planner left out with its own reason
    // (a sortie would need more moves than the limit, say) that the
    // referee's simple rule does not prove: written, with a warning
    // (`report.unproven`). A sensor neither read nor listed is a bug.
    let incomplete = report.issues.iter().filter(|i| i.rule == "incomplete").count();
    if incomplete > report.unproven.len() {
        let first = report.issues.first().expect("an incomplete issue");
        return Err(Error::IllegalFlight(format!("the plan is not complete: {first}")));
    }
    let check_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut files = files;
    files.extend(output_files(&DayPlan::from_fleet(&plan), world, outputs)?);
    let output_seconds = t.elapsed().as_secs_f64();
    Ok(DayOutcome { plan, files, report, plan_seconds, check_seconds, output_seconds })
}

/// The plan directory's files: `sortie-1.txt` … , `readings.geojson`,
/// `plan.json`.
pub fn render(plan: &FleetPlan, world: &World) -> std::io::Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::with_capacity(plan.sorties.len() + 2);
    for (k, s) in plan.sorties.iter().enumerate() {
        let mut bytes = Vec::new();
        report::write_flightpath(&mut bytes, &s.flight, world)?;
        files.push((report::sortie_name(k + 1), bytes));
    }
    let mut readings = Vec::new();
    report::write_fleet_readings(&mut readings, plan, world)?;
    files.push(("readings.geojson".to_string(), readings));
    let mut summary = Vec::new();
    report::write_plan_json(&mut summary, plan, world)?;
    files.push(("plan.json".to_string(), summary));
    Ok(files)
}
