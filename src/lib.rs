//! SeatLab: a crash-sled simulator — a 20-segment superellipsoid occupant on a seat, belted, thrown
//! by a crash pulse, stepped with rapier3d, measured like an instrumented dummy.
//!
//! # Data flow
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
pub mod app;
pub mod criteria;
pub mod frame;
pub mod iso_mme;
pub mod record;
pub mod render;
pub mod render_cli;
pub mod replay_cli;
pub mod run;
pub mod scene;
pub mod sim;
pub mod sweep;
pub mod ui;
