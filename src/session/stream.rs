//! Runs streamed into the session: [`RunMsg`]s from [`crate::run::stream`] over a channel, and
//! the finished run as a [`RunResult`] with its curves and criteria.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::Sender;
use std::time::Instant;

use super::{RunResult, curves_and_criteria};
pub use crate::run::stream::{BLOCK_STEPS, SettledSlot, StreamEvent};
use crate::run::stream::{StreamEnd, stream_run};
use crate::scene::Scene;

/// What a streaming run sends.
#[derive(Debug)]
pub enum RunMsg {
    /// Progress and blocks as the run goes.
    Event(StreamEvent),
    /// The finished run with its criteria (also a run that ended early on divergence).
    Done(Box<RunResult>),
    /// The run was cancelled (superseded) and sends nothing more.
    Cancelled,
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
    let mut send = |e: StreamEvent| tx.is_some_and(|tx| tx.send(RunMsg::Event(e)).is_ok());
    let emit: Option<crate::run::stream::Emit<'_>> = if tx.is_some() { Some(&mut send) } else { None };
    match stream_run(scene, path, cancel, emit, slot) {
        StreamEnd::Cancelled => {
            if let Some(tx) = tx {
                let _ = tx.send(RunMsg::Cancelled);
            }
            None
        }
        StreamEnd::Failed(e) => {
            out.error = Some(e);
            Some(out)
        }
        StreamEnd::Done { frames, table, error } => {
            out.frames = frames;
            out.error = error;
            (out.series, out.report, out.occupants) = curves_and_criteria(Some(scene), &table);
            out.events = super::marker_events(&table);
            out.table = Some(table);
            out.elapsed_s = start.elapsed().as_secs_f64();
            Some(out)
        }
    }
}
