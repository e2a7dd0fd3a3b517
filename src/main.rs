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

/// Why a command failed, and its exit code: 2 when the user's input (a file, field, value or
/// path) is wrong, 1 when the work itself failed.
struct Fail {
    code: u8,
    message: String,
}

impl Fail {
    fn input(message: impl std::fmt::Display) -> Self {
        Self { code: 2, message: message.to_string() }
    }
    fn work(message: impl std::fmt::Display) -> Self {
        Self { code: 1, message: message.to_string() }
    }
}

type Outcome = Result<(), Fail>;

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
    match dispatch(command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", seatlab::clip_quoted(&f.message));
            ExitCode::from(f.code)
        }
    }
}

fn load_scene(path: &std::path::Path) -> Result<Scene, Fail> {
    Scene::load(path).map_err(Fail::input)
}

fn dispatch(command: Command) -> Outcome {
    match command {
        Command::App { scene, exit_after_frames, screenshot } => {
            let scene = scene.unwrap_or_else(default_scene);
            load_scene(&scene)?;
            if let Some(p) = &screenshot {
                seatlab::outputs::check_file(p)
                    .map_err(|e| Fail::input(format!("{}: screenshot: {e}", p.display())))?;
            }
            let n = seatlab::app::run(&scene, exit_after_frames, screenshot).map_err(Fail::work)?;
            say(&format!("drew {n} frames"));
            Ok(())
        }
        Command::View { scene, exit_after_frames } => {
            let s = load_scene(&scene)?;
            let times: Vec<f64> = (0..=(s.simulation.duration_ms.round() as usize)).map(|k| k as f64 * 1e-3).collect();
            let frames = seatlab::render_cli::frames_at(&s, &scene, &times).map_err(Fail::work)?;
            let n = seatlab::render::window::play(frames, &format!("SeatLab — {}", s.name), exit_after_frames)
                .map_err(Fail::work)?;
            say(&format!("drew {n} frames"));
            Ok(())
        }
        Command::Render { scene, frames } => {
            let s = load_scene(&scene)?;
            let FrameSpec { times, view, size, msaa } = frames.parse().map_err(Fail::input)?;
            let output = &frames.output;
            check_output(output, "image (-o)")?;
            let adapter =
                seatlab::render_cli::render_to_png(&s, &scene, &times, view, size, msaa, output).map_err(Fail::work)?;
            say(&format!("rendered {} frame(s) on {adapter} to {}", times.len(), output.display()));
            Ok(())
        }
        Command::Check { scene } => {
            let s = load_scene(&scene)?;
            // Everything building the world checks (belt points on segment surfaces, …) too.
            seatlab::sim::World::new(&s, &scene).map_err(|e| {
                let e = seatlab::run::RunError::from(e);
                if e.is_input_error() { Fail::input(e) } else { Fail::work(e) }
            })?;
            say(&s.to_ron_string());
            Ok(())
        }
        Command::Sweep { sweep, out, threads, shard, record, quiet } => {
            let sweep_err = |e: seatlab::sweep::SweepError| {
                if e.is_input_error() { Fail::input(e) } else { Fail::work(e) }
            };
            let shard = shard.as_deref().map(seatlab::sweep::exec::parse_shard).transpose().map_err(Fail::input)?;
            let plan = seatlab::sweep::Plan::load(&sweep).map_err(sweep_err)?;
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
            let table = result.map_err(sweep_err)?;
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
            Ok(())
        }
        Command::Merge { dirs, out } => {
            let t = seatlab::sweep::merge_dirs(&dirs).map_err(Fail::input)?;
            check_output_dir(&out)?;
            t.write(&out).map_err(Fail::work)?;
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
            Ok(())
        }
        Command::Inspect { recording } => {
            let rec = seatlab::record::Recording::open(&recording).map_err(Fail::input)?;
            say(&seatlab::replay_cli::inspect_text(&rec));
            Ok(())
        }
        Command::Recover { recording, output } => {
            check_output(&output, "recovered file (-o)")?;
            let bytes = std::fs::read(&recording).map_err(|e| Fail::input(format!("{}: {e}", recording.display())))?;
            let (fixed, r) = seatlab::record::recover_bytes(&recording, &bytes).map_err(Fail::input)?;
            seatlab::outputs::write_atomic(&output, &fixed)
                .map_err(|e| Fail::work(format!("{}: cannot write: {e}", output.display())))?;
            say(&format!("{}: {r}\nwrote {}", recording.display(), output.display()));
            Ok(())
        }
        Command::Replay { recording, frames: args } => {
            let FrameSpec { times, view, size, msaa } = args.parse().map_err(Fail::input)?;
            let output = &args.output;
            check_output(output, "image (-o)")?;
            let rec = seatlab::record::Recording::open(&recording).map_err(Fail::input)?;
            if let Some(r) = rec.recovery() {
                eprintln!("note: {}: {r}", recording.display());
            }
            if let Some(t) = times.iter().find(|t| **t > rec.duration_s() + 0.5 * rec.dt_s()) {
                return Err(Fail::input(format!(
                    "{}: time {:.1} ms is after the end of the recording ({:.1} ms)",
                    recording.display(),
                    t * 1e3,
                    rec.duration_s() * 1e3
                )));
            }
            let frames = rec.frames_with_history(&times).map_err(Fail::input)?;
            let adapter = seatlab::render_cli::frames_to_png(&frames, view, size, msaa, output).map_err(Fail::work)?;
            say(&format!("rendered {} frame(s) from the recording on {adapter} to {}", times.len(), output.display()));
            Ok(())
        }
        Command::Run { scene, out, iso_mme, record, quiet } => {
            run(&scene, &out, iso_mme.as_deref(), record.as_deref(), quiet)
        }
    }
}

/// Exit 2 naming `path` when a file cannot be written there.
fn check_output(path: &std::path::Path, what: &str) -> Outcome {
    seatlab::outputs::check_file(path)
        .map_err(|e| Fail::input(format!("{}: {what} cannot be written there: {e}", path.display())))
}

/// Exit 2 naming `dir` when it cannot hold new files.
fn check_output_dir(dir: &std::path::Path) -> Outcome {
    seatlab::outputs::check_dir(dir)
        .map_err(|e| Fail::input(format!("{}: output folder cannot be written there: {e}", dir.display())))
}

fn run(
    scene: &std::path::Path,
    out: &std::path::Path,
    iso_mme: Option<&std::path::Path>,
    record: Option<&std::path::Path>,
    quiet: bool,
) -> Outcome {
    let s = load_scene(scene)?;
    let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg:>9} [{bar:40}] {percent:>3}%")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let opts = seatlab::run::RunOptions { out_dir: Some(out), iso_mme_dir: iso_mme, record };
    let result = seatlab::run::run_scene(&s, scene, &opts, |phase, f| {
        if let Some(b) = &bar {
            b.set_message(phase.to_owned());
            b.set_position((f * 1000.0) as u64);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = match result {
        Ok(r) => r,
        Err(e) if e.is_input_error() => return Err(Fail::input(e)),
        Err(e) if e.is_crash_divergence() => {
            return Err(Fail::work(format!(
                "{e}\n(the samples before the error and a report naming it are in {})",
                out.display()
            )));
        }
        Err(e) => return Err(Fail::work(format!("{e}\n(nothing was replaced in {})", out.display()))),
    };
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
    Ok(())
}
