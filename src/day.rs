//! One fleet day end to end, shared by `aqmaps fleet` and the benchmarks:
//! plan a world's sorties, render the whole plan directory into memory,
//! check it with the independent referee, and (separately) write it as one
//! unit.
//!
//! Nothing is written unless the check passed: a broken rule is an
//! internal error. The directory is written next to its target and renamed
//! into place, so a reader never sees a half-written plan, and a plan of
//! fewer sorties never leaves an old `sortie-K.txt` behind. This module
//! does not parse command lines or print.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use crate::check;
use crate::error::Error;
use crate::fleet::{self, FleetConfig, FleetPlan};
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

/// Plans, renders and checks a day. `progress(done, total)` is called as
/// sorties are flown.
pub fn run(
    world: &World,
    cfg: &FleetConfig,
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
    if let Some(first) = report.issues.first() {
        return Err(Error::IllegalFlight(format!("the plan is not complete: {first}")));
    }
    let check_seconds = t.elapsed().as_secs_f64();
    Ok(DayOutcome { plan, files, report, plan_seconds, check_seconds })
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

/// Writes `files` as the directory `out`, as one unit: into a fresh
/// directory beside it, then renamed into place. An existing `out` must be
/// empty or an earlier plan directory (it has a `plan.json`); it is
/// replaced whole. On error `out` is left as it was.
pub fn write_plan_dir(out: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let fail = |path: &Path, source: std::io::Error| Error::Write {
        path: path.display().to_string(),
        source,
    };
    if out.exists() {
        if !out.is_dir() {
            return Err(Error::Usage(format!("{} exists and is not a directory", out.display())));
        }
        let empty = std::fs::read_dir(out).map_err(|e| fail(out, e))?.next().is_none();
        if !empty && !out.join("plan.json").is_file() {
            return Err(Error::Usage(format!(
                "{} is not empty and is not a plan directory (no plan.json); choose another --out",
                out.display()
            )));
        }
    }
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = out
        .file_name()
        .ok_or_else(|| Error::Usage(format!("{} is not a directory name", out.display())))?
        .to_string_lossy()
        .to_string();
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempdir_in(parent)
        .map_err(|e| fail(parent, e))?;
    for (file, bytes) in files {
        let path = tmp.path().join(file);
        let mut f = std::fs::File::create(&path).map_err(|e| fail(&path, e))?;
        f.write_all(bytes).map_err(|e| fail(&path, e))?;
        f.sync_all().map_err(|e| fail(&path, e))?;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o755))
            .map_err(|e| fail(tmp.path(), e))?;
    }
    let fresh = tmp.keep();
    let old = if out.exists() {
        let old = parent.join(format!(".{name}.old.{}", std::process::id()));
        std::fs::rename(out, &old).map_err(|e| fail(out, e))?;
        Some(old)
    } else {
        None
    };
    if let Err(e) = std::fs::rename(&fresh, out) {
        // Put the old plan back.
        if let Some(old) = &old {
            let _ = std::fs::rename(old, out);
        }
        let _ = std::fs::remove_dir_all(&fresh);
        return Err(fail(out, e));
    }
    if let Some(old) = old {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}
