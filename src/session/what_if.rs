//! "What if ±δ": the scene run at a field's two neighbouring values in the background (one
//! thread each), and each criterion's change per unit of the field (central difference).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, channel};

use super::{RunResult, stream};
use crate::scene::Scene;

/// Sets one numeric field of a scene.
pub type FieldSetter = Arc<dyn Fn(&mut Scene, f64) + Send + Sync>;

/// Relative step of the what-if (of the field's value; at least [`MIN_DELTA`]).
pub const REL_DELTA: f64 = 0.01;
/// Smallest step, in the field's unit.
pub const MIN_DELTA: f64 = 0.1;

/// One criterion's sensitivity.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensitivity {
    /// Criterion name.
    pub criterion: String,
    /// Limit set of the row (rows repeat per set).
    pub limit_set: Option<String>,
    /// Unit of the criterion.
    pub unit: String,
    /// Change of the criterion per unit of the field.
    pub per_unit: f64,
}

/// A what-if in progress or done.
pub struct WhatIf {
    /// Key of the field (the panel's).
    pub key: String,
    /// Label of the field (with its unit).
    pub label: String,
    /// The field's value.
    pub value: f64,
    /// The step δ.
    pub delta: f64,
    /// The scene it was asked for (a what-if of an older scene is stale).
    scene: Scene,
    rx: Receiver<(usize, RunResult)>,
    cancel: Arc<AtomicBool>,
    /// The runs at value − δ and value + δ, as they finish.
    pub runs: [Option<RunResult>; 2],
    /// Why a side could not run (its value is out of range).
    pub refused: Option<String>,
}

impl Drop for WhatIf {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

impl WhatIf {
    /// Starts the two runs of `scene` with `set(value ∓ δ)`.
    pub fn start(scene: &Scene, path: PathBuf, key: &str, label: &str, value: f64, set: &FieldSetter) -> Self {
        let delta = (value.abs() * REL_DELTA).max(MIN_DELTA);
        let (tx, rx) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let mut refused = None;
        for (side, v) in [(0usize, value - delta), (1, value + delta)] {
            let mut s = scene.clone();
            set(&mut s, v);
            if let Err(e) = crate::scene::validate(&s, &path) {
                refused = Some(format!("{label} = {v}: {e}"));
                continue;
            }
            let (tx, cancel, path) = (tx.clone(), cancel.clone(), path.clone());
            std::thread::spawn(move || {
                if let Some(r) = stream::simulate_streaming(&s, &path, &cancel, None, None) {
                    let _ = tx.send((side, r));
                }
            });
        }
        Self {
            key: key.to_owned(),
            label: label.to_owned(),
            value,
            delta,
            scene: scene.clone(),
            rx,
            cancel,
            runs: [None, None],
            refused,
        }
    }

    /// Whether it was asked for `scene` (else it is stale).
    pub fn of_scene(&self, scene: &Scene) -> bool {
        self.scene == *scene
    }

    /// Whether this what-if is for `key` at `value` of `scene`.
    pub fn is_for(&self, key: &str, value: f64, scene: &Scene) -> bool {
        self.key == key && self.value == value && self.scene == *scene
    }

    /// Takes finished runs; true when one arrived.
    pub fn poll(&mut self) -> bool {
        let mut got = false;
        while let Ok((side, r)) = self.rx.try_recv() {
            self.runs[side] = Some(r);
            got = true;
        }
        got
    }

    /// Whether both runs are in (or one was refused and the other is in).
    pub fn done(&self) -> bool {
        self.runs.iter().all(Option::is_some)
    }

    /// Each criterion's change per unit of the field: (minus, plus) central difference over 2δ.
    pub fn sensitivities(&self) -> Vec<Sensitivity> {
        let [Some(lo), Some(hi)] = &self.runs else { return Vec::new() };
        let (Some(lo), Some(hi)) = (&lo.report, &hi.report) else { return Vec::new() };
        // Same scene structure: the rows pair up in order (a criterion repeats per side or part).
        lo.rows
            .iter()
            .zip(&hi.rows)
            .filter(|(a, b)| a.criterion == b.criterion && a.limit_set == b.limit_set)
            .map(|(a, b)| Sensitivity {
                criterion: a.criterion.clone(),
                limit_set: a.limit_set.clone(),
                unit: a.unit.clone(),
                per_unit: (b.value - a.value) / (2.0 * self.delta),
            })
            .collect()
    }
}
