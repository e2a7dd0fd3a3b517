//! Headless run: settle, simulate the crash, write `channels.csv` and `report.json`.
//!
//! Every output path is checked before anything is simulated. The outputs are written beside
//! their places ([`crate::outputs`]) and moved in when the run ends, so a run that fails to
//! write leaves the previous outputs whole; a run that diverges still keeps every sample before
//! the error, and its report records the error.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

pub mod driver;
pub mod iso_mme;
pub mod settle_cache;
pub mod stream;

use crate::channels::{Axis, Channel};
use crate::criteria::{self, ChannelTable, Dummy};
use crate::scene::{Scene, SizePreset};
use crate::sim::{SimError, World};

/// Where a run writes.
#[derive(Clone, Debug, Default)]
pub struct RunOptions<'a> {
    /// Folder for `channels.csv`, `channels_index.csv` and `report.json`.
    pub out_dir: Option<&'a Path>,
    /// Folder for an ISO-MME export of the coded channels.
    pub iso_mme_dir: Option<&'a Path>,
    /// MCAP recording of the run (poses every step, geometry, channels, events, report).
    pub record: Option<&'a Path>,
    /// How the recording's chunks are compressed.
    pub record_compression: crate::record::ChunkCompression,
}

impl RunOptions<'_> {
    /// Checks every output path (folders can hold new files, the recording's folder too) before
    /// anything is simulated.
    pub fn check(&self) -> Result<(), RunError> {
        let bad = |path: &Path, what: &str, e: std::io::Error| RunError::Output {
            path: path.to_owned(),
            message: format!("{what} cannot be written there: {e}"),
        };
        if let Some(d) = self.out_dir {
            crate::outputs::check_dir(d).map_err(|e| bad(d, "output folder (--out)", e))?;
        }
        if let Some(d) = self.iso_mme_dir {
            crate::outputs::check_dir(d).map_err(|e| bad(d, "ISO-MME folder (--iso-mme)", e))?;
        }
        if let Some(p) = self.record {
            crate::outputs::check_file(p).map_err(|e| bad(p, "recording (--record)", e))?;
        }
        Ok(())
    }
}

/// The dummy whose limits apply to a scene's first occupant.
pub fn dummy_of(scene: &Scene) -> Option<Dummy> {
    dummy_of_occupant(scene, 0)
}

/// The dummy whose limits apply to occupant `k`.
pub fn dummy_of_occupant(scene: &Scene, k: usize) -> Option<Dummy> {
    scene.occupants.get(k).map(|o| match o.size {
        SizePreset::Female05 => Dummy::F05,
        SizePreset::Male50 => Dummy::M50,
        SizePreset::Male95 => Dummy::M95,
    })
}

/// The ISO-MME code of each channel (None where there is none): a lone occupant's at position 1
/// (or its `iso_position`); with several, each occupant's and its belts' at its position. Each
/// code is given to one channel only (the first that has it).
pub fn iso_codes(scene: &Scene, names: &[&str]) -> Vec<Option<iso_mme::IsoChannel>> {
    let position = |k: usize| {
        let o = &scene.occupants[k];
        o.iso_position.unwrap_or(if scene.occupants.len() > 1 { (k + 1).min(9) as u8 } else { 1 })
    };
    let several = scene.occupants.len() > 1;
    names
        .iter()
        .map(|name| {
            if Channel::parse(name) == Some(Channel::VehicleDecel) {
                return dummy_of(scene).and_then(|d| iso_mme::iso_channel(name, d));
            }
            // Whose channel: an occupant's (prefixed when there are several) or a belt's.
            let (k, local) = if several {
                if let Some((k, rest)) = scene
                    .occupants
                    .iter()
                    .enumerate()
                    .find_map(|(k, o)| name.strip_prefix(&format!("{}.", o.name)).map(|r| (k, r)))
                {
                    (k, rest)
                } else {
                    let belt = scene.belts.iter().find(|b| name.starts_with(&format!("belt.{}.", b.name)))?;
                    (belt.occupant, *name)
                }
            } else {
                (0, *name)
            };
            iso_mme::iso_channel_at(local, dummy_of_occupant(scene, k)?, position(k))
        })
        .scan(std::collections::BTreeSet::new(), |seen, code| {
            // A code names one channel: a second channel with it (two shoulder belts of one
            // occupant) keeps SeatLab's name.
            Some(code.filter(|c| seen.insert(c.code.clone())))
        })
        .collect()
}

/// Occupant `k`'s channels among a run's, named as for a lone occupant: (column index, name).
/// Its `name.` prefix is dropped; the other occupants' channels and belts are left out.
fn occupant_columns(scene: &Scene, table: &ChannelTable, k: usize) -> Vec<(usize, String)> {
    let prefix = |o: &crate::scene::OccupantDesc| format!("{}.", o.name);
    let mine = scene.occupants.get(k).map(prefix).unwrap_or_default();
    let others: Vec<String> =
        scene.occupants.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, o)| prefix(o)).collect();
    let other_belts: Vec<String> =
        scene.belts.iter().filter(|b| b.occupant != k).map(|b| format!("belt.{}.", b.name)).collect();
    table
        .names
        .iter()
        .enumerate()
        .filter_map(|(i, name)| match name.strip_prefix(&mine) {
            Some(rest) => Some((i, rest.to_owned())),
            None if others.iter().chain(&other_belts).any(|p| name.starts_with(p.as_str())) => None,
            None => Some((i, name.clone())),
        })
        .collect()
}

/// Occupant `k`'s view of a run's channels, named as for a lone occupant: with several
/// occupants its `name.` prefix is dropped, the other occupants' channels and belts left out.
pub fn occupant_table<'a>(scene: &Scene, table: &'a ChannelTable, k: usize) -> std::borrow::Cow<'a, ChannelTable> {
    if scene.occupants.len() < 2 {
        return std::borrow::Cow::Borrowed(table);
    }
    let (names, columns) =
        occupant_columns(scene, table, k).into_iter().map(|(i, name)| (name, table.columns[i].clone())).unzip();
    std::borrow::Cow::Owned(ChannelTable { dt_s: table.dt_s, t0_s: table.t0_s, names, columns })
}

/// Criteria of every occupant: (name, report), in scene order. Each occupant's view
/// ([`occupant_table`]) borrows the table's columns, moved out and back, not copied.
pub fn criteria_per_occupant(scene: &Scene, table: &mut ChannelTable) -> Vec<(String, criteria::Report)> {
    (0..scene.occupants.len())
        .filter_map(|k| {
            let picked = occupant_columns(scene, table, k);
            let mut view = ChannelTable {
                dt_s: table.dt_s,
                t0_s: table.t0_s,
                names: Vec::with_capacity(picked.len()),
                columns: Vec::with_capacity(picked.len()),
            };
            for (i, name) in &picked {
                view.names.push(name.clone());
                view.columns.push(std::mem::take(&mut table.columns[*i]));
            }
            let report = criteria_of_view(scene, &view, k);
            for ((i, _), column) in picked.iter().zip(view.columns) {
                table.columns[*i] = column;
            }
            Some((scene.occupants[k].name.clone(), report?))
        })
        .collect()
}

fn occupant_criteria(scene: &Scene, table: &ChannelTable, k: usize) -> Option<criteria::Report> {
    criteria_of_view(scene, &occupant_table(scene, table, k), k)
}

/// Occupant `k`'s criteria from its view of the channels ([`occupant_table`]).
pub fn criteria_of_view(scene: &Scene, view: &ChannelTable, k: usize) -> Option<criteria::Report> {
    let dummy = dummy_of_occupant(scene, k)?;
    if view.is_empty() {
        return None;
    }
    let impact = if scene.pulse.direction.0 < 0.0 { criteria::Impact::Rear } else { criteria::Impact::Frontal };
    Some(criteria::evaluate(view, dummy, impact, &criteria::LimitSets::shipped()))
}

/// The criteria of a run's channels against the shipped limit sets for the scene's first occupant
/// (frontal or rear sets by the pulse direction); None without an occupant or samples.
pub fn criteria_for(scene: &Scene, table: &ChannelTable) -> Option<criteria::Report> {
    occupant_criteria(scene, table, 0)
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad input or divergence.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The recording could not be written.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// An output path given by the user cannot be written (found before simulating).
    #[error("{path}: {message}")]
    Output {
        /// Path.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// Output could not be written.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// Path.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

impl RunError {
    /// Whether the error is the user's input (exit code 2) rather than a run failure.
    pub fn is_input_error(&self) -> bool {
        matches!(self, Self::Sim(SimError::Scene(_) | SimError::BeltPoint { .. }) | Self::Output { .. })
    }

    /// Whether the crash phase diverged (its samples up to then and a report naming the error
    /// are written; a divergence while settling writes nothing).
    pub fn is_crash_divergence(&self) -> bool {
        matches!(self, Self::Sim(SimError::Diverged { phase: "crash", .. }))
    }
}

/// Peak of one channel.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Peak {
    /// Channel name.
    pub channel: String,
    /// Unit.
    pub unit: String,
    /// Largest value.
    pub max: f64,
    /// Time of the largest value.
    pub t_max_s: f64,
    /// Smallest value.
    pub min: f64,
    /// Time of the smallest value.
    pub t_min_s: f64,
}

/// The run report (`report.json`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Report {
    /// Scene name.
    pub scene: String,
    /// Settling time.
    pub settling_duration_s: f64,
    /// Kinetic energy at t = 0.
    pub settled_kinetic_energy_j: f64,
    /// Deepest penetration at t = 0: plate, body, depth (m).
    pub settled_max_penetration: Option<(String, String, f64)>,
    /// Pulse velocity change (m/s) and peak (g).
    pub pulse_delta_v_m_per_s: f64,
    /// Pulse peak.
    pub pulse_peak_g: f64,
    /// Crash-phase steps taken.
    pub steps: usize,
    /// Time step.
    pub dt_s: f64,
    /// Key peaks (headline numbers, g and kN where named so).
    pub headline: Vec<(String, f64)>,
    /// Injury criteria of the first occupant against the shipped limit sets (None without one).
    pub criteria: Option<criteria::Report>,
    /// With several occupants, every occupant's criteria by name (the first's equal `criteria`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub occupant_criteria: Vec<(String, criteria::Report)>,
    /// Peaks of every channel.
    pub peaks: Vec<Peak>,
    /// Error that ended the run early, if any.
    pub error: Option<String>,
    /// The recording written, if any: (path, bytes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording: Option<(PathBuf, u64)>,
}

/// Runs a scene: settles, steps the crash, evaluates the criteria; writes what `opts` asks for.
pub fn run_scene(
    scene: &Scene,
    scene_path: &Path,
    opts: &RunOptions<'_>,
    mut progress: impl FnMut(&str, f64),
) -> Result<Report, RunError> {
    opts.check()?;
    let mut world = World::new(scene, scene_path)?;
    let settle = world.settle(|f| progress("settling", f))?;
    run_settled(world, settle, scene, opts, progress)
}

/// The crash phase of a run whose world is already settled (built from `scene`, or a settled
/// world of an equal [`crate::sim::settling_key`] given `scene`'s crash settings).
pub fn run_settled(
    mut world: World,
    settle: crate::sim::SettleReport,
    scene: &Scene,
    opts: &RunOptions<'_>,
    mut progress: impl FnMut(&str, f64),
) -> Result<Report, RunError> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| RunError::Io { path: path.clone(), source }
    };
    let mut stage = opts.out_dir.map(|d| crate::outputs::Staging::new(d).map_err(io(d))).transpose()?;
    let mut iso_stage = match (opts.iso_mme_dir, dummy_of(scene)) {
        (Some(d), Some(_)) => Some(crate::outputs::Staging::new(d).map_err(io(d))?),
        _ => None,
    };
    let mut staged = |rel: &str| -> Result<Option<PathBuf>, RunError> {
        match &mut stage {
            Some(s) => Ok(Some(s.file(rel).map_err(io(s.dest()))?)),
            None => Ok(None),
        }
    };
    let (csv_path, index_path, report_path) =
        (staged("channels.csv")?, staged("channels_index.csv")?, staged("report.json")?);
    let mut csv = match &csv_path {
        Some(p) => Some((BufWriter::new(File::create(p).map_err(io(p))?), p.clone())),
        None => None,
    };
    // Column names: the ISO-MME code where one exists (values converted to its signs), else ours.
    let names: Vec<&str> = world.channels().iter().map(|c| c.name.as_str()).collect();
    // Only the outputs need them (a sweep's runs have none).
    let coded = if csv.is_some() || iso_stage.is_some() { iso_codes(scene, &names) } else { Vec::new() };
    let factors: Vec<f64> = coded.iter().map(|c| c.as_ref().map_or(1.0, |c| c.factor)).collect();
    if let (Some((w, p)), Some(ip)) = (&mut csv, &index_path) {
        write_header_and_index(&world, &coded, w, p, ip)?;
    }
    let recorder =
        opts.record.map(|path| start_recorder(&world, &settle, scene, path, opts.record_compression)).transpose()?;
    let steps = driver::crash_steps(&world);
    let mut table = driver::TableObserver::with_capacity(&world, steps);
    let mut csv = csv.map(|(w, path)| CsvObserver { w, path, factors, line: Vec::new() });
    let mut recorder = recorder.map(|r| RecorderObserver { r, pending: None });
    let mut prog = driver::ProgressObserver::new(steps, |f| progress("crash", f));
    let driven = {
        let mut obs: Vec<&mut dyn driver::Observer> = vec![&mut table];
        if let Some(c) = &mut csv {
            obs.push(c);
        }
        if let Some(r) = &mut recorder {
            obs.push(r);
        }
        obs.push(&mut prog);
        driver::drive(&mut world, steps, &mut obs)?
    };
    if let Some(c) = &mut csv {
        c.w.flush().map_err(io(&c.path))?;
    }
    let (done, error) = (driven.steps_done, driven.error);
    let recorder = recorder.map(|r| r.r);
    let (dv, peak_g) = world.pulse().delta_v_and_peak(world.duration_s());
    let (mut table, peaks) = table.into_table_and_peaks(&world);
    let peaks = peak_rows(&world, &peaks);
    let occupant_criteria =
        if scene.occupants.len() > 1 { criteria_per_occupant(scene, &mut table) } else { Vec::new() };
    let criteria = match occupant_criteria.first() {
        Some((_, first)) => Some(first.clone()),
        None => criteria_for(scene, &table),
    };
    if let Some(st) = &mut iso_stage {
        let units: Vec<&str> = world.channels().iter().map(|c| c.unit).collect();
        let dir = st.stage_dir().to_owned();
        iso_mme::write(&dir, &scene.name, &scene.name, &table, &units, &coded).map_err(io(&dir))?;
        st.adopt_all().map_err(io(&dir))?;
    }
    let report = Report {
        scene: scene.name.clone(),
        settling_duration_s: settle.duration_s,
        settled_kinetic_energy_j: settle.kinetic_energy_j,
        settled_max_penetration: settle.max_penetration,
        pulse_delta_v_m_per_s: dv,
        pulse_peak_g: peak_g,
        steps: done,
        dt_s: world.dt_s(),
        headline: headline(&peaks, &occupant_prefixes(scene)),
        criteria,
        occupant_criteria,
        peaks,
        error: error.as_ref().map(ToString::to_string),
        recording: None,
    };
    let mut report = report;
    if let (Some(r), Some(path)) = (recorder, opts.record) {
        let json = serde_json::to_string_pretty(&report).ok();
        let stats = r.finish(json)?;
        let partial = crate::outputs::partial_path(path);
        std::fs::rename(&partial, path).map_err(io(path))?;
        report.recording = Some((path.to_owned(), stats.bytes));
    }
    if let Some(p) = &report_path {
        let text = serde_json::to_string_pretty(&report).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        std::fs::write(p, text).map_err(io(p))?;
    }
    if let Some(st) = iso_stage {
        let d = st.dest().to_owned();
        st.commit().map_err(io(&d))?;
    }
    if let Some(st) = stage {
        let d = st.dest().to_owned();
        st.commit().map_err(io(&d))?;
    }
    match error {
        Some(e) => Err(e.into()),
        None => Ok(report),
    }
}

/// The header of `channels.csv` (ISO-MME codes where they exist) and `channels_index.csv`.
fn write_header_and_index(
    world: &World,
    coded: &[Option<iso_mme::IsoChannel>],
    w: &mut BufWriter<File>,
    csv_path: &Path,
    index_path: &Path,
) -> Result<(), RunError> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| RunError::Io { path: path.clone(), source }
    };
    let mut header = vec!["time [s]".to_owned()];
    let mut index =
        vec![["column".to_owned(), "seatlab_channel".to_owned(), "unit".to_owned(), "iso_factor".to_owned()]];
    for (c, code) in world.channels().iter().zip(coded) {
        let col = code.as_ref().map_or(c.name.as_str(), |k| k.code.as_str());
        header.push(format!("{col} [{}]", c.unit));
        let factor = code.as_ref().map_or(1.0, |k| k.factor).to_string();
        index.push([col.to_owned(), c.name.clone(), c.unit.to_owned(), factor]);
    }
    w.write_all(crate::csv_io::record_line(&header).as_bytes()).map_err(io(csv_path))?;
    std::fs::write(index_path, crate::csv_io::record_lines(&index)).map_err(io(index_path))
}

/// The MCAP recorder of a run, writing to the recording's `.partial` path until the run ends.
fn start_recorder(
    world: &World,
    settle: &crate::sim::SettleReport,
    scene: &Scene,
    path: &Path,
    compression: crate::record::ChunkCompression,
) -> Result<crate::record::Recorder, RunError> {
    let (scene_ron, files) = crate::record::writer::embed_scene(scene)?;
    let info = crate::record::RecordingInfo {
        scene_name: scene.name.clone(),
        scene_ron,
        files,
        dt_s: world.dt_s(),
        duration_s: world.duration_s(),
        settling_duration_s: settle.duration_s,
        settled_kinetic_energy_j: settle.kinetic_energy_j,
        compression,
    };
    let channels: Vec<(String, String)> =
        world.channels().iter().map(|c| (c.name.clone(), c.unit.to_owned())).collect();
    let partial = crate::outputs::partial_path(path);
    Ok(crate::record::Recorder::create(&partial, info, world.statics(), &channels)?)
}

/// Every channel's peaks as report rows.
fn peak_rows(world: &World, peaks: &[driver::ChannelPeaks]) -> Vec<Peak> {
    world
        .channels()
        .iter()
        .zip(peaks)
        .map(|(c, p)| Peak {
            channel: c.name.clone(),
            unit: c.unit.to_owned(),
            max: p.0,
            t_max_s: p.1,
            min: p.2,
            t_min_s: p.3,
        })
        .collect()
}

/// Headline peaks: accelerations in g, forces in kN.
fn headline(peaks: &[Peak], prefixes: &[String]) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for p in prefixes {
        let find = |name: &str| peaks.iter().find(|k| k.channel.strip_prefix(p.as_str()) == Some(name));
        let who = p.strip_suffix('.').map_or(String::new(), |n| format!("{n}: "));
        for (label, ch, scale, use_min) in headline_channels() {
            if let Some(k) = find(&ch.to_string()) {
                out.push((format!("{who}{label}"), if use_min { k.min * scale } else { k.max * scale }));
            }
        }
    }
    let is_tension = |name: &str| matches!(Channel::parse(name), Some(Channel::BeltTension { .. }));
    for p in peaks.iter().filter(|p| is_tension(&p.channel)) {
        out.push((format!("{} peak [kN]", p.channel), p.max * 1e-3));
    }
    out
}

/// The channel-name prefixes of a scene's occupants (one empty prefix for a lone occupant).
pub fn occupant_prefixes(scene: &Scene) -> Vec<String> {
    if scene.occupants.len() > 1 {
        scene.occupants.iter().map(|o| format!("{}.", o.name)).collect()
    } else {
        vec![String::new()]
    }
}

/// Headline quantities: label, channel, scale, whether the minimum is the peak.
fn headline_channels() -> [(&'static str, Channel<'static>, f64, bool); 5] {
    let g = 1.0 / crate::units::G0;
    [
        ("head resultant acceleration [g]", Channel::AccRes { body: "head" }, g, false),
        ("chest (thorax) resultant acceleration [g]", Channel::AccRes { body: "thorax" }, g, false),
        ("pelvis resultant acceleration [g]", Channel::AccRes { body: "pelvis" }, g, false),
        (
            "upper neck tension (OC, J211 Fz) [kN]",
            Channel::LoadCell {
                cell: crate::channels::UPPER_NECK_CELL,
                load: crate::channels::Load::Force,
                axis: Axis::Z,
            },
            1e-3,
            false,
        ),
        ("head forward excursion [mm]", Channel::Disp { body: "head", axis: Axis::X }, 1e3, false),
    ]
}

/// Formats the headline peaks as a table for the terminal.
pub fn headline_table(report: &Report) -> String {
    let mut s = format!("{:<52} {:>10}\n", "quantity", "peak");
    for (k, v) in &report.headline {
        s.push_str(&format!("{k:<52} {v:>10.2}\n"));
    }
    s
}

/// `channels.csv`, one line per sample (ISO-MME signs on coded columns).
struct CsvObserver {
    w: BufWriter<File>,
    path: PathBuf,
    factors: Vec<f64>,
    line: Vec<u8>,
}

impl driver::Observer for CsvObserver {
    fn sample(&mut self, _k: usize, t: f64, world: &World) -> Result<(), RunError> {
        // Numbers never need quoting: the record is joined here, the header and index go
        // through `csv_io`.
        self.line.clear();
        let _ = write!(self.line, "{t:.6}");
        for (v, f) in world.sample().iter().zip(&self.factors) {
            self.line.push(b',');
            crate::numfmt::push_exp6(&mut self.line, v * f);
        }
        self.line.push(b'\n');
        self.w.write_all(&self.line).map_err(|source| RunError::Io { path: self.path.clone(), source })
    }
}

/// The MCAP recorder: each step's state at t_k with the sample it produced, then the final state.
struct RecorderObserver {
    r: crate::record::Recorder,
    pending: Option<crate::frame::Snapshot>,
}

impl driver::Observer for RecorderObserver {
    fn state(&mut self, _k: usize, world: &World) -> Result<(), RunError> {
        self.pending = Some(self.snapshot(world));
        Ok(())
    }
    fn sample(&mut self, k: usize, _t: f64, world: &World) -> Result<(), RunError> {
        let snap = self.pending.take().unwrap_or_else(|| world.snapshot());
        Ok(self.r.step(k as u64, snap, Some(world.sample()))?)
    }
    fn finish(&mut self, steps_done: usize, world: &World) -> Result<(), RunError> {
        let snap = self.snapshot(world);
        Ok(self.r.step(steps_done as u64, snap, None)?)
    }
}

impl RecorderObserver {
    /// `world`'s state in one of the recorder's reused snapshots.
    fn snapshot(&mut self, world: &World) -> crate::frame::Snapshot {
        let mut snap = self.r.snapshot_slot();
        world.snapshot_into(&mut snap);
        snap
    }
}
