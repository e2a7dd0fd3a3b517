//! The force elements of one step: contacts, friction, belts, the chest, airbags, passive joints, tethers, the inertial field; joint loads by free-body balance.

use super::*;

impl World {
    pub(super) fn compute_forces(&mut self, crash: bool, dt: f64) {
        self.seat_belt_forces_n.clear();
        for b in &mut self.bodies {
            b.f_ext = DVec3::ZERO;
            b.m_ext = DVec3::ZERO;
            b.f_ext_distal = DVec3::ZERO;
        }
        // Belts first: their push on the chest is a fixed load in the sternum's solve.
        self.belt_forces(crash);
        self.plate_contacts(crash, dt);
        self.pair_contacts();
        self.airbag_contacts(crash);
        self.chest_forces(dt);
        self.airbag_flow(crash, dt);
        self.tether_forces();
        self.joint_resistance(dt);
    }

    /// Plate–body contacts: penalty normal force, friction, per-plate totals; those on the front
    /// of a chest after its sternum is solved with them.
    fn plate_contacts(&mut self, crash: bool, dt: f64) {
        self.chest_contacts.clear();
        // Plates.
        for (pi, plate) in self.plates.iter().enumerate() {
            let total = &mut self.plate_force_n[pi];
            *total = DVec3::ZERO;
            self.contact_out[pi].fill((0.0, 0.0, DVec3::ZERO));
            for &bi in &self.plate_bodies[pi] {
                let b = &mut self.bodies[bi];
                let r = b.rot_m;
                if plate.out_of_reach(b.pos, b.radius_m) {
                    self.contact_state[pi][bi] = ContactState::default();
                    continue;
                }
                let Some((depth, deepest)) = plate.penetration(&b.shape, &r, b.pos) else {
                    self.contact_state[pi][bi] = ContactState::default();
                    continue;
                };
                if !crash && plate.kind == PlateKind::Headrest {
                    self.headrest_touched_settling = true;
                }
                let at = deepest + 0.5 * depth * plate.normal;
                // Where the body meets the plate's face, for the recording's contact markers.
                let surface_m = deepest + depth * plate.normal;
                let v = b.point_velocity(at) - plate.velocity_m_per_s;
                let rate = -plate.normal.dot(v);
                let geom = if matches!(plate.law, ContactLaw::Polytropic { .. }) {
                    cap_geometry(&b.shape, &r, plate.normal)
                } else {
                    CapGeometry::default()
                };
                let state = &mut self.contact_state[pi][bi];
                if !state.touching && self.stepped && depth > ENTRY_SLACK_M + 2.0 * rate.max(0.0) * dt {
                    continue;
                }
                state.touching = true;
                // On the front of a chest: solved with the sternum below.
                let front = b.rot_m * DVec3::X;
                let share = |o: &OccupantSlot| {
                    -plate.normal.dot(front).min(0.0) * o.chest.share(b.rot_m.transpose() * (deepest - b.pos))
                };
                if let Some((oi, cos)) =
                    self.occupants.iter().position(|o| o.thorax() == bi).map(|oi| (oi, share(&self.occupants[oi])))
                    && cos > 0.0
                {
                    let c = ChestContact {
                        pair: None,
                        bag: None,
                        plate: pi,
                        body: bi,
                        occupant: oi,
                        depth_m: depth,
                        rate_m_per_s: rate,
                        cos,
                        at,
                        surface_m,
                        normal: plate.normal,
                        v_m_per_s: v,
                        geom,
                    };
                    self.chest_contacts.push(c);
                    continue;
                }
                let fn_ = normal_force_n(&plate.law, depth, rate, &geom, state);
                let v_t = v - v.dot(plate.normal) * plate.normal;
                let ft = friction_force_n(&plate.friction, fn_, v_t);
                b.apply(fn_ * plate.normal + ft, at);
                *total += fn_ * plate.normal + ft;
                if !crash && fn_ > 0.0 && plate.kind == PlateKind::Headrest {
                    self.headrest_loaded_settling = true;
                }
                self.contact_out[pi][bi] = (fn_, ft.length(), surface_m);
            }
        }
    }

    /// Each sternum solved with the belt's push and the contacts on its chest's front (their
    /// depth less its deflection), then those contacts applied to the thorax.
    fn chest_forces(&mut self, dt: f64) {
        for oi in 0..self.occupants.len() {
            let (plates, pairs, state, contacts) =
                (&self.plates, &self.pairs, &self.contact_state, &self.chest_contacts);
            let load = |d: f64, r: f64| -> f64 {
                contacts
                    .iter()
                    .filter(|c| c.occupant == oi)
                    .map(|c| {
                        let depth = c.depth_m - d * c.cos;
                        if depth <= 0.0 {
                            return 0.0;
                        }
                        if let Some((_, _, gauge)) = c.bag {
                            return c.cos * gauge * c.geom.area_and_volume(depth).0;
                        }
                        let (law, mut trial) = match c.pair {
                            Some(k) => (&pairs[k].law, pairs[k].state),
                            None => (&plates[c.plate].law, state[c.plate][c.body]),
                        };
                        c.cos * normal_force_n(law, depth, c.rate_m_per_s - r * c.cos, &c.geom, &mut trial)
                    })
                    .sum()
            };
            let o = &mut self.occupants[oi];
            o.chest.step(dt, o.chest_belt_n, o.chest_belt_k, load);
        }
        for k in 0..self.chest_contacts.len() {
            let c = self.chest_contacts[k];
            let chest = &self.occupants[c.occupant].chest;
            let depth = c.depth_m - chest.deflection_m * c.cos;
            let rate = c.rate_m_per_s - chest.rate_m_per_s * c.cos;
            let v_t = c.v_m_per_s - c.v_m_per_s.dot(c.normal) * c.normal;
            if let Some((k, j, gauge)) = c.bag {
                // The bag's pressure over the thorax's cap at its depth less the sternum's travel.
                let f = gauge * c.geom.area_and_volume(depth.max(0.0)).0 * c.normal;
                self.bodies[c.body].apply(f, c.at);
                if let Some(Some(bc)) = self.airbag_contacts[k].get_mut(j) {
                    let held = bc.force_n - bc.bottoming_n;
                    bc.force_n = f + bc.bottoming_n;
                    self.airbags[k].mount_force_n += held - f;
                }
                continue;
            }
            if let Some(k) = c.pair {
                let pair = &mut self.pairs[k];
                let fn_ = if depth > 0.0 {
                    normal_force_n(&pair.law, depth, rate, &c.geom, &mut pair.state)
                } else {
                    pair.state = ContactState::default();
                    0.0
                };
                let f_on_b = fn_ * c.normal + friction_force_n(&pair.friction, fn_, v_t);
                pair.normal_n = fn_;
                let (a, b) = (pair.a, pair.b);
                self.bodies[b].apply(f_on_b, c.at);
                self.bodies[a].apply(-f_on_b, c.at);
                continue;
            }
            let plate = &self.plates[c.plate];
            let fn_ = if depth > 0.0 {
                normal_force_n(&plate.law, depth, rate, &c.geom, &mut self.contact_state[c.plate][c.body])
            } else {
                0.0
            };
            let ft = friction_force_n(&plate.friction, fn_, v_t);
            self.bodies[c.body].apply(fn_ * plate.normal + ft, c.at);
            self.plate_force_n[c.plate] += fn_ * plate.normal + ft;
            self.contact_out[c.plate][c.body] = (fn_, ft.length(), c.surface_m);
        }
    }

    /// Segment–segment contacts (those on the front of a chest after its sternum is solved).
    fn pair_contacts(&mut self) {
        // Segment pairs.
        for (k, pair) in self.pairs.iter_mut().enumerate() {
            let (a, b) = (&self.bodies[pair.a], &self.bodies[pair.b]);
            pair.normal_n = 0.0;
            if (b.pos - a.pos).length() > pair.reach_m {
                pair.state = ContactState::default();
                continue;
            }
            let (shape_b, centre_b) = match &pair.b_part {
                Some((s, c)) => (s, b.pos + b.rot_m * *c),
                None => (&b.shape, b.pos),
            };
            let pose_b = (shape_b, &b.rot_m, centre_b);
            let Some((depth, n, at)) =
                pair_depth_beyond((&a.shape, &a.rot_m, a.pos), pose_b, pair.allowance_m, &mut pair.hint)
            else {
                pair.state = ContactState::default();
                continue;
            };
            let v_rel = b.point_velocity(at) - a.point_velocity(at);
            let rate = -n.dot(v_rel);
            // The chin (or a hand, an arm) on the front of a chest: solved with the sternum.
            let chest = self.occupants.iter().enumerate().find_map(|(oi, o)| {
                let (thorax, out) = if o.thorax() == pair.a {
                    (a, n)
                } else if o.thorax() == pair.b {
                    (b, -n)
                } else {
                    return None;
                };
                let cos = out.dot(thorax.rot_m * DVec3::X).max(0.0);
                let share = cos * o.chest.share(thorax.rot_m.transpose() * (at - thorax.pos));
                (share > 0.0).then_some((oi, share))
            });
            if let Some((oi, cos)) = chest {
                self.chest_contacts.push(ChestContact {
                    pair: Some(k),
                    bag: None,
                    plate: 0,
                    body: 0,
                    occupant: oi,
                    depth_m: depth,
                    rate_m_per_s: rate,
                    cos,
                    at,
                    surface_m: DVec3::ZERO,
                    normal: n,
                    v_m_per_s: v_rel,
                    geom: CapGeometry::default(),
                });
                (pair.point_m, pair.normal) = (at, n);
                continue;
            }
            let fn_ = normal_force_n(&pair.law, depth, rate, &CapGeometry::default(), &mut pair.state);
            let v_t = v_rel - v_rel.dot(n) * n;
            let f_on_b = fn_ * n + friction_force_n(&pair.friction, fn_, v_t);
            pair.normal_n = fn_;
            (pair.point_m, pair.normal) = (at, n);
            self.bodies[pair.b].apply(f_on_b, at);
            self.bodies[pair.a].apply(-f_on_b, at);
        }
    }

    /// Belt webbing forces (fitted at t = 0, active in the crash phase).
    fn belt_forces(&mut self, crash: bool) {
        for o in &mut self.occupants {
            o.chest_belt_n = 0.0;
            o.chest_belt_k = 0.0;
        }
        // Belts (fitted at t = 0).
        if crash {
            let decel = self.pulse.decel_g(self.time_s);
            for bi in 0..self.belts.len() {
                let pos = self.belt_node_positions(bi);
                self.belts[bi].update(self.time_s, self.dt_crash_s, decel, &pos);
                let forces = self.belts[bi].node_forces(&pos);
                for oi in 0..self.occupants.len() {
                    let thorax = self.occupants[oi].thorax();
                    let rearward = -(self.bodies[thorax].rot_m * DVec3::X);
                    let (belt, chest) = (&self.belts[bi], &self.occupants[oi].chest);
                    let push = |i: usize| match belt.nodes[i] {
                        NodeKind::Body { body, local_m } | NodeKind::Ring(_, Some((body, local_m)))
                            if body == thorax =>
                        {
                            chest.share(local_m) * rearward
                        }
                        _ => DVec3::ZERO,
                    };
                    self.occupants[oi].chest_belt_k += belt.push_stiffness_n_per_m(&pos, push, self.dt_crash_s);
                }
                if self.seat_belt_nodes.iter().any(|n| n.0 == bi) {
                    for (node, f) in self.belts[bi].fixed_node_forces(&pos) {
                        if self.seat_belt_nodes.iter().any(|n| n.0 == bi && n.1 == node) {
                            self.seat_belt_forces_n.push(f);
                        }
                    }
                }
                for slot in &mut self.belt_body_force[bi] {
                    slot.1 = 0.0;
                }
                for (node, force) in forces {
                    if let NodeKind::Body { body, local_m } | NodeKind::Ring(_, Some((body, local_m))) =
                        self.belts[bi].nodes[node]
                    {
                        if let Some(o) = self.occupants.iter_mut().find(|o| o.thorax() == body) {
                            o.chest_belt_n -= o.chest.share(local_m) * force.dot(self.bodies[body].rot_m * DVec3::X);
                        }
                        self.bodies[body].apply(force, pos[node]);
                        if let Some(slot) = self.belt_body_force[bi].iter_mut().find(|s| s.0 == body) {
                            slot.1 += force.length();
                        }
                    }
                }
            }
        }
    }

    /// Tethers (always active).
    fn tether_forces(&mut self) {
        // Tethers (always active).
        for t in &mut self.tethers {
            let b = &mut self.bodies[t.body];
            let d = b.pos - t.anchor_m;
            let len = d.length();
            let u = d.normalize_or_zero();
            let stretch = len - t.rest_length_m;
            let tension = if stretch > 0.0 {
                (t.stiffness_n_per_m * stretch + t.damping_n_s_per_m * u.dot(b.vel)).max(0.0)
            } else {
                0.0
            };
            t.tension_n = tension;
            let at = b.pos;
            b.apply(-tension * u, at);
        }
    }

    /// Passive joint resistance: internal torques, explicit. A joint axis' constant friction is
    /// an elasto-plastic (bristle) element: a stiff torsion spring between the two segments that
    /// slips at the friction torque, with damping. While it sticks it holds a steady load below the
    /// friction with no creep; while it slips it is Coulomb's law. Its stiffness and damping
    /// follow the two segments' inertia about the axis (the child turning about the joint centre,
    /// the parent about its centre of mass) and the step, so the spring's period is about 21
    /// steps and its damping ratio 0.5 whatever the limb and `dt`.
    fn joint_resistance(&mut self, dt: f64) {
        for j in &mut self.joints {
            let (parent, child) = (&self.bodies[j.parent], &self.bodies[j.child]);
            let qp = parent.rot;
            let theta = j.angle_rad(&self.bodies);
            // Rate of the relative rotation, parent frame (the small-deviation rate of `theta`).
            let rate = qp.inverse() * (child.angvel - parent.angvel);
            let mut tau_parent = DVec3::ZERO;
            // The child's axes in the parent's frame, computed only for joints with friction.
            let mut child_from_parent: Option<DMat3> = None;
            // Welded on both sides (a rig's fixed segments), the joint cannot turn: no friction.
            let movable = !(parent.fixed && child.fixed);
            for (k, axis) in j.resistance.axes.iter().enumerate() {
                let mut tau = axis.torque_nm(theta[k], rate[k]);
                let limit_nm = axis.friction_nm;
                if limit_nm > 0.0 && movable {
                    // 1/I of the relative rotation about the parent's axis k: the parent about its
                    // centre of mass (its principal axes are its frame's), the child about the joint.
                    let m = *child_from_parent.get_or_insert_with(|| child.rot_m.transpose() * parent.rot_m);
                    let a_child = m.col(k);
                    let inv_parent = if parent.fixed { 0.0 } else { parent.inertia_local[k].recip() };
                    let inv_child = a_child.dot(child.inverse_inertia_about_joint_local * a_child);
                    let inertia = 1.0 / (inv_parent + inv_child);
                    tau += friction_spring_torque_nm(&mut j.friction_spring_nm[k], limit_nm, inertia, rate[k], dt);
                }
                tau_parent[k] = tau;
            }
            j.torque_world = qp * tau_parent;
            j.angle_now_rad = theta;
        }
    }

    /// Where a belt point on a body has moved in its frame by the sternum's deflection: rearward
    /// by its share of it for points on the front of a thorax, else zero.
    fn sternum_shift_m(&self, body: usize, local_m: DVec3) -> DVec3 {
        match self.occupants.iter().find(|o| o.thorax() == body) {
            Some(o) => DVec3::X * (o.chest.share(local_m) * o.chest.deflection_m),
            _ => DVec3::ZERO,
        }
    }

    /// World positions of a belt's nodes (those on a chest's front where the sternum has moved them).
    pub(super) fn belt_node_positions(&self, bi: usize) -> Vec<DVec3> {
        self.belt_node_positions_with(bi, |b| (b.pos, b.rot))
    }

    /// [`World::belt_node_positions`] with each body's pose given by `pose` (centre, orientation).
    pub(super) fn belt_node_positions_with(&self, bi: usize, pose: impl Fn(&Body) -> (DVec3, DQuat)) -> Vec<DVec3> {
        self.belts[bi]
            .nodes
            .iter()
            .zip(&self.belt_fixed[bi])
            .map(|(n, fixed)| match (n, fixed) {
                (NodeKind::Body { body, local_m } | NodeKind::Ring(_, Some((body, local_m))), _) => {
                    let (pos, rot) = pose(&self.bodies[*body]);
                    pos + rot * (*local_m - self.sternum_shift_m(*body, *local_m))
                }
                (_, Some(p)) => *p,
                (_, None) => DVec3::ZERO,
            })
            .collect()
    }

    /// Joint loads by free-body balance, leaves to root: force and moment (about the joint centre)
    /// that the parent exerts on each child, vehicle frame.
    pub(super) fn joint_loads(&mut self) {
        for first in self.occupants.iter().map(|o| o.first).collect::<Vec<_>>() {
            self.occupant_joint_loads(first);
        }
    }

    pub(super) fn occupant_joint_loads(&mut self, first: usize) {
        let mut sum_f = [DVec3::ZERO; SEGMENT_NAMES.len()];
        let mut sum_m = [DVec3::ZERO; SEGMENT_NAMES.len()];
        let a_frame = self.g_eff + self.pulse_acc_now();
        for local in (0..SEGMENT_NAMES.len()).rev() {
            let i = first + local;
            let b = &self.bodies[i];
            let resid_f = b.mass_kg * (b.acc - a_frame) - b.f_ext;
            let r = b.rot_m;
            let iw = r * DMat3::from_diagonal(b.inertia_local) * r.transpose();
            let resid_m = iw * b.angacc + b.angvel.cross(iw * b.angvel) - b.m_ext;
            let f = resid_f + sum_f[local];
            let joint_pt = b.pos + b.rot * b.joint_in_child_m;
            let m = resid_m - (joint_pt - b.pos).cross(f) + sum_m[local];
            self.joint_force[i] = f;
            self.joint_moment[i] = m;
            if let Some(p) = b.parent {
                sum_f[p - first] += f;
                sum_m[p - first] += m + (joint_pt - self.bodies[p].pos).cross(f);
            }
        }
    }

    /// Vehicle acceleration at the current step (acc channels are inertial: relative + vehicle).
    pub(super) fn pulse_acc_now(&self) -> DVec3 {
        if self.phase == Phase::Crash { self.pulse.vehicle_acc_m_per_s2(self.time_s) } else { DVec3::ZERO }
    }
}
