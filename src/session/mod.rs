//! The headless session behind the app: the scene with validation and undo/redo, background re-runs through the run driver, the reference run, playback and recordings — no egui, no rapier; `ui/` draws it.
//!
//! Everything the panels change goes through here, so tests and benchmarks drive it directly or
//! through the UI.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use crate::channels::{Axis, Channel, Load};
use crate::criteria::{self, ChannelTable};
use crate::frame::Frame;
use crate::record::Recording;
use crate::run::criteria_for;
use crate::scene::Scene;

/// The pulse of a scene as (time ms, deceleration g) over its duration, with Δv (km/h) and
/// peak (g), for a preview; None if the pulse cannot be built (e.g. its CSV is unreadable).
pub fn pulse_preview(scene: &Scene, points: usize) -> Option<(Vec<[f64; 2]>, f64, f64)> {
    let p = crate::sim::pulse::Pulse::from_desc(&scene.pulse).ok()?;
    let end = scene.simulation.duration_ms * 1e-3;
    let (dv, peak) = p.delta_v_and_peak(end);
    let pts = (0..=points)
        .map(|k| {
            let t = end * k as f64 / points as f64;
            [t * 1e3, p.decel_g(t)]
        })
        .collect();
    Some((pts, dv * 3.6, peak))
}

/// Frames are kept every this many seconds of crash time for playback.
pub const FRAME_STEP_S: f64 = 1e-3;

/// Plot series, 1 kHz.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Time, ms.
    pub t_ms: Vec<f64>,
    /// Named curves: (group, name, values).
    pub curves: Vec<(String, String, Vec<f64>)>,
}

/// The outcome of one simulation (or of an opened recording).
#[derive(Clone, Debug, Default)]
pub struct RunResult {
    /// Frames every `FRAME_STEP_S`, with trail and running peaks.
    pub frames: Vec<Frame>,
    /// Plot curves.
    pub series: Series,
    /// Criteria against the shipped limits.
    pub report: Option<criteria::Report>,
    /// Where it came from (scene name or recording path).
    pub source: String,
    /// Wall time it took, s.
    pub elapsed_s: f64,
    /// Error that ended the run early.
    pub error: Option<String>,
    /// With several occupants, each one's curves and criteria (`series` and `report` show one).
    pub occupants: Vec<OccupantView>,
}

/// One occupant's plots and criteria.
#[derive(Clone, Debug, Default)]
pub struct OccupantView {
    /// Occupant name.
    pub name: String,
    /// Its plot curves (its own belts only).
    pub series: Series,
    /// Its criteria.
    pub report: Option<criteria::Report>,
}

/// Each occupant's view of a run with several occupants (empty for one).
fn occupant_views(scene: Option<&Scene>, table: &ChannelTable) -> Vec<OccupantView> {
    let Some(scene) = scene.filter(|s| s.occupants.len() > 1) else { return Vec::new() };
    (0..scene.occupants.len())
        .map(|k| {
            let view = crate::run::occupant_table(scene, table, k);
            OccupantView {
                name: scene.occupants[k].name.clone(),
                series: series_from(&view),
                report: crate::run::criteria_of_view(scene, &view, k),
            }
        })
        .collect()
}

/// The curves and criteria a run shows first, and each occupant's view when there are several
/// (the first occupant's is shown): every criterion evaluated once.
fn curves_and_criteria(
    scene: Option<&Scene>,
    table: &ChannelTable,
) -> (Series, Option<criteria::Report>, Vec<OccupantView>) {
    let views = occupant_views(scene, table);
    match views.first() {
        Some(v) => (v.series.clone(), v.report.clone(), views),
        None => (series_from(table), scene.and_then(|s| criteria_for(s, table)), views),
    }
}

impl RunResult {
    /// Shows occupant `k`'s curves and criteria (nothing changes with one occupant).
    pub fn show_occupant(&mut self, k: usize) {
        if let Some(v) = self.occupants.get(k) {
            self.series = v.series.clone();
            self.report = v.report.clone();
        }
    }

    /// The HIC15 window (t1, t2) in ms, if evaluated.
    pub fn hic_window_ms(&self) -> Option<(f64, f64)> {
        let r = self.report.as_ref()?.rows.iter().find(|r| r.criterion == "hic15")?;
        Some((r.t_s? * 1e3, r.t2_s? * 1e3))
    }

    /// Duration of the frames, s.
    pub fn duration_s(&self) -> f64 {
        self.frames.len().saturating_sub(1) as f64 * FRAME_STEP_S
    }
}

/// Channels plotted: (group, label, channel, scale).
fn plotted() -> [(&'static str, &'static str, Channel<'static>, f64); 6] {
    let g = 1.0 / crate::units::G0;
    let oc = crate::channels::UPPER_NECK_CELL;
    [
        ("acceleration [g]", "head", Channel::AccRes { body: "head" }, g),
        ("acceleration [g]", "chest", Channel::AccRes { body: "thorax" }, g),
        ("acceleration [g]", "pelvis", Channel::AccRes { body: "pelvis" }, g),
        ("upper neck [kN, N*m/100]", "Fz (OC)", Channel::LoadCell { cell: oc, load: Load::Force, axis: Axis::Z }, 1e-3),
        ("upper neck [kN, N*m/100]", "Fx (OC)", Channel::LoadCell { cell: oc, load: Load::Force, axis: Axis::X }, 1e-3),
        (
            "upper neck [kN, N*m/100]",
            "My/100 (OC)",
            Channel::LoadCell { cell: oc, load: Load::Moment, axis: Axis::Y },
            1e-2,
        ),
    ]
}

/// The plotted curves of `table` (the first occupant's, with several), sampled at the frame rate.
pub fn series_from(table: &ChannelTable) -> Series {
    let every = ((FRAME_STEP_S / table.dt_s).round() as usize).max(1);
    let n = table.columns.first().map_or(0, Vec::len);
    let t_ms: Vec<f64> = (0..n).step_by(every).map(|k| (table.t0_s + k as f64 * table.dt_s) * 1e3).collect();
    let mut curves = Vec::new();
    // With several occupants, the first one's channels (`name.head.acc…`).
    let col = |name: &str| {
        let suffix = format!(".{name}");
        table.names.iter().position(|n| n == name).or_else(|| table.names.iter().position(|n| n.ends_with(&suffix)))
    };
    for (group, label, ch, scale) in plotted() {
        if let Some(i) = col(&ch.to_string()) {
            curves.push((
                group.to_string(),
                label.to_string(),
                table.columns[i].iter().step_by(every).map(|v| v * scale).collect(),
            ));
        }
    }
    // Each part by its name, prefixed by its belt's name unless the belt has the default name.
    let tensions: Vec<(usize, &str, &str)> = table
        .names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| match Channel::parse(n) {
            Some(Channel::BeltTension { belt, part }) => Some((i, belt, part)),
            _ => None,
        })
        .collect();
    for &(i, belt, part) in &tensions {
        let label = if belt == "belt" { part.to_owned() } else { format!("{belt}.{part}") };
        curves.push((
            "belt tension [kN]".into(),
            label,
            table.columns[i].iter().step_by(every).map(|v| v * 1e-3).collect(),
        ));
    }
    Series { t_ms, curves }
}

/// Simulates `scene` (settle, crash) through the run driver, keeping frames every millisecond
/// and every sample.
pub fn simulate(scene: &Scene, path: &Path) -> RunResult {
    use crate::run::driver::{self, FramesObserver, TableObserver};
    let start = Instant::now();
    let mut out = RunResult { source: scene.name.clone(), ..RunResult::default() };
    let (mut world, _) = match driver::settled(scene, path, |_| {}) {
        Ok(w) => w,
        Err(e) => {
            out.error = Some(e.to_string());
            return out;
        }
    };
    let steps = driver::crash_steps(&world);
    let every = ((FRAME_STEP_S / world.dt_s()).round() as usize).max(1);
    let mut frames = FramesObserver::new(&world, move |k| k % every == 0);
    let mut table = TableObserver::with_capacity(&world, steps);
    match driver::drive(&mut world, steps, &mut [&mut frames, &mut table]) {
        Ok(d) => out.error = d.error.map(|e| e.to_string()),
        Err(e) => out.error = Some(e.to_string()),
    }
    out.frames = frames.frames.into_iter().map(|(_, f)| f).collect();
    let table = table.into_table(&world);
    (out.series, out.report, out.occupants) = curves_and_criteria(Some(scene), &table);
    out.elapsed_s = start.elapsed().as_secs_f64();
    out
}

/// Everything the app shows and edits.
pub struct AppState {
    /// The scene being edited.
    pub scene: Scene,
    /// Where it was loaded from (anchors relative paths).
    pub scene_path: PathBuf,
    undo: Vec<Scene>,
    redo: Vec<Scene>,
    /// Latest finished run (or opened recording).
    pub result: Option<RunResult>,
    /// Playback time, s.
    pub time_s: f64,
    /// Playing.
    pub playing: bool,
    /// Playback speed (crash seconds per wall second), 0.001 to 1.
    pub speed: f64,
    /// Loop at the end.
    pub looping: bool,
    job: Option<(u64, Receiver<RunResult>, Instant)>,
    generation: u64,
    /// Status line.
    pub message: String,
    /// Edit-to-result latency of the latest re-simulation, s.
    pub last_latency_s: Option<f64>,
    /// Path typed in the file field.
    pub path_input: String,
    /// A recording is shown instead of a live run.
    pub replaying: Option<PathBuf>,
    /// A reference run to compare with (ghost in the viewport, dashed curves, a table column).
    pub reference: Option<RunResult>,
    /// Which occupant the plots and criteria show (with several).
    pub occupant: usize,
}

impl AppState {
    /// A state for `scene` (starts its simulation).
    pub fn new(scene: Scene, scene_path: PathBuf) -> Self {
        let mut s = Self {
            scene,
            scene_path,
            undo: Vec::new(),
            redo: Vec::new(),
            result: None,
            time_s: 0.0,
            playing: false,
            speed: 0.05,
            looping: true,
            job: None,
            generation: 0,
            message: String::new(),
            last_latency_s: None,
            path_input: String::new(),
            replaying: None,
            occupant: 0,
            reference: None,
        };
        s.resimulate();
        s
    }

    /// Loads a scene file.
    pub fn open_scene(&mut self, path: &Path) -> Result<(), String> {
        let scene = Scene::load(path).map_err(|e| e.to_string())?;
        self.undo.push(self.scene.clone());
        self.redo.clear();
        self.scene = scene;
        self.scene_path = path.to_owned();
        self.replaying = None;
        self.resimulate();
        Ok(())
    }

    /// Applies an edit: validated first (a refused edit leaves the scene and says why), then
    /// undoable, then re-simulated in the background.
    pub fn edit(&mut self, f: impl FnOnce(&mut Scene)) -> Result<(), String> {
        let mut next = self.scene.clone();
        f(&mut next);
        if next == self.scene {
            return Ok(());
        }
        if let Err(e) = crate::scene::validate(&next, &self.scene_path) {
            self.message = format!("refused: {e}");
            return Err(self.message.clone());
        }
        self.undo.push(std::mem::replace(&mut self.scene, next));
        self.redo.clear();
        self.replaying = None;
        self.resimulate();
        Ok(())
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if let Some(prev) = self.undo.pop() {
            self.redo.push(std::mem::replace(&mut self.scene, prev));
            self.resimulate();
        }
    }

    /// Redoes an undone edit.
    pub fn redo(&mut self) {
        if let Some(next) = self.redo.pop() {
            self.undo.push(std::mem::replace(&mut self.scene, next));
            self.resimulate();
        }
    }

    /// Whether undo / redo have something.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        (!self.undo.is_empty(), !self.redo.is_empty())
    }

    /// Starts simulating the current scene on a worker thread; an older job's result is dropped.
    pub fn resimulate(&mut self) {
        self.generation += 1;
        let (tx, rx) = channel();
        let (scene, path) = (self.scene.clone(), self.scene_path.clone());
        std::thread::spawn(move || {
            let _ = tx.send(simulate(&scene, &path));
        });
        self.job = Some((self.generation, rx, Instant::now()));
        self.message = "simulating...".into();
    }

    /// Whether a simulation is running.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Shows occupant `k`'s plots and criteria (also for the reference run and later runs).
    pub fn select_occupant(&mut self, k: usize) {
        self.occupant = k;
        for r in self.result.iter_mut().chain(self.reference.iter_mut()) {
            r.show_occupant(k);
        }
    }

    /// Takes a finished simulation; true when the shown result changed.
    pub fn poll(&mut self) -> bool {
        let Some((generation, rx, started)) = &self.job else { return false };
        match rx.try_recv() {
            Ok(result) => {
                if *generation == self.generation {
                    self.last_latency_s = Some(started.elapsed().as_secs_f64());
                    self.message = match &result.error {
                        Some(e) => format!("run ended early: {e}"),
                        None => format!("simulated in {:.2} s", result.elapsed_s),
                    };
                    self.time_s = self.time_s.min(result.duration_s());
                    let mut result = result;
                    result.show_occupant(self.occupant);
                    self.result = Some(result);
                }
                self.job = None;
                true
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => false,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.job = None;
                self.message = "the simulation thread stopped".into();
                true
            }
        }
    }

    /// Blocks until the running simulation is done (tests, benchmarks).
    pub fn wait(&mut self) {
        while self.busy() {
            if !self.poll() {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
    }

    /// Advances playback by `wall_s` seconds of wall time.
    pub fn advance(&mut self, wall_s: f64) {
        let Some(r) = &self.result else { return };
        if !self.playing {
            return;
        }
        let end = r.duration_s();
        self.time_s += wall_s * self.speed;
        if self.time_s > end {
            if self.looping {
                self.time_s = 0.0;
            } else {
                self.time_s = end;
                self.playing = false;
            }
        }
    }

    /// Steps playback by one frame (±1 ms).
    pub fn step_frame(&mut self, dir: i32) {
        let end = self.result.as_ref().map_or(0.0, RunResult::duration_s);
        self.playing = false;
        self.time_s = (self.time_s + f64::from(dir) * FRAME_STEP_S).clamp(0.0, end);
    }

    /// The frame at the playback time.
    pub fn current_frame(&self) -> Option<&Frame> {
        let r = self.result.as_ref()?;
        let k = ((self.time_s / FRAME_STEP_S).round() as usize).min(r.frames.len().checked_sub(1)?);
        r.frames.get(k)
    }

    /// Keeps the shown run as the reference to compare later runs with.
    pub fn set_reference(&mut self) {
        if let Some(r) = &self.result {
            self.reference = Some(r.clone());
            self.message = format!("reference: {}", r.source);
        }
    }

    /// The frame to draw: the current one, plus the reference run's bodies at the same time
    /// (named `ref:…`, drawn in the ghost colour).
    pub fn display_frame(&self) -> Option<Frame> {
        let mut f = self.current_frame()?.clone();
        if let Some(r) = &self.reference {
            let k = ((self.time_s / FRAME_STEP_S).round() as usize).min(r.frames.len().saturating_sub(1));
            if let Some(g) = r.frames.get(k) {
                f = f.with_ghost(g, &r.source);
            }
        }
        Some(f)
    }

    /// Opens a recording: its frames, channels and criteria replace the live run.
    pub fn open_recording(&mut self, path: &Path) -> Result<(), String> {
        let start = Instant::now();
        let rec = Recording::open(path).map_err(|e| e.to_string())?;
        let n = (rec.duration_s() / FRAME_STEP_S).round() as usize;
        let times: Vec<f64> = (0..=n).map(|k| k as f64 * FRAME_STEP_S).collect();
        let frames = rec.frames_with_history(&times).map_err(|e| e.to_string())?;
        let table = rec.channel_table().map_err(|e| e.to_string())?;
        let scene = rec.scene_ron().and_then(|t| Scene::from_ron_str(&t, path).ok());
        let (series, report, occupants) = curves_and_criteria(scene.as_ref(), &table);
        self.generation += 1;
        self.job = None;
        let mut result = RunResult {
            frames,
            series,
            report,
            source: path.display().to_string(),
            elapsed_s: start.elapsed().as_secs_f64(),
            error: rec.recovery().map(|r| format!("damaged recording: {r}")),
            occupants,
        };
        result.show_occupant(self.occupant);
        self.result = Some(result);
        self.replaying = Some(path.to_owned());
        self.time_s = 0.0;
        self.message = format!("replaying {}", path.display());
        Ok(())
    }

    /// Records the current scene to `path` (simulated again, on this thread).
    pub fn record(&mut self, path: &Path) -> Result<(), String> {
        let opts = crate::run::RunOptions { record: Some(path), ..Default::default() };
        let r = crate::run::run_scene(&self.scene, &self.scene_path, &opts, |_, _| {}).map_err(|e| e.to_string())?;
        self.message = match r.recording {
            Some((p, b)) => format!("recorded {} ({:.1} MB)", p.display(), b as f64 / 1e6),
            None => "recorded".into(),
        };
        Ok(())
    }

    /// Saves the scene as RON.
    pub fn save_scene(&mut self, path: &Path) -> Result<(), String> {
        std::fs::write(path, self.scene.to_ron_string()).map_err(|e| format!("{}: {e}", path.display()))?;
        self.message = format!("saved {}", path.display());
        Ok(())
    }
}
