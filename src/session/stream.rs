//! Runs streamed as they are computed: settling progress, then blocks of frames and samples
//! from the run driver, then the finished run; a shared flag cancels a superseded run.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::Instant;

use super::{FRAME_STEP_S, RunResult, curves_and_criteria};
use crate::criteria::ChannelTable;
use crate::frame::{Frame, History};
use crate::run::driver::ObserverError;
use crate::run::driver::{self, Observer};
use crate::scene::Scene;
use crate::sim::World;

/// Crash steps per streamed block (5 ms at the default 0.1 ms step).
pub const BLOCK_STEPS: usize = 50;

/// What a streaming run sends.
#[derive(Debug)]
pub enum RunMsg {
    /// Settling, this fraction of its longest allowed duration done.
    Settling(f64),
    /// The crash has started: channel names and sample period.
    Started {
        /// Channel names, in sample order.
        names: Vec<String>,
        /// Sample period, s.
        dt_s: f64,
        /// Crash duration, s.
        duration_s: f64,
    },
    /// The next block: frames (every [`FRAME_STEP_S`]) and samples (one row per step).
    Block {
        /// New frames with trail and running peaks.
        frames: Vec<Frame>,
        /// New samples, one row per step.
        rows: Vec<Vec<f64>>,
        /// Crash time computed so far, s.
        front_s: f64,
    },
    /// The finished run with its criteria (also a run that ended early on divergence).
    Done(Box<RunResult>),
    /// The run was cancelled (superseded) and sends nothing more.
    Cancelled,
}

/// Frames, samples and their pending block.
struct StreamObserver<'a> {
    history: History,
    every: usize,
    frames: Vec<Frame>,
    columns: Vec<Vec<f64>>,
    pending_frames: Vec<Frame>,
    pending_rows: Vec<Vec<f64>>,
    tx: Option<&'a Sender<RunMsg>>,
    cancel: &'a AtomicBool,
    dt_s: f64,
}

impl StreamObserver<'_> {
    fn flush(&mut self, front_s: f64) {
        let Some(tx) = self.tx else { return };
        if self.pending_rows.is_empty() && self.pending_frames.is_empty() {
            return;
        }
        let msg = RunMsg::Block {
            frames: std::mem::take(&mut self.pending_frames),
            rows: std::mem::take(&mut self.pending_rows),
            front_s,
        };
        // Nobody listens any more: stop computing.
        if tx.send(msg).is_err() {
            self.cancel.store(true, Ordering::Relaxed);
        }
    }
}

impl Observer for StreamObserver<'_> {
    fn state(&mut self, k: usize, world: &World) -> Result<(), ObserverError> {
        // A whole frame only every `every` steps; the trail needs the head centre every step.
        self.history.push_head_center(self.history.head_body().and_then(|h| world.body_center_f32(h)));
        if k % self.every == 0 {
            let f = self.history.decorate(&world.frame());
            if self.tx.is_some() {
                self.pending_frames.push(f.clone());
            }
            self.frames.push(f);
        }
        Ok(())
    }

    fn sample(&mut self, k: usize, _t_s: f64, world: &World) -> Result<(), ObserverError> {
        let s = world.sample();
        self.history.push_sample(s);
        if self.columns.len() != s.len() {
            self.columns.resize(s.len(), Vec::new());
        }
        for (c, v) in self.columns.iter_mut().zip(s) {
            c.push(*v);
        }
        if self.tx.is_some() {
            self.pending_rows.push(s.to_vec());
            if (k + 1) % BLOCK_STEPS == 0 {
                self.flush(k as f64 * self.dt_s);
            }
        }
        Ok(())
    }

    fn finish(&mut self, steps_done: usize, _world: &World) -> Result<(), ObserverError> {
        self.flush(steps_done as f64 * self.dt_s);
        Ok(())
    }
}

/// The last settled world of a session, by [`settling_key`](crate::sim::settling_key), with the
/// headrest it settled against: an edit that does not change the settling (belts, pulse, headrest
/// law, duration) starts its crash from a duplicate, bit for bit what it would settle to itself.
pub type SettledSlot = Arc<std::sync::Mutex<Option<(String, World, Option<crate::scene::HeadrestDesc>)>>>;

/// A world ready for the crash: from the slot when the settling is the same, else built and
/// settled (without belts, which act only after t = 0) and kept in the slot.
fn settled_world(
    scene: &Scene,
    path: &Path,
    cancel: &Arc<AtomicBool>,
    tx: Option<&Sender<RunMsg>>,
    slot: Option<&SettledSlot>,
) -> Result<World, crate::sim::SimError> {
    let key = crate::sim::settling_key(scene);
    let headrest = scene.seat.as_ref().and_then(|s| s.headrest.clone());
    let cached = slot.and_then(|s| {
        let guard = s.lock().ok()?;
        let (k, w, h) = guard.as_ref()?;
        (*k == key && !(w.headrest_loaded_while_settling() && *h != headrest)).then(|| w.duplicate())
    });
    let mut world = match cached {
        Some(w) => w,
        None => {
            let mut bare = scene.clone();
            bare.belts.clear();
            let mut w = World::new(&bare, path)?;
            w.set_cancel(cancel.clone());
            let mut last_sent = -1.0;
            w.settle(|f| {
                if let Some(tx) = tx {
                    if f - last_sent >= 0.02 {
                        last_sent = f;
                        let _ = tx.send(RunMsg::Settling(f));
                    }
                }
            })?;
            if let Some(s) = slot {
                if let Ok(mut g) = s.lock() {
                    *g = Some((key, w.duplicate(), headrest));
                }
            }
            w
        }
    };
    world.set_cancel(cancel.clone());
    world.apply_crash_settings(scene, path)?;
    Ok(world)
}

/// Simulates `scene` (settle, crash) through the run driver, keeping frames every millisecond
/// and every sample; with `tx`, streams progress and blocks as it goes; with `slot`, reuses the
/// settled world of an edit that kept the settling. `cancel` stops it at the next step (then it
/// returns None and sends [`RunMsg::Cancelled`]).
pub fn simulate_streaming(
    scene: &Scene,
    path: &Path,
    cancel: &Arc<AtomicBool>,
    tx: Option<&Sender<RunMsg>>,
    slot: Option<&SettledSlot>,
) -> Option<RunResult> {
    let start = Instant::now();
    let mut out = RunResult { source: scene.name.clone(), ..RunResult::default() };
    let cancelled = || {
        if let Some(tx) = tx {
            let _ = tx.send(RunMsg::Cancelled);
        }
        None
    };
    let mut world = match settled_world(scene, path, cancel, tx, slot) {
        Ok(w) => w,
        Err(crate::sim::SimError::Cancelled { .. }) => return cancelled(),
        Err(e) => {
            out.error = Some(e.to_string());
            return Some(out);
        }
    };
    let steps = driver::crash_steps(&world);
    let dt_s = world.dt_s();
    if let Some(tx) = tx {
        let names = world.channels().iter().map(|c| c.name.clone()).collect();
        let _ = tx.send(RunMsg::Started { names, dt_s, duration_s: world.duration_s() });
    }
    let names: Vec<&str> = world.channels().iter().map(|c| c.name.as_str()).collect();
    let mut obs = StreamObserver {
        history: History::new(world.body_names(), &names),
        every: ((FRAME_STEP_S / dt_s).round() as usize).max(1),
        frames: Vec::new(),
        columns: vec![Vec::with_capacity(steps + 1); names.len()],
        pending_frames: Vec::new(),
        pending_rows: Vec::new(),
        tx,
        cancel,
        dt_s,
    };
    match driver::drive(&mut world, steps, &mut [&mut obs]) {
        Ok(d) => match d.error {
            Some(crate::sim::SimError::Cancelled { .. }) => return cancelled(),
            e => out.error = e.map(|e| e.to_string()),
        },
        Err(e) => out.error = Some(e.to_string()),
    }
    out.frames = std::mem::take(&mut obs.frames);
    let table = ChannelTable {
        dt_s,
        t0_s: 0.0,
        names: world.channels().iter().map(|c| c.name.clone()).collect(),
        columns: std::mem::take(&mut obs.columns),
    };
    (out.series, out.report, out.occupants) = curves_and_criteria(Some(scene), &table);
    out.table = Some(table);
    out.elapsed_s = start.elapsed().as_secs_f64();
    Some(out)
}
