//! Physical constants and unit conversions shared by every layer (below everything: imports nothing).

/// Standard gravity, m/s² (the g of accelerations in g).
pub const G0: f64 = 9.806_65;

/// Metres per millimetre.
pub const M_PER_MM: f64 = 1e-3;
