//! Range and consistency checks of a parsed scene; every error names the field path and the allowed range.

use std::path::Path;

use super::{
    AnchorPoint, BeltDesc, BeltNodeDesc, ContactLaw, FrictionDesc, PlateDesc, PulseShape, Scene, SceneError, WebbingLaw,
};
use crate::anthropometry::SEGMENT_NAMES;

/// Occupants one seat (bench) takes.
const MAX_OCCUPANTS: usize = 4;

/// Closest lateral spacing of two occupants' mid-sagittal planes.
const MIN_OCCUPANT_SPACING_MM: f64 = 300.0;

/// Channel roots an occupant name must not shadow.
const RESERVED_NAMES: [&str; 11] =
    ["vehicle", "seat", "belt", "contact", "pair", "tether", "energy", "joint", "t1", "plate", "airbag"];

/// Largest crash-phase step, ms: the sample period CFC 1000 still accepts (5 kHz).
pub const MAX_DT_MS: f64 = 0.2;

struct Checker<'a> {
    file: &'a Path,
}

impl Checker<'_> {
    fn err(&self, field: &str, value: impl std::fmt::Display, allowed: &str) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_owned(),
            field: field.to_owned(),
            value: crate::clip(&value.to_string()).into_owned(),
            allowed: crate::clip(allowed).into_owned(),
        }
    }

    /// `lo <= v <= hi`, finite.
    fn range(&self, field: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.err(field, v, &format!("allowed range [{lo}, {hi}]")))
        }
    }

    /// `lo < v <= hi`, finite.
    fn positive(&self, field: &str, v: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > 0.0 && v <= hi {
            Ok(())
        } else {
            Err(self.err(field, v, &format!("allowed range (0, {hi}]")))
        }
    }

    fn point(&self, field: &str, p: (f64, f64, f64)) -> Result<(), SceneError> {
        let lim = 10_000.0;
        self.range(&format!("{field}.0"), p.0, -lim, lim)?;
        self.range(&format!("{field}.1"), p.1, -lim, lim)?;
        self.range(&format!("{field}.2"), p.2, -lim, lim)
    }

    fn law(&self, field: &str, law: &ContactLaw) -> Result<(), SceneError> {
        match law {
            ContactLaw::Linear { stiffness_n_per_m, damping_n_s_per_m } => {
                self.positive(&format!("{field}.stiffness_n_per_m"), *stiffness_n_per_m, 1e8)?;
                self.range(&format!("{field}.damping_n_s_per_m"), *damping_n_s_per_m, 0.0, 1e5)
            }
            ContactLaw::Table { loading_mm_n, unloading_stiffness_n_per_m, damping_n_s_per_m } => {
                if loading_mm_n.len() < 2 {
                    return Err(self.err(
                        &format!("{field}.loading_mm_n"),
                        format!("{} points", loading_mm_n.len()),
                        "at least 2 points (penetration mm, force N)",
                    ));
                }
                let mut prev = (-1.0, -1.0);
                for (i, &(d, f)) in loading_mm_n.iter().enumerate() {
                    let name = format!("{field}.loading_mm_n[{i}]");
                    self.range(&format!("{name}.0"), d, 0.0, 1000.0)?;
                    self.range(&format!("{name}.1"), f, 0.0, 1e7)?;
                    if d <= prev.0 || f < prev.1 {
                        return Err(self.err(
                            &name,
                            format!("({d}, {f})"),
                            "penetration strictly increasing and force non-decreasing",
                        ));
                    }
                    prev = (d, f);
                }
                if loading_mm_n[0] != (0.0, 0.0) {
                    return Err(self.err(
                        &format!("{field}.loading_mm_n[0]"),
                        format!("{:?}", loading_mm_n[0]),
                        "the curve starts at (0.0, 0.0)",
                    ));
                }
                self.positive(&format!("{field}.unloading_stiffness_n_per_m"), *unloading_stiffness_n_per_m, 1e8)?;
                self.range(&format!("{field}.damping_n_s_per_m"), *damping_n_s_per_m, 0.0, 1e5)
            }
            ContactLaw::Polytropic { p0_pa, v0_m3, gamma, vn0_m_per_s } => {
                self.positive(&format!("{field}.p0_pa"), *p0_pa, 1e7)?;
                self.positive(&format!("{field}.v0_m3"), *v0_m3, 10.0)?;
                self.range(&format!("{field}.gamma"), *gamma, 1.0, 3.0)?;
                self.positive(&format!("{field}.vn0_m_per_s"), *vn0_m_per_s, 100.0)
            }
        }
    }

    fn friction(&self, field: &str, f: &FrictionDesc) -> Result<(), SceneError> {
        self.range(&format!("{field}.mu"), f.mu, 0.0, 2.0)?;
        self.positive(&format!("{field}.v0_m_per_s"), f.v0_m_per_s, 10.0)
    }

    fn plate(&self, field: &str, p: &PlateDesc, body_names: &[String]) -> Result<(), SceneError> {
        self.point(&format!("{field}.center_mm"), p.center_mm)?;
        let (nx, ny, nz) = p.normal;
        let len = (nx * nx + ny * ny + nz * nz).sqrt();
        if !len.is_finite() || len < 1e-6 {
            return Err(self.err(&format!("{field}.normal"), format!("{:?}", p.normal), "a non-zero finite vector"));
        }
        self.positive(&format!("{field}.half_length_mm"), p.half_length_mm, 10_000.0)?;
        self.positive(&format!("{field}.half_width_mm"), p.half_width_mm, 10_000.0)?;
        self.positive(&format!("{field}.thickness_mm"), p.thickness_mm, 10_000.0)?;
        self.law(&format!("{field}.law"), &p.law)?;
        self.friction(&format!("{field}.friction"), &p.friction)?;
        for (i, b) in p.bodies.iter().enumerate() {
            if !body_names.contains(b) {
                return Err(self.err(
                    &format!("{field}.bodies[{i}]"),
                    format!("{b:?}"),
                    &format!("one of {body_names:?}"),
                ));
            }
        }
        Ok(())
    }
}

/// Checks every field of `scene` against its allowed range.
pub fn validate(scene: &Scene, file: &Path) -> Result<(), SceneError> {
    let c = Checker { file };
    // Segment names name bodies only where there is an occupant to carry them.
    let segments: &[&str] = if scene.occupants.is_empty() { &[] } else { &SEGMENT_NAMES };
    let mut body_names: Vec<String> = segments.iter().map(|s| (*s).to_owned()).collect();
    for rb in &scene.rigid_bodies {
        body_names.push(rb.name.clone());
    }

    validate_occupants(&c, scene)?;
    validate_seat(&c, scene)?;
    validate_bodies(&c, scene, &body_names)?;
    for (k, b) in scene.belts.iter().enumerate() {
        validate_belt(&c, k, b, scene.occupants.len(), &body_names)?;
    }
    validate_airbags(&c, scene, &body_names)?;
    validate_pulse(&c, scene)?;
    validate_simulation(&c, &scene.simulation)
}

/// A direction: finite and non-zero.
fn direction(c: &Checker<'_>, field: &str, d: (f64, f64, f64)) -> Result<(), SceneError> {
    let len = (d.0 * d.0 + d.1 * d.1 + d.2 * d.2).sqrt();
    if len.is_finite() && len > 1e-6 { Ok(()) } else { Err(c.err(field, format!("{d:?}"), "a non-zero finite vector")) }
}

/// A time table: at least one point, x from 0 strictly increasing up to `x_max`, y in [0, y_max].
fn time_table(c: &Checker<'_>, field: &str, pts: &[(f64, f64)], x_max: f64, y_max: f64) -> Result<(), SceneError> {
    if pts.is_empty() || pts[0].0 != 0.0 {
        return Err(c.err(field, format!("{} points", pts.len()), "at least 1 point, the first at 0.0 ms"));
    }
    let mut prev = -1.0;
    for (i, &(x, y)) in pts.iter().enumerate() {
        c.range(&format!("{field}[{i}].0"), x, 0.0, x_max)?;
        c.range(&format!("{field}[{i}].1"), y, 0.0, y_max)?;
        if x <= prev {
            return Err(c.err(&format!("{field}[{i}]"), format!("({x}, {y})"), "time strictly increasing"));
        }
        prev = x;
    }
    Ok(())
}

/// Airbags and the steering wheel.
fn validate_airbags(c: &Checker<'_>, scene: &Scene, body_names: &[String]) -> Result<(), SceneError> {
    for (k, a) in scene.airbags.iter().enumerate() {
        let f = |s: &str| format!("airbags[{k}].{s}");
        let plain = !a.name.is_empty() && a.name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
        if !plain || scene.airbags[..k].iter().any(|o| o.name == a.name) {
            return Err(c.err(&f("name"), format!("{:?}", a.name), "a unique name of letters, digits and _"));
        }
        c.point(&f("mount_mm"), a.mount_mm)?;
        direction(c, &f("direction"), a.direction)?;
        c.range(&f("semi_axes_mm.0"), a.semi_axes_mm.0, 20.0, 1000.0)?;
        c.range(&f("semi_axes_mm.1"), a.semi_axes_mm.1, 20.0, 1000.0)?;
        c.range(&f("semi_axes_mm.2"), a.semi_axes_mm.2, 20.0, 1000.0)?;
        c.range(&f("exponent"), a.exponent, 2.0, 10.0)?;
        match a.trigger {
            super::AirbagTrigger::Time(ms) => c.range(&f("trigger.Time"), ms, 0.0, 1000.0)?,
            super::AirbagTrigger::Sensor { g, delay_ms } => {
                c.positive(&f("trigger.g"), g, 200.0)?;
                c.range(&f("trigger.delay_ms"), delay_ms, 0.0, 1000.0)?;
            }
        }
        c.range(&f("deploy_ms"), a.deploy_ms, 0.0, 200.0)?;
        time_table(c, &f("inflator.mass_flow_ms_kg_per_s"), &a.inflator.mass_flow_ms_kg_per_s, 1000.0, 100.0)?;
        time_table(c, &f("inflator.temperature_ms_k"), &a.inflator.temperature_ms_k, 1000.0, 5000.0)?;
        if let Some((i, _)) = a.inflator.temperature_ms_k.iter().enumerate().find(|(_, p)| p.1 < 100.0) {
            return Err(c.err(
                &f(&format!("inflator.temperature_ms_k[{i}].1")),
                a.inflator.temperature_ms_k[i].1,
                "allowed range [100, 5000] K",
            ));
        }
        c.range(&f("inflator.scale"), a.inflator.scale, 0.0, 10.0)?;
        c.range(&f("gas.cv_j_per_kg_k"), a.gas.cv_j_per_kg_k, 100.0, 20_000.0)?;
        let lo = a.gas.cv_j_per_kg_k * 1.05;
        if !(a.gas.cp_j_per_kg_k.is_finite() && a.gas.cp_j_per_kg_k >= lo && a.gas.cp_j_per_kg_k <= 30_000.0) {
            return Err(c.err(
                &f("gas.cp_j_per_kg_k"),
                a.gas.cp_j_per_kg_k,
                &format!("allowed range [{lo}, 30000] (γ = cp/cv ≥ 1.05)"),
            ));
        }
        for (i, v) in a.vents.iter().enumerate() {
            c.range(&f(&format!("vents[{i}].area_mm2")), v.area_mm2, 0.0, 100_000.0)?;
            c.range(&f(&format!("vents[{i}].discharge_coefficient")), v.discharge_coefficient, 0.0, 1.0)?;
            if let Some(p) = v.opens_at_kpa {
                c.range(&f(&format!("vents[{i}].opens_at_kpa")), p, 0.0, 1000.0)?;
            }
        }
        c.range(&f("fabric.leak_mm2_per_m2"), a.fabric.leak_mm2_per_m2, 0.0, 100_000.0)?;
        c.range(&f("ambient.pressure_kpa"), a.ambient.pressure_kpa, 10.0, 1000.0)?;
        c.range(&f("ambient.temperature_k"), a.ambient.temperature_k, 150.0, 500.0)?;
        c.range(&f("bottoming.gap_mm"), a.bottoming.gap_mm, 0.0, 500.0)?;
        c.range(&f("bottoming.stiffness_n_per_m"), a.bottoming.stiffness_n_per_m, 0.0, 1e8)?;
        for (i, b) in a.bodies.iter().enumerate() {
            if !body_names.contains(b) {
                return Err(c.err(&f(&format!("bodies[{i}]")), format!("{b:?}"), &format!("one of {body_names:?}")));
            }
        }
    }
    if let Some(w) = &scene.steering_wheel {
        c.point("steering_wheel.center_mm", w.center_mm)?;
        direction(c, "steering_wheel.axis", w.axis)?;
        c.positive("steering_wheel.rim_radius_mm", w.rim_radius_mm, 500.0)?;
        c.positive("steering_wheel.rim_section_mm", w.rim_section_mm, 0.5 * w.rim_radius_mm)?;
        c.positive("steering_wheel.hub_radius_mm", w.hub_radius_mm, w.rim_radius_mm - w.rim_section_mm)?;
        c.law("steering_wheel.law", &w.law)?;
        c.friction("steering_wheel.friction", &w.friction)?;
    }
    Ok(())
}

/// Occupant count, names, positions, sizes and postures.
fn validate_occupants(c: &Checker<'_>, scene: &Scene) -> Result<(), SceneError> {
    if scene.occupants.len() > MAX_OCCUPANTS {
        return Err(c.err(
            "occupants",
            format!("{} occupants", scene.occupants.len()),
            &format!("at most {MAX_OCCUPANTS} occupants, side by side on the one seat"),
        ));
    }
    if scene.occupants.len() > 1 {
        for (i, o) in scene.occupants.iter().enumerate() {
            let f = format!("occupants[{i}].name");
            let ok = o.name.chars().next().is_some_and(|ch| ch.is_ascii_lowercase())
                && o.name.chars().all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_')
                && !RESERVED_NAMES.contains(&o.name.as_str())
                && !SEGMENT_NAMES.contains(&o.name.as_str());
            if !ok {
                return Err(c.err(
                    &f,
                    format!("{:?}", o.name),
                    &format!(
                        "with several occupants each name prefixes its channels: lowercase letters, digits and _, \
                         starting with a letter, not one of {RESERVED_NAMES:?} or a segment name"
                    ),
                ));
            }
            for (j, other) in scene.occupants.iter().enumerate().take(i) {
                if other.name == o.name {
                    return Err(c.err(&f, format!("{:?}", o.name), &format!("unique (occupants[{j}] has it too)")));
                }
                if (other.y_mm - o.y_mm).abs() < MIN_OCCUPANT_SPACING_MM {
                    return Err(c.err(
                        &format!("occupants[{i}].y_mm"),
                        o.y_mm,
                        &format!(
                            "at least {MIN_OCCUPANT_SPACING_MM} mm from occupants[{j}].y_mm = {} (they would overlap)",
                            other.y_mm
                        ),
                    ));
                }
            }
        }
    }
    for (i, o) in scene.occupants.iter().enumerate() {
        let f = format!("occupants[{i}]");
        if let Some(h) = o.stature_mm {
            c.range(&format!("{f}.stature_mm"), h, 1000.0, 2200.0)?;
        }
        if let Some(m) = o.mass_kg {
            c.range(&format!("{f}.mass_kg"), m, 20.0, 200.0)?;
        }
        c.range(&format!("{f}.y_mm"), o.y_mm, -2000.0, 2000.0)?;
        if let Some(p) = o.iso_position {
            c.range(&format!("{f}.iso_position"), f64::from(p), 1.0, 9.0)?;
            if let Some(j) = scene.occupants[..i].iter().position(|x| x.iso_position == Some(p)) {
                return Err(c.err(&format!("{f}.iso_position"), p, &format!("unique (occupants[{j}] has it too)")));
            }
        }
        let p = &o.posture;
        if let Some(a) = p.thigh_angle_deg {
            c.range(&format!("{f}.posture.thigh_angle_deg"), a, -30.0, 45.0)?;
        }
        if let Some(a) = p.shank_angle_deg {
            c.range(&format!("{f}.posture.shank_angle_deg"), a, -30.0, 80.0)?;
        }
        c.range(&format!("{f}.posture.upper_arm_angle_deg"), p.upper_arm_angle_deg, -30.0, 90.0)?;
        if let Some(a) = p.forearm_angle_deg {
            c.range(&format!("{f}.posture.forearm_angle_deg"), a, -60.0, 80.0)?;
        }
        c.range(&format!("{f}.posture.head_pitch_deg"), p.head_pitch_deg, -30.0, 30.0)?;
        for (k, s) in o.fixed_segments.iter().enumerate() {
            if !SEGMENT_NAMES.contains(&s.as_str()) {
                return Err(c.err(
                    &format!("{f}.fixed_segments[{k}]"),
                    format!("{s:?}"),
                    &format!("one of {SEGMENT_NAMES:?}"),
                ));
            }
        }
        if scene.seat.is_none() {
            return Err(c.err("seat", "None", "a seat is required when there are occupants"));
        }
    }
    Ok(())
}

/// The seat, its headrest and suspension.
fn validate_seat(c: &Checker<'_>, scene: &Scene) -> Result<(), SceneError> {
    if let Some(s) = &scene.seat {
        c.range("seat.bight_mm.0", s.bight_mm.0, -5000.0, 5000.0)?;
        c.range("seat.bight_mm.1", s.bight_mm.1, -5000.0, 5000.0)?;
        c.range("seat.cushion_angle_deg", s.cushion_angle_deg, -10.0, 35.0)?;
        c.range("seat.cushion_length_mm", s.cushion_length_mm, 200.0, 1000.0)?;
        c.range("seat.width_mm", s.width_mm, 250.0, 2000.0)?;
        c.range("seat.backrest_angle_deg", s.backrest_angle_deg, -10.0, 60.0)?;
        c.range("seat.backrest_height_mm", s.backrest_height_mm, 200.0, 1200.0)?;
        c.positive("seat.foam_thickness_mm", s.foam_thickness_mm, 500.0)?;
        c.law("seat.cushion_law", &s.cushion_law)?;
        c.law("seat.backrest_law", &s.backrest_law)?;
        c.friction("seat.friction", &s.friction)?;
        if let Some(h) = &s.headrest {
            c.range("seat.headrest.backset_mm", h.backset_mm, 0.0, 300.0)?;
            c.range("seat.headrest.height_mm", h.height_mm, -200.0, 200.0)?;
            c.range("seat.headrest.tilt_deg", h.tilt_deg, -45.0, 45.0)?;
            c.range("seat.headrest.face_height_mm", h.face_height_mm, 50.0, 500.0)?;
            c.range("seat.headrest.width_mm", h.width_mm, 50.0, 1000.0)?;
            c.positive("seat.headrest.thickness_mm", h.thickness_mm, 500.0)?;
            c.law("seat.headrest.law", &h.law)?;
            c.friction("seat.headrest.friction", &h.friction)?;
        }
        if let Some(sp) = &s.suspension {
            let f = "seat.suspension";
            c.positive(&format!("{f}.seat_mass_kg"), sp.seat_mass_kg, 500.0)?;
            let (x, y, z) = sp.axis;
            let len = (x * x + y * y + z * z).sqrt();
            if !len.is_finite() || len < 1e-6 {
                return Err(c.err(&format!("{f}.axis"), format!("{:?}", sp.axis), "a non-zero finite vector"));
            }
            c.range(&format!("{f}.stiffness_n_per_m"), sp.stiffness_n_per_m, 0.0, 1e7)?;
            c.range(&format!("{f}.damping_n_s_per_m"), sp.damping_n_s_per_m, 0.0, 1e5)?;
            if let Some(p) = sp.preload_n {
                c.range(&format!("{f}.preload_n"), p, -1e5, 1e5)?;
            }
            c.range(&format!("{f}.stroke_mm.0"), sp.stroke_mm.0, 0.0, 500.0)?;
            c.range(&format!("{f}.stroke_mm.1"), sp.stroke_mm.1, 0.0, 500.0)?;
            c.positive(&format!("{f}.stop_stiffness_n_per_m"), sp.stop_stiffness_n_per_m, 1e8)?;
        }
    }
    Ok(())
}

/// Interior and scene plates, plain rigid bodies and tethers.
fn validate_bodies(c: &Checker<'_>, scene: &Scene, body_names: &[String]) -> Result<(), SceneError> {
    for (kind, p) in scene.interior.plates() {
        if let Some(p) = p {
            c.plate(&format!("interior.{}", kind.field()), p, body_names)?;
        }
    }
    for (k, p) in scene.plates.iter().enumerate() {
        c.plate(&format!("plates[{k}]"), p, body_names)?;
    }

    for (k, rb) in scene.rigid_bodies.iter().enumerate() {
        let f = format!("rigid_bodies[{k}]");
        if SEGMENT_NAMES.contains(&rb.name.as_str()) || scene.rigid_bodies[..k].iter().any(|o| o.name == rb.name) {
            return Err(c.err(&format!("{f}.name"), &rb.name, "a unique name, not a segment name"));
        }
        c.range(&format!("{f}.mass_kg"), rb.mass_kg, 1e-3, 1e5)?;
        c.range(&format!("{f}.exponent"), rb.exponent, 2.0, 20.0)?;
        c.positive(&format!("{f}.semi_axes_mm.0"), rb.semi_axes_mm.0, 5000.0)?;
        c.positive(&format!("{f}.semi_axes_mm.1"), rb.semi_axes_mm.1, 5000.0)?;
        c.positive(&format!("{f}.semi_axes_mm.2"), rb.semi_axes_mm.2, 5000.0)?;
        if let Some((a, b, d)) = rb.inertia_kg_m2 {
            c.positive(&format!("{f}.inertia_kg_m2.0"), a, 1e5)?;
            c.positive(&format!("{f}.inertia_kg_m2.1"), b, 1e5)?;
            c.positive(&format!("{f}.inertia_kg_m2.2"), d, 1e5)?;
        }
        c.point(&format!("{f}.position_mm"), rb.position_mm)?;
        c.range(&format!("{f}.rotation_deg.0"), rb.rotation_deg.0, -360.0, 360.0)?;
        c.range(&format!("{f}.rotation_deg.1"), rb.rotation_deg.1, -360.0, 360.0)?;
        c.range(&format!("{f}.rotation_deg.2"), rb.rotation_deg.2, -360.0, 360.0)?;
        let v = rb.velocity_m_per_s;
        c.range(&format!("{f}.velocity_m_per_s.0"), v.0, -100.0, 100.0)?;
        c.range(&format!("{f}.velocity_m_per_s.1"), v.1, -100.0, 100.0)?;
        c.range(&format!("{f}.velocity_m_per_s.2"), v.2, -100.0, 100.0)?;
    }

    for (k, im) in scene.impactors.iter().enumerate() {
        let f = format!("impactors[{k}]");
        let plain = im.name.chars().next().is_some_and(|ch| ch.is_ascii_lowercase())
            && im.name.chars().all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_');
        if !plain || scene.impactors[..k].iter().any(|o| o.name == im.name) {
            return Err(c.err(
                &format!("{f}.name"),
                format!("{:?}", im.name),
                "a unique name of lowercase letters, digits and _, starting with a letter",
            ));
        }
        c.range(&format!("{f}.mass_kg"), im.mass_kg, 0.1, 1e4)?;
        c.positive(&format!("{f}.face_diameter_mm"), im.face_diameter_mm, 2000.0)?;
        c.point(&format!("{f}.face_center_mm"), im.face_center_mm)?;
        let (dx, dy, dz) = im.direction;
        let len = (dx * dx + dy * dy + dz * dz).sqrt();
        if !len.is_finite() || len < 1e-6 {
            return Err(c.err(&format!("{f}.direction"), format!("{:?}", im.direction), "a non-zero finite vector"));
        }
        c.range(&format!("{f}.speed_m_per_s"), im.speed_m_per_s, 0.0, 50.0)?;
        if let Some(g) = im.gap_mm {
            c.range(&format!("{f}.gap_mm"), g, 0.0, 1000.0)?;
        }
        c.law(&format!("{f}.law"), &im.law)?;
        c.friction(&format!("{f}.friction"), &im.friction)?;
        if im.bodies.is_empty() {
            return Err(c.err(&format!("{f}.bodies"), "[]", "at least one body name"));
        }
        for (i, b) in im.bodies.iter().enumerate() {
            if !body_names.contains(b) {
                return Err(c.err(&format!("{f}.bodies[{i}]"), format!("{b:?}"), &format!("one of {body_names:?}")));
            }
        }
    }

    for (k, t) in scene.tethers.iter().enumerate() {
        let f = format!("tethers[{k}]");
        if !scene.rigid_bodies.iter().any(|b| b.name == t.body) {
            let names: Vec<&str> = scene.rigid_bodies.iter().map(|b| b.name.as_str()).collect();
            return Err(c.err(&format!("{f}.body"), &t.body, &format!("one of {names:?}")));
        }
        c.point(&format!("{f}.anchor_mm"), t.anchor_mm)?;
        c.positive(&format!("{f}.stiffness_n_per_m"), t.stiffness_n_per_m, 1e8)?;
        c.range(&format!("{f}.damping_n_s_per_m"), t.damping_n_s_per_m, 0.0, 1e6)?;
        if let Some(l) = t.rest_length_mm {
            c.range(&format!("{f}.rest_length_mm"), l, 0.0, 10_000.0)?;
        }
    }
    Ok(())
}

/// The pulse direction and shape.
fn validate_pulse(c: &Checker<'_>, scene: &Scene) -> Result<(), SceneError> {
    let (dx, dy, dz) = scene.pulse.direction;
    if !(dx * dx + dy * dy + dz * dz).is_normal() {
        return Err(c.err("pulse.direction", format!("{:?}", scene.pulse.direction), "a non-zero vector"));
    }
    match &scene.pulse.shape {
        PulseShape::None | PulseShape::Csv(_) => {}
        PulseShape::HalfSine { delta_v_kmh, duration_ms } => {
            c.range("pulse.shape.delta_v_kmh", *delta_v_kmh, -200.0, 200.0)?;
            c.positive("pulse.shape.duration_ms", *duration_ms, 2000.0)?;
        }
        PulseShape::Parabolic { delta_v_kmh, duration_ms } => {
            c.range("pulse.shape.delta_v_kmh", *delta_v_kmh, -200.0, 200.0)?;
            c.positive("pulse.shape.duration_ms", *duration_ms, 2000.0)?;
        }
        PulseShape::Constant { decel_g, duration_ms } => {
            c.range("pulse.shape.decel_g", *decel_g, -200.0, 200.0)?;
            c.positive("pulse.shape.duration_ms", *duration_ms, 10_000.0)?;
        }
        PulseShape::Triangle { peak_g, peak_ms, duration_ms } => {
            c.range("pulse.shape.peak_g", *peak_g, -200.0, 200.0)?;
            c.positive("pulse.shape.duration_ms", *duration_ms, 2000.0)?;
            c.range("pulse.shape.peak_ms", *peak_ms, 0.0, *duration_ms)?;
        }
        PulseShape::Trapezoid { plateau_g, rise_ms, plateau_ms, fall_ms } => {
            c.range("pulse.shape.plateau_g", *plateau_g, -200.0, 200.0)?;
            c.range("pulse.shape.rise_ms", *rise_ms, 0.0, 2000.0)?;
            c.range("pulse.shape.plateau_ms", *plateau_ms, 0.0, 2000.0)?;
            c.range("pulse.shape.fall_ms", *fall_ms, 0.0, 2000.0)?;
        }
        PulseShape::Table(points) => {
            if points.len() < 2 {
                return Err(c.err("pulse.shape", format!("{} points", points.len()), "at least 2 (ms, g) points"));
            }
            let mut prev = f64::NEG_INFINITY;
            for (k, &(t, a)) in points.iter().enumerate() {
                c.range(&format!("pulse.shape[{k}].0"), t, 0.0, 10_000.0)?;
                c.range(&format!("pulse.shape[{k}].1"), a, -200.0, 200.0)?;
                if t <= prev {
                    return Err(c.err(&format!("pulse.shape[{k}].0"), t, "time strictly increasing"));
                }
                prev = t;
            }
        }
    }
    Ok(())
}

/// Time step, duration, gravity and settling.
fn validate_simulation(c: &Checker<'_>, s: &super::SimulationDesc) -> Result<(), SceneError> {
    // The criteria filter head accelerations at CFC 1000, which needs a sample every 0.2 ms or
    // less (`Cfc::min_sample_rate_hz`); channels are sampled every step.
    if !(s.dt_ms.is_finite() && (0.001..=MAX_DT_MS).contains(&s.dt_ms)) {
        return Err(c.err(
            "simulation.dt_ms",
            s.dt_ms,
            &format!(
                "allowed range [0.001, {MAX_DT_MS}] (channels are sampled every step and the CFC 1000 filter of the \
                 head criteria needs at least 5 kHz)"
            ),
        ));
    }
    c.range("simulation.duration_ms", s.duration_ms, s.dt_ms, 10_000.0)?;
    c.range("simulation.gravity_m_per_s2", s.gravity_m_per_s2, -100.0, 100.0)?;
    let st = &s.settling;
    c.range("simulation.settling.dt_ms", st.dt_ms, 0.001, 2.0)?;
    c.positive("simulation.settling.kinetic_energy_threshold_j", st.kinetic_energy_threshold_j, 1e3)?;
    c.range("simulation.settling.min_duration_ms", st.min_duration_ms, 0.0, 60_000.0)?;
    c.range("simulation.settling.max_duration_ms", st.max_duration_ms, st.min_duration_ms, 60_000.0)?;
    Ok(())
}

fn anchor(c: &Checker<'_>, field: &str, a: &AnchorPoint) -> Result<(), SceneError> {
    match a {
        AnchorPoint::Vehicle(p) | AnchorPoint::Seat(p) => c.point(field, *p),
    }
}

fn curve(c: &Checker<'_>, field: &str, pts: &[(f64, f64)], x_max: f64, y_max: f64) -> Result<(), SceneError> {
    if pts.len() < 2 || pts[0] != (0.0, 0.0) {
        return Err(c.err(field, format!("{} points", pts.len()), "at least 2 points starting at (0.0, 0.0)"));
    }
    let mut prev = (-1.0, -1.0);
    for (i, &(x, y)) in pts.iter().enumerate() {
        c.range(&format!("{field}[{i}].0"), x, 0.0, x_max)?;
        c.range(&format!("{field}[{i}].1"), y, 0.0, y_max)?;
        if x <= prev.0 || y < prev.1 {
            return Err(c.err(
                &format!("{field}[{i}]"),
                format!("({x}, {y})"),
                "x strictly increasing, y non-decreasing",
            ));
        }
        prev = (x, y);
    }
    Ok(())
}

fn validate_belt(
    c: &Checker<'_>,
    k: usize,
    b: &BeltDesc,
    occupants: usize,
    bodies: &[String],
) -> Result<(), SceneError> {
    let f = format!("belts[{k}]");
    if occupants > 0 && b.occupant >= occupants {
        return Err(c.err(&format!("{f}.occupant"), b.occupant, &format!("an occupant index below {occupants}")));
    }
    let n = b.path.len();
    let is_end = |node: &BeltNodeDesc| matches!(node, BeltNodeDesc::Anchor(_) | BeltNodeDesc::Retractor(_));
    if n < 3 || !is_end(&b.path[0]) || !is_end(&b.path[n - 1]) {
        return Err(c.err(
            &format!("{f}.path"),
            format!("{n} nodes"),
            "at least 3 nodes, the first and last an Anchor(..) or Retractor(..)",
        ));
    }
    let mut retractors = 0;
    let mut parts = 1;
    for (q, node) in b.path.iter().enumerate() {
        let qf = format!("{f}.path[{q}]");
        match node {
            BeltNodeDesc::Anchor(a) => anchor(c, &qf, a)?,
            BeltNodeDesc::Retractor(a) => {
                retractors += 1;
                anchor(c, &qf, a)?;
            }
            BeltNodeDesc::Ring { at, friction } => {
                anchor(c, &format!("{qf}.at"), at)?;
                c.range(&format!("{qf}.friction"), *friction, 0.0, 2.0)?;
                parts += 1;
            }
            BeltNodeDesc::Body { segment, y_mm, z_mm } | BeltNodeDesc::BodyRing { segment, y_mm, z_mm, .. } => {
                if let BeltNodeDesc::BodyRing { friction, .. } = node {
                    c.range(&format!("{qf}.friction"), *friction, 0.0, 2.0)?;
                    parts += 1;
                }
                if !bodies.contains(segment) {
                    return Err(c.err(&format!("{qf}.segment"), format!("{segment:?}"), &format!("one of {bodies:?}")));
                }
                c.range(&format!("{qf}.y_mm"), *y_mm, -500.0, 500.0)?;
                c.range(&format!("{qf}.z_mm"), *z_mm, -500.0, 500.0)?;
            }
        }
        if q > 0 && q + 1 < n && is_end(node) {
            return Err(c.err(&qf, "an end node inside the path", "Anchor and Retractor only as first or last node"));
        }
    }
    if retractors > 1 {
        return Err(c.err(&format!("{f}.path"), format!("{retractors} retractors"), "at most one Retractor end"));
    }
    if (retractors == 1) != b.retractor.is_some() {
        return Err(c.err(
            &format!("{f}.retractor"),
            if b.retractor.is_some() { "Some(..)" } else { "None" },
            "a retractor description exactly when the path has a Retractor(..) end",
        ));
    }
    if !b.part_names.is_empty() && b.part_names.len() != parts {
        return Err(c.err(
            &format!("{f}.part_names"),
            b.part_names.len(),
            &format!("{parts} names (one per part between rings)"),
        ));
    }
    c.positive(&format!("{f}.stiffness_scale"), b.stiffness_scale, 10.0)?;
    c.range(&format!("{f}.slack_mm"), b.slack_mm, 0.0, 500.0)?;
    webbing(c, &format!("{f}.webbing"), &b.webbing)?;
    if !b.part_webbing.is_empty() && b.part_webbing.len() != parts {
        return Err(c.err(
            &format!("{f}.part_webbing"),
            b.part_webbing.len(),
            &format!("{parts} laws (one per part) or none"),
        ));
    }
    for (i, law) in b.part_webbing.iter().enumerate() {
        webbing(c, &format!("{f}.part_webbing[{i}]"), law)?;
    }
    if let Some(r) = &b.retractor {
        let rf = format!("{f}.retractor");
        if let Some(g) = r.vehicle_lock_g {
            c.range(&format!("{rf}.vehicle_lock_g"), g, 0.01, 50.0)?;
        }
        if let Some(a) = r.webbing_lock_m_per_s2 {
            c.range(&format!("{rf}.webbing_lock_m_per_s2"), a, 0.1, 1e4)?;
        }
        c.range(&format!("{rf}.lock_delay_ms"), r.lock_delay_ms, 0.0, 500.0)?;
        c.positive(&format!("{rf}.spool_stiffness_n_per_m"), r.spool_stiffness_n_per_m, 1e9)?;
        c.range(&format!("{rf}.rewind_force_n"), r.rewind_force_n, 0.0, 200.0)?;
        if let Some(p) = &r.pretensioner {
            let pf = format!("{rf}.pretensioner");
            match &p.trigger {
                crate::scene::PretensionerTrigger::Time(t) => c.range(&format!("{pf}.trigger"), *t, 0.0, 10_000.0)?,
                crate::scene::PretensionerTrigger::Decel { g, delay_ms } => {
                    c.range(&format!("{pf}.trigger.g"), *g, 0.01, 100.0)?;
                    c.range(&format!("{pf}.trigger.delay_ms"), *delay_ms, 0.0, 500.0)?;
                }
            }
            curve(c, &format!("{pf}.pull_in_ms_mm"), &p.pull_in_ms_mm, 1000.0, 1000.0)?;
            c.positive(&format!("{pf}.force_limit_n"), p.force_limit_n, 1e6)?;
        }
        for (i, st) in r.load_limiter.iter().enumerate() {
            let sf = format!("{rf}.load_limiter[{i}]");
            c.positive(&format!("{sf}.force_n"), st.force_n, 1e6)?;
            if let Some(u) = st.until_payout_mm {
                c.positive(&format!("{sf}.until_payout_mm"), u, 2000.0)?;
            }
        }
        if let Some(cf) = &r.constant_force {
            c.positive(&format!("{rf}.constant_force.force_n"), cf.force_n, 1e6)?;
            c.range(&format!("{rf}.constant_force.ramp_ms"), cf.ramp_ms, 0.0, 1000.0)?;
        }
    }
    Ok(())
}

fn webbing(c: &Checker<'_>, wf: &str, law: &WebbingLaw) -> Result<(), SceneError> {
    match law {
        WebbingLaw::Linear { stiffness_n_per_strain, damping_n_s_per_strain } => {
            c.positive(&format!("{wf}.stiffness_n_per_strain"), *stiffness_n_per_strain, 1e8)?;
            c.range(&format!("{wf}.damping_n_s_per_strain"), *damping_n_s_per_strain, 0.0, 1e6)?;
        }
        WebbingLaw::Polynomial { loading, rate_n_s_per_m, unloading } => {
            for (i, v) in [loading.0, loading.1, loading.2].into_iter().enumerate() {
                c.range(&format!("{wf}.loading.{i}"), v, -1e12, 1e12)?;
            }
            c.positive(&format!("{wf}.loading.0"), loading.0, 1e9)?;
            c.range(&format!("{wf}.rate_n_s_per_m"), *rate_n_s_per_m, 0.0, 1e7)?;
            c.range(&format!("{wf}.unloading.0"), unloading.0, -1e12, 1e12)?;
            c.range(&format!("{wf}.unloading.1"), unloading.1, -1e12, 1e12)?;
        }
        WebbingLaw::Table { loading_pct_n, unloading_pct_n, damping_n_s_per_strain } => {
            curve(c, &format!("{wf}.loading_pct_n"), loading_pct_n, 100.0, 1e6)?;
            curve(c, &format!("{wf}.unloading_pct_n"), unloading_pct_n, 100.0, 1e6)?;
            c.range(&format!("{wf}.damping_n_s_per_strain"), *damping_n_s_per_strain, 0.0, 1e6)?;
        }
    }
    Ok(())
}
