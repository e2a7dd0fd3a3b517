//! The headless session behind the app: the scene with validation and undo/redo, background re-runs through the run driver, the reference run, playback and recordings — no egui, no rapier; `ui/` draws it.
//!
//! Everything the panels change goes through here, so tests and benchmarks drive it directly or
//! through the UI.

pub mod margins;
pub mod stream;
pub mod sweep_view;
pub mod what_if;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use stream::{RunMsg, SettledSlot, StreamEvent};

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

/// The pulse shapes the scene panel offers, by name.
pub const PULSE_SHAPES: [&str; 8] =
    ["none", "half-sine", "constant", "parabolic", "triangle", "trapezoid", "table", "CSV file"];

/// The name of a pulse shape, as in [`PULSE_SHAPES`].
pub fn pulse_shape_name(shape: &crate::scene::PulseShape) -> &'static str {
    use crate::scene::PulseShape as P;
    PULSE_SHAPES[match shape {
        P::None => 0,
        P::HalfSine { .. } => 1,
        P::Constant { .. } => 2,
        P::Parabolic { .. } => 3,
        P::Triangle { .. } => 4,
        P::Trapezoid { .. } => 5,
        P::Table(_) => 6,
        P::Csv(_) => 7,
    }]
}

/// The scene's pulse as shape `name` (one of [`PULSE_SHAPES`]) with the same velocity change
/// and duration: analytic shapes from Δv and the time the pulse ends; a table sampled from the
/// pulse every duration/20 (the same pulse wherever it is piecewise linear between samples); a
/// CSV file only as the pulse already is one. Err: why not.
pub fn pulse_as(scene: &Scene, name: &str) -> Result<crate::scene::PulseShape, String> {
    use crate::scene::PulseShape as P;
    const G0: f64 = 9.80665;
    let p = crate::sim::pulse::Pulse::from_desc(&scene.pulse).map_err(|e| e.to_string())?;
    let window_s = scene.simulation.duration_ms * 1e-3;
    // The end of the pulse: the last of 2000 samples over the simulated time that is not zero.
    let n = 2000;
    let end_s = (0..=n)
        .rev()
        .map(|k| window_s * f64::from(k) / f64::from(n))
        .find(|&t| p.decel_g(t).abs() > 1e-9)
        .map_or(0.07, |t| (t + window_s / f64::from(n)).min(window_s));
    let (dv_m_s, _) = p.delta_v_and_peak(end_s);
    let (dv_kmh, t_ms) = (dv_m_s * 3.6, end_s * 1e3);
    let mean_g = dv_m_s / end_s.max(1e-6) / G0;
    Ok(match name {
        "none" => P::None,
        "half-sine" => P::HalfSine { delta_v_kmh: dv_kmh, duration_ms: t_ms },
        "parabolic" => P::Parabolic { delta_v_kmh: dv_kmh, duration_ms: t_ms },
        "constant" => P::Constant { decel_g: mean_g, duration_ms: t_ms },
        "triangle" => P::Triangle { peak_g: 2.0 * mean_g, peak_ms: 0.5 * t_ms, duration_ms: t_ms },
        "trapezoid" => P::Trapezoid {
            plateau_g: mean_g / 0.75,
            rise_ms: 0.25 * t_ms,
            plateau_ms: 0.5 * t_ms,
            fall_ms: 0.25 * t_ms,
        },
        "table" => P::Table(
            (0..=20)
                .map(|k| {
                    let t = end_s * f64::from(k) / 20.0;
                    ((t * 1e4).round() / 10.0, (p.decel_g(t) * 1e3).round() / 1e3)
                })
                .collect(),
        ),
        "CSV file" => match &scene.pulse.shape {
            P::Csv(path) => P::Csv(path.clone()),
            _ => return Err("type the CSV file's path (time_s,decel_g) in the pulse's file field".into()),
        },
        other => return Err(format!("`{other}` is not a pulse shape ({})", PULSE_SHAPES.join(", "))),
    })
}

/// Frames are kept every this many seconds of crash time for playback.
pub use crate::run::stream::FRAME_STEP_S;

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
    /// Every sample of a simulated run (None for an opened recording).
    pub table: Option<ChannelTable>,
    /// Whether the run is still being computed (frames and curves up to its front, no criteria).
    pub streaming: bool,
    /// Events worth a marker: retractor states, pretensioner fired, load limiter, airbags fired,
    /// deployed and venting, first contact of each interior part and airbag (seat and floor
    /// contacts left out).
    pub events: Vec<crate::record::events::Event>,
}

/// Writes the channels `names` of `table` as CSV (time in s, then one column each, headed
/// `name [unit]`); a name not in the table is an error naming it.
pub fn write_channels_csv(table: &ChannelTable, names: &[String], path: &std::path::Path) -> Result<(), String> {
    use std::fmt::Write as _;
    let cols: Vec<&[f64]> =
        names.iter().map(|n| table.get(n).ok_or_else(|| format!("no channel `{n}`"))).collect::<Result<_, _>>()?;
    let mut out = String::from("time [s]");
    for n in names {
        let _ = write!(out, ",{n} [{}]", crate::channels::unit_of(n));
    }
    out.push('\n');
    for k in 0..cols.first().map_or(0, |c| c.len()) {
        let _ = write!(out, "{}", table.t0_s + k as f64 * table.dt_s);
        for c in &cols {
            let _ = write!(out, ",{}", c[k]);
        }
        out.push('\n');
    }
    std::fs::write(path, out).map_err(|e| e.to_string())
}

/// Writes the curves of one plot group as CSV: time in ms, then one column per curve, headed by
/// its name (the group's unit is in its title, e.g. `belt tension [kN]`).
pub fn write_series_csv(series: &Series, group: &str, path: &std::path::Path) -> Result<(), String> {
    use std::fmt::Write as _;
    let curves: Vec<&(String, String, Vec<f64>)> = series.curves.iter().filter(|(g, _, _)| g == group).collect();
    if curves.is_empty() {
        return Err(format!("no plot `{group}`"));
    }
    let mut out = format!("time [ms] ({group})");
    for (_, name, _) in &curves {
        let _ = write!(out, ",{name}");
    }
    out.push('\n');
    for (k, t) in series.t_ms.iter().enumerate() {
        let _ = write!(out, "{t}");
        for (_, _, ys) in &curves {
            let _ = write!(out, ",{}", ys.get(k).copied().unwrap_or(f64::NAN));
        }
        out.push('\n');
    }
    std::fs::write(path, out).map_err(|e| e.to_string())
}

/// The events of a run's channels worth a marker on the timeline and the plots.
pub fn marker_events(table: &ChannelTable) -> Vec<crate::record::events::Event> {
    let names: Vec<&str> = table.names.iter().map(String::as_str).collect();
    let mut det = crate::record::events::EventDetector::new(&names);
    let n = table.columns.first().map_or(0, Vec::len);
    let mut all = Vec::new();
    let mut row = vec![0.0; table.columns.len()];
    for k in 0..n {
        for (r, c) in row.iter_mut().zip(&table.columns) {
            *r = c[k];
        }
        det.push(table.t0_s + k as f64 * table.dt_s, &row, &mut all);
    }
    let mut seen = std::collections::HashSet::new();
    all.into_iter()
        .filter(|e| match e.kind.as_str() {
            "retractor" | "pretensioner_fired" | "airbag_fired" | "airbag_deployed" | "airbag_vent_open" => true,
            "contact_start" => {
                let plate = e.subject.split('/').next().unwrap_or("");
                let seat_or_floor = ["cushion", "backrest", "floor"].iter().any(|p| plate.ends_with(p));
                !seat_or_floor && seen.insert(plate.to_owned())
            }
            _ => false,
        })
        .collect()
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
/// and every sample (what a streamed run ends with, computed in one go).
pub fn simulate(scene: &Scene, path: &Path) -> RunResult {
    stream::simulate_streaming(scene, path, &Arc::new(AtomicBool::new(false)), None, None).unwrap_or_default()
}

/// A recording's frames (every [`FRAME_STEP_S`]), channels and criteria as a run to show.
pub fn read_recording(path: &Path) -> Result<RunResult, String> {
    let start = Instant::now();
    let rec = Recording::open(path).map_err(|e| e.to_string())?;
    let n = (rec.duration_s() / FRAME_STEP_S).round() as usize;
    let times: Vec<f64> = (0..=n).map(|k| k as f64 * FRAME_STEP_S).collect();
    let frames = rec.frames_with_history(&times).map_err(|e| e.to_string())?;
    let table = rec.channel_table().map_err(|e| e.to_string())?;
    let scene = rec.scene_ron().and_then(|t| Scene::from_ron_str(&t, path).ok());
    let (series, report, occupants) = curves_and_criteria(scene.as_ref(), &table);
    Ok(RunResult {
        frames,
        series,
        report,
        source: path.display().to_string(),
        elapsed_s: start.elapsed().as_secs_f64(),
        error: rec.recovery().map(|r| format!("damaged recording: {r}")),
        occupants,
        events: marker_events(&table),
        table: Some(table),
        streaming: false,
    })
}

/// How far the current run has got.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Progress {
    /// Nothing is being computed.
    Idle,
    /// Settling: this fraction of the longest allowed settling done.
    Settling(f64),
    /// The crash, computed up to `front_s` of `duration_s`.
    Crash {
        /// Crash time computed, s.
        front_s: f64,
        /// Crash duration, s.
        duration_s: f64,
    },
}

/// A run being computed on a worker thread.
struct Job {
    rx: Receiver<RunMsg>,
    started: Instant,
    cancel: Arc<AtomicBool>,
    /// Samples received so far.
    table: Option<ChannelTable>,
}

/// What a background task (recording, opening a recording) sends.
enum TaskMsg {
    /// Phase and fraction done.
    Progress(String, f64),
    /// A recording was written: the message to show.
    Recorded(Result<String, String>),
    /// A recording was read into a run to show.
    Opened(PathBuf, Result<Box<RunResult>, String>),
}

/// A background task and how far it has got.
struct Task {
    rx: Receiver<TaskMsg>,
    /// What it is doing and the fraction done (None: no measure).
    progress: (String, Option<f64>),
}

/// Decrements the live-worker count when a worker ends.
struct LiveGuard(Arc<AtomicUsize>);

impl Drop for LiveGuard {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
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
    job: Option<Job>,
    generation: u64,
    /// The worker of the latest job (the next one joins it before it starts computing).
    worker: Option<std::thread::JoinHandle<()>>,
    /// Worker threads alive.
    live: Arc<AtomicUsize>,
    /// Runs that computed to their end and were shown.
    finished_runs: u64,
    /// How far the current run has got.
    pub progress: Progress,
    /// The latest finished run (its criteria stand beside a streaming one).
    pub previous: Option<RunResult>,
    /// A field or handle is being dragged: edits wait for the running job instead of cancelling it.
    dragging: bool,
    /// The drag has pushed its one undo step.
    drag_undo_pushed: bool,
    /// An edit arrived while a drag's run was computing: run it when that one ends.
    pending: bool,
    /// The settled world of the latest run, reused by edits that keep the settling.
    settled: SettledSlot,
    /// The latest "what if ±δ" of a field.
    pub what_if: Option<what_if::WhatIf>,
    /// Recording or opening a recording in the background.
    task: Option<Task>,
    /// The scene as last loaded or saved (edits since make it unsaved).
    saved: Scene,
    /// A file whose comments the user was warned a save drops (the next save to it goes ahead).
    drop_comments_ok: Option<PathBuf>,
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
    /// A sweep's results folder opened in the viewer.
    pub sweep: Option<sweep_view::SweepView>,
}

impl AppState {
    /// A state for `scene` (starts its simulation).
    pub fn new(scene: Scene, scene_path: PathBuf) -> Self {
        let mut s = Self {
            saved: scene.clone(),
            drop_comments_ok: None,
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
            worker: None,
            live: Arc::new(AtomicUsize::new(0)),
            finished_runs: 0,
            progress: Progress::Idle,
            previous: None,
            dragging: false,
            drag_undo_pushed: false,
            pending: false,
            settled: SettledSlot::default(),
            what_if: None,
            task: None,
            message: String::new(),
            last_latency_s: None,
            path_input: String::new(),
            replaying: None,
            occupant: 0,
            reference: None,
            sweep: None,
        };
        s.resimulate();
        s
    }

    /// Loads a scene file.
    pub fn open_scene(&mut self, path: &Path) -> Result<(), String> {
        let scene = Scene::load(path).map_err(|e| e.to_string())?;
        self.undo.push(self.scene.clone());
        self.redo.clear();
        self.saved = scene.clone();
        self.scene = scene;
        self.scene_path = path.to_owned();
        self.replaying = None;
        self.resimulate();
        Ok(())
    }

    /// Opens a sweep's results folder in the viewer (`results.csv`; the sweep file beside it is
    /// read on a worker so that a row can load its run).
    pub fn open_sweep(&mut self, dir: &Path) -> Result<(), String> {
        let v = sweep_view::SweepView::open(dir)?;
        self.message = format!("sweep {}: {} runs", v.table.name, v.table.rows.len());
        self.sweep = Some(v);
        Ok(())
    }

    /// Shows run `index` of the opened sweep: its recording when the sweep recorded it, else
    /// its scene rebuilt from the sweep file and simulated (undoable, unsaved: it differs from
    /// the base scene's file).
    pub fn open_sweep_run(&mut self, index: usize) -> Result<(), String> {
        let Some(view) = self.sweep.as_mut() else { return Err("no sweep is open".into()) };
        view.selected = Some(index);
        if let Some(rec) = view.recording(index) {
            self.open_recording_in_background(&rec);
            return Ok(());
        }
        let (scene, base, base_path, what) = view.scene_for(index).inspect_err(|e| self.message = e.clone())?;
        // The plan holds the base scene as loaded: no second read of its file.
        self.saved = base;
        self.undo.push(std::mem::replace(&mut self.scene, scene));
        self.redo.clear();
        self.scene_path = base_path;
        self.replaying = None;
        self.resimulate();
        self.message = format!("sweep run {index}: {what}");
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
        let before = std::mem::replace(&mut self.scene, next);
        // A drag is one undo step.
        if !(self.dragging && self.drag_undo_pushed) {
            self.undo.push(before);
            self.drag_undo_pushed = self.dragging;
        }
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

    /// Starts simulating the current scene on a worker thread, streaming; the run it supersedes
    /// is cancelled (it stops within a step) and the new one starts computing once the old one has
    /// stopped, so one run computes at a time. While a drag is on and a run is computing, the
    /// newest edit waits for that run to finish instead (a drag's edits come faster than runs).
    pub fn resimulate(&mut self) {
        if self.dragging && self.job.is_some() {
            self.pending = true;
            return;
        }
        self.start_job();
    }

    fn start_job(&mut self) {
        self.pending = false;
        self.generation += 1;
        if let Some(old) = self.job.take() {
            old.cancel.store(true, Ordering::Relaxed);
        }
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = channel();
        let (scene, path) = (self.scene.clone(), self.scene_path.clone());
        let previous_worker = self.worker.take();
        let (flag, slot, live) = (cancel.clone(), self.settled.clone(), self.live.clone());
        live.fetch_add(1, Ordering::SeqCst);
        self.worker = Some(std::thread::spawn(move || {
            let _guard = LiveGuard(live);
            if let Some(h) = previous_worker {
                let _ = h.join();
            }
            if flag.load(Ordering::Relaxed) {
                let _ = tx.send(RunMsg::Cancelled);
                return;
            }
            if let Some(r) = stream::simulate_streaming(&scene, &path, &flag, Some(&tx), Some(&slot)) {
                let _ = tx.send(RunMsg::Done(Box::new(r)));
            }
        }));
        self.job = Some(Job { rx, started: Instant::now(), cancel, table: None });
        self.progress = Progress::Settling(0.0);
        self.message = "simulating...".into();
    }

    /// A drag of a field or handle starts: its edits are one undo step and re-run at the pace
    /// runs finish, each with the newest value.
    pub fn begin_drag(&mut self) {
        if !self.dragging {
            self.dragging = true;
            self.drag_undo_pushed = false;
        }
    }

    /// The drag ends: the final value is run to the end (cancelling a run of an older value).
    pub fn end_drag(&mut self) {
        if !self.dragging {
            return;
        }
        self.dragging = false;
        if self.pending {
            self.start_job();
        }
    }

    /// Whether a drag is on.
    pub fn dragging(&self) -> bool {
        self.dragging
    }

    /// Worker threads still alive (finished and cancelled ones are gone).
    pub fn live_workers(&self) -> usize {
        self.live.load(Ordering::SeqCst)
    }

    /// Runs that computed to their end and were shown since the session started.
    pub fn finished_runs(&self) -> u64 {
        self.finished_runs
    }

    /// Whether a simulation is running or waiting to run, or a recording is written or read.
    pub fn busy(&self) -> bool {
        self.job.is_some() || self.pending || self.task.is_some()
    }

    /// The background task's phase and fraction done, if one is running.
    pub fn task_progress(&self) -> Option<(&str, Option<f64>)> {
        self.task.as_ref().map(|t| (t.progress.0.as_str(), t.progress.1))
    }

    /// Records the current scene to `path` (MCAP) on a worker thread, with progress.
    pub fn record_in_background(&mut self, path: &Path) {
        let (tx, rx) = channel();
        let (scene, scene_path, out) = (self.scene.clone(), self.scene_path.clone(), path.to_owned());
        std::thread::spawn(move || {
            let opts = crate::run::RunOptions { record: Some(&out), ..Default::default() };
            let progress = |phase: &str, f: f64| {
                let _ = tx.send(TaskMsg::Progress(phase.to_owned(), f));
            };
            let r = crate::run::run_scene(&scene, &scene_path, &opts, progress).map_err(|e| e.to_string());
            let msg = r.map(|r| match r.recording {
                Some((p, b)) => format!("recorded {} ({:.1} MB)", p.display(), b as f64 / 1e6),
                None => "recorded".into(),
            });
            let _ = tx.send(TaskMsg::Recorded(msg));
        });
        self.task = Some(Task { rx, progress: ("recording".into(), Some(0.0)) });
        self.message = format!("recording {}...", path.display());
    }

    /// Opens a recording on a worker thread; it replaces the live run when read.
    pub fn open_recording_in_background(&mut self, path: &Path) {
        let (tx, rx) = channel();
        let p = path.to_owned();
        std::thread::spawn(move || {
            let r = read_recording(&p).map(Box::new);
            let _ = tx.send(TaskMsg::Opened(p, r));
        });
        self.task = Some(Task { rx, progress: (format!("opening {}", path.display()), None) });
        self.message = format!("opening {}...", path.display());
    }

    /// Takes what the background task sent; true when something changed.
    fn poll_task(&mut self) -> bool {
        let Some(task) = self.task.as_mut() else { return false };
        let mut changed = false;
        loop {
            match task.rx.try_recv() {
                Ok(TaskMsg::Progress(phase, f)) => {
                    task.progress = (phase, Some(f));
                    changed = true;
                }
                Ok(TaskMsg::Recorded(r)) => {
                    self.message = r.unwrap_or_else(|e| format!("recording failed: {e}"));
                    self.task = None;
                    return true;
                }
                Ok(TaskMsg::Opened(path, r)) => {
                    self.task = None;
                    match r {
                        Ok(result) => self.show_recording(&path, *result),
                        Err(e) => self.message = e,
                    }
                    return true;
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => return changed,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    self.task = None;
                    self.message = "the background task stopped".into();
                    return true;
                }
            }
        }
    }

    /// Shows occupant `k`'s plots and criteria (also for the reference run and later runs).
    pub fn select_occupant(&mut self, k: usize) {
        self.occupant = k;
        for r in self.result.iter_mut().chain(self.reference.iter_mut()).chain(self.previous.iter_mut()) {
            r.show_occupant(k);
        }
    }

    /// Runs the scene at `value ∓ δ` of the field `key` (set by `set`) in the background, unless
    /// that what-if is already there; the older one is cancelled.
    pub fn what_if(&mut self, key: &str, label: &str, value: f64, set: what_if::FieldSetter) {
        if self.what_if.as_ref().is_some_and(|w| w.is_for(key, value, &self.scene)) {
            return;
        }
        self.what_if = Some(what_if::WhatIf::start(&self.scene, self.scene_path.clone(), key, label, value, &set));
    }

    /// Takes what the running simulation has sent (progress, blocks, the finished run); true
    /// when what is shown changed.
    pub fn poll(&mut self) -> bool {
        if let Some(v) = self.sweep.as_mut() {
            v.poll();
        }
        let mut changed = self.what_if.as_mut().is_some_and(what_if::WhatIf::poll);
        changed |= self.poll_task();
        while let Some(job) = self.job.as_mut() {
            let msg = match job.rx.try_recv() {
                Ok(m) => m,
                Err(std::sync::mpsc::TryRecvError::Empty) => break,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    self.job = None;
                    self.progress = Progress::Idle;
                    self.message = "the simulation thread stopped".into();
                    return true;
                }
            };
            changed = true;
            match msg {
                RunMsg::Event(StreamEvent::Settling(f)) => self.progress = Progress::Settling(f),
                RunMsg::Event(StreamEvent::Started { names, dt_s, duration_s }) => {
                    let columns = vec![Vec::new(); names.len()];
                    job.table = Some(ChannelTable { dt_s, t0_s: 0.0, names, columns });
                    self.progress = Progress::Crash { front_s: 0.0, duration_s };
                }
                RunMsg::Event(StreamEvent::Block { frames, rows, front_s }) => self.take_block(frames, rows, front_s),
                RunMsg::Done(result) => {
                    self.finish(*result);
                    if self.pending {
                        self.start_job();
                    }
                }
                RunMsg::Cancelled => {
                    self.job = None;
                    self.progress = Progress::Idle;
                }
            }
        }
        changed
    }

    /// Appends a block to the streaming run shown (the first block replaces the older run).
    fn take_block(&mut self, frames: Vec<Frame>, rows: Vec<Vec<f64>>, front_s: f64) {
        let Some(job) = self.job.as_mut() else { return };
        let Some(table) = job.table.as_mut() else { return };
        for row in &rows {
            for (c, v) in table.columns.iter_mut().zip(row) {
                c.push(*v);
            }
        }
        let series = series_from(table);
        if let Progress::Crash { duration_s, .. } = self.progress {
            self.progress = Progress::Crash { front_s, duration_s };
        }
        let fresh = !self.result.as_ref().is_some_and(|r| r.streaming);
        if fresh {
            self.result = Some(RunResult { source: self.scene.name.clone(), streaming: true, ..RunResult::default() });
        }
        if let Some(r) = self.result.as_mut() {
            r.frames.extend(frames);
            r.series = series;
        }
    }

    /// Shows a finished run.
    fn finish(&mut self, mut result: RunResult) {
        if let Some(job) = self.job.take() {
            self.last_latency_s = Some(job.started.elapsed().as_secs_f64());
        }
        self.progress = Progress::Idle;
        self.message = match &result.error {
            Some(e) => format!("run ended early: {e}"),
            None => format!("simulated in {:.2} s", result.elapsed_s),
        };
        self.time_s = self.time_s.min(result.duration_s());
        result.show_occupant(self.occupant);
        self.finished_runs += 1;
        self.previous = Some(result.clone());
        self.result = Some(result);
    }

    /// Blocks until the running simulation is done and its thread has ended (tests, benchmarks).
    pub fn wait(&mut self) {
        while self.busy() {
            if !self.poll() {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
        if let Some(h) = self.worker.take() {
            let _ = h.join();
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
        let result = read_recording(path)?;
        self.show_recording(path, result);
        Ok(())
    }

    /// Shows a recording read by [`read_recording`] in place of the live run.
    fn show_recording(&mut self, path: &Path, mut result: RunResult) {
        self.generation += 1;
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
        }
        self.pending = false;
        self.progress = Progress::Idle;
        result.show_occupant(self.occupant);
        self.result = Some(result);
        self.replaying = Some(path.to_owned());
        self.time_s = 0.0;
        self.message = format!("replaying {}", path.display());
    }

    /// Saves the scene as RON.
    pub fn save_scene(&mut self, path: &Path) -> Result<(), String> {
        // The scene is written anew from its fields: a file's comments would be lost. Say so
        // plainly first; a second save to the same file goes ahead.
        let comments = std::fs::read_to_string(path)
            .map(|t| t.lines().filter(|l| l.trim_start().starts_with("//")).count())
            .unwrap_or(0);
        if comments > 0 && self.drop_comments_ok.as_deref() != Some(path) {
            self.drop_comments_ok = Some(path.to_owned());
            self.message = format!(
                "{}: saving rewrites the file without its {comments} comment line(s); Save again to save anyway",
                path.display()
            );
            return Err(self.message.clone());
        }
        self.drop_comments_ok = None;
        std::fs::write(path, self.scene.to_ron_string()).map_err(|e| format!("{}: {e}", path.display()))?;
        self.message = format!("saved {}", path.display());
        self.saved = self.scene.clone();
        self.scene_path = path.to_owned();
        Ok(())
    }

    /// Whether the scene has edits that are not saved.
    pub fn unsaved(&self) -> bool {
        self.scene != self.saved
    }

    /// The window title: the file, a mark when unsaved, the scene name.
    pub fn title(&self) -> String {
        let file = self.scene_path.file_name().map_or_else(|| "untitled".into(), |f| f.to_string_lossy().into_owned());
        let mark = if self.unsaved() { " *" } else { "" };
        format!("SeatLab — {file}{mark} ({})", self.scene.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::PulseShape;

    #[test]
    fn a_pulse_changed_to_another_shape_keeps_its_delta_v() {
        let scene = crate::scene::default_scene_for_tests().0;
        let (_, dv_kmh, _) = pulse_preview(&scene, 2000).unwrap_or_else(|| panic!("preview"));
        for name in PULSE_SHAPES.iter().filter(|n| !["none", "CSV file"].contains(n)) {
            let mut s = scene.clone();
            s.pulse.shape = pulse_as(&scene, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(pulse_shape_name(&s.pulse.shape), *name);
            crate::scene::validate(&s, Path::new("t.ron")).unwrap_or_else(|e| panic!("{name}: {e}"));
            let (_, dv2, _) = pulse_preview(&s, 2000).unwrap_or_else(|| panic!("{name}"));
            assert!((dv2 - dv_kmh).abs() < 0.01 * dv_kmh, "{name}: {dv2} vs {dv_kmh} km/h");
        }
        // The default half-sine, 56 km/h in 70 ms, comes back as itself.
        match pulse_as(&scene, "half-sine") {
            Ok(PulseShape::HalfSine { delta_v_kmh, duration_ms }) => {
                assert!(
                    (delta_v_kmh - 56.0).abs() < 0.1 && (duration_ms - 70.0).abs() < 0.2,
                    "{delta_v_kmh} {duration_ms}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(pulse_as(&scene, "CSV file").is_err(), "a CSV pulse needs a file");
        assert!(pulse_as(&scene, "sawtooth").is_err());
    }
}
