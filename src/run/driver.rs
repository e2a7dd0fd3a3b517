//! The one run driver: steps a settled world and hands each state and sample to observers (channel table, peaks, CSV, recorder, frames, progress), for `run`, `render`, the session, sweeps and rigs alike.

use crate::criteria::ChannelTable;
use crate::frame::{Frame, History};
use crate::sim::{SimError, World};

/// Why an observer stopped the run.
pub type ObserverError = super::RunError;

/// Something that watches a run step by step. Step k goes from t_k to t_k+1: `state(k)` sees the
/// world at t_k before the step, `sample(k, t_k)` the sample the step produced (stamped t_k),
/// and `finish(n)` the state after the last step taken (n steps).
pub trait Observer {
    /// The state at t_k, before step k (k = 0..=steps; the last one after the final step).
    fn state(&mut self, _k: usize, _world: &World) -> Result<(), ObserverError> {
        Ok(())
    }
    /// The sample of step k, stamped `t_s` = t_k.
    fn sample(&mut self, _k: usize, _t_s: f64, _world: &World) -> Result<(), ObserverError> {
        Ok(())
    }
    /// The run ended after `steps_done` steps (fewer than asked when it diverged).
    fn finish(&mut self, _steps_done: usize, _world: &World) -> Result<(), ObserverError> {
        Ok(())
    }
}

/// How a drive ended.
#[derive(Debug)]
pub struct Driven {
    /// Steps taken.
    pub steps_done: usize,
    /// The divergence that ended it early, if any.
    pub error: Option<SimError>,
}

/// Steps of a whole crash phase.
pub fn crash_steps(world: &World) -> usize {
    (world.duration_s() / world.dt_s()).round() as usize
}

/// Steps `world` `steps` times, calling every observer in order. A divergence ends the run
/// (`Driven::error`); an observer's error ends it and is returned.
pub fn drive(world: &mut World, steps: usize, observers: &mut [&mut dyn Observer]) -> Result<Driven, ObserverError> {
    let mut done = 0;
    let mut error = None;
    for k in 0..steps {
        for o in observers.iter_mut() {
            o.state(k, world)?;
        }
        let t = world.time_s();
        if let Err(e) = world.step() {
            error = Some(e);
            break;
        }
        done += 1;
        for o in observers.iter_mut() {
            o.sample(k, t, world)?;
        }
    }
    if error.is_none() {
        for o in observers.iter_mut() {
            o.state(steps, world)?;
        }
    }
    for o in observers.iter_mut() {
        o.finish(done, world)?;
    }
    Ok(Driven { steps_done: done, error })
}

/// Every sample as a table (t0 = 0). Samples are kept one after another as they come (one copy
/// per step) and turned into columns once, at the end.
#[derive(Default)]
pub struct TableObserver {
    /// Channels per sample (0 until the first sample).
    width: usize,
    /// The samples, one row of `width` values per step.
    rows: Vec<f64>,
    /// Each sample's time stamp, s.
    times_s: Vec<f64>,
}

/// A channel's largest value and its time, then its smallest and its time (the first sample
/// where each was reached; NaN samples never count).
pub type ChannelPeaks = (f64, f64, f64, f64);

impl TableObserver {
    /// An empty table with room for `steps` samples.
    pub fn with_capacity(world: &World, steps: usize) -> Self {
        let width = world.channels().len();
        Self { width, rows: Vec::with_capacity(steps * width), times_s: Vec::with_capacity(steps) }
    }

    /// The table of `world`'s channels.
    pub fn into_table(self, world: &World) -> ChannelTable {
        self.into_table_and_peaks(world).0
    }

    /// The table of `world`'s channels and every channel's peaks, found while its column is
    /// gathered (sample by sample in time order, as a running maximum and minimum would).
    pub fn into_table_and_peaks(self, world: &World) -> (ChannelTable, Vec<ChannelPeaks>) {
        let n = self.rows.len().checked_div(self.width).unwrap_or(0);
        let mut peaks = Vec::with_capacity(self.width);
        let columns = (0..self.width)
            .map(|c| {
                let mut p = (f64::NEG_INFINITY, 0.0, f64::INFINITY, 0.0);
                let column = (0..n)
                    .map(|k| {
                        let v = self.rows[k * self.width + c];
                        if v > p.0 {
                            (p.0, p.1) = (v, self.times_s[k]);
                        }
                        if v < p.2 {
                            (p.2, p.3) = (v, self.times_s[k]);
                        }
                        v
                    })
                    .collect();
                peaks.push(p);
                column
            })
            .collect();
        let table = ChannelTable {
            dt_s: world.dt_s(),
            t0_s: 0.0,
            names: world.channels().iter().map(|c| c.name.clone()).collect(),
            columns,
        };
        (table, peaks)
    }
}

impl Observer for TableObserver {
    fn sample(&mut self, _k: usize, t_s: f64, world: &World) -> Result<(), ObserverError> {
        let sample = world.sample();
        if self.rows.is_empty() {
            self.width = sample.len();
        }
        debug_assert_eq!(sample.len(), self.width, "a world's channel count is fixed");
        self.rows.extend_from_slice(sample);
        self.times_s.push(t_s);
        Ok(())
    }
}

/// Frames with the head trail and running peaks, kept at the steps asked for.
pub struct FramesObserver {
    history: History,
    keep: Box<dyn FnMut(usize) -> bool + Send>,
    /// Kept frames with their step.
    pub frames: Vec<(usize, Frame)>,
}

impl FramesObserver {
    /// Keeps the frame of every step `keep` accepts.
    pub fn new(world: &World, keep: impl FnMut(usize) -> bool + Send + 'static) -> Self {
        let names: Vec<&str> = world.channels().iter().map(|c| c.name.as_str()).collect();
        Self { history: History::new(world.body_names(), &names), keep: Box::new(keep), frames: Vec::new() }
    }
}

impl Observer for FramesObserver {
    fn state(&mut self, k: usize, world: &World) -> Result<(), ObserverError> {
        // A whole frame only where one is kept; the trail needs the head centre every step.
        self.history.push_head_center(self.history.head_body().and_then(|h| world.body_center_f32(h)));
        if (self.keep)(k) {
            let frame = world.frame();
            self.frames.push((k, self.history.decorate(&frame)));
        }
        Ok(())
    }
    fn sample(&mut self, _k: usize, _t_s: f64, world: &World) -> Result<(), ObserverError> {
        self.history.push_sample(world.sample());
        Ok(())
    }
}

/// Calls a function with the crash-phase fraction done, every 100 steps.
pub struct ProgressObserver<F: FnMut(f64)> {
    steps: usize,
    f: F,
}

impl<F: FnMut(f64)> ProgressObserver<F> {
    /// Reports `k / steps` to `f`.
    pub fn new(steps: usize, f: F) -> Self {
        Self { steps, f }
    }
}

impl<F: FnMut(f64)> Observer for ProgressObserver<F> {
    fn sample(&mut self, k: usize, _t_s: f64, _world: &World) -> Result<(), ObserverError> {
        if k % 100 == 0 {
            (self.f)(k as f64 / self.steps as f64);
        }
        Ok(())
    }
}

/// Builds and settles a scene's world.
pub fn settled(
    scene: &crate::scene::Scene,
    path: &std::path::Path,
    progress: impl FnMut(f64),
) -> Result<(World, crate::sim::SettleReport), SimError> {
    let mut world = World::new(scene, path)?;
    let report = world.settle(progress)?;
    Ok((world, report))
}

/// Simulates `scene` to the latest of `times_s` (crash time, nearest step) and returns the frames
/// there, each with the head trail up to its time.
pub fn frames_at(scene: &crate::scene::Scene, path: &std::path::Path, times_s: &[f64]) -> Result<Vec<Frame>, SimError> {
    frames_through(scene, path, times_s, false).map(|(f, _)| f)
}

/// The frames at `times_s` as [`frames_at`], and the whole run's channel table (the run goes on
/// to its end).
pub fn frames_and_table_at(
    scene: &crate::scene::Scene,
    path: &std::path::Path,
    times_s: &[f64],
) -> Result<(Vec<Frame>, ChannelTable), SimError> {
    let (frames, table) = frames_through(scene, path, times_s, true)?;
    Ok((frames, table.unwrap_or_default()))
}

fn frames_through(
    scene: &crate::scene::Scene,
    path: &std::path::Path,
    times_s: &[f64],
    whole_run: bool,
) -> Result<(Vec<Frame>, Option<ChannelTable>), SimError> {
    let (mut world, _) = settled(scene, path, |_| {})?;
    let dt = world.dt_s();
    let last = times_s.iter().copied().fold(0.0, f64::max).min(world.duration_s());
    let steps = if whole_run { crash_steps(&world) } else { (last / dt).round() as usize };
    let wanted: Vec<usize> = times_s.iter().map(|t| ((t.min(last)) / dt).round() as usize).collect();
    let keep = wanted.clone();
    let mut frames = FramesObserver::new(&world, move |k| keep.contains(&k));
    let mut table = TableObserver::with_capacity(&world, if whole_run { steps + 1 } else { 0 });
    let mut observers: Vec<&mut dyn Observer> = vec![&mut frames];
    if whole_run {
        observers.push(&mut table);
    }
    let driven = drive(&mut world, steps, &mut observers).map_err(|e| match e {
        super::RunError::Sim(s) => s,
        other => SimError::Diverged { time_s: 0.0, phase: "crash", body: String::new(), what: other.to_string() },
    })?;
    if let Some(e) = driven.error {
        return Err(e);
    }
    let out =
        wanted.iter().filter_map(|w| frames.frames.iter().find(|(k, _)| k == w).map(|(_, f)| f.clone())).collect();
    Ok((out, whole_run.then(|| table.into_table(&world))))
}
