//! The simulation: rapier3d rigid bodies and spherical joints, with SeatLab's own force elements
//! (penalty contacts, friction, belts, joint resistance) and sensors, stepped in the vehicle frame.
//!
//! The crash pulse enters as the inertial field −a_vehicle(t) added to gravity on every dynamic
//! body; accelerometer channels report inertial acceleration (relative + vehicle).

pub mod airbag;
pub mod belt;
pub mod chest;
pub mod contact;
pub mod positioning;
pub mod pulse;
pub mod superellipsoid;
mod world;

/// Uniform numbers in [0, 1) from a xorshift generator, for the tests' random cases (fixed seeds:
/// the tests repeat).
#[cfg(test)]
pub(crate) fn test_uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub use world::{
    ChannelDesc, ContactPair, JointAngleReading, Phase, SettleReport, SimError, World, settling_key,
    settling_key_with_headrest_place,
};
