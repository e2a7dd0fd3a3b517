//! Settled worlds shared between runs: each settling configuration settles once and every run that shares it starts from a bit-exact duplicate (what it would settle to itself).

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

use super::{Report, RunError, RunOptions, run_scene, run_settled};
use crate::scene::Scene;
use crate::sim::{SettleReport, World, settling_key};

/// A settled world, the report of its settling and the headrest law it settled with.
type Settled = Result<(World, SettleReport, Option<crate::scene::HeadrestDesc>), String>;

/// Settled worlds by [`settling_key`]: each settling configuration of a sweep settles once and
/// every run that shares it starts from a duplicate (bit for bit what it would settle to itself).
#[derive(Default)]
pub struct SettleCache {
    slots: Mutex<HashMap<String, Arc<Mutex<Option<Settled>>>>>,
}

impl SettleCache {
    /// Runs `scene`, settling it or starting from the settled world of its settling key.
    pub fn run(&self, scene: &Scene, path: &Path, opts: &RunOptions<'_>) -> Result<Report, String> {
        let slot = match self.slots.lock() {
            Ok(mut m) => m.entry(settling_key(scene)).or_default().clone(),
            Err(_) => return run_scene(scene, path, opts, |_, _| {}).map_err(|e| e.to_string()),
        };
        let Ok(mut guard) = slot.lock() else {
            return run_scene(scene, path, opts, |_, _| {}).map_err(|e| e.to_string());
        };
        let settled = guard.get_or_insert_with(|| {
            // Belts act only after t = 0: the settling world is built without them, so a run's
            // bad belt point is that run's error, not its neighbours'.
            let mut bare = scene.clone();
            bare.belts.clear();
            let mut w = World::new(&bare, path).map_err(|e| RunError::from(e).to_string())?;
            let report = w.settle(|_| {}).map_err(|e| RunError::from(e).to_string())?;
            Ok((w, report, scene.seat.as_ref().and_then(|s| s.headrest.clone())))
        });
        let (mut world, report) = match settled {
            Ok((w, r, headrest)) => {
                let same_headrest = scene.seat.as_ref().and_then(|s| s.headrest.as_ref()) == headrest.as_ref();
                if w.headrest_loaded_while_settling() && !same_headrest {
                    drop(guard);
                    return run_scene(scene, path, opts, |_, _| {}).map_err(|e| e.to_string());
                }
                (w.duplicate(), r.clone())
            }
            Err(e) => return Err(e.clone()),
        };
        drop(guard);
        world.apply_crash_settings(scene, path).map_err(|e| RunError::from(e).to_string())?;
        run_settled(world, report, scene, opts, |_, _| {}).map_err(|e| e.to_string())
    }
}
