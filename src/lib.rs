//! SeatLab: a crash-sled simulator — a 20-segment superellipsoid occupant on a seat, belted, thrown
//! by a crash pulse, stepped with rapier3d, measured like an instrumented dummy.
//!
//! # Data flow
//! (`docs/architecture.md` draws it and says what lives in each folder.)
//! `scenes/*.ron` → [`scene::Scene`] (serde, validated) → [`sim::World`] (rapier3d bodies and
//! spherical joints + SeatLab's force elements) → per-step samples (sensor channels) →
//! [`run`] (CSV channels, JSON report, and an MCAP recording through [`record`]); a
//! [`frame::Frame`] per instant (live from the world, or rebuilt from a recording) → [`render`].
//!
//! # Conventions
//! - SI units inside (m, kg, s, N, rad); units in field names at file boundaries (`_mm`, `_deg`).
//! - Vehicle (sled) frame: x forward (direction of travel), y left, z up. SAE J211 uses z down:
//!   every channel states its frame. The simulation runs in the vehicle frame; the pulse enters
//!   as the inertial field −a_vehicle(t).
//! - Accelerations in channels are inertial (relative to the vehicle + vehicle acceleration).
//! - Joint loads: the force and moment (about the joint centre) that the parent segment exerts on
//!   the child, from the free-body balance of the subtree, in the child's segment frame.

pub mod anthropometry;
#[cfg(feature = "gui")]
pub mod app;
pub mod certify;
pub mod channels;
pub mod cli;
pub mod criteria;
pub mod csv_io;
pub mod frame;
pub mod fuzzing;
pub mod numfmt;
pub mod outputs;
pub mod plot_svg;
pub mod record;
#[cfg(feature = "gui")]
pub mod render;
pub mod run;
pub mod scene;
pub mod session;
pub mod sim;
pub mod sweep;
#[cfg(feature = "gui")]
pub mod ui;
pub mod units;

/// Longest quoted value in a message, in characters.
pub const CLIP_CHARS: usize = 200;

/// `s` for quoting in a message: cut to [`CLIP_CHARS`] characters with the number left out.
pub fn clip(s: &str) -> std::borrow::Cow<'_, str> {
    match s.char_indices().nth(CLIP_CHARS) {
        None => std::borrow::Cow::Borrowed(s),
        Some((i, _)) => std::borrow::Cow::Owned(format!("{}… ({} more characters)", &s[..i], s[i..].chars().count())),
    }
}

/// `msg` with every `back-quoted` value longer than [`CLIP_CHARS`] cut (see [`clip`]), and the
/// whole message cut to 20 times that: what SeatLab prints of an error.
pub fn clip_quoted(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(CLIP_CHARS * 20));
    for (i, part) in msg.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 1 { out.push_str(&clip(part)) } else { out.push_str(part) }
    }
    match out.char_indices().nth(CLIP_CHARS * 20) {
        Some((i, _)) => format!("{}… (message cut)", &out[..i]),
        None => out,
    }
}
