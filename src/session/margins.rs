//! Each body segment's worst criterion margin (1 − the report's margin, i.e. value / limit, over the rows with a limit that bear on it), for colouring the occupant in the viewport.

use crate::criteria::Report;

/// A segment's worst criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentMargin {
    /// Segment name (as in frames, without an occupant prefix).
    pub segment: &'static str,
    /// Largest value / limit of the rows on it (1 is at the limit).
    pub ratio: f64,
    /// That row: criterion, side or part, limit set.
    pub criterion: String,
}

/// The segments a criterion row bears on: by the criterion, and for a one-sided limb row by the
/// side its note names (`L femur; …`); empty for rows on no segment (belt loads, excursions).
pub fn segments_of(criterion: &str, note: &str) -> &'static [&'static str] {
    let side = note.split(';').next().unwrap_or("").trim();
    let (left, right) = (side.starts_with("L "), side.starts_with("R "));
    let c = criterion;
    if c.starts_with("hic") || c.starts_with("head_3ms") || c == "bric" {
        &["head"]
    } else if c.starts_with("nij") || c.starts_with("neck_") || c == "nkm" || c == "nic" {
        &["upper_neck", "lower_neck"]
    } else if c.starts_with("chest_") || c == "viscous_criterion" || c == "cti" || c.starts_with("t1_") {
        &["thorax"]
    } else if c.starts_with("pelvis") || c.starts_with("lumbar") {
        &["pelvis"]
    } else if c.starts_with("abdomen") {
        &["abdomen"]
    } else if c.starts_with("femur") || c.starts_with("knee") {
        match (left, right) {
            (true, false) => &["L_thigh"],
            (false, true) => &["R_thigh"],
            _ => &["L_thigh", "R_thigh"],
        }
    } else if c.starts_with("tibia") {
        match (left, right) {
            (true, false) => &["L_shank"],
            (false, true) => &["R_shank"],
            _ => &["L_shank", "R_shank"],
        }
    } else {
        &[]
    }
}

/// Every segment's worst margin over the report's rows that have one (a limit), against
/// `limit_set` only when given, worst first.
pub fn segment_margins(report: &Report, limit_set: Option<&str>) -> Vec<SegmentMargin> {
    let mut out: Vec<SegmentMargin> = Vec::new();
    for row in report.rows.iter().filter(|r| limit_set.is_none() || r.limit_set.as_deref() == limit_set) {
        let Some(margin) = row.margin.filter(|m| m.is_finite()) else { continue };
        let ratio = 1.0 - margin;
        let what = format!("{} {}", row.display_name(), row.limit_set.as_deref().unwrap_or(""));
        for &segment in segments_of(&row.criterion, &row.note) {
            match out.iter_mut().find(|m| m.segment == segment) {
                Some(m) if m.ratio >= ratio => {}
                Some(m) => {
                    m.ratio = ratio;
                    m.criterion = what.trim().to_owned();
                }
                None => out.push(SegmentMargin { segment, ratio, criterion: what.trim().to_owned() }),
            }
        }
    }
    out.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
    out
}

/// The colour of a margin ratio, linear RGBA: green at 0, amber at 0.8, red from 1.
pub fn margin_color(ratio: f64) -> [f32; 4] {
    let r = ratio.clamp(0.0, 1.0) as f32;
    let (green, amber, red) = ([0.10, 0.55, 0.15], [0.95, 0.60, 0.05], [0.85, 0.05, 0.05]);
    let mix = |a: [f32; 3], b: [f32; 3], t: f32| [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t);
    let [x, y, z] = if r < 0.8 { mix(green, amber, r / 0.8) } else { mix(amber, red, (r - 0.8) / 0.2) };
    [x, y, z, 1.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_map_to_their_segments_and_sides() {
        assert_eq!(segments_of("hic15", ""), ["head"]);
        assert_eq!(segments_of("nij", "mode NTF"), ["upper_neck", "lower_neck"]);
        assert_eq!(segments_of("chest_deflection", ""), ["thorax"]);
        assert_eq!(segments_of("femur_compression_duration", "L femur; force exceeded"), ["L_thigh"]);
        assert_eq!(segments_of("femur_compression", "worse of L/R, mid-shaft"), ["L_thigh", "R_thigh"]);
        assert_eq!(segments_of("tibia_compression", "R tibia"), ["R_shank"]);
        assert!(segments_of("belt_force", "belt.lap").is_empty());
    }

    #[test]
    fn margin_colours_run_green_amber_red() {
        assert_eq!(margin_color(0.0), [0.10, 0.55, 0.15, 1.0]);
        assert_eq!(margin_color(0.8), [0.95, 0.60, 0.05, 1.0]);
        let red = margin_color(1.0);
        assert!([0.85, 0.05, 0.05, 1.0].iter().zip(red).all(|(a, b)| (a - b).abs() < 1e-6), "{red:?}");
        assert_eq!(margin_color(3.0), margin_color(1.0));
    }
}
