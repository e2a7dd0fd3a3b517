//! Settled worlds shared between runs: each settling configuration settles once and every run that shares it starts from a bit-exact duplicate (what it would settle to itself).

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::{Report, RunError, RunOptions, run_scene, run_settled};
use crate::scene::Scene;
use crate::sim::{SettleReport, World, settling_key, settling_key_with_headrest_place};

/// A settled world and the report of its settling.
type Settled = Result<(World, SettleReport), String>;

/// Settled worlds by [`settling_key`] (and, for headrests the head reaches, by
/// [`settling_key_with_headrest_place`]): each settling configuration of a sweep settles once and
/// every run that shares it starts from a duplicate (bit for bit what it would settle to itself).
#[derive(Default)]
pub struct SettleCache {
    slots: Mutex<HashMap<String, Arc<Mutex<Option<Settled>>>>>,
    /// Settlings done so far, the cache's own and those of runs that fit none of its worlds.
    settlings: AtomicUsize,
}

impl SettleCache {
    /// Runs `scene`, settling it or starting from a settled world it fits
    /// ([`World::settling_fits`]): first the one of its [`settling_key`], else the one that also
    /// has its headrest's place, else (a headrest the head loaded, with another law) its own.
    pub fn run(&self, scene: &Scene, path: &Path, opts: &RunOptions<'_>) -> Result<Report, String> {
        let (loose, placed) = (settling_key(scene), settling_key_with_headrest_place(scene));
        let keys = if loose == placed { vec![loose] } else { vec![loose, placed] };
        for key in keys {
            match self.settled(key, scene, path) {
                Some(Ok((mut world, report))) => {
                    world.apply_crash_settings(scene, path).map_err(|e| RunError::from(e).to_string())?;
                    return run_settled(world, report, scene, opts, |_, _| {}).map_err(|e| e.to_string());
                }
                Some(Err(e)) => return Err(e),
                None => {}
            }
        }
        self.settlings.fetch_add(1, Ordering::Relaxed);
        run_scene(scene, path, opts, |_, _| {}).map_err(|e| e.to_string())
    }

    /// How many times the runs so far settled (a sweep of n runs needs between 1 and n).
    pub fn settlings(&self) -> usize {
        self.settlings.load(Ordering::Relaxed)
    }

    /// A duplicate of the world settled under `key` (settled from `scene` if it is the first
    /// there) and its report, if `scene` fits it; None if it does not (or a lock was poisoned).
    fn settled(&self, key: String, scene: &Scene, path: &Path) -> Option<Settled> {
        let slot = self.slots.lock().ok()?.entry(key).or_default().clone();
        let mut guard = slot.lock().ok()?;
        let settled = guard.get_or_insert_with(|| {
            // Belts act only after t = 0: the settling world is built without them, so a run's
            // bad belt point is that run's error, not its neighbours'.
            self.settlings.fetch_add(1, Ordering::Relaxed);
            let mut bare = scene.clone();
            bare.belts.clear();
            let mut w = World::new(&bare, path).map_err(|e| RunError::from(e).to_string())?;
            let report = w.settle(|_| {}).map_err(|e| RunError::from(e).to_string())?;
            Ok((w, report))
        });
        match settled {
            Ok((w, r)) => w.settling_fits(scene).then(|| Ok((w.duplicate(), r.clone()))),
            Err(e) => Some(Err(e.clone())),
        }
    }
}
