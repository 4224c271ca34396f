//! Sharded batches: `batch --shard K/N` splits the work into a partition,
//! `merge` rebuilds exactly the summary of one unsharded run (real days,
//! the sample world with several starts and empty shards, small generated
//! worlds as fleet days), refuses missing, duplicated and foreign shards
//! with one line naming the file, and `--resume` after a stopped shard
//! redoes only the missing work.

use std::path::{Path, PathBuf};

use aqmaps::generate::{generate_city, CityParams};
use aqmaps::run::shard::{members, pair_keys, Shard};
use chrono::{Datelike, NaiveDate};
use serde_json::Value;

use crate::util::{aqmaps, code, stderr, webserver};

const START: &str = "55.944425,-3.188396";

/// Runs `aqmaps args...` (with `env` set) and returns exit code, stdout, stderr.
fn run<S: AsRef<std::ffi::OsStr>>(args: &[S], env: &[(&str, &str)]) -> (i32, String, String) {
    let mut cmd = aqmaps();
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().expect("the binary runs");
    (code(&o), String::from_utf8_lossy(&o.stdout).into_owned(), stderr(&o))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A summary without its timings and how the work was shared (the only
/// fields that may differ).
fn untimed(text: &str) -> Value {
    let mut v: Value = serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text}"));
    let o = v.as_object_mut().unwrap();
    for k in [
        "wall_seconds",
        "mean_plan_seconds",
        "median_plan_seconds",
        "mean_bound_seconds",
        "max_plan_seconds",
        "mean_seconds",
        "max_seconds",
        "reused_plans",
    ] {
        o.remove(k);
    }
    for list in ["per_flight", "per_world"] {
        if let Some(rows) = o.get_mut(list).and_then(Value::as_array_mut) {
            for r in rows {
                let r = r.as_object_mut().unwrap();
                r.remove("plan_seconds");
                r.remove("bound_seconds");
                r.remove("seconds");
                r.remove("reused");
            }
        }
    }
    v
}

/// The text summary without its timing lines (and a world line's seconds).
fn untimed_text(text: &str) -> String {
    text.lines()
        .filter(|l| {
            !l.starts_with("planning time")
                && !l.starts_with("reused plans")
                && !l.starts_with("wall time")
                && !l.starts_with("bound time")
        })
        .map(|l| match l.rsplit_once(", ") {
            Some((head, tail)) if l.contains(" sorties, ") && tail.ends_with(" s") => head,
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every file under `dir` (relative path, bytes), sorted, leaving out the
/// shard summaries and the inputs record.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                if Shard::parse_file_name(&name).is_none() && name != "batch-inputs.json" {
                    out.push((rel, std::fs::read(&p).unwrap()));
                }
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, dir, &mut v);
    v.sort();
    v
}

/// (inode, mtime) of a file: both change when a file is written again
/// (writes are a fresh file renamed into place).
fn stamp(p: &Path) -> (u64, std::time::SystemTime) {
    use std::os::unix::fs::MetadataExt;
    let m = std::fs::metadata(p).unwrap();
    (m.ino(), m.modified().unwrap())
}

fn shard_file(dir: &Path, k: usize, n: usize) -> Value {
    let path = dir.join(format!("summary-{k}-of-{n}.json"));
    serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap()
}

#[test]
fn shards_partition_the_work_for_every_n_up_to_7() {
    // Nine days given out of order, three starts.
    let dates: Vec<NaiveDate> = [5, 1, 9, 2, 8, 3, 7, 4, 6]
        .iter()
        .map(|&d| NaiveDate::from_ymd_opt(2020, 3, d).unwrap())
        .collect();
    let keys = pair_keys(&dates, 3);
    assert_eq!(keys.len(), 27);
    for n in 1..=7 {
        let mut seen = vec![0; keys.len()];
        let mut sizes = Vec::new();
        for k in 1..=n {
            let shard = Shard { index: k, count: n };
            let m = members(&keys, shard);
            assert!(m.windows(2).all(|w| w[0] < w[1]), "positions in order");
            assert_eq!(m, members(&keys, shard), "the same every time");
            for &i in &m {
                seen[i] += 1;
            }
            sizes.push(m.len());
        }
        assert!(seen.iter().all(|&c| c == 1), "N = {n}: every pair in exactly one shard");
        let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
        assert!(hi - lo <= 1, "N = {n}: shares {sizes:?}");
    }
    // The deal is fixed by the inputs alone: the pairs sorted by (day,
    // start), rank r to shard r mod N + 1.
    let mine = |k: usize, n: usize| {
        let mut v: Vec<(u32, usize)> = members(&keys, Shard { index: k, count: n })
            .into_iter()
            .map(|i| (keys[i].0.day(), keys[i].1))
            .collect();
        v.sort();
        v
    };
    assert_eq!(mine(1, 4), vec![(1, 0), (2, 1), (3, 2), (5, 0), (6, 1), (7, 2), (9, 0)]);
    assert_eq!(mine(4, 4), vec![(2, 0), (3, 1), (4, 2), (6, 0), (7, 1), (8, 2)]);
    assert_eq!(mine(1, 1).len(), 27);
}

#[test]
fn bad_shard_values_are_refused_with_one_line() {
    for bad in ["0/4", "5/4", "1/0", "0/0", "x", "1/", "/4", "-1/4", "1/4/2", "1.5/4", ""] {
        assert!(Shard::parse(bad).is_err(), "{bad:?} accepted");
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("o");
        let flag = format!("--shard={bad}");
        let (c, _, err) = run(
            &["batch", "--dates", "2020-01-01", "--start", START, &flag, "--out", s(&out)],
            &[],
        );
        assert_eq!(c, 2, "--shard {bad:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "--shard {bad:?}: {err}");
        assert!(err.contains("--shard"), "{err}");
        assert!(!out.exists(), "--shard {bad:?} created the output directory");
    }
    assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
    assert_eq!(Shard::parse("1/1"), Ok(Shard { index: 1, count: 1 }));
}

/// Runs the unsharded batch `args` into `a` and `n` shards into `b`, then
/// merges `b`; asserts the merged summary (JSON and text, timings aside)
/// and every output file equal the unsharded run's. Returns the merged
/// JSON.
fn assert_merge_equals_unsharded(args: &[&str], a: &Path, b: &Path, n: usize) -> Value {
    let with = |extra: &[&str]| -> Vec<String> {
        args.iter().chain(extra).map(|a| a.to_string()).collect()
    };
    let (exit, one, err) = run(&with(&["--out", s(a), "--json"]), &[]);
    assert!(exit == 0 || exit == 4, "unsharded: exit {exit}: {err}");
    let (_, one_text, _) = run(&with(&["--out", s(a)]), &[]);
    let names: Vec<String> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| Shard::parse_file_name(n).is_none() && n != "batch-inputs.json"),
        "an unsharded run wrote shard files: {names:?}"
    );
    for k in 1..=n {
        let shard = format!("{k}/{n}");
        let (c, _, err) = run(&with(&["--out", s(b), "--shard", &shard]), &[]);
        assert!(c == 0 || c == 4, "shard {shard}: exit {c}: {err}");
        assert!(err.contains(&format!("summary-{k}-of-{n}.json")), "{err}");
        assert_eq!(shard_file(b, k, n)["shard"]["resumed"], 0);
    }
    let (c, merged, err) = run(&["merge", s(b), "--json"], &[]);
    assert_eq!(c, exit, "merge: {err}");
    assert_eq!(untimed(&merged), untimed(&one), "merged and unsharded summaries differ");
    let (_, merged_text, _) = run(&["merge", s(b)], &[]);
    assert_eq!(untimed_text(&merged_text), untimed_text(&one_text));
    let file = b.join("merged.json");
    let (c, _, err) = run(&["merge", s(b), "-o", s(&file)], &[]);
    assert_eq!(c, exit, "{err}");
    assert_eq!(untimed(&std::fs::read_to_string(&file).unwrap()), untimed(&one));
    std::fs::remove_file(&file).unwrap();
    let (ta, tb) = (tree(a), tree(b));
    assert_eq!(
        ta.iter().map(|f| &f.0).collect::<Vec<_>>(),
        tb.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert!(ta == tb, "sharded outputs differ from the unsharded ones");
    untimed(&merged)
}

#[test]
fn merged_shards_of_real_days_equal_one_unsharded_run() {
    let Some(web) = webserver() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // Six days, given out of order (the summary keeps the given order).
    let dates = "2021-06-15,2020-01-01,2020-03-03,2020-12-31,2021-02-02,2020-07-07";
    let args = ["batch", "--dates", dates, "--start", START, "--data", s(&web), "--effort", "fast"];
    let v = assert_merge_equals_unsharded(&args, &tmp.path().join("a"), &tmp.path().join("b"), 4);
    assert_eq!(v["flights"], 6);
    assert_eq!(v["complete"], 6);
    assert_eq!(v["per_flight"][0]["date"], "2021-06-15");
}

#[test]
fn merged_shards_with_several_starts_and_an_empty_shard_equal_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let starts = tmp.path().join("starts.txt");
    std::fs::write(&starts, "# two starts\n55.944425,-3.188396\n55.9430,-3.1900\n").unwrap();
    // 3 days x 2 starts = 6 pairs in 7 shards: shard 7 has nothing to do.
    let args = [
        "batch",
        "--from",
        "2020-02-01",
        "--to",
        "2020-02-03",
        "--starts",
        s(&starts),
        "--effort",
        "fast",
    ];
    let v = assert_merge_equals_unsharded(&args, &tmp.path().join("a"), &tmp.path().join("b"), 7);
    assert_eq!(v["flights"], 6);
    assert_eq!(shard_file(&tmp.path().join("b"), 7, 7)["flights"], 0);
}

/// Three small generated cities, listed with a comment and paths relative
/// to the list, in `dir/worlds/`; returns the list.
fn world_list(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir.join("worlds")).unwrap();
    std::fs::create_dir_all(dir.join("lists")).unwrap();
    let mut list = String::from("# three small cities\n\n");
    for seed in 1..=3 {
        let world = generate_city(&CityParams::new(30, seed));
        let name = format!("city-{seed}.geojson");
        std::fs::write(dir.join("worlds").join(&name), aqmaps::source::world_to_geojson(&world))
            .unwrap();
        list.push_str(&format!("../worlds/{name}  # seed {seed}\n"));
    }
    let path = dir.join("lists").join("worlds.txt");
    std::fs::write(&path, list).unwrap();
    path
}

#[test]
fn merged_shards_of_generated_worlds_equal_one_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let list = world_list(tmp.path());
    let args = ["batch", "--worlds", s(&list), "--effort", "fast"];
    let v = assert_merge_equals_unsharded(&args, &tmp.path().join("a"), &tmp.path().join("b"), 2);
    assert_eq!(v["worlds"], 3);
    assert_eq!(v["legal"], 3);
    assert_eq!(v["complete"], 3);
    let rows = v["per_world"].as_array().unwrap();
    assert_eq!(rows[0]["name"], "city-1");
    for r in rows {
        assert!(r["total_moves"].as_u64().unwrap() > 0);
        assert!(r["lower_bound"].as_u64().unwrap() <= r["total_moves"].as_u64().unwrap());
        let plan = tmp.path().join("b").join(r["name"].as_str().unwrap()).join("plan.json");
        let plan: Value = serde_json::from_slice(&std::fs::read(plan).unwrap()).unwrap();
        assert_eq!(plan["total_moves"], r["total_moves"]);
    }
    // Two worlds of the same name are refused, naming the line.
    std::fs::write(
        tmp.path().join("lists/twice.txt"),
        "../worlds/city-1.geojson\n../worlds/city-1.geojson\n",
    )
    .unwrap();
    let twice = tmp.path().join("lists/twice.txt");
    let (c, _, err) =
        run(&["batch", "--worlds", s(&twice), "--out", s(&tmp.path().join("c"))], &[]);
    assert_eq!(c, 3, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("twice.txt:2"), "{err}");
}

#[test]
fn merge_refuses_missing_duplicated_and_foreign_shards_naming_them() {
    let tmp = tempfile::tempdir().unwrap();
    let b = tmp.path().join("b");
    let args = ["batch", "--from", "2020-04-01", "--to", "2020-04-03", "--start", START];
    let args = [&args[..], &["--effort", "fast", "--out", s(&b)]].concat();
    for k in 1..=3 {
        let (c, _, err) = run(&[&args[..], &["--shard", &format!("{k}/3")]].concat(), &[]);
        assert_eq!(c, 0, "{err}");
    }
    let (c, _, err) = run(&["merge", s(&b)], &[]);
    assert_eq!(c, 0, "{err}");
    let refused = |needle: &[&str]| {
        let (c, out, err) = run(&["merge", s(&b), "--json"], &[]);
        assert_ne!(c, 0, "merge accepted: {out}");
        assert!(out.is_empty(), "merge printed a summary: {out}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        for n in needle {
            assert!(err.contains(n), "{err:?} lacks {n:?}");
        }
    };
    let file = |k: usize, n: usize| b.join(format!("summary-{k}-of-{n}.json"));
    let keep = tmp.path().join("kept.json");
    // Missing.
    std::fs::rename(file(2, 3), &keep).unwrap();
    refused(&["summary-2-of-3.json", "missing"]);
    // Duplicated: shard 1's summary under shard 2's name.
    std::fs::copy(file(1, 3), file(2, 3)).unwrap();
    refused(&["summary-2-of-3.json", "duplicate"]);
    std::fs::rename(&keep, file(2, 3)).unwrap();
    // Another N.
    std::fs::copy(file(1, 3), file(1, 2)).unwrap();
    refused(&["summary-1-of-2.json", "of 2"]);
    std::fs::remove_file(file(1, 2)).unwrap();
    // Not a canonical name.
    std::fs::copy(file(1, 3), b.join("summary-01-of-3.json")).unwrap();
    refused(&["summary-01-of-3.json"]);
    std::fs::remove_file(b.join("summary-01-of-3.json")).unwrap();
    // Foreign: shard 2 of the same days with another seed.
    let c_dir = tmp.path().join("c");
    let foreign = [&args[..args.len() - 1], &[s(&c_dir), "--shard", "2/3", "--seed", "1"]].concat();
    let (c, _, err) = run(&foreign, &[]);
    assert_eq!(c, 0, "{err}");
    std::fs::copy(c_dir.join("summary-2-of-3.json"), file(2, 3)).unwrap();
    refused(&["summary-2-of-3.json", "different command", "seed"]);
    // Nothing to merge.
    let (c, _, err) = run(&["merge", s(&c_dir.join("nothing"))], &[]);
    assert_ne!(c, 0);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // A shard of another command is refused before it writes into b.
    let other = [&args[..], &["--shard", "1/3", "--seed", "1"]].concat();
    let (c, _, err) = run(&other, &[]);
    assert_eq!(c, 2, "{err}");
    assert!(err.contains("batch-inputs.json") && err.contains("seed"), "{err}");
}

#[test]
fn a_stopped_shard_resumes_without_replanning_and_merges_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = ["batch", "--from", "2020-05-01", "--to", "2020-05-06", "--start", START];
    let args = [&args[..], &["--effort", "fast", "--jobs", "1"]].concat();
    let (c, one, err) = run(&[&args[..], &["--out", s(&a), "--json"]].concat(), &[]);
    assert_eq!(c, 0, "{err}");
    // Shard 1 of 2 (May 1, 3 and 5) stops after two flights, as if killed.
    let shard1 = [&args[..], &["--out", s(&b), "--shard", "1/2"]].concat();
    let (c, _, err) = run(&shard1, &[("AQMAPS_STOP_AFTER", "2")]);
    assert_ne!(c, 0, "the hook did not stop the shard");
    assert!(err.contains("stopped after 2"), "{err}");
    assert!(!b.join("summary-1-of-2.json").exists(), "a stopped shard wrote its summary");
    let fp = |d: u32| b.join(format!("flightpath-{d:02}-05-2020.txt"));
    let rd = |d: u32| b.join(format!("readings-{d:02}-05-2020.geojson"));
    assert!(fp(1).exists() && fp(3).exists() && !fp(5).exists());
    let before = (stamp(&fp(1)), stamp(&rd(1)));
    // May 3's readings are damaged (as by hand): it must be planned again.
    std::fs::write(rd(3), b"{\"type\": \"FeatureCollection\", \"features\": [").unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    let (c, _, err) = run(&[&shard1[..], &["--resume"]].concat(), &[]);
    assert_eq!(c, 0, "{err}");
    assert!(err.contains("resumed 1 of 3 flights"), "{err}");
    assert_eq!(shard_file(&b, 1, 2)["shard"]["resumed"], 1);
    assert_eq!(shard_file(&b, 1, 2)["shard"]["items"], 3);
    assert_eq!((stamp(&fp(1)), stamp(&rd(1))), before, "a finished flight was written again");
    assert_eq!(
        std::fs::read(rd(3)).unwrap(),
        std::fs::read(a.join("readings-03-05-2020.geojson")).unwrap()
    );
    let (c, _, err) =
        run(&[&args[..], &["--out", s(&b), "--shard", "2/2", "--resume"]].concat(), &[]);
    assert_eq!(c, 0, "{err}");
    let (c, merged, err) = run(&["merge", s(&b), "--json"], &[]);
    assert_eq!(c, 0, "{err}");
    assert!(err.contains("(1 resumed)"), "{err}");
    assert_eq!(untimed(&merged), untimed(&one));
    assert!(tree(&a) == tree(&b), "resumed outputs differ from the unsharded ones");
    // Resuming a finished shard replans nothing.
    let (c, _, err) = run(&[&shard1[..], &["--resume"]].concat(), &[]);
    assert_eq!(c, 0, "{err}");
    assert!(err.contains("resumed 3 of 3 flights"), "{err}");
    let (_, merged_again, _) = run(&["merge", s(&b), "--json"], &[]);
    assert_eq!(untimed(&merged_again), untimed(&one));
}

#[test]
fn a_stopped_world_shard_resumes_without_replanning() {
    let tmp = tempfile::tempdir().unwrap();
    let list = world_list(tmp.path());
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = ["batch", "--worlds", s(&list), "--effort", "fast"];
    let (c, one, err) = run(&[&args[..], &["--out", s(&a), "--json"]].concat(), &[]);
    assert!(c == 0 || c == 4, "{err}");
    // Shard 1 of 2 is city-1 and city-3; it stops after city-1.
    let shard1 = [&args[..], &["--out", s(&b), "--shard", "1/2"]].concat();
    let (c, _, err) = run(&shard1, &[("AQMAPS_STOP_AFTER", "1")]);
    assert_ne!(c, 0);
    assert!(err.contains("stopped after 1"), "{err}");
    let plan1 = b.join("city-1").join("plan.json");
    assert!(plan1.exists() && !b.join("city-3").exists());
    let before = stamp(&plan1);
    std::thread::sleep(std::time::Duration::from_millis(20));
    let (c, _, err) = run(&[&shard1[..], &["--resume"]].concat(), &[]);
    assert!(c == 0 || c == 4, "{err}");
    assert!(err.contains("resumed 1 of 2 worlds"), "{err}");
    assert_eq!(stamp(&plan1), before, "a finished world was planned again");
    let (c, _, err) =
        run(&[&args[..], &["--out", s(&b), "--shard", "2/2", "--resume"]].concat(), &[]);
    assert!(c == 0 || c == 4, "{err}");
    let (_, merged, err) = run(&["merge", s(&b), "--json"], &[]);
    assert!(err.contains("(1 resumed)"), "{err}");
    assert_eq!(untimed(&merged), untimed(&one));
    assert!(tree(&a) == tree(&b), "resumed plan directories differ from the unsharded ones");
}

/// The deploy scripts' own checks, opt-in (`AQMAPS_CLUSTER_TESTS=1`, as
/// root, with `../shared/webserver`): each runs two 731-day batches (about
/// 3-5 minutes), too long for CI's budget, so neither CI nor the slow suite
/// runs them. `test-shards.sh`: 4 plain shards + merge equal one run, and a
/// shard killed halfway resumes without replanning; `test-local.sh`: the
/// same array under a real single-node Slurm.
#[test]
fn the_cluster_scripts_pass_when_asked() {
    if std::env::var_os("AQMAPS_CLUSTER_TESTS").is_none() {
        eprintln!("note: AQMAPS_CLUSTER_TESTS not set; skipping deploy/*.sh");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for script in ["deploy/test-shards.sh", "deploy/slurm/test-local.sh"] {
        let o = std::process::Command::new("bash")
            .arg(root.join(script))
            .env("AQMAPS", env!("CARGO_BIN_EXE_aqmaps"))
            .output()
            .expect("bash runs");
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{script}: {out}\n{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.contains("PASS"), "{script}: {out}");
    }
}
