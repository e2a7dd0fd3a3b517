//! Parameter sweeps: a base scene and parameters by field path; full-factorial, explicit-list or
//! Latin-hypercube designs in blocks; every run's criteria in `results.csv`, the Pearson
//! correlation of each parameter with each criterion, sharding and merging for clusters.

pub mod design;
pub mod exec;
pub mod results;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::scene::{Scene, SceneError};

pub use design::{Design, Values};
pub use exec::{SweepOptions, run_sweep};
pub use results::{Correlation, ResultsTable, merge_dirs};

/// The sweep file as written beside its results (`DIR/sweep.ron`, its base scene by absolute
/// path): what the app's sweep viewer rebuilds a run's scene from.
pub const SOURCE_FILE: &str = "sweep.ron";

/// Most runs a sweep may have (all blocks together).
pub const MAX_RUNS: u64 = 100_000;

/// One swept parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterDesc {
    /// Field path in the scene, e.g. `seat.backrest_angle_deg` or `belts[0].stiffness_scale`.
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// A block of runs with one design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockDesc {
    /// How the values combine.
    pub design: Design,
    /// Parameters.
    pub parameters: Vec<ParameterDesc>,
}

/// A sweep file (`*.sweep.ron`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepDesc {
    /// Name.
    pub name: String,
    /// Base scene, relative to the sweep file.
    pub base: PathBuf,
    /// Blocks of runs (a study made of several factorial sets lists each).
    pub blocks: Vec<BlockDesc>,
    /// Correlations are also computed within each group of equal values of these parameters.
    #[serde(default)]
    pub group_by: Vec<String>,
    /// Record every run to `runs/run_NNNN.mcap`.
    #[serde(default)]
    pub record: bool,
    /// Channel peaks written beside the criteria (columns `max CHANNEL [unit]`, …), correlated
    /// like them: loads and strokes a study needs that no injury criterion gives.
    #[serde(default)]
    pub outputs: Vec<OutputDesc>,
}

impl SweepDesc {
    /// Parses a sweep file's text (`file` names it in errors).
    pub fn from_ron_str(text: &str, file: &Path) -> Result<Self, SweepError> {
        ron::Options::default().from_str(text).map_err(|e| {
            let mut message = e.code.to_string();
            if matches!(e.code, ron::Error::SuggestRawIdentifier(_)) {
                message.push_str(
                    " — a value stands where a field name belongs: designs and values take named fields, e.g. \
                     `LatinHypercube(runs: 100, seed: 1)`, `Range(start: 0.5, end: 1.5, steps: 5)`",
                );
            }
            SweepError::Input {
                file: file.to_owned(),
                field: format!("line {}, column {}", e.span.start.line, e.span.start.col),
                message,
            }
        })
    }
}

/// A channel peak as a results column.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDesc {
    /// Channel name, as in `channels_index.csv` (e.g. `seat.suspension.force`).
    pub channel: String,
    /// Which peak.
    pub stat: PeakStat,
}

/// Which extreme of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PeakStat {
    /// Largest value.
    Max,
    /// Smallest value.
    Min,
    /// Largest magnitude.
    AbsMax,
}

impl OutputDesc {
    /// Column name in `results.csv`.
    pub fn column(&self, unit: &str) -> String {
        let stat = match self.stat {
            PeakStat::Max => "max",
            PeakStat::Min => "min",
            PeakStat::AbsMax => "absmax",
        };
        format!("{stat} {} [{unit}]", self.channel)
    }

    /// The column and its value from a run report (None if the channel is missing).
    pub fn value(&self, report: &crate::run::Report) -> Option<(String, f64)> {
        let p = report.peaks.iter().find(|p| p.channel == self.channel)?;
        let v = match self.stat {
            PeakStat::Max => p.max,
            PeakStat::Min => p.min,
            PeakStat::AbsMax => p.max.abs().max(p.min.abs()),
        };
        Some((self.column(&p.unit), v))
    }
}

/// Why a sweep could not be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file or a parameter is wrong (exit code 2).
    #[error("{file}: {field}: {message}")]
    Input {
        /// File.
        file: PathBuf,
        /// Field path in the sweep file.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// The base scene or a modified scene is invalid (exit code 2).
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// An output path given by the user cannot be written (found before any run; exit code 2).
    #[error("{path}: {message}")]
    Output {
        /// Path.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// Output could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        message: String,
    },
}

impl SweepError {
    /// Whether the user's input is at fault (exit code 2).
    pub fn is_input_error(&self) -> bool {
        matches!(self, Self::Input { .. } | Self::Scene(_) | Self::Output { .. })
    }
}

/// A hash of the scene's [`crate::sim::settling_key`] (see [`RunSpec::settling_hash`]).
fn settling_hash(scene: &Scene) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    crate::sim::settling_key(scene).hash(&mut h);
    h.finish()
}

/// One run of a sweep: its global index, block, and parameter values (in `columns` order).
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Index over the whole sweep.
    pub index: usize,
    /// Block it comes from.
    pub block: usize,
    /// Value of every parameter column (the base scene's value where the block does not set it).
    pub values: Vec<f64>,
    /// A hash of its scene's [`crate::sim::settling_key`], set when the plan is loaded: runs with
    /// the same one share a settling. Only the order a sweep takes its runs in depends on it,
    /// never a result, so a collision would cost time, not bits.
    pub settling_hash: u64,
}

/// A sweep ready to run: the base scene, the parameter columns and every run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Sweep file.
    pub file: PathBuf,
    /// The sweep.
    pub desc: SweepDesc,
    /// Base scene path.
    pub base_path: PathBuf,
    /// Base scene.
    pub base: Scene,
    /// Parameter paths, in column order (first appearance over the blocks).
    pub columns: Vec<String>,
    /// Runs.
    pub runs: Vec<RunSpec>,
    /// FNV-1a hash of the sweep and base scene text (shards must agree on it).
    pub hash: u64,
}

impl Plan {
    /// Reads a sweep file and its base scene and expands the design.
    pub fn load(file: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(file).map_err(|e| SweepError::Input {
            file: file.to_owned(),
            field: "(file)".into(),
            message: format!("cannot read: {e}"),
        })?;
        let desc = SweepDesc::from_ron_str(&text, file)?;
        let base_path = file.parent().unwrap_or_else(|| Path::new(".")).join(&desc.base);
        let base = Scene::load(&base_path)?;
        let base_text = std::fs::read(&base_path).unwrap_or_default();
        let hash = crate::record::fnv1a64(&[text.as_bytes(), &base_text]);
        Self::new(file, desc, base_path, base, hash)
    }

    /// Expands `desc` over `base`; checks every path and every run's scene.
    pub fn new(file: &Path, desc: SweepDesc, base_path: PathBuf, base: Scene, hash: u64) -> Result<Self, SweepError> {
        let bad = |field: String, message: String| SweepError::Input { file: file.to_owned(), field, message };
        if desc.blocks.is_empty() {
            return Err(bad("blocks".into(), "at least one block of parameters is needed".into()));
        }
        let base_json = serde_json::to_value(&base).map_err(|e| bad("base".into(), e.to_string()))?;
        let mut columns: Vec<String> = Vec::new();
        let mut defaults: Vec<f64> = Vec::new();
        for (bi, block) in desc.blocks.iter().enumerate() {
            if block.parameters.is_empty() {
                return Err(bad(format!("blocks[{bi}].parameters"), "at least one parameter".into()));
            }
            for (pi, p) in block.parameters.iter().enumerate() {
                let field = format!("blocks[{bi}].parameters[{pi}].path");
                let v = get_path(&base_json, &p.path).map_err(|m| bad(field.clone(), format!("`{}`: {m}", p.path)))?;
                let v = v.as_f64().ok_or_else(|| {
                    bad(field.clone(), format!("`{}` is not a number in the base scene (found {v})", p.path))
                })?;
                if !columns.contains(&p.path) {
                    columns.push(p.path.clone());
                    defaults.push(v);
                }
            }
        }
        for g in &desc.group_by {
            if !columns.contains(g) {
                return Err(bad("group_by".into(), format!("`{g}` is not one of the swept parameters {columns:?}")));
            }
        }
        if !desc.outputs.is_empty() {
            let world = crate::sim::World::new(&base, &base_path).map_err(|e| bad("base".into(), e.to_string()))?;
            for (i, o) in desc.outputs.iter().enumerate() {
                if !world.channels().iter().any(|c| c.name == o.channel) {
                    return Err(bad(
                        format!("outputs[{i}].channel"),
                        format!(
                            "`{}` is not a channel of the base scene (`seatlab run BASE --out DIR` lists them in \
                             DIR/channels_index.csv)",
                            o.channel
                        ),
                    ));
                }
            }
        }
        // The run count first, by arithmetic: a design too large is refused before it is expanded.
        let mut total: Option<u64> = Some(0);
        for (bi, block) in desc.blocks.iter().enumerate() {
            let n = design::run_count(&block.design, &block.parameters)
                .map_err(|(field, m)| bad(format!("blocks[{bi}].{field}"), m))?;
            total = total.and_then(|t| n.and_then(|n| t.checked_add(n)));
            if total.is_none_or(|t| t > MAX_RUNS) {
                let count = match n {
                    Some(n) => format!("{n} runs"),
                    None => "more than 2^64 runs".to_owned(),
                };
                return Err(bad(
                    format!("blocks[{bi}].design"),
                    format!("this block expands to {count}; a sweep may have at most {MAX_RUNS} runs in all"),
                ));
            }
        }
        let mut runs = Vec::new();
        for (bi, block) in desc.blocks.iter().enumerate() {
            let rows = design::expand(&block.design, &block.parameters)
                .map_err(|(field, m)| bad(format!("blocks[{bi}].{field}"), m))?;
            for row in rows {
                let mut values = defaults.clone();
                for (p, v) in block.parameters.iter().zip(row) {
                    if let Some(c) = columns.iter().position(|c| *c == p.path) {
                        values[c] = v;
                    }
                }
                runs.push(RunSpec { index: runs.len(), block: bi, values, settling_hash: 0 });
            }
        }
        let mut plan = Self { file: file.to_owned(), desc, base_path, base, columns, runs, hash };
        // Every run's scene is validated, and built as a world wherever the parts that building
        // checks (occupants, seat, belts) differ from a run already built: a bad belt point is
        // refused here, up front, not as a failed row. Each run's settling hash is taken from it.
        let mut built = std::collections::HashSet::new();
        let mut settling_hashes = Vec::with_capacity(plan.runs.len());
        for r in &plan.runs {
            let scene = plan.scene_for(r)?;
            settling_hashes.push(settling_hash(&scene));
            let key = serde_json::to_string(&(&scene.occupants, &scene.seat, &scene.belts, &scene.interior))
                .unwrap_or_default();
            if built.insert(key) {
                crate::sim::World::new(&scene, &plan.base_path).map_err(|e| match e {
                    crate::sim::SimError::Scene(e) => SweepError::Scene(e),
                    other => SweepError::Input {
                        file: plan.file.clone(),
                        field: format!("run {} ({})", r.index, plan.describe(r)),
                        message: other.to_string(),
                    },
                })?;
            }
        }
        for (r, h) in plan.runs.iter_mut().zip(settling_hashes) {
            r.settling_hash = h;
        }
        Ok(plan)
    }

    /// The base scene with a run's values set (validated).
    pub fn scene_for(&self, run: &RunSpec) -> Result<Scene, SweepError> {
        let mut json = serde_json::to_value(&self.base)
            .map_err(|e| SweepError::Io { path: self.base_path.clone(), message: e.to_string() })?;
        for (path, v) in self.columns.iter().zip(&run.values) {
            let slot = get_path_mut(&mut json, path).map_err(|m| SweepError::Input {
                file: self.file.clone(),
                field: path.clone(),
                message: m,
            })?;
            *slot =
                serde_json::Number::from_f64(*v).map(serde_json::Value::Number).ok_or_else(|| SweepError::Input {
                    file: self.file.clone(),
                    field: path.clone(),
                    message: format!("value {v} is not finite"),
                })?;
        }
        let mut scene: Scene = serde_json::from_value(json).map_err(|e| SweepError::Input {
            file: self.file.clone(),
            field: format!("run {}", run.index),
            message: e.to_string(),
        })?;
        scene.name = format!("{}#{}", self.base.name, run.index);
        let label = PathBuf::from(format!("{} (run {}: {})", self.base_path.display(), run.index, self.describe(run)));
        crate::scene::validate(&scene, &label)?;
        Ok(scene)
    }

    /// The sweep's text for [`SOURCE_FILE`]: its description with the base scene by absolute path,
    /// so it can be loaded from the results folder.
    pub fn source_ron(&self) -> String {
        let mut desc = self.desc.clone();
        desc.base = std::path::absolute(&self.base_path).unwrap_or_else(|_| self.base_path.clone());
        let text = ron::ser::to_string_pretty(&desc, ron::ser::PrettyConfig::default())
            .unwrap_or_else(|e| format!("// serialisation failed: {e}"));
        format!("// written by seatlab sweep beside results.csv: the sweep `{}`\n{text}\n", self.file.display())
    }

    /// The plan of the sweep whose results are in `dir` (from its [`SOURCE_FILE`]).
    pub fn load_from_results(dir: &Path) -> Result<Self, SweepError> {
        Self::load(&dir.join(SOURCE_FILE))
    }

    /// `path=value` pairs of a run.
    pub fn describe(&self, run: &RunSpec) -> String {
        self.columns.iter().zip(&run.values).map(|(p, v)| format!("{p}={v}")).collect::<Vec<_>>().join(", ")
    }
}

/// Splits `a.b[2].c` into `["a", "b", "2", "c"]`.
fn path_parts(path: &str) -> Vec<String> {
    path.replace('[', ".").replace(']', "").split('.').filter(|s| !s.is_empty()).map(str::to_owned).collect()
}

fn step<'a>(v: &'a serde_json::Value, part: &str) -> Result<&'a serde_json::Value, String> {
    match v {
        serde_json::Value::Object(m) => m.get(part).ok_or_else(|| {
            format!("no field `{part}` here (fields: {})", m.keys().cloned().collect::<Vec<_>>().join(", "))
        }),
        serde_json::Value::Array(a) => part
            .parse::<usize>()
            .ok()
            .and_then(|i| a.get(i))
            .ok_or_else(|| format!("`{part}` is not an index in [0, {})", a.len())),
        serde_json::Value::Null => Err(format!("`{part}`: the base scene has nothing here (None)")),
        other => Err(format!("`{part}`: cannot go into the value {other}")),
    }
}

fn get_path<'a>(root: &'a serde_json::Value, path: &str) -> Result<&'a serde_json::Value, String> {
    let mut v = root;
    for part in path_parts(path) {
        v = step(v, &part)?;
    }
    Ok(v)
}

fn get_path_mut<'a>(root: &'a mut serde_json::Value, path: &str) -> Result<&'a mut serde_json::Value, String> {
    get_path(root, path)?;
    let mut v = root;
    for part in path_parts(path) {
        v = match v {
            serde_json::Value::Object(m) => m.get_mut(&part).ok_or("missing")?,
            serde_json::Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get_mut(i)).ok_or("missing")?,
            _ => return Err("missing".into()),
        };
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths() {
        assert_eq!(path_parts("belts[0].stiffness_scale"), ["belts", "0", "stiffness_scale"]);
        let v = serde_json::json!({"a": {"b": [1.0, {"c": 2.5}]}});
        assert_eq!(get_path(&v, "a.b[1].c").ok().and_then(|x| x.as_f64()), Some(2.5));
        assert!(get_path(&v, "a.x").err().is_some_and(|e| e.contains("fields: b")));
        assert!(get_path(&v, "a.b[7]").err().is_some_and(|e| e.contains("[0, 2)")));
    }
}
