//! Runs a sweep's runs on all cores (or one shard of them); the results do not depend on the
//! thread count or the sharding: every run is independent and deterministic.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::results::{ResultRow, ResultsTable, criterion_columns};
use super::{Plan, SweepError};
use crate::run::RunOptions;
use crate::run::settle_cache::SettleCache;

/// How to run a sweep.
#[derive(Clone, Debug, Default)]
pub struct SweepOptions<'a> {
    /// Folder for `results.csv`, `correlation.csv`, `sweep.ron` and `runs/` (recordings).
    pub out_dir: Option<&'a Path>,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Run only shard `i` of `n` (runs with index % n == i).
    pub shard: Option<(usize, usize)>,
    /// Record every run (also set by the sweep file).
    pub record: bool,
    /// How the recordings' chunks are compressed.
    pub record_compression: crate::record::ChunkCompression,
}

/// Criterion columns of several occupants: each column and failed limit named `occupant: …`.
fn occupant_columns(
    reports: &[(String, crate::criteria::Report)],
) -> (std::collections::BTreeMap<String, f64>, Vec<String>) {
    let (mut values, mut fails) = (std::collections::BTreeMap::new(), Vec::new());
    for (name, r) in reports {
        let (v, f) = criterion_columns(r);
        values.extend(v.into_iter().map(|(k, x)| (format!("{name}: {k}"), x)));
        fails.extend(f.into_iter().map(|x| format!("{name}: {x}")));
    }
    (values, fails)
}

/// Parses `i/n` (0 ≤ i < n).
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s.split_once('/').ok_or_else(|| format!("shard `{s}`: expected i/n, e.g. 0/4"))?;
    match (i.trim().parse::<usize>(), n.trim().parse::<usize>()) {
        (Ok(i), Ok(n)) if n >= 1 && i < n => Ok((i, n)),
        _ => Err(format!("shard `{s}`: need whole numbers with 0 ≤ i < n")),
    }
}

/// The order to take runs in: each run's place among the runs of its settling configuration
/// (equal [`super::RunSpec::settling_hash`]) first, then its place in the plan.
fn settlings_first(keys: &[u64]) -> Vec<usize> {
    let mut seen: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    let mut ranked: Vec<(usize, usize)> = keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let count = seen.entry(*key).or_insert(0);
            *count += 1;
            (*count, k)
        })
        .collect();
    ranked.sort_unstable();
    ranked.into_iter().map(|(_, k)| k).collect()
}

/// Runs the plan (or its shard); writes the results when `out_dir` is set.
pub fn run_sweep(
    plan: &Plan,
    opts: &SweepOptions<'_>,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<ResultsTable, SweepError> {
    let runs: Vec<&super::RunSpec> =
        plan.runs.iter().filter(|r| opts.shard.is_none_or(|(i, n)| r.index % n == i)).collect();
    let mut stage = match opts.out_dir {
        Some(d) => Some(crate::outputs::Staging::new(d).map_err(|e| SweepError::Output {
            path: d.to_owned(),
            message: format!("output folder (--out) cannot be written there: {e}"),
        })?),
        None => None,
    };
    let record = opts.record || plan.desc.record;
    // Every run's recording path in the staging folder, made before any run starts.
    let mut record_paths: Vec<Option<std::path::PathBuf>> = vec![None; runs.len()];
    if let (true, Some(st)) = (record, &mut stage) {
        for (slot, run) in record_paths.iter_mut().zip(&runs) {
            let rel = format!("runs/run_{:04}.mcap", run.index);
            *slot =
                Some(st.file(&rel).map_err(|e| SweepError::Io { path: st.dest().join(&rel), message: e.to_string() })?);
        }
    }
    let threads = match opts.threads {
        0 => std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get),
        n => n,
    }
    .clamp(1, runs.len().max(1));
    // The order the runs are taken in: every settling configuration's first run before any
    // run's second, so the threads settle different configurations side by side instead of one
    // waiting on the other's settling. A run's result does not depend on when or where it runs
    // (each starts from what it would settle to itself, `run::settle_cache`), and the rows stay
    // in the plan's order.
    let order = settlings_first(&runs.iter().map(|r| r.settling_hash).collect::<Vec<_>>());
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<ResultRow>>> = Mutex::new(vec![None; runs.len()]);
    let first_error: Mutex<Option<SweepError>> = Mutex::new(None);
    let cache = SettleCache::default();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                while let Some(&k) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let run = runs[k];
                    let row = match plan.scene_for(run) {
                        Ok(scene) => {
                            let ro = RunOptions {
                                record: record_paths[k].as_deref(),
                                record_compression: opts.record_compression,
                                ..RunOptions::default()
                            };
                            let (status, criteria, fails) = match cache.run(&scene, &plan.base_path, &ro) {
                                Ok(report) => {
                                    let (mut v, f) = if report.occupant_criteria.is_empty() {
                                        report.criteria.as_ref().map(criterion_columns).unwrap_or_default()
                                    } else {
                                        occupant_columns(&report.occupant_criteria)
                                    };
                                    v.extend(plan.desc.outputs.iter().filter_map(|o| o.value(&report)));
                                    ("ok".to_owned(), v, f)
                                }
                                Err(e) => (format!("error: {e}"), Default::default(), Vec::new()),
                            };
                            ResultRow {
                                index: run.index,
                                block: run.block,
                                values: run.values.clone(),
                                status,
                                criteria,
                                fails,
                            }
                        }
                        Err(e) => {
                            if let Ok(mut f) = first_error.lock() {
                                f.get_or_insert(e);
                            }
                            break;
                        }
                    };
                    if let Ok(mut r) = rows.lock() {
                        r[k] = Some(row);
                    }
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, runs.len());
                }
            });
        }
    });
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(e);
    }
    let rows: Vec<ResultRow> = rows.into_inner().unwrap_or_default().into_iter().flatten().collect();
    let table = ResultsTable {
        name: plan.desc.name.clone(),
        hash: plan.hash,
        total_runs: plan.runs.len(),
        parameters: plan.columns.clone(),
        group_by: plan.desc.group_by.clone(),
        rows,
    };
    if let Some(mut st) = stage {
        table.write_into(&mut st)?;
        let src = st
            .file(super::SOURCE_FILE)
            .map_err(|e| SweepError::Io { path: st.dest().to_owned(), message: e.to_string() })?;
        std::fs::write(&src, plan.source_ron())
            .map_err(|e| SweepError::Io { path: st.dest().join(super::SOURCE_FILE), message: e.to_string() })?;
        let d = st.dest().to_owned();
        st.commit().map_err(|e| SweepError::Io { path: d, message: e.to_string() })?;
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every settling's first run comes before any second run, each group in the plan's order.
    #[test]
    fn settlings_first_takes_each_configurations_first_run_first() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
        let a = crate::scene::Scene::load(&path).expect("shipped scene");
        let mut b = a.clone();
        b.simulation.gravity_m_per_s2 = 9.0;
        let mut c = a.clone();
        c.simulation.gravity_m_per_s2 = 8.0;
        // A pulse is not part of the settling: a scene with another pulse settles as `a`.
        let mut a2 = a.clone();
        a2.pulse.shape = crate::scene::PulseShape::None;
        let h = super::super::settling_hash;
        let keys = [h(&a), h(&a2), h(&b), h(&a), h(&b), h(&c)];
        assert_eq!(settlings_first(&keys), [0, 2, 5, 1, 4, 3]);
    }
}
