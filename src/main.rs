//! The `seatlab` command line: a thin wrapper over the library.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use seatlab::scene::Scene;

#[derive(Parser)]
#[command(name = "seatlab", version, about = "Crash-sled simulator: a 20-segment occupant, a seat, belts and a pulse")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Parse and validate a scene, print it back.
    Check {
        /// Scene file (RON).
        scene: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { scene } => match Scene::load(&scene) {
            Ok(s) => {
                println!("{}", s.to_ron_string());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Run { scene, out, iso_mme, quiet } => {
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
            let opts = seatlab::run::RunOptions { out_dir: Some(&out), iso_mme_dir: iso_mme.as_deref() };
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
                    print!("{}", seatlab::run::headline_table(&report));
                    if let Some(c) = &report.criteria {
                        println!();
                        print!("{}", c.table());
                    }
                    println!("wrote {}/channels.csv and {}/report.json", out.display(), out.display());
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
