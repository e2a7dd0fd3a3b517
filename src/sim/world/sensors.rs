//! The sensor sample of one step: accelerations, joint loads, belt and contact channels, in the order of the channel list.

use super::*;
use crate::channels::{
    Axis, Channel, ContactForce, Frame, LOWER_NECK_CELL, LOWER_NECK_JOINT, Load, ProbeQuantity, Suspension,
    UPPER_NECK_CELL, UPPER_NECK_JOINT, iso_to_sae, prefixed,
};

impl World {
    /// Fills the sample; with `layout` also (re)builds the channel list.
    pub(super) fn fill_sample(&mut self, layout: bool) {
        if self.occupant_segments > 0 {
            self.joint_loads();
        }
        let mut s = Sink { layout, names: Vec::new(), values: std::mem::take(&mut self.sample) };
        s.values.clear();
        let t = self.time_s;
        s.push(|| Channel::VehicleDecel.to_string(), "g", self.pulse.decel_g(t));
        for o in &self.occupants {
            self.occupant_sensors(o, &mut s);
        }
        self.body_and_belt_sensors(&mut s);
        self.seat_sensors(&mut s);
        self.contact_sensors(&mut s);
        self.airbag_sensors(&mut s);
        s.push(|| Channel::KineticEnergy.to_string(), "J", self.kinetic_energy_j());
        if layout {
            self.channels = s.names;
        }
        self.sample = s.values;
    }

    /// An occupant's channels: accelerations, head kinematics, joint loads, bone axial forces.
    fn occupant_sensors(&self, o: &OccupantSlot, s: &mut Sink) {
        let (first, p) = (o.first, o.prefix.as_str());
        for (name, local) in [("head", HEAD), ("thorax", THORAX), ("pelvis", PELVIS)] {
            let b = &self.bodies[first + local];
            let a = b.acc;
            s.push3(
                |axis| prefixed(p, Channel::Acc { body: name, frame: Frame::Vehicle, axis }),
                "m/s^2",
                a.to_array(),
            );
            s.push(|| prefixed(p, Channel::AccRes { body: name }), "m/s^2", a.length());
            let al = iso_to_sae((b.rot.inverse() * a).to_array());
            s.push3(|axis| prefixed(p, Channel::Acc { body: name, frame: Frame::Sae, axis }), "m/s^2", al);
        }
        let head = first + HEAD;
        let hb = &self.bodies[head];
        let w_sae = iso_to_sae((hb.rot.inverse() * hb.angvel).to_array());
        s.push3(|axis| prefixed(p, Channel::AngVel { body: "head", axis }), "rad/s", w_sae);
        // T1: the thorax point at the C7/T1 joint, a = a_cg + α × r + ω × (ω × r), thorax frame.
        let ln = first + LOWER_NECK;
        let th = &self.bodies[first + THORAX];
        let r = self.bodies[ln].pos + self.bodies[ln].rot * self.bodies[ln].joint_in_child_m - th.pos;
        let a_t1 = th.acc + th.angacc.cross(r) + th.angvel.cross(th.angvel.cross(r));
        let a_t1_sae = iso_to_sae((th.rot.inverse() * a_t1).to_array());
        s.push3(|axis| prefixed(p, Channel::Acc { body: "t1", frame: Frame::Sae, axis }), "m/s^2", a_t1_sae);
        s.push(|| prefixed(p, Channel::ChestDeflection), "m", -o.chest.deflection_m);
        s.push(|| prefixed(p, Channel::SternumForce), "N", o.chest.force_n);
        let d = self.bodies[head].pos - o.head_pos0;
        s.push3(|axis| prefixed(p, Channel::Disp { body: "head", axis }), "m", d.to_array());
        let rel = self.head_rel_rot(first) * o.head_rel_rot0.inverse();
        let th = rel.to_scaled_axis();
        s.push3(|axis| prefixed(p, Channel::HeadRotRelThorax(axis)), "rad", th.to_array());
        for (local, joint) in SEGMENT_JOINTS.iter().enumerate().skip(1) {
            let i = first + local;
            let b = &self.bodies[i];
            let fl = b.rot.inverse() * self.joint_force[i];
            let ml = b.rot.inverse() * self.joint_moment[i];
            s.push3(|axis| prefixed(p, Channel::JointForce { joint, axis }), "N", fl.to_array());
            s.push3(|axis| prefixed(p, Channel::JointMoment { joint, axis }), "N*m", ml.to_array());
            // The neck load cells: the same loads (parent on child, child frame) in J211 axes.
            let cell = match *joint {
                UPPER_NECK_JOINT => UPPER_NECK_CELL,
                LOWER_NECK_JOINT => LOWER_NECK_CELL,
                _ => continue,
            };
            for (load, v3, unit) in [(Load::Force, fl, "N"), (Load::Moment, ml, "N*m")] {
                s.push3(|axis| prefixed(p, Channel::LoadCell { cell, load, axis }), unit, iso_to_sae(v3.to_array()));
            }
        }
        let n = SEGMENT_JOINTS.len();
        for j in self.joints.iter().filter(|j| (first..first + n).contains(&j.child)) {
            let joint = SEGMENT_JOINTS[j.child - first];
            // The poses have not moved since the joint resistance read them this step.
            let angle = if s.layout { j.angle_rad(&self.bodies) } else { j.angle_now_rad };
            s.push3(|axis| prefixed(p, Channel::JointAngle { joint, axis }), "rad", angle.to_array());
        }
        let a_frame = self.g_eff + self.pulse_acc_now();
        for (bone, thigh, distal) in BONE_CELLS {
            let (i, k) = (first + thigh, first + distal);
            let b = &self.bodies[i];
            let f_mid = 0.5 * b.mass_kg * (b.acc - a_frame) - b.f_ext_distal + self.joint_force[k];
            let axis = b.rot * DVec3::Z;
            // Along the bone's axis, tension positive (J211: compression is Fz < 0).
            let cell = Channel::LoadCell { cell: bone, load: Load::Force, axis: Axis::Z };
            s.push(|| prefixed(p, cell), "N", f_mid.dot(axis));
        }
    }

    /// Plain rigid bodies' kinematics and every belt's channels.
    fn body_and_belt_sensors(&self, s: &mut Sink) {
        for b in self.bodies.iter().skip(self.occupant_segments) {
            let name = &b.name;
            s.push3(|axis| Channel::Pos { body: name, axis }.to_string(), "m", b.pos.to_array());
            s.push3(|axis| Channel::Vel { body: name, axis }.to_string(), "m/s", b.vel.to_array());
            s.push3(
                |axis| Channel::Acc { body: name, frame: Frame::Vehicle, axis }.to_string(),
                "m/s^2",
                b.acc.to_array(),
            );
        }
        for (bi, belt) in self.belts.iter().enumerate() {
            let bn = &belt.name;
            for part in &belt.parts {
                let pn = &part.name;
                s.push(|| Channel::BeltTension { belt: bn, part: pn }.to_string(), "N", part.tension_n);
                s.push(|| Channel::BeltLength { belt: bn, part: pn }.to_string(), "m", part.length_m);
            }
            if let Some(r) = &belt.retractor {
                s.push(|| Channel::BeltPayout(bn).to_string(), "m", r.payout_m);
                s.push(|| Channel::BeltRetractorState(bn).to_string(), "code", r.state.code());
                s.push(|| Channel::BeltPretensionerStroke(bn).to_string(), "m", r.stroke_m);
            }
            for &(body, f) in &self.belt_body_force[bi] {
                let seg = &self.bodies[body].name;
                s.push(|| Channel::BeltForce { belt: bn, segment: seg }.to_string(), "N", f);
            }
        }
    }

    /// Seat load, seat plate totals and the suspension.
    fn seat_sensors(&self, s: &mut Sink) {
        if self.has_seat {
            s.push3(|axis| Channel::SeatLoad(axis).to_string(), "N", self.seat_load_n.to_array());
            for (pi, plate) in self.plates.iter().enumerate().filter(|(_, p)| p.on_seat) {
                let pn = &plate.name;
                s.push3(
                    |axis| Channel::PlateTotal { plate: pn, axis }.to_string(),
                    "N",
                    self.plate_force_n[pi].to_array(),
                );
            }
        }
        if let Some(sp) = &self.suspension {
            s.push(|| Channel::SeatSuspension(Suspension::Disp).to_string(), "m", sp.s_m);
            s.push(|| Channel::SeatSuspension(Suspension::Vel).to_string(), "m/s", sp.v_m_per_s);
            s.push(|| Channel::SeatSuspension(Suspension::Force).to_string(), "N", sp.axial_n);
            let a = sp.axis * sp.a_rel_m_per_s2 + self.pulse_acc_now();
            s.push3(|axis| Channel::SeatAcc(axis).to_string(), "m/s^2", a.to_array());
            s.push3(|axis| Channel::SeatGuideForce(axis).to_string(), "N", sp.guide_n.to_array());
            s.push(|| Channel::SeatGuideForceRes.to_string(), "N", sp.guide_n.length());
        }
    }

    /// Tethers, plate–body contacts and segment pairs.
    fn contact_sensors(&self, s: &mut Sink) {
        for t in &self.tethers {
            let tn = &t.name;
            s.push(|| Channel::TetherTension(tn).to_string(), "N", t.tension_n);
        }
        for im in &self.impactors {
            let name = &im.name;
            let a = im.a_m_per_s2 + (self.gravity - self.g_eff).dot(im.axis);
            for (quantity, v) in ProbeQuantity::ALL.into_iter().zip([im.force_n, a, im.s_m, im.v_m_per_s, im.depth_m]) {
                s.push(|| Channel::Impactor { name, quantity }.to_string(), quantity.unit(), v);
            }
        }
        for (pi, plate) in self.plates.iter().enumerate() {
            let out = &self.contact_out[pi];
            let names = || {
                self.plate_bodies[pi].iter().flat_map(|&bi| {
                    let b = &self.bodies[bi];
                    // An occupant's contacts carry its prefix in front: `rear_left.contact.cushion.pelvis.normal`.
                    let p = b.name.strip_suffix(b.segment.as_str()).unwrap_or("");
                    let pn = plate.name.strip_prefix(p).unwrap_or(&plate.name);
                    [ContactForce::Normal, ContactForce::Friction].map(|force| ChannelDesc {
                        name: prefixed(p, Channel::Contact { plate: pn, segment: &b.segment, force }),
                        unit: "N",
                    })
                })
            };
            s.extend(names, self.plate_bodies[pi].iter().flat_map(|&bi| [out[bi].0, out[bi].1]));
        }
        let names = || {
            self.pairs.iter().map(|pair| {
                let (a, b) = (&self.bodies[pair.a].name, &self.bodies[pair.b].name);
                ChannelDesc { name: Channel::PairNormal { a, b }.to_string(), unit: "N" }
            })
        };
        s.extend(names, self.pairs.iter().map(|pair| pair.normal_n));
    }
}

/// Index of a segment within an occupant, for the constants below: an unknown name is a
/// compile error.
const fn seg(name: &str) -> usize {
    match segment_index(name) {
        Some(i) => i,
        None => panic!("not a segment name"),
    }
}

/// Segment indices within an occupant, found when compiling.
pub(super) const HEAD: usize = seg("head");
pub(super) const THORAX: usize = seg("thorax");
const LOWER_NECK: usize = seg("lower_neck");
const PELVIS: usize = seg("pelvis");

/// The long bones' load cells: each cell's name, the segment it is in and the segment below.
const BONE_CELLS: [(&str, usize, usize); 4] = [
    ("L_femur", seg("L_thigh"), seg("L_shank")),
    ("R_femur", seg("R_thigh"), seg("R_shank")),
    ("L_tibia", seg("L_shank"), seg("L_foot")),
    ("R_tibia", seg("R_shank"), seg("R_foot")),
];

pub(super) struct Sink {
    pub(super) layout: bool,
    pub(super) names: Vec<ChannelDesc>,
    pub(super) values: Vec<f64>,
}

impl Sink {
    #[inline]
    pub(super) fn push(&mut self, name: impl FnOnce() -> String, unit: &'static str, value: f64) {
        if self.layout {
            self.names.push(ChannelDesc { name: name(), unit });
        }
        self.values.push(value);
    }

    /// Channels in bulk: their descriptions (made only when the list is laid out) and values, in
    /// the same order and number.
    #[inline]
    pub(super) fn extend<N: IntoIterator<Item = ChannelDesc>>(
        &mut self,
        names: impl FnOnce() -> N,
        values: impl IntoIterator<Item = f64>,
    ) {
        if self.layout {
            self.names.extend(names());
        }
        self.values.extend(values);
    }

    /// A channel per axis (x, y, z), `name` naming each.
    #[inline]
    pub(super) fn push3(&mut self, name: impl Fn(Axis) -> String, unit: &'static str, values: [f64; 3]) {
        if self.layout {
            self.names.extend(Axis::ALL.map(|axis| ChannelDesc { name: name(axis), unit }));
        }
        self.values.extend_from_slice(&values);
    }
}
