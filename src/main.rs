//! The `seatlab` command line: a thin wrapper over the library.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use seatlab::scene::Scene;

#[derive(Parser)]
#[command(name = "seatlab", version, about = "Crash-sled simulator: a 20-segment occupant, a seat, belts and a pulse")]
struct Cli {
    /// Without a command: the app on the default scene (a headless run where there is no display).
    #[command(subcommand)]
    command: Option<Command>,
}

/// Which frames to render and how (shared by `render` and `replay`).
#[derive(clap::Args)]
struct FrameArgs {
    /// Time of the frame, e.g. 80ms.
    #[arg(long, default_value = "0ms")]
    at: String,
    /// Storyboard times, e.g. 0:200:40ms.
    #[arg(long)]
    sheet: Option<String>,
    /// side, front, top or iso.
    #[arg(long, default_value = "side")]
    view: String,
    /// Image size of one frame.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Output PNG.
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Force MSAA x4 (default: x4 on a hardware adapter, off on a software one).
    #[arg(long)]
    msaa: bool,
}

/// `FrameArgs` checked: times (s), view, size, MSAA.
struct FrameSpec {
    times: Vec<f64>,
    view: seatlab::render::View,
    size: (u32, u32),
    msaa: seatlab::render::Msaa,
}

impl FrameArgs {
    fn parse(&self) -> Result<FrameSpec, String> {
        let times = match &self.sheet {
            Some(spec) => seatlab::render_cli::parse_sheet(spec)?,
            None => vec![seatlab::render_cli::parse_time_s(&self.at)?],
        };
        let view = self.view.parse()?;
        let size = seatlab::render_cli::parse_size(&self.size)?;
        let msaa = if self.msaa { seatlab::render::Msaa::X4 } else { seatlab::render::Msaa::Auto };
        Ok(FrameSpec { times, view, size, msaa })
    }
}

#[derive(Subcommand)]
enum Command {
    /// The desktop app: viewport, scene editor, live plots, criteria, recordings.
    App {
        /// Scene file (RON); default: the default scene.
        scene: Option<PathBuf>,
        /// Close after this many frames once the first run is shown (smoke tests).
        #[arg(long)]
        exit_after_frames: Option<u32>,
        /// Save a screenshot of the window here before closing (with --exit-after-frames).
        #[arg(long)]
        screenshot: Option<PathBuf>,
    },
    /// Headless run: settle, crash, write channels.csv and report.json.
    Run {
        /// Scene file (RON).
        scene: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Also export the coded channels as ISO-MME (ISO/TS 13499) into this folder.
        #[arg(long)]
        iso_mme: Option<PathBuf>,
        /// Also record the run to this MCAP file (Foxglove schemas; replay with `seatlab replay`).
        #[arg(long)]
        record: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Render frames from a recording without re-simulating: `--at` or `--sheet start:end:step`.
    Replay {
        /// Recording (MCAP).
        recording: PathBuf,
        #[command(flatten)]
        frames: FrameArgs,
    },
    /// Print a recording's topics, duration, scene, events and report.
    Inspect {
        /// Recording (MCAP).
        recording: PathBuf,
    },
    /// Copy every complete chunk of a damaged (e.g. truncated) recording into a valid file.
    Recover {
        /// Damaged recording.
        recording: PathBuf,
        /// Output MCAP.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// Render frames off-screen: one at `--at`, or a storyboard with `--sheet start:end:step`.
    Render {
        /// Scene file (RON).
        scene: PathBuf,
        #[command(flatten)]
        frames: FrameArgs,
    },
    /// Play a run in a window (space pauses, arrows step, 1–4 views, drag orbits, wheel zooms).
    View {
        /// Scene file (RON).
        scene: PathBuf,
        /// Close after this many drawn frames (smoke tests).
        #[arg(long)]
        exit_after_frames: Option<u32>,
    },
    /// Run a parameter sweep (`*.sweep.ron`) on all cores; `--shard i/n` runs one slice of it.
    Sweep {
        /// Sweep file (RON).
        sweep: PathBuf,
        /// Output folder (results.csv, correlation.csv, runs/).
        #[arg(long, default_value = "sweep_out")]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run only shard i of n (0-based, e.g. $SLURM_ARRAY_TASK_ID/4).
        #[arg(long)]
        shard: Option<String>,
        /// Record every run to OUT/runs/run_NNNN.mcap.
        #[arg(long)]
        record: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Join the results of sweep shards into one results.csv (and correlation.csv).
    Merge {
        /// Shard output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Parse and validate a scene, print it back.
    Check {
        /// Scene file (RON).
        scene: PathBuf,
    },
}

/// Prints to stdout; a closed pipe (`| head`) is not an error worth a panic.
fn say(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes());
    if !text.ends_with('\n') {
        let _ = out.write_all(b"\n");
    }
}

/// The default scene, from the working directory or the source tree.
fn default_scene() -> PathBuf {
    let rel = PathBuf::from("scenes/frontal_50m_3pt.ron");
    if rel.exists() { rel } else { PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel) }
}

fn has_display() -> bool {
    std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or_else(|| {
        if has_display() {
            Command::App { scene: None, exit_after_frames: None, screenshot: None }
        } else {
            eprintln!("no display: running the default scene headless (seatlab run … --out out)");
            Command::Run {
                scene: default_scene(),
                out: PathBuf::from("out"),
                iso_mme: None,
                record: None,
                quiet: false,
            }
        }
    });
    match command {
        Command::App { scene, exit_after_frames, screenshot } => {
            let scene = scene.unwrap_or_else(default_scene);
            if let Err(e) = Scene::load(&scene) {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
            match seatlab::app::run(&scene, exit_after_frames, screenshot) {
                Ok(n) => {
                    say(&format!("drew {n} frames"));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::View { scene, exit_after_frames } => {
            let s = match Scene::load(&scene) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let times: Vec<f64> = (0..=(s.simulation.duration_ms.round() as usize)).map(|k| k as f64 * 1e-3).collect();
            let frames = match seatlab::render_cli::frames_at(&s, &scene, &times) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::FAILURE;
                }
            };
            match seatlab::render::window::play(frames, &format!("SeatLab — {}", s.name), exit_after_frames) {
                Ok(n) => {
                    say(&format!("drew {n} frames"));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Render { scene, frames } => {
            let bad = |msg: String| {
                eprintln!("error: {msg}");
                ExitCode::from(2)
            };
            let s = match Scene::load(&scene) {
                Ok(s) => s,
                Err(e) => return bad(e.to_string()),
            };
            let FrameSpec { times, view, size, msaa } = match frames.parse() {
                Ok(f) => f,
                Err(e) => return bad(e),
            };
            let output = &frames.output;
            match seatlab::render_cli::render_to_png(&s, &scene, &times, view, size, msaa, output) {
                Ok(adapter) => {
                    say(&format!("rendered {} frame(s) on {adapter} to {}", times.len(), output.display()));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Check { scene } => match Scene::load(&scene) {
            Ok(s) => {
                say(&s.to_ron_string());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Sweep { sweep, out, threads, shard, record, quiet } => {
            let shard = match shard.as_deref().map(seatlab::sweep::exec::parse_shard).transpose() {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let plan = match seatlab::sweep::Plan::load(&sweep) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: {e}");
                    return if e.is_input_error() { ExitCode::from(2) } else { ExitCode::FAILURE };
                }
            };
            let bar = (!quiet && std::io::stderr().is_terminal())
                .then(|| indicatif::ProgressBar::new(plan.runs.len() as u64));
            let opts = seatlab::sweep::SweepOptions { out_dir: Some(&out), threads, shard, record };
            let start = std::time::Instant::now();
            let result = seatlab::sweep::run_sweep(&plan, &opts, |done, total| {
                if let Some(b) = &bar {
                    b.set_length(total as u64);
                    b.set_position(done as u64);
                }
            });
            if let Some(b) = &bar {
                b.finish_and_clear();
            }
            match result {
                Ok(table) => {
                    let failed = table.rows.iter().filter(|r| r.status != "ok").count();
                    say(&seatlab::sweep::results::summary_text(&table));
                    say(&format!(
                        "{} runs ({} failed) in {:.2} s; wrote {}/results.csv and {}/correlation.csv",
                        table.rows.len(),
                        failed,
                        start.elapsed().as_secs_f64(),
                        out.display(),
                        out.display()
                    ));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    if e.is_input_error() { ExitCode::from(2) } else { ExitCode::FAILURE }
                }
            }
        }
        Command::Merge { dirs, out } => match seatlab::sweep::merge_dirs(&dirs).and_then(|t| t.write(&out).map(|()| t))
        {
            Ok(t) => {
                say(&format!(
                    "merged {} of {} runs from {} folders into {}/results.csv",
                    t.rows.len(),
                    t.total_runs,
                    dirs.len(),
                    out.display()
                ));
                if t.rows.len() < t.total_runs {
                    eprintln!("warning: {} runs are missing (a shard not merged?)", t.total_runs - t.rows.len());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Inspect { recording } => match seatlab::record::Recording::open(&recording) {
            Ok(rec) => {
                say(&seatlab::replay_cli::inspect_text(&rec));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Recover { recording, output } => match seatlab::record::recover_file(&recording, &output) {
            Ok(r) => {
                say(&format!("{r}\nwrote {}", output.display()));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Replay { recording, frames: args } => {
            let bad = |msg: String| {
                eprintln!("error: {msg}");
                ExitCode::from(2)
            };
            let FrameSpec { times, view, size, msaa } = match args.parse() {
                Ok(f) => f,
                Err(e) => return bad(e),
            };
            let output = &args.output;
            let rec = match seatlab::record::Recording::open(&recording) {
                Ok(r) => r,
                Err(e) => return bad(e.to_string()),
            };
            if let Some(r) = rec.recovery() {
                eprintln!("note: {}: {r}", recording.display());
            }
            if let Some(t) = times.iter().find(|t| **t > rec.duration_s() + 0.5 * rec.dt_s()) {
                return bad(format!(
                    "{}: time {:.1} ms is after the end of the recording ({:.1} ms)",
                    recording.display(),
                    t * 1e3,
                    rec.duration_s() * 1e3
                ));
            }
            let frames = match rec.frames_with_history(&times) {
                Ok(f) => f,
                Err(e) => return bad(e.to_string()),
            };
            match seatlab::render_cli::frames_to_png(&frames, view, size, msaa, output) {
                Ok(adapter) => {
                    say(&format!(
                        "rendered {} frame(s) from the recording on {adapter} to {}",
                        times.len(),
                        output.display()
                    ));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Run { scene, out, iso_mme, record, quiet } => {
            let s = match Scene::load(&scene) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
                let b = indicatif::ProgressBar::new(1000);
                b.set_style(
                    indicatif::ProgressStyle::with_template("{msg:>9} [{bar:40}] {percent:>3}%")
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                b
            });
            let opts = seatlab::run::RunOptions {
                out_dir: Some(&out),
                iso_mme_dir: iso_mme.as_deref(),
                record: record.as_deref(),
            };
            let result = seatlab::run::run_scene(&s, &scene, &opts, |phase, f| {
                if let Some(b) = &bar {
                    b.set_message(phase.to_owned());
                    b.set_position((f * 1000.0) as u64);
                }
            });
            if let Some(b) = &bar {
                b.finish_and_clear();
            }
            match result {
                Ok(report) => {
                    say(&seatlab::run::headline_table(&report));
                    if report.occupant_criteria.is_empty() {
                        if let Some(c) = &report.criteria {
                            say(&c.table());
                        }
                    }
                    for (name, c) in &report.occupant_criteria {
                        say(&format!("occupant {name}:\n{}", c.table()));
                    }
                    say(&format!("wrote {}/channels.csv and {}/report.json", out.display(), out.display()));
                    if let Some((p, bytes)) = &report.recording {
                        say(&format!("recorded {} ({:.1} MB)", p.display(), *bytes as f64 / 1e6));
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    if e.is_input_error() {
                        ExitCode::from(2)
                    } else {
                        eprintln!("(samples before the error are kept in {}/channels.csv)", out.display());
                        ExitCode::FAILURE
                    }
                }
            }
        }
    }
}
