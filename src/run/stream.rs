//! Runs streamed as they are computed: settling progress, the channel names, blocks of frames and
//! samples from the run driver, the finished frames and channels; a shared flag cancels a run at
//! its next step, and a settled world is reused by runs that keep the settling.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::driver::{self, Observer, ObserverError};
use crate::criteria::ChannelTable;
use crate::frame::{Frame, History};
use crate::scene::Scene;
use crate::sim::World;

/// Crash steps per streamed block (5 ms at the default 0.1 ms step).
pub const BLOCK_STEPS: usize = 50;

/// Frames are kept every this many seconds of crash time.
pub const FRAME_STEP_S: f64 = 1e-3;

/// What a streaming run reports as it goes.
#[derive(Debug)]
pub enum StreamEvent {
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
}

/// How a streamed run ended.
#[derive(Debug)]
pub enum StreamEnd {
    /// It ran (to its end, or to a divergence named in `error`): every frame and sample.
    Done {
        /// Frames every [`FRAME_STEP_S`].
        frames: Vec<Frame>,
        /// Every sample.
        table: ChannelTable,
        /// What ended it early.
        error: Option<String>,
    },
    /// It could not start (bad scene, no settling).
    Failed(String),
    /// It was cancelled.
    Cancelled,
}

/// Receives the events of a streamed run; returns false when nobody listens any more (the run
/// then stops).
pub type Emit<'a> = &'a mut dyn FnMut(StreamEvent) -> bool;

/// Frames, samples and their pending block.
struct StreamObserver<'a, 'e> {
    history: History,
    every: usize,
    frames: Vec<Frame>,
    columns: Vec<Vec<f64>>,
    pending_frames: Vec<Frame>,
    pending_rows: Vec<Vec<f64>>,
    emit: Option<Emit<'e>>,
    cancel: &'a AtomicBool,
    dt_s: f64,
}

impl StreamObserver<'_, '_> {
    fn flush(&mut self, front_s: f64) {
        let Some(emit) = self.emit.as_mut() else { return };
        if self.pending_rows.is_empty() && self.pending_frames.is_empty() {
            return;
        }
        let event = StreamEvent::Block {
            frames: std::mem::take(&mut self.pending_frames),
            rows: std::mem::take(&mut self.pending_rows),
            front_s,
        };
        // Nobody listens any more: stop computing.
        if !emit(event) {
            self.cancel.store(true, Ordering::Relaxed);
        }
    }
}

impl Observer for StreamObserver<'_, '_> {
    fn state(&mut self, k: usize, world: &World) -> Result<(), ObserverError> {
        // A whole frame only every `every` steps; the trail needs the head centre every step.
        self.history.push_head_center(self.history.head_body().and_then(|h| world.body_center_f32(h)));
        if k % self.every == 0 {
            let f = self.history.decorate(&world.frame());
            if self.emit.is_some() {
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
        if self.emit.is_some() {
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

/// The last settled world of a session, by [`settling_key`](crate::sim::settling_key): an edit
/// that does not change the settling (belts, pulse, duration, a headrest the head stays clear of:
/// [`World::settling_fits`]) starts its crash from a duplicate, bit for bit what it would settle
/// to itself.
pub type SettledSlot = Arc<std::sync::Mutex<Option<(String, World)>>>;

/// A world ready for the crash: from the slot when the settling is the same, else built and
/// settled (without belts, which act only after t = 0) and kept in the slot.
fn settled_world(
    scene: &Scene,
    path: &Path,
    cancel: &Arc<AtomicBool>,
    emit: &mut Option<Emit<'_>>,
    slot: Option<&SettledSlot>,
) -> Result<World, crate::sim::SimError> {
    let key = crate::sim::settling_key(scene);
    let cached = slot.and_then(|s| {
        let guard = s.lock().ok()?;
        let (k, w) = guard.as_ref()?;
        (*k == key && w.settling_fits(scene)).then(|| w.duplicate())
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
                if let Some(emit) = emit.as_mut() {
                    if f - last_sent >= 0.02 {
                        last_sent = f;
                        if !emit(StreamEvent::Settling(f)) {
                            cancel.store(true, Ordering::Relaxed);
                        }
                    }
                }
            })?;
            if let Some(s) = slot {
                if let Ok(mut g) = s.lock() {
                    *g = Some((key, w.duplicate()));
                }
            }
            w
        }
    };
    world.set_cancel(cancel.clone());
    world.apply_crash_settings(scene, path)?;
    Ok(world)
}

/// Simulates `scene` (settle, crash) through the run driver, keeping frames every
/// [`FRAME_STEP_S`] and every sample; with `emit`, reports progress and blocks as it goes; with
/// `slot`, reuses the settled world of a run that kept the settling. `cancel` stops it at the next
/// step.
pub fn stream_run(
    scene: &Scene,
    path: &Path,
    cancel: &Arc<AtomicBool>,
    mut emit: Option<Emit<'_>>,
    slot: Option<&SettledSlot>,
) -> StreamEnd {
    let mut world = match settled_world(scene, path, cancel, &mut emit, slot) {
        Ok(w) => w,
        Err(crate::sim::SimError::Cancelled { .. }) => return StreamEnd::Cancelled,
        Err(e) => return StreamEnd::Failed(e.to_string()),
    };
    let steps = driver::crash_steps(&world);
    let dt_s = world.dt_s();
    if let Some(emit) = emit.as_mut() {
        let names = world.channels().iter().map(|c| c.name.clone()).collect();
        if !emit(StreamEvent::Started { names, dt_s, duration_s: world.duration_s() }) {
            return StreamEnd::Cancelled;
        }
    }
    let names: Vec<&str> = world.channels().iter().map(|c| c.name.as_str()).collect();
    let mut obs = StreamObserver {
        history: History::new(world.body_names(), &names),
        every: ((FRAME_STEP_S / dt_s).round() as usize).max(1),
        frames: Vec::new(),
        columns: vec![Vec::with_capacity(steps + 1); names.len()],
        pending_frames: Vec::new(),
        pending_rows: Vec::new(),
        emit,
        cancel,
        dt_s,
    };
    let error = match driver::drive(&mut world, steps, &mut [&mut obs]) {
        Ok(d) => match d.error {
            Some(crate::sim::SimError::Cancelled { .. }) => return StreamEnd::Cancelled,
            e => e.map(|e| e.to_string()),
        },
        Err(e) => Some(e.to_string()),
    };
    let table = ChannelTable {
        dt_s,
        t0_s: 0.0,
        names: world.channels().iter().map(|c| c.name.clone()).collect(),
        columns: std::mem::take(&mut obs.columns),
    };
    StreamEnd::Done { frames: std::mem::take(&mut obs.frames), table, error }
}
