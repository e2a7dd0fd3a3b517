//! Occupant segment and joint tables (20 segments, 19 spherical joints) read from `assets/occupants/`.
//!
//! Frames: each segment's frame is parallel to the body frame of the standing posture (x forward,
//! y left, z up); the seated posture rotates segments about their joints (`sim::positioning`).

use glam::DVec3;

use serde::{Deserialize, Serialize};

/// Anthropometric size presets shipped in `assets/occupants/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SizePreset {
    /// Hybrid III 5th-percentile female.
    Female05,
    /// Hybrid III 50th-percentile male.
    Male50,
    /// Hybrid III 95th-percentile male.
    Male95,
}

impl SizePreset {
    /// The asset file stem of the preset.
    pub fn asset_stem(self) -> &'static str {
        match self {
            Self::Female05 => "occupant20_05F",
            Self::Male50 => "occupant20_50M",
            Self::Male95 => "occupant20_95M",
        }
    }
}

/// The 20 segment names, root first, in the order of the asset tables.
pub const SEGMENT_NAMES: [&str; 20] = [
    "pelvis",
    "abdomen",
    "thorax",
    "lower_neck",
    "upper_neck",
    "head",
    "L_clavicle",
    "L_upper_arm",
    "L_forearm",
    "L_hand",
    "L_thigh",
    "L_shank",
    "L_foot",
    "R_clavicle",
    "R_upper_arm",
    "R_forearm",
    "R_hand",
    "R_thigh",
    "R_shank",
    "R_foot",
];

/// Index of a segment by name (a `const fn`: a constant index is found when compiling).
pub const fn segment_index(name: &str) -> Option<usize> {
    let mut i = 0;
    while i < SEGMENT_NAMES.len() {
        if str_eq(SEGMENT_NAMES[i], name) {
            return Some(i);
        }
        i += 1;
    }
    None
}

/// `a == b`, usable in a constant.
const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// One rigid segment of the occupant.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentDesc {
    /// Name (one of [`SEGMENT_NAMES`]).
    pub name: String,
    /// Parent segment index (None for the pelvis).
    pub parent: Option<usize>,
    /// Name of the joint to the parent.
    pub joint: String,
    /// Mass.
    pub mass_kg: f64,
    /// Superellipsoid semi-axes in the segment frame.
    pub semi_axes_m: DVec3,
    /// Superellipsoid degree.
    pub exponent: f64,
    /// Principal inertia about the centre of mass, segment axes.
    pub inertia_kg_m2: DVec3,
    /// Joint centre relative to the parent's centre of mass (parent frame).
    pub joint_in_parent_m: DVec3,
    /// Joint centre relative to this segment's centre of mass.
    pub joint_in_child_m: DVec3,
    /// Where the numbers come from.
    pub source: String,
}

/// Passive resistance of one rotational axis of a joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisResistance {
    /// Free range lower bound, rad (relative to the seated posture).
    pub free_min_rad: f64,
    /// Free range upper bound, rad.
    pub free_max_rad: f64,
    /// Stiffness for positive rotation.
    pub stiffness_pos_nm_per_rad: f64,
    /// Stiffness for negative rotation.
    pub stiffness_neg_nm_per_rad: f64,
    /// Extra stiffness beyond the free range.
    pub stop_stiffness_nm_per_rad: f64,
    /// Viscous damping.
    pub damping_nms_per_rad: f64,
    /// Progression of the stop: beyond the free range by e the stop torque is
    /// k_stop e (1 + e / e₀); e₀ in rad (0: a linear stop).
    pub stop_progression_rad: f64,
    /// Fraction of the stop torque lost while the joint moves back out of the stop (a rubber
    /// bumper's hysteresis), 0–1.
    pub stop_energy_loss: f64,
    /// How far past the free range the end stop lets the joint go before the segment is beyond
    /// the joint's range of motion, rad (the bumper's travel; a kinematic check, not a force).
    pub stop_travel_rad: f64,
    /// Width of the stop's soft onset, rad (0: the stop's stiffness starts at once). Over the first
    /// e_s beyond the free range the stop's stiffness grows linearly from zero, so the stop acts on
    /// the depth g(e) = e²/(2 e_s) there and e − e_s/2 past it: torque and stiffness are continuous
    /// where the stop engages (a bumper's rounded nose, not a wall).
    pub stop_onset_rad: f64,
    /// The joint's constant (Coulomb) friction as its "g setting": the friction holds the distal
    /// limb, held straight and level, against this many g (1: the Hybrid III's "1 g"; 0: none).
    pub friction_g: f64,
    /// The friction torque that setting gives on this occupant's segments, N·m (set by
    /// [`OccupantModel::load`]: `friction_g` × g₀ × [`distal_limb_moment_kg_m`]).
    pub friction_nm: f64,
}

/// Rotation rate below which the stop hysteresis fades in, rad/s.
const JOINT_RATE_SCALE_RAD_PER_S: f64 = 0.5;

impl AxisResistance {
    /// Resisting torque about this axis for a rotation `theta_rad` at rate `rate_rad_per_s`
    /// (sign opposite to the rotation): the range's stiffness and the progressive stop beyond it
    /// (less its hysteresis when moving back out).
    pub fn torque_nm(&self, theta_rad: f64, rate_rad_per_s: f64) -> f64 {
        let k = if theta_rad >= 0.0 { self.stiffness_pos_nm_per_rad } else { self.stiffness_neg_nm_per_rad };
        let mut tau = -k * theta_rad;
        let beyond = if theta_rad > self.free_max_rad {
            theta_rad - self.free_max_rad
        } else if theta_rad < self.free_min_rad {
            theta_rad - self.free_min_rad
        } else {
            0.0
        };
        if beyond != 0.0 {
            let beyond = self.stop_depth_rad(beyond);
            let progression =
                if self.stop_progression_rad > 0.0 { 1.0 + beyond.abs() / self.stop_progression_rad } else { 1.0 };
            // +1 driving deeper into the stop, −1 coming back out; smooth through rest.
            let loading = (beyond.signum() * rate_rad_per_s / JOINT_RATE_SCALE_RAD_PER_S).tanh();
            let kept = 1.0 - self.stop_energy_loss * 0.5 * (1.0 - loading);
            tau -= self.stop_stiffness_nm_per_rad * beyond * progression * kept;
        }
        tau
    }

    /// The depth the stop acts on for a rotation `beyond_rad` past the free range (signed): the
    /// rotation itself, or with a soft onset e_s, e²/(2 e_s) up to e_s and e − e_s/2 past it.
    fn stop_depth_rad(&self, beyond_rad: f64) -> f64 {
        let es = self.stop_onset_rad;
        if es <= 0.0 {
            return beyond_rad;
        }
        let e = beyond_rad.abs();
        let g = if e < es { e * e / (2.0 * es) } else { e - 0.5 * es };
        g.copysign(beyond_rad)
    }
}

/// The resistance of a joint about the x, y, z axes of the parent frame.
#[derive(Clone, Debug, PartialEq)]
pub struct JointResistance {
    /// Joint name.
    pub joint: String,
    /// Per axis x, y, z.
    pub axes: [AxisResistance; 3],
    /// Source.
    pub source: String,
}

/// The rib cage behind the sternum: force against the sternum's rearward deflection relative to
/// the spine (the Hybrid III chest potentiometer's measure).
#[derive(Clone, Debug, PartialEq)]
pub struct ChestLaw {
    /// Loading curve: (deflection mm, force N), from (0, 0), extrapolated with the last slope.
    pub loading_mm_n: Vec<(f64, f64)>,
    /// Unloading (and reloading) slope below the largest deflection reached, N/m, down to …
    pub unloading_stiffness_n_per_m: f64,
    /// … the unloading curve: the loading curve times this ratio (0 to 1).
    pub unloading_ratio: f64,
    /// Viscous damping of the sternum's motion, N·s/m.
    pub damping_n_s_per_m: f64,
    /// Top of the rib cage above the thorax's centre, m: loads on the front below it press on
    /// the sternum, those above (the shoulder belt over the clavicle) go to the spine.
    pub top_m: f64,
    /// Where the numbers come from.
    pub source: String,
}

/// A complete occupant model of one size.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupantModel {
    /// Segments in [`SEGMENT_NAMES`] order.
    pub segments: Vec<SegmentDesc>,
    /// Joint resistance per segment index (index 0, the pelvis, has none: entry unused).
    pub joints: Vec<JointResistance>,
    /// The chest deflection element's rib cage.
    pub chest: ChestLaw,
    /// Stature.
    pub stature_m: f64,
}

/// Errors in an asset table (a bug in the shipped data, or a user-edited asset).
#[derive(Debug, thiserror::Error)]
#[error("assets/occupants/{file}: line {line}: {message}")]
pub struct AssetError {
    /// File name.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

const T50M: &str = include_str!("../../assets/occupants/occupant20_50M.csv");
const T05F: &str = include_str!("../../assets/occupants/occupant20_05F.csv");
const T95M: &str = include_str!("../../assets/occupants/occupant20_95M.csv");
const JOINTS: &str = include_str!("../../assets/occupants/joints_50M.csv");
const JOINTS_05F: &str = include_str!("../../assets/occupants/joints_05F.csv");
const CHEST: &str = include_str!("../../assets/occupants/chest_50M.csv");
const CHEST_05F: &str = include_str!("../../assets/occupants/chest_05F.csv");

/// A rib cage from `chest_*.csv`: one row, the loading curve as `mm:N` pairs.
fn parse_chest(file: &str, text: &str) -> Result<ChestLaw, AssetError> {
    let rows = records(file, text)?;
    let [(line, f)] = rows.as_slice() else {
        return Err(AssetError { file: file.to_owned(), line: 0, message: format!("{} rows, expected 1", rows.len()) });
    };
    let e = |message: String| AssetError { file: file.to_owned(), line: *line, message };
    let mut loading_mm_n = Vec::new();
    for pair in f.first().map(String::as_str).unwrap_or("").split_whitespace() {
        let parsed = pair.split_once(':').and_then(|(d, p)| Some((d.parse::<f64>().ok()?, p.parse::<f64>().ok()?)));
        let (d, p) = parsed.ok_or_else(|| e(format!("loading point {pair:?} is not mm:N")))?;
        if loading_mm_n.last().is_some_and(|l: &(f64, f64)| d <= l.0 || p < l.1) || !(d.is_finite() && p.is_finite()) {
            return Err(e(format!("loading point {pair:?}: deflections must rise and forces not fall")));
        }
        loading_mm_n.push((d, p));
    }
    if loading_mm_n.first() != Some(&(0.0, 0.0)) || loading_mm_n.len() < 2 {
        return Err(e("the loading curve must start at 0:0 and have at least two points".into()));
    }
    let (k, r, c) = (num(file, *line, f, 1)?, num(file, *line, f, 2)?, num(file, *line, f, 3)?);
    if !(k > 0.0 && (0.0..=1.0).contains(&r) && c >= 0.0) {
        return Err(e(format!("unloading stiffness {k} must be > 0, unloading ratio {r} 0 to 1, damping {c} >= 0")));
    }
    let top_mm = num(file, *line, f, 4)?;
    Ok(ChestLaw {
        loading_mm_n,
        unloading_stiffness_n_per_m: k,
        unloading_ratio: r,
        damping_n_s_per_m: c,
        top_m: top_mm * 1e-3,
        source: f.get(5).cloned().unwrap_or_default(),
    })
}

/// Stature and total mass of each preset (see the asset headers).
pub fn preset_stature_mass(size: SizePreset) -> (f64, f64) {
    match size {
        SizePreset::Female05 => (1.5011, 49.002),
        SizePreset::Male50 => (1.7526, 78.073),
        SizePreset::Male95 => (1.880, 101.2),
    }
}

/// The first moment of the limb beyond segment `seg`'s proximal joint when it is held out
/// straight and level, kg·m: Σ mᵢ dᵢ over `seg` and the segments it carries, dᵢ the distance from
/// that joint to segment i's centre of mass along the straightened chain (each segment's joint to
/// joint length on the way, then the joint to the centre of mass). A limb held so is where gravity's
/// moment about the joint is largest; a Hybrid III joint set to "1 g" just holds it there [D].
pub fn distal_limb_moment_kg_m(segments: &[SegmentDesc], seg: usize) -> f64 {
    // Distance from `seg`'s proximal joint to segment k's proximal joint along the chain; only
    // segments whose parent comes before them (the table's order) are reached in one pass.
    let mut reach_m: Vec<Option<f64>> = vec![None; segments.len()];
    reach_m[seg] = Some(0.0);
    let mut moment = 0.0;
    for (k, s) in segments.iter().enumerate() {
        if k != seg {
            let Some(p) = s.parent else { continue };
            let Some(rp) = reach_m[p] else { continue };
            reach_m[k] = Some(rp + (s.joint_in_parent_m - segments[p].joint_in_child_m).length());
        }
        if let Some(r) = reach_m[k] {
            moment += s.mass_kg * (r + s.joint_in_child_m.length());
        }
    }
    moment
}

/// Data records of a CSV asset (comments and the header skipped): (1-based line, fields).
fn records(file: &str, text: &str) -> Result<Vec<(usize, Vec<String>)>, AssetError> {
    crate::csv_io::records(text, true).map_err(|message| AssetError { file: file.to_owned(), line: 0, message })
}

fn num(file: &str, line: usize, fields: &[String], col: usize) -> Result<f64, AssetError> {
    let s = fields.get(col).map(String::as_str).unwrap_or("");
    if s.is_empty() {
        return Ok(0.0);
    }
    s.trim().parse::<f64>().map_err(|_| AssetError {
        file: file.to_owned(),
        line,
        message: format!("column {} is {s:?}, not a number", col + 1),
    })
}

fn parse_segments(file: &str, text: &str) -> Result<Vec<SegmentDesc>, AssetError> {
    let mut segs = Vec::new();
    for (line, f) in records(file, text)? {
        let e = |message: String| AssetError { file: file.to_owned(), line, message };
        if f.len() < 18 {
            return Err(e(format!("{} columns, expected 18", f.len())));
        }
        let n = |c| num(file, line, &f, c);
        let parent = if f[1].is_empty() {
            None
        } else {
            Some(segment_index(&f[1]).ok_or_else(|| e(format!("unknown parent {:?}", f[1])))?)
        };
        segs.push(SegmentDesc {
            name: f[0].clone(),
            parent,
            joint: f[2].clone(),
            mass_kg: n(3)?,
            semi_axes_m: DVec3::new(n(4)?, n(5)?, n(6)?),
            exponent: n(7)?,
            inertia_kg_m2: DVec3::new(n(8)?, n(9)?, n(10)?),
            joint_in_parent_m: DVec3::new(n(11)?, n(12)?, n(13)?),
            joint_in_child_m: DVec3::new(n(14)?, n(15)?, n(16)?),
            source: f[17].clone(),
        });
    }
    let names: Vec<&str> = segs.iter().map(|s| s.name.as_str()).collect();
    if names != SEGMENT_NAMES {
        return Err(AssetError {
            file: file.to_owned(),
            line: 0,
            message: format!("segments {names:?}, expected {SEGMENT_NAMES:?} in that order"),
        });
    }
    Ok(segs)
}

fn parse_joints(segs: &[SegmentDesc]) -> Result<Vec<JointResistance>, AssetError> {
    let file = "joints_50M.csv";
    let mut joints: Vec<JointResistance> = segs
        .iter()
        .map(|s| JointResistance {
            joint: s.joint.clone(),
            axes: [AxisResistance {
                free_min_rad: -1.0,
                free_max_rad: 1.0,
                stiffness_pos_nm_per_rad: 0.0,
                stiffness_neg_nm_per_rad: 0.0,
                stop_stiffness_nm_per_rad: 0.0,
                damping_nms_per_rad: 0.0,
                stop_progression_rad: 0.0,
                stop_energy_loss: 0.0,
                stop_travel_rad: 0.0,
                stop_onset_rad: 0.0,
                friction_g: 0.0,
                friction_nm: 0.0,
            }; 3],
            source: String::new(),
        })
        .collect();
    let seen = apply_joint_rows(file, JOINTS, segs, &mut joints)?;
    for (i, s) in segs.iter().enumerate().skip(1) {
        if seen[i] != [true; 3] {
            return Err(AssetError {
                file: file.to_owned(),
                line: 0,
                message: format!("joint {} lacks an axis (x, y, z all required)", s.joint),
            });
        }
    }
    Ok(joints)
}

/// Sets the (joint, axis) rows of the joint table `text` in `joints`; returns which axes of which
/// segment's joint it set.
fn apply_joint_rows(
    file: &str,
    text: &str,
    segs: &[SegmentDesc],
    joints: &mut [JointResistance],
) -> Result<Vec<[bool; 3]>, AssetError> {
    let mut seen = vec![[false; 3]; segs.len()];
    for (line, f) in records(file, text)? {
        let e = |message: String| AssetError { file: file.to_owned(), line, message };
        let idx = segs
            .iter()
            .position(|s| s.parent.is_some() && s.joint == f[0])
            .ok_or_else(|| e(format!("unknown joint {:?}", f[0])))?;
        let axis = match f.get(1).map(String::as_str) {
            Some("x") => 0,
            Some("y") => 1,
            Some("z") => 2,
            other => return Err(e(format!("axis {other:?}, expected x, y or z"))),
        };
        let n = |c| num(file, line, &f, c);
        let (lo, hi) = (n(2)?.to_radians(), n(3)?.to_radians());
        if lo > 0.0 || hi < 0.0 {
            return Err(e(format!("free range [{lo}, {hi}] rad must contain 0")));
        }
        let loss = n(9)?;
        if !(0.0..=1.0).contains(&loss) {
            return Err(e(format!("stop_energy_loss {loss}: allowed 0 to 1")));
        }
        let travel = n(10)?;
        if !(0.0..=180.0).contains(&travel) {
            return Err(e(format!("stop_travel_deg {travel}: allowed 0 to 180")));
        }
        let onset = n(11)?;
        if !(0.0..=90.0).contains(&onset) {
            return Err(e(format!("stop_onset_deg {onset}: allowed 0 to 90")));
        }
        let friction_g = n(12)?;
        if !(0.0..=5.0).contains(&friction_g) {
            return Err(e(format!("friction_g {friction_g}: allowed 0 to 5")));
        }
        joints[idx].axes[axis] = AxisResistance {
            free_min_rad: lo,
            free_max_rad: hi,
            stiffness_pos_nm_per_rad: n(4)?,
            stiffness_neg_nm_per_rad: n(5)?,
            stop_stiffness_nm_per_rad: n(6)?,
            damping_nms_per_rad: n(7)?,
            stop_progression_rad: n(8)?.to_radians(),
            stop_energy_loss: loss,
            stop_travel_rad: travel.to_radians(),
            stop_onset_rad: onset.to_radians(),
            friction_g,
            friction_nm: 0.0,
        };
        joints[idx].source = f.get(13).cloned().unwrap_or_default();
        seen[idx][axis] = true;
    }
    Ok(seen)
}

impl OccupantModel {
    /// Loads a preset, optionally scaled to a stature and a total mass.
    ///
    /// Scaling: lengths × s = H/H₀, masses × r = M/M₀, inertias × r s², joint stiffness × r s
    /// (a gravity moment m g L scales so).
    pub fn load(size: SizePreset, stature_m: Option<f64>, mass_kg: Option<f64>) -> Result<Self, AssetError> {
        let (file, text) = match size {
            SizePreset::Female05 => ("occupant20_05F.csv", T05F),
            SizePreset::Male50 => ("occupant20_50M.csv", T50M),
            SizePreset::Male95 => ("occupant20_95M.csv", T95M),
        };
        let mut segments = parse_segments(file, text)?;
        let mut joints = parse_joints(&segments)?;
        let (h0, _) = preset_stature_mass(size);
        let m0: f64 = segments.iter().map(|s| s.mass_kg).sum();
        let (h50, m50) = preset_stature_mass(SizePreset::Male50);
        // The 5F's rib cage is its own (tuned on the 572.134 rig); the 95M's is the 50M's scaled.
        let (mut chest, (h_chest, m_chest)) = match size {
            SizePreset::Female05 => (parse_chest("chest_05F.csv", CHEST_05F)?, (h0, m0)),
            _ => (parse_chest("chest_50M.csv", CHEST)?, (h50, m50)),
        };
        let h = stature_m.unwrap_or(h0);
        let m = mass_kg.unwrap_or(m0);
        let s = h / h0;
        let r = m / m0;
        for seg in &mut segments {
            seg.mass_kg *= r;
            seg.semi_axes_m *= s;
            seg.inertia_kg_m2 *= r * s * s;
            seg.joint_in_parent_m *= s;
            seg.joint_in_child_m *= s;
        }
        let scale = |a: &mut AxisResistance, k: f64| {
            a.stiffness_pos_nm_per_rad *= k;
            a.stiffness_neg_nm_per_rad *= k;
            a.stop_stiffness_nm_per_rad *= k;
            a.damping_nms_per_rad *= k;
        };
        let k_scale = (m / m50) * (h / h50);
        for j in &mut joints {
            for a in &mut j.axes {
                scale(a, k_scale);
            }
        }
        // The 5F's own rows (its neck, tuned on the 572.133 rigs) replace the scaled 50M's; they
        // are the 5F preset's values and scale only with a stature or mass asked for.
        if size == SizePreset::Female05 {
            let tuned = apply_joint_rows("joints_05F.csv", JOINTS_05F, &segments, &mut joints)?;
            for (j, set) in joints.iter_mut().zip(&tuned) {
                for (a, _) in j.axes.iter_mut().zip(set).filter(|(_, set)| **set) {
                    scale(a, r * s);
                }
            }
        }
        // The chest from the table's dummy by impulse-momentum similarity (lengths × H/H₀, time ×
        // H/H₀ at equal speed, so force × (M/M₀)/(H/H₀)) [D].
        let (sl, sm) = (h / h_chest, m / m_chest);
        for p in &mut chest.loading_mm_n {
            *p = (p.0 * sl, p.1 * sm / sl);
        }
        chest.unloading_stiffness_n_per_m *= sm / (sl * sl);
        chest.damping_n_s_per_m *= sm / sl;
        chest.top_m *= sl;
        // Each joint's constant friction from its g setting and this occupant's limb.
        for (i, j) in joints.iter_mut().enumerate().skip(1) {
            let moment_kg_m = distal_limb_moment_kg_m(&segments, i);
            for a in &mut j.axes {
                a.friction_nm = a.friction_g * crate::units::G0 * moment_kg_m;
            }
        }
        Ok(Self { segments, joints, chest, stature_m: h })
    }

    /// Total mass.
    pub fn total_mass_kg(&self) -> f64 {
        self.segments.iter().map(|s| s.mass_kg).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_load_with_their_total_masses() {
        for (size, m) in [(SizePreset::Female05, 49.0), (SizePreset::Male50, 78.07), (SizePreset::Male95, 101.2)] {
            let model = OccupantModel::load(size, None, None).expect("shipped asset loads");
            assert_eq!(model.segments.len(), 20);
            assert!((model.total_mass_kg() - m).abs() < 0.05, "{size:?}: {}", model.total_mass_kg());
            assert!(model.segments.iter().all(|s| !s.source.is_empty()));
        }
    }

    #[test]
    fn scaling_to_mass_and_stature() {
        let m = OccupantModel::load(SizePreset::Male50, Some(1.9), Some(90.0)).expect("loads");
        assert!((m.total_mass_kg() - 90.0).abs() < 1e-6);
        assert!((m.stature_m - 1.9).abs() < 1e-12);
    }

    /// The 5F's neck y rows are its own (joints_05F.csv), scaled only with a stature or mass asked
    /// for; its other rows and axes are the 50M's scaled by (m/m50)(H/H50).
    #[test]
    fn the_5f_takes_its_own_neck_rows_and_the_50m_rest_scaled() {
        let m50 = OccupantModel::load(SizePreset::Male50, None, None).expect("loads");
        let f = OccupantModel::load(SizePreset::Female05, None, None).expect("loads");
        let (h05, _) = preset_stature_mass(SizePreset::Female05);
        let (h50, mass50) = preset_stature_mass(SizePreset::Male50);
        // The 50M's rows as loaded carry its own (m/m50) = 78.07 / 78.073.
        let k = (f.total_mass_kg() / mass50) * (h05 / h50) / (m50.total_mass_kg() / mass50);
        let oc = segment_index("head").expect("head");
        let own = &f.joints[oc].axes[1];
        assert!((own.stiffness_pos_nm_per_rad - 87.44).abs() < 1e-9, "the 5F's OC flexion row: {own:?}");
        assert!((own.free_max_rad.to_degrees() - 28.039).abs() < 1e-9);
        let scaled = &f.joints[oc].axes[0];
        let from = &m50.joints[oc].axes[0];
        assert!((scaled.stiffness_pos_nm_per_rad - from.stiffness_pos_nm_per_rad * k).abs() < 1e-9, "{scaled:?}");
        assert_eq!(scaled.free_max_rad, from.free_max_rad);
        let hip = segment_index("L_thigh").expect("thigh");
        assert!(
            (f.joints[hip].axes[1].damping_nms_per_rad - m50.joints[hip].axes[1].damping_nms_per_rad * k).abs() < 1e-9
        );
        // A 5F scaled to 1.2 × its mass: its own rows scale by 1.2 (stature unchanged).
        let heavy = OccupantModel::load(SizePreset::Female05, None, Some(1.2 * f.total_mass_kg())).expect("loads");
        let r = heavy.joints[oc].axes[1].stiffness_pos_nm_per_rad / own.stiffness_pos_nm_per_rad;
        assert!((r - 1.2).abs() < 1e-9, "{r}");
    }

    /// The 5F's rib cage is its own table (chest_05F.csv), scaled from it by similarity for a 5F
    /// of another size; the 95M's is the 50M's scaled.
    #[test]
    fn the_5f_has_its_own_chest_and_the_95m_the_50m_scaled() {
        let f = OccupantModel::load(SizePreset::Female05, None, None).expect("loads");
        assert_eq!(f.chest.loading_mm_n[1], (10.0, 1490.0), "{:?}", f.chest.loading_mm_n);
        assert_eq!(f.chest.unloading_stiffness_n_per_m, 266_000.0);
        let (h05, _) = preset_stature_mass(SizePreset::Female05);
        let tall = OccupantModel::load(SizePreset::Female05, Some(1.1 * h05), None).expect("loads");
        let (d, p) = tall.chest.loading_mm_n[1];
        assert!((d - 11.0).abs() < 1e-9 && (p - 1490.0 / 1.1).abs() < 1e-9, "{d} {p}");
        let m50 = OccupantModel::load(SizePreset::Male50, None, None).expect("loads");
        let m95 = OccupantModel::load(SizePreset::Male95, None, None).expect("loads");
        let (h95, _) = preset_stature_mass(SizePreset::Male95);
        let (h50, _) = preset_stature_mass(SizePreset::Male50);
        let (d50, _) = m50.chest.loading_mm_n[1];
        let (d95, _) = m95.chest.loading_mm_n[1];
        assert!((d95 / d50 - h95 / h50).abs() < 1e-9, "{d95} {d50}");
    }

    #[test]
    fn stop_torque_adds_beyond_range() {
        let a = AxisResistance {
            free_min_rad: -0.5,
            free_max_rad: 0.5,
            stiffness_pos_nm_per_rad: 10.0,
            stiffness_neg_nm_per_rad: 20.0,
            stop_stiffness_nm_per_rad: 100.0,
            damping_nms_per_rad: 0.0,
            stop_progression_rad: 0.0,
            stop_energy_loss: 0.0,
            stop_travel_rad: 0.2,
            stop_onset_rad: 0.0,
            friction_g: 0.0,
            friction_nm: 0.0,
        };
        assert!((a.torque_nm(0.2, 0.0) + 2.0).abs() < 1e-12);
        assert!((a.torque_nm(-0.2, 0.0) - 4.0).abs() < 1e-12);
        assert!((a.torque_nm(0.6, 0.0) + 6.0 + 10.0).abs() < 1e-9);
        // Progressive: 0.1 rad beyond with e0 = 0.1 rad doubles the stop torque.
        let p = AxisResistance { stop_progression_rad: 0.1, ..a };
        assert!((p.torque_nm(0.6, 0.0) + 6.0 + 20.0).abs() < 1e-9);
        // Hysteresis: driving in keeps the full stop torque, backing out loses 60 % of it.
        let h = AxisResistance { stop_energy_loss: 0.6, ..a };
        assert!((h.torque_nm(0.6, 100.0) + 6.0 + 10.0).abs() < 1e-6);
        assert!((h.torque_nm(0.6, -100.0) + 6.0 + 4.0).abs() < 1e-6);
        // Soft onset e_s = 0.2 rad: 0.1 rad beyond acts as 0.1²/0.4 = 0.025 rad, 0.3 rad as 0.2 rad.
        let s = AxisResistance { stop_onset_rad: 0.2, ..a };
        assert!((s.torque_nm(0.6, 0.0) + 6.0 + 2.5).abs() < 1e-9);
        assert!((s.torque_nm(0.8, 0.0) + 8.0 + 20.0).abs() < 1e-9);
        assert!((s.torque_nm(-0.6, 0.0) - 12.0 - 2.5).abs() < 1e-9);
        // Torque and stiffness are continuous where the stop engages and where the onset ends.
        let stiffness =
            |r: &AxisResistance, th: f64| (r.torque_nm(th - 1e-7, 0.0) - r.torque_nm(th + 1e-7, 0.0)) / 2e-7;
        assert!((stiffness(&s, 0.5 + 1e-6) - 10.0).abs() < 1e-2, "{}", stiffness(&s, 0.5 + 1e-6));
        assert!((stiffness(&s, 0.7) - 110.0).abs() < 1e-2, "{}", stiffness(&s, 0.7));
        let sp = AxisResistance { stop_progression_rad: 0.1, ..s };
        assert!((sp.torque_nm(0.8, 0.0) + 8.0 + 20.0 * 3.0).abs() < 1e-9);
    }

    /// A joint row's `stop_onset_deg` is read in degrees and its `friction_g` as given; values
    /// outside 0–90° and 0–5 g are refused, naming the file, the line and the column.
    #[test]
    fn joint_rows_read_the_soft_onset_and_friction_and_refuse_them_out_of_range() {
        let segs = parse_segments("occupant20_50M.csv", T50M).expect("segments");
        let mut joints = parse_joints(&segs).expect("joints");
        let header = "joint,axis,free_min_deg,free_max_deg,stiffness_pos_nm_per_rad,stiffness_neg_nm_per_rad,\
                      stop_stiffness_nm_per_rad,damping_nms_per_rad,stop_progression_deg,stop_energy_loss,\
                      stop_travel_deg,stop_onset_deg,friction_g,source";
        let text = |onset: &str, friction: &str| {
            format!("{header}\n# a comment\nmidcervical,y,-20,20,50,30,1000,0.5,10,0.1,15,{onset},{friction},test\n")
        };
        apply_joint_rows("t.csv", &text("12", "0.5"), &segs, &mut joints).expect("a valid row");
        let neck = segment_index("upper_neck").expect("upper neck");
        let y = &joints[neck].axes[1];
        assert!((y.stop_onset_rad - 12f64.to_radians()).abs() < 1e-15, "{y:?}");
        assert_eq!(y.friction_g, 0.5, "{y:?}");
        assert_eq!(joints[neck].source, "test");
        let err = apply_joint_rows("t.csv", &text("95", "0"), &segs, &mut joints).expect_err("95 deg refused");
        assert_eq!((err.file.as_str(), err.line), ("t.csv", 3), "{err:?}");
        assert!(err.message.contains("stop_onset_deg 95") && err.message.contains("0 to 90"), "{err:?}");
        let err = apply_joint_rows("t.csv", &text("0", "-1"), &segs, &mut joints).expect_err("-1 g refused");
        assert!(err.message.contains("friction_g -1") && err.message.contains("0 to 5"), "{err:?}");
    }

    /// The 1 g friction by hand, 50M left leg: the hip carries thigh, shank and foot held out
    /// straight, each at its distance from the hip along the straightened chain (the joint to
    /// joint lengths of the segment table), the knee shank and foot, the ankle the foot; the
    /// other leg and the arms add nothing. The pin joints (knee, elbow) have it only about their
    /// hinge (y); the neck and spine none.
    #[test]
    fn one_g_friction_is_the_distal_limb_held_straight_and_level() {
        let m = OccupantModel::load(SizePreset::Male50, None, None).expect("loads");
        let s = |n: &str| &m.segments[segment_index(n).expect("segment")];
        let (thigh, shank, foot) = (s("L_thigh"), s("L_shank"), s("L_foot"));
        let thigh_len = (shank.joint_in_parent_m - thigh.joint_in_child_m).length();
        let shank_len = (foot.joint_in_parent_m - shank.joint_in_child_m).length();
        let (d_t, d_s, d_f) =
            (thigh.joint_in_child_m.length(), shank.joint_in_child_m.length(), foot.joint_in_child_m.length());
        let hip =
            thigh.mass_kg * d_t + shank.mass_kg * (thigh_len + d_s) + foot.mass_kg * (thigh_len + shank_len + d_f);
        let knee = shank.mass_kg * d_s + foot.mass_kg * (shank_len + d_f);
        let j = |n: &str| &m.joints[segment_index(n).expect("segment")];
        let g = crate::units::G0;
        println!(
            "1 g friction, 50M: hip {:.2}, knee {:.2}, ankle {:.2} N·m",
            g * hip,
            g * knee,
            g * foot.mass_kg * d_f
        );
        assert!(thigh_len > 0.35 && shank_len > 0.35, "leg lengths {thigh_len} {shank_len} m");
        for (name, want) in [("L_thigh", hip), ("L_shank", knee), ("L_foot", foot.mass_kg * d_f)] {
            assert!((j(name).axes[1].friction_nm - g * want).abs() < 1e-9, "{name}: {:?}", j(name).axes[1]);
        }
        assert!(j("L_thigh").axes.iter().all(|a| a.friction_nm == j("L_thigh").axes[1].friction_nm));
        assert!(j("L_shank").axes[0].friction_nm == 0.0 && j("L_shank").axes[2].friction_nm == 0.0);
        assert!(j("L_forearm").axes[1].friction_nm > 0.0 && j("L_forearm").axes[0].friction_nm == 0.0);
        for n in ["abdomen", "thorax", "lower_neck", "upper_neck", "head", "L_clavicle"] {
            assert!(j(n).axes.iter().all(|a| a.friction_nm == 0.0), "{n}");
        }
        // Mirror images, and the 95M's torque is the 50M's times (m/m50)(H/H50) (mass × length).
        assert!((j("R_thigh").axes[1].friction_nm - j("L_thigh").axes[1].friction_nm).abs() < 1e-9);
        let m95 = OccupantModel::load(SizePreset::Male95, None, None).expect("loads");
        let (h95, w95) = preset_stature_mass(SizePreset::Male95);
        let (h50, w50) = preset_stature_mass(SizePreset::Male50);
        let ratio = m95.joints[segment_index("L_thigh").expect("segment")].axes[1].friction_nm / (g * hip);
        assert!((ratio - (w95 / w50) * (h95 / h50)).abs() < 0.02, "95M/50M {ratio}");
    }
}

#[cfg(test)]
mod hip_tests {
    use super::*;

    /// 49 CFR 572.35(c) [V]: femur flexed from horizontal at 5–10 °/s, pelvis fixed: at most
    /// 94.9 N·m at 30°, and 203.4 N·m reached between 40° and 50° (flexion is −y at the hip).
    #[test]
    fn hip_flexion_meets_the_part_572_hip_joint_femur_flexion_requirement() {
        let m = OccupantModel::load(SizePreset::Male50, None, None).expect("loads");
        let hip = &m.joints[segment_index("L_thigh").expect("segment")].axes[1];
        let rate = -(7.5f64).to_radians();
        // The torque resisting a flexion of `deg` (positive: it opposes the negative rotation):
        // the joint's law and, as the femur is moving, its constant friction (the 1 g setting).
        let resisting = |deg: f64| hip.torque_nm(-(deg.to_radians()), rate) + hip.friction_nm;
        let (t30, t40, t50) = (resisting(30.0), resisting(40.0), resisting(50.0));
        println!(
            "hip flexion torque: {t30:.1} N·m at 30°, {t40:.1} at 40°, {t50:.1} at 50° ({:.1} N·m of it friction)",
            hip.friction_nm
        );
        assert!(t30 <= 94.9, "{t30} N·m at 30°");
        assert!(t40 < 203.4 && t50 > 203.4, "203.4 N·m between 40° ({t40}) and 50° ({t50})");
    }
}
