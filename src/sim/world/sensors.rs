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
        for name in ["head", "thorax", "pelvis"] {
            let b = &self.bodies[first + seg(name)];
            let a = b.acc;
            for (axis, v) in Axis::ALL.into_iter().zip(a.to_array()) {
                s.push(|| prefixed(p, Channel::Acc { body: name, frame: Frame::Vehicle, axis }), "m/s^2", v);
            }
            s.push(|| prefixed(p, Channel::AccRes { body: name }), "m/s^2", a.length());
            let al = iso_to_sae((b.rot.inverse() * a).to_array());
            for (axis, v) in Axis::ALL.into_iter().zip(al) {
                s.push(|| prefixed(p, Channel::Acc { body: name, frame: Frame::Sae, axis }), "m/s^2", v);
            }
        }
        let head = first + seg("head");
        let hb = &self.bodies[head];
        let w_sae = iso_to_sae((hb.rot.inverse() * hb.angvel).to_array());
        for (axis, v) in Axis::ALL.into_iter().zip(w_sae) {
            s.push(|| prefixed(p, Channel::AngVel { body: "head", axis }), "rad/s", v);
        }
        // T1: the thorax point at the C7/T1 joint, a = a_cg + α × r + ω × (ω × r), thorax frame.
        let ln = first + seg("lower_neck");
        let th = &self.bodies[first + seg("thorax")];
        let r = self.bodies[ln].pos + self.bodies[ln].rot * self.bodies[ln].joint_in_child_m - th.pos;
        let a_t1 = th.acc + th.angacc.cross(r) + th.angvel.cross(th.angvel.cross(r));
        for (axis, v) in Axis::ALL.into_iter().zip(iso_to_sae((th.rot.inverse() * a_t1).to_array())) {
            s.push(|| prefixed(p, Channel::Acc { body: "t1", frame: Frame::Sae, axis }), "m/s^2", v);
        }
        s.push(|| prefixed(p, Channel::ChestDeflection), "m", -o.chest.deflection_m);
        s.push(|| prefixed(p, Channel::SternumForce), "N", o.chest.force_n);
        let d = self.bodies[head].pos - o.head_pos0;
        for (axis, v) in Axis::ALL.into_iter().zip(d.to_array()) {
            s.push(|| prefixed(p, Channel::Disp { body: "head", axis }), "m", v);
        }
        let rel = self.head_rel_rot(first) * o.head_rel_rot0.inverse();
        let th = rel.to_scaled_axis();
        for (axis, v) in Axis::ALL.into_iter().zip(th.to_array()) {
            s.push(|| prefixed(p, Channel::HeadRotRelThorax(axis)), "rad", v);
        }
        for (local, joint) in SEGMENT_JOINTS.iter().enumerate().skip(1) {
            let i = first + local;
            let b = &self.bodies[i];
            let fl = b.rot.inverse() * self.joint_force[i];
            let ml = b.rot.inverse() * self.joint_moment[i];
            for (axis, v) in Axis::ALL.into_iter().zip(fl.to_array()) {
                s.push(|| prefixed(p, Channel::JointForce { joint, axis }), "N", v);
            }
            for (axis, v) in Axis::ALL.into_iter().zip(ml.to_array()) {
                s.push(|| prefixed(p, Channel::JointMoment { joint, axis }), "N*m", v);
            }
            // The neck load cells: the same loads (parent on child, child frame) in J211 axes.
            let cell = match *joint {
                UPPER_NECK_JOINT => UPPER_NECK_CELL,
                LOWER_NECK_JOINT => LOWER_NECK_CELL,
                _ => continue,
            };
            for (load, v3, unit) in [(Load::Force, fl, "N"), (Load::Moment, ml, "N*m")] {
                for (axis, v) in Axis::ALL.into_iter().zip(iso_to_sae(v3.to_array())) {
                    s.push(|| prefixed(p, Channel::LoadCell { cell, load, axis }), unit, v);
                }
            }
        }
        let n = SEGMENT_JOINTS.len();
        for j in self.joints.iter().filter(|j| (first..first + n).contains(&j.child)) {
            let joint = SEGMENT_JOINTS[j.child - first];
            // The poses have not moved since the joint resistance read them this step.
            let angle = if s.layout { j.angle_rad(&self.bodies) } else { j.angle_now_rad };
            for (axis, v) in Axis::ALL.into_iter().zip(angle.to_array()) {
                s.push(|| prefixed(p, Channel::JointAngle { joint, axis }), "rad", v);
            }
        }
        let a_frame = self.g_eff + self.pulse_acc_now();
        for (bone, thigh, distal) in [
            ("L_femur", "L_thigh", "L_shank"),
            ("R_femur", "R_thigh", "R_shank"),
            ("L_tibia", "L_shank", "L_foot"),
            ("R_tibia", "R_shank", "R_foot"),
        ] {
            let (i, k) = (first + seg(thigh), first + seg(distal));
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
            for (axis, v) in Axis::ALL.into_iter().zip(b.pos.to_array()) {
                s.push(|| Channel::Pos { body: name, axis }.to_string(), "m", v);
            }
            for (axis, v) in Axis::ALL.into_iter().zip(b.vel.to_array()) {
                s.push(|| Channel::Vel { body: name, axis }.to_string(), "m/s", v);
            }
            for (axis, v) in Axis::ALL.into_iter().zip(b.acc.to_array()) {
                s.push(|| Channel::Acc { body: name, frame: Frame::Vehicle, axis }.to_string(), "m/s^2", v);
            }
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
            for (axis, v) in Axis::ALL.into_iter().zip(self.seat_load_n.to_array()) {
                s.push(|| Channel::SeatLoad(axis).to_string(), "N", v);
            }
            for (pi, plate) in self.plates.iter().enumerate().filter(|(_, p)| p.on_seat) {
                let pn = &plate.name;
                for (axis, v) in Axis::ALL.into_iter().zip(self.plate_force_n[pi].to_array()) {
                    s.push(|| Channel::PlateTotal { plate: pn, axis }.to_string(), "N", v);
                }
            }
        }
        if let Some(sp) = &self.suspension {
            s.push(|| Channel::SeatSuspension(Suspension::Disp).to_string(), "m", sp.s_m);
            s.push(|| Channel::SeatSuspension(Suspension::Vel).to_string(), "m/s", sp.v_m_per_s);
            s.push(|| Channel::SeatSuspension(Suspension::Force).to_string(), "N", sp.axial_n);
            let a = sp.axis * sp.a_rel_m_per_s2 + self.pulse_acc_now();
            for (axis, v) in Axis::ALL.into_iter().zip(a.to_array()) {
                s.push(|| Channel::SeatAcc(axis).to_string(), "m/s^2", v);
            }
            for (axis, v) in Axis::ALL.into_iter().zip(sp.guide_n.to_array()) {
                s.push(|| Channel::SeatGuideForce(axis).to_string(), "N", v);
            }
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
            for &bi in &self.plate_bodies[pi] {
                let b = &self.bodies[bi];
                let (fn_, ft, _) = self.contact_out[pi][bi];
                // An occupant's contacts carry its prefix in front: `rear_left.contact.cushion.pelvis.normal`.
                let name = |force| {
                    let p = b.name.strip_suffix(b.segment.as_str()).unwrap_or("");
                    let pn = plate.name.strip_prefix(p).unwrap_or(&plate.name);
                    prefixed(p, Channel::Contact { plate: pn, segment: &b.segment, force })
                };
                s.push(|| name(ContactForce::Normal), "N", fn_);
                s.push(|| name(ContactForce::Friction), "N", ft);
            }
        }
        for pair in &self.pairs {
            let (a, b) = (&self.bodies[pair.a].name, &self.bodies[pair.b].name);
            s.push(|| Channel::PairNormal { a, b }.to_string(), "N", pair.normal_n);
        }
    }
}

/// Index of a segment within an occupant (the names are SeatLab's own constants).
pub(super) fn seg(name: &str) -> usize {
    segment_index(name).unwrap_or(0)
}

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
}
