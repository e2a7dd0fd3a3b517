//! A sweep's results folder opened in the app: its runs, the Pearson r of each parameter with each criterion, and each run's scene rebuilt from the sweep file written beside the results (on a worker).

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, TryRecvError};

use crate::scene::Scene;
use crate::sweep::{Plan, ResultsTable};

/// Where the sweep file that rebuilds a run's scene stands.
enum PlanSlot {
    /// Read and checked on a worker thread (every run's scene is validated).
    Loading(Receiver<Result<Plan, String>>),
    Ready(Box<Plan>),
    Failed(String),
}

/// An opened sweep results folder.
pub struct SweepView {
    /// The folder.
    pub dir: PathBuf,
    /// `results.csv`.
    pub table: ResultsTable,
    /// Criterion (and output) columns, in the table's order.
    pub criteria: Vec<String>,
    /// Pearson r over all successful runs, `r[parameter][criterion]` (None: a side is constant).
    pub r: Vec<Vec<Option<f64>>>,
    /// The scatter's parameter (index into `table.parameters`).
    pub x_parameter: usize,
    /// The scatter's criterion (index into `criteria`).
    pub y_criterion: usize,
    /// The run last opened from the viewer.
    pub selected: Option<usize>,
    plan: PlanSlot,
}

impl SweepView {
    /// Reads `dir/results.csv` and starts reading the sweep file beside it.
    pub fn open(dir: &Path) -> Result<Self, String> {
        let results = dir.join("results.csv");
        let table = ResultsTable::from_csv(&results).map_err(|e| e.to_string())?;
        let criteria = table.criterion_names();
        let corr = table.correlations();
        let r: Vec<Vec<Option<f64>>> = table
            .parameters
            .iter()
            .map(|p| {
                criteria
                    .iter()
                    .map(|c| {
                        corr.iter()
                            .find(|x| x.group == "all" && &x.parameter == p && &x.criterion == c)
                            .and_then(|x| x.r)
                    })
                    .collect()
            })
            .collect();
        let source = dir.join(crate::sweep::SOURCE_FILE);
        let plan = if source.is_file() {
            let (tx, rx) = std::sync::mpsc::channel();
            let d = dir.to_owned();
            std::thread::spawn(move || {
                let _ = tx.send(Plan::load_from_results(&d).map_err(|e| e.to_string()));
            });
            PlanSlot::Loading(rx)
        } else {
            PlanSlot::Failed(format!(
                "{}: no {} (written by seatlab sweep since this version): runs can be shown only from their recordings",
                dir.display(),
                crate::sweep::SOURCE_FILE
            ))
        };
        // The scatter starts on the criterion most strongly correlated with any parameter.
        let mut best = (0, 0, -1.0);
        for (pi, row) in r.iter().enumerate() {
            for (ci, v) in row.iter().enumerate() {
                if let Some(v) = v.filter(|v| v.abs() > best.2) {
                    best = (pi, ci, v.abs());
                }
            }
        }
        Ok(Self {
            dir: dir.to_owned(),
            table,
            criteria,
            r,
            x_parameter: best.0,
            y_criterion: best.1,
            selected: None,
            plan,
        })
    }

    /// Takes the sweep file's plan when the worker has read it.
    pub fn poll(&mut self) {
        if let PlanSlot::Loading(rx) = &self.plan {
            self.plan = match rx.try_recv() {
                Ok(Ok(p)) => PlanSlot::Ready(Box::new(p)),
                Ok(Err(e)) => PlanSlot::Failed(e),
                Err(TryRecvError::Empty) => return,
                Err(TryRecvError::Disconnected) => PlanSlot::Failed("the sweep file reader stopped".into()),
            };
        }
    }

    /// Whether the sweep file is still being read.
    pub fn loading(&self) -> bool {
        matches!(self.plan, PlanSlot::Loading(_))
    }

    /// Why runs cannot be rebuilt from the sweep file, if they cannot.
    pub fn plan_error(&self) -> Option<&str> {
        match &self.plan {
            PlanSlot::Failed(e) => Some(e),
            _ => None,
        }
    }

    /// (parameter value, criterion value, run index) of every run that has the criterion.
    pub fn scatter(&self, parameter: usize, criterion: usize) -> Vec<(f64, f64, usize)> {
        let Some(c) = self.criteria.get(criterion) else { return Vec::new() };
        self.table.rows.iter().filter_map(|r| Some((*r.values.get(parameter)?, *r.criteria.get(c)?, r.index))).collect()
    }

    /// Run `index`'s recording, when the sweep recorded its runs.
    pub fn recording(&self, index: usize) -> Option<PathBuf> {
        Some(self.dir.join(format!("runs/run_{index:04}.mcap"))).filter(|p| p.is_file())
    }

    /// Run `index`'s scene, the base scene (as its file holds it), the base scene's path
    /// (relative files resolve from there) and the run's `path=value` pairs.
    pub fn scene_for(&self, index: usize) -> Result<(Scene, Scene, PathBuf, String), String> {
        let plan = match &self.plan {
            PlanSlot::Ready(p) => p,
            PlanSlot::Loading(_) => return Err("the sweep file is still being read".into()),
            PlanSlot::Failed(e) => return Err(e.clone()),
        };
        let run = plan.runs.iter().find(|r| r.index == index).ok_or_else(|| format!("no run {index} in the sweep"))?;
        let scene = plan.scene_for(run).map_err(|e| e.to_string())?;
        Ok((scene, plan.base.clone(), plan.base_path.clone(), plan.describe(run)))
    }
}
