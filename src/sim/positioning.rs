//! Seated positioning: segment pitch angles from the seat and posture, forward kinematics through
//! the joint tree, then the pelvis moved so the occupant touches cushion and backrest.

use glam::{DMat3, DQuat, DVec3};

use super::contact::{Plate, pair_penetration};
use super::superellipsoid::Superellipsoid;
use crate::anthropometry::{OccupantModel, SegmentDesc, segment_index};
use crate::scene::PostureDesc;

/// Segment poses of a positioned occupant (vehicle frame).
#[derive(Clone, Debug, PartialEq)]
pub struct SeatedPose {
    /// Orientation of each segment (vehicle from segment).
    pub rotations: Vec<DQuat>,
    /// Centre of mass of each segment.
    pub centers_m: Vec<DVec3>,
    /// Shank angle used (solved or given).
    pub shank_angle_deg: f64,
    /// Forearm angle used (solved or given).
    pub forearm_angle_deg: f64,
}

fn idx(name: &str) -> usize {
    segment_index(name).unwrap_or(0)
}

/// Shape of segment `i`.
pub fn shape(model: &OccupantModel, i: usize) -> Superellipsoid {
    Superellipsoid { semi_axes_m: model.segments[i].semi_axes_m, exponent: model.segments[i].exponent }
}

/// Segment indices the posture sets, looked up once per positioning (not per trial pose).
struct Indices {
    trunk: [usize; 6],
    /// Left then right: clavicle, upper arm, forearm, hand, thigh, shank, foot.
    limbs: [[usize; 7]; 2],
    /// How each segment turns with the forearms' inward yaw.
    yaw: Vec<Yaw>,
}

/// A segment's share of the forearms' inward yaw.
#[derive(Clone, Copy)]
enum Yaw {
    None,
    Left,
    Right,
}

impl Indices {
    fn new(model: &OccupantModel) -> Self {
        let trunk = ["pelvis", "abdomen", "thorax", "lower_neck", "upper_neck", "head"].map(idx);
        let limbs = ["L", "R"].map(|side| {
            ["clavicle", "upper_arm", "forearm", "hand", "thigh", "shank", "foot"].map(|n| idx(&format!("{side}_{n}")))
        });
        let yaw = model
            .segments
            .iter()
            .map(|seg| match seg.name.as_str() {
                "L_forearm" | "L_hand" => Yaw::Left,
                "R_forearm" | "R_hand" => Yaw::Right,
                _ => Yaw::None,
            })
            .collect();
        Self { trunk, limbs, yaw }
    }
}

/// Pitch (rotation about +y; positive tilts the top forward) of every segment.
fn pitches(
    ix: &Indices,
    backrest_deg: f64,
    thigh_deg: f64,
    shank_deg: f64,
    posture: &PostureDesc,
    forearm_deg: f64,
) -> Vec<f64> {
    let b = backrest_deg.to_radians();
    let mut p = vec![0.0; 20];
    let trunk = [-b, -b, -b, -0.6 * b, -0.3 * b, posture.head_pitch_deg.to_radians()];
    for (&i, v) in ix.trunk.iter().zip(trunk) {
        p[i] = v;
    }
    for [clavicle, upper_arm, forearm, hand, thigh, shank, foot] in ix.limbs {
        p[clavicle] = -b;
        p[upper_arm] = -(b + posture.upper_arm_angle_deg.to_radians());
        p[forearm] = -(90f64 - forearm_deg).to_radians();
        p[hand] = p[forearm];
        p[thigh] = -(90.0 + thigh_deg).to_radians();
        p[shank] = -shank_deg.to_radians();
        p[foot] = 0.0;
    }
    p
}

/// Each segment's last (yaw, pitch) and the rotation made of them: the searches below vary one
/// angle at a time, so most segments' rotations repeat from one trial pose to the next.
type RotationMemo = std::cell::RefCell<Vec<Option<(f64, f64, DQuat)>>>;

impl Indices {
    /// Segment `i`'s turn about z when the forearms' inward yaw is `yaw_in`.
    fn yaw_of(&self, i: usize, yaw_in: f64) -> f64 {
        match self.yaw[i] {
            Yaw::Left => -yaw_in,
            Yaw::Right => yaw_in,
            Yaw::None => 0.0,
        }
    }

    /// Segment `i` and its ancestors up to the topmost one that turns with the yaw, top first:
    /// what [`centre_at_yaw`] recomputes (empty where none turns).
    fn turning_chain(&self, model: &OccupantModel, i: usize) -> Vec<usize> {
        let mut chain = vec![i];
        while let Some(p) = model.segments[chain[chain.len() - 1]].parent {
            chain.push(p);
        }
        let top = chain.iter().rposition(|&k| !matches!(self.yaw[k], Yaw::None));
        chain.truncate(top.map_or(0, |t| t + 1));
        chain.reverse();
        chain
    }
}

/// A segment's rotation from its yaw and pitch.
fn rotation(yaw: f64, pitch: f64) -> DQuat {
    DQuat::from_rotation_z(yaw) * DQuat::from_rotation_y(pitch)
}

/// The centre of `seg` at rotation `rot`, hung from its parent (at `parent_rot`, `parent_pos`) by
/// their joint.
fn hung_centre(seg: &SegmentDesc, parent_rot: DQuat, parent_pos: DVec3, rot: DQuat) -> DVec3 {
    let joint = parent_pos + parent_rot * seg.joint_in_parent_m;
    joint - rot * seg.joint_in_child_m
}

/// Forward kinematics with the pelvis centre at `root`; `yaw_in` turns the forearms and hands
/// inward (about z) so the hands reach the thighs. Rotations come from `memo` where a segment's
/// angles are those of the last call.
fn forward(
    model: &OccupantModel,
    ix: &Indices,
    pitch: &[f64],
    yaw_in: f64,
    root: DVec3,
    memo: &RotationMemo,
) -> (Vec<DQuat>, Vec<DVec3>) {
    let n = model.segments.len();
    let mut rot = vec![DQuat::IDENTITY; n];
    let mut pos = vec![root; n];
    let mut memo = memo.borrow_mut();
    memo.resize(n, None);
    for (i, seg) in model.segments.iter().enumerate() {
        let yaw = ix.yaw_of(i, yaw_in);
        rot[i] = match memo[i] {
            Some((y, p, q)) if y.to_bits() == yaw.to_bits() && p.to_bits() == pitch[i].to_bits() => q,
            _ => {
                let q = rotation(yaw, pitch[i]);
                memo[i] = Some((yaw, pitch[i], q));
                q
            }
        };
        if let Some(p) = seg.parent {
            pos[i] = hung_centre(seg, rot[p], pos[p], rot[i]);
        }
    }
    (rot, pos)
}

/// The centre of the last segment of `chain` (from [`Indices::turning_chain`]) in the pose
/// `forward` gives at inward yaw `yaw_in`, from `rot` and `pos`, a pose of the same pitches and
/// root at any yaw. Only the segments that turn with the yaw and those below them move, so only
/// the chain is recomputed, with `forward`'s arithmetic (so the same bits); an empty chain means
/// segment `i` does not move.
fn centre_at_yaw(
    model: &OccupantModel,
    ix: &Indices,
    pitch: &[f64],
    yaw_in: f64,
    (rot, pos): (&[DQuat], &[DVec3]),
    (chain, i): (&[usize], usize),
) -> DVec3 {
    if chain.is_empty() {
        return pos[i];
    }
    let (mut parent_rot, mut parent_pos) = (DQuat::IDENTITY, DVec3::ZERO);
    for (n, &k) in chain.iter().enumerate() {
        let seg = &model.segments[k];
        let q = rotation(ix.yaw_of(k, yaw_in), pitch[k]);
        let mut c = pos[k];
        if let Some(p) = seg.parent {
            let (pr, pp) = if n == 0 { (rot[p], pos[p]) } else { (parent_rot, parent_pos) };
            c = hung_centre(seg, pr, pp, q);
        }
        (parent_rot, parent_pos) = (q, c);
    }
    parent_pos
}

fn max_depth(model: &OccupantModel, plate: &Plate, rot: &[DQuat], pos: &[DVec3], names: &[&str]) -> f64 {
    names
        .iter()
        .map(|n| {
            let i = idx(n);
            plate.signed_depth(&shape(model, i), &DMat3::from_quat(rot[i]), pos[i])
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Solves `f(x) = 0` for increasing-or-decreasing `f` on [lo, hi] by bisection; None if not bracketed.
fn bisect(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> Option<f64> {
    let (mut a, mut b) = (lo, hi);
    let (fa, fb) = (f(a), f(b));
    if fa.signum() == fb.signum() {
        return None;
    }
    let rising = fb > fa;
    for _ in 0..50 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == rising {
            b = m;
        } else {
            a = m;
        }
    }
    Some(0.5 * (a + b))
}

/// The seat surfaces the occupant is placed against.
pub struct SeatPlanes<'a> {
    /// Cushion plate.
    pub cushion: &'a Plate,
    /// Cushion angle, front up.
    pub cushion_angle_deg: f64,
    /// Backrest plate.
    pub backrest: &'a Plate,
    /// Backrest angle from vertical.
    pub backrest_angle_deg: f64,
    /// Floor, if any (the feet are placed on it).
    pub floor: Option<&'a Plate>,
}

/// Places the occupant against cushion and backrest, feet on the floor, hands on the thighs.
pub fn position(model: &OccupantModel, posture: &PostureDesc, seat: &SeatPlanes<'_>, y_m: f64) -> SeatedPose {
    let SeatPlanes { cushion, cushion_angle_deg, backrest, backrest_angle_deg, floor } = *seat;
    let thigh = posture.thigh_angle_deg.unwrap_or(cushion_angle_deg);
    let ix = Indices::new(model);
    let memo = RotationMemo::default();
    let unplaced = |shank: f64, forearm: f64, yaw: f64| {
        let p = pitches(&ix, backrest_angle_deg, thigh, shank, posture, forearm);
        forward(model, &ix, &p, yaw, DVec3::new(0.0, y_m, 0.0), &memo)
    };
    let pose_at = |shank: f64, forearm: f64, yaw: f64| {
        let (rot, pos0) = unplaced(shank, forearm, yaw);
        let dc = max_depth(model, cushion, &rot, &pos0, &["pelvis", "L_thigh", "R_thigh"]);
        let db = max_depth(model, backrest, &rot, &pos0, &["pelvis", "abdomen", "thorax"]);
        // n_c·t = dc and n_b·t = db with t = (tx, 0, tz).
        let (nc, nb) = (cushion.normal, backrest.normal);
        let det = nc.x * nb.z - nc.z * nb.x;
        let t = if det.abs() > 1e-9 {
            DVec3::new((dc * nb.z - db * nc.z) / det, 0.0, (nc.x * db - nb.x * dc) / det)
        } else {
            nc * dc
        };
        let pos: Vec<DVec3> = pos0.iter().map(|p| *p + t).collect();
        (rot, pos)
    };
    let default_forearm = 20.0;
    let shank = posture.shank_angle_deg.unwrap_or_else(|| {
        floor
            .and_then(|fl| {
                bisect(-10.0, 75.0, |s| {
                    let (rot, pos) = pose_at(s, default_forearm, 0.0);
                    max_depth(model, fl, &rot, &pos, &["L_foot", "R_foot"])
                })
            })
            .unwrap_or(30.0)
    });
    let (h, t) = (idx("L_hand"), idx("L_thigh"));
    // Yaw so the left hand centre is above the left thigh axis (mirrored on the right). The
    // seat's push t has no y component, so the pose before it gives the same lateral offsets.
    // Only the forearms and hands turn with the yaw, so the trial yaws recompute just the left
    // forearm and hand on one pose of the rest.
    let hand_chain = ix.turning_chain(model, h);
    let yaw_for = |forearm: f64| {
        let (rot, pos) = unplaced(shank, forearm, 0.0);
        let p = pitches(&ix, backrest_angle_deg, thigh, shank, posture, forearm);
        bisect(0.0, 1.2, |yaw| {
            let hand = centre_at_yaw(model, &ix, &p, yaw, (&rot, &pos), (&hand_chain, h));
            (hand.y + 0.0) - (pos[t].y + 0.0)
        })
        .unwrap_or(0.0)
    };
    let hand_in_thigh = |a: f64| {
        let (rot, pos) = pose_at(shank, a, yaw_for(a));
        let (ra, rb) = (DMat3::from_quat(rot[h]), DMat3::from_quat(rot[t]));
        pair_penetration((&shape(model, h), &ra, pos[h]), (&shape(model, t), &rb, pos[t])).0
    };
    let forearm = posture.forearm_angle_deg.unwrap_or_else(|| {
        bisect(-30.0, 80.0, hand_in_thigh).unwrap_or_else(|| {
            // No angle puts the hand just on the thigh (e.g. an upright backrest keeps it inside
            // the thigh at every angle): take the angle closest to touching, so settling does
            // not start with the hand thrown out of the thigh.
            (0..=110)
                .map(|k| -30.0 + f64::from(k))
                .map(|a| (a, hand_in_thigh(a).abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(default_forearm, |(a, _)| a)
        })
    });
    let (rotations, centers_m) = pose_at(shank, forearm, yaw_for(forearm));
    SeatedPose { rotations, centers_m, shank_angle_deg: shank, forearm_angle_deg: forearm }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::SizePreset;

    /// The yaw search's partial recomputation gives `forward`'s centres to the bit.
    #[test]
    fn centre_at_yaw_is_forwards_centre() {
        for size in [SizePreset::Male50, SizePreset::Female05, SizePreset::Male95] {
            let model = OccupantModel::load(size, None, None).expect("shipped asset loads");
            let ix = Indices::new(&model);
            let posture = PostureDesc::default();
            for (backrest, forearm) in [(25.0, 20.0), (10.0, -30.0), (35.0, 71.3)] {
                let p = pitches(&ix, backrest, 12.0, 40.0, &posture, forearm);
                let root = DVec3::new(0.1, -0.37, 0.2);
                let (rot, pos) = forward(&model, &ix, &p, 0.0, root, &RotationMemo::default());
                for yaw in [0.0, 0.3, 1.2, 0.123_456_789] {
                    let (_, at_yaw) = forward(&model, &ix, &p, yaw, root, &RotationMemo::default());
                    for (i, c) in at_yaw.iter().enumerate() {
                        let chain = ix.turning_chain(&model, i);
                        let partial = centre_at_yaw(&model, &ix, &p, yaw, (&rot, &pos), (&chain, i));
                        assert_eq!(
                            partial.to_array().map(f64::to_bits),
                            c.to_array().map(f64::to_bits),
                            "segment {i}, yaw {yaw}"
                        );
                    }
                }
            }
        }
    }
}
