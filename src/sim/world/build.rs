//! Building a `World` from a scene: bodies, joints, plates, belts, occupants, channels; duplicating a settled world and applying a run's crash settings to it.

use super::*;

impl World {
    /// Builds the world: positions the occupant, creates bodies and joints, plates, belts.
    pub fn new(scene: &Scene, scene_path: &Path) -> Result<Self, SimError> {
        let sim = &scene.simulation;
        let gravity = DVec3::new(0.0, 0.0, -sim.gravity_m_per_s2);
        let mut physics = PhysicsWorld::new();
        physics.integration_parameters.num_solver_iterations = 1;
        physics.integration_parameters.normalized_max_linear_velocity = f32::MAX;
        physics.gravity = to_f32(gravity);

        let mut plates: Vec<Plate> = Vec::new();
        let mut bodies: Vec<Body> = Vec::new();
        let mut joints = Vec::new();
        let mut occupants: Vec<OccupantSlot> = Vec::new();

        let interior = &scene.interior;
        for (kind, p) in interior.plates() {
            if let Some(p) = p {
                plates.push(Plate::from_desc(kind.field(), p).with_kind(PlateKind::Interior(kind)));
            }
        }
        for (k, p) in scene.plates.iter().enumerate() {
            plates.push(Plate::from_desc(&format!("plate{k}"), p));
        }

        if let Some(seat) = &scene.seat {
            build_seat_and_occupants(scene, seat, &mut physics, &mut plates, &mut bodies, &mut joints, &mut occupants)?;
        }

        build_rigid_bodies(scene, &mut physics, &mut bodies);
        plates.extend(airbags::steering_wheel_plates(scene));
        let airbags::AirbagSetup { airbags, bodies: airbag_bodies, contacts: airbag_contacts } =
            airbags::build_airbags(scene, &bodies);
        let mut impactors = Vec::new();
        for d in &scene.impactors {
            impactors.push(Impactor::from_desc(d, plates.len()));
            plates.push(Impactor::plate_of(d));
        }

        let pairs = segment_pairs(&bodies, &occupants);

        let BeltSetup { belts, belt_fixed, seat_belt_nodes, belt_body_force } =
            build_belts(scene, scene_path, &bodies, &occupants)?;

        let tethers = build_tethers(scene, &bodies);
        let suspension = build_suspension(scene, &plates);
        let has_seat = scene.seat.is_some();
        let n_plates = plates.len();
        let contact_state = plates.iter().map(|_| vec![ContactState::default(); bodies.len()]).collect();
        let contact_out = plates.iter().map(|_| vec![(0.0, 0.0, DVec3::ZERO); bodies.len()]).collect();
        let plate_bodies = plate_bodies(&plates, &bodies);
        let n = bodies.len();
        let mut world = Self {
            physics,
            bodies,
            occupant_segments: occupants.len() * SEGMENT_NAMES.len(),
            occupants,
            joints,
            plates,
            contact_state,
            contact_out,
            plate_bodies,
            pairs,
            belts,
            belt_fixed,
            belt_body_force,
            tethers,
            suspension,
            impactors,
            seat_load_n: DVec3::ZERO,
            seat_belt_forces_n: Vec::new(),
            has_seat,
            stepped: false,
            headrest_loaded_settling: false,
            headrest_touched_settling: false,
            settled_headrest: scene.seat.as_ref().and_then(|s| s.headrest.clone()),
            swept_m: vec![(DVec3::INFINITY, DVec3::NEG_INFINITY); n],
            seat_belt_nodes,
            plate_force_n: vec![DVec3::ZERO; n_plates],
            pulse: Pulse::from_desc(&scene.pulse)?,
            gravity,
            g_eff: gravity,
            dt_crash_s: sim.dt_ms * 1e-3,
            dt_settle_s: sim.settling.dt_ms * 1e-3,
            duration_s: sim.duration_ms * 1e-3,
            settle: sim.settling.clone(),
            phase: Phase::Settling,
            time_s: 0.0,
            channels: Vec::new(),
            sample: Vec::new(),
            joint_force: vec![DVec3::ZERO; n],
            joint_moment: vec![DVec3::ZERO; n],
            scratch_torque: Vec::with_capacity(n),
            cancel: None,
            belt_hardware: Vec::new(),
            chest_contacts: Vec::new(),
            airbags,
            airbag_bodies,
            airbag_contacts,
        };
        world.read_state();
        world.fill_sample(true);
        world.belt_hardware = world.compute_belt_hardware();
        Ok(world)
    }

    /// An independent copy of this world in its current state (rapier's bodies, joints and
    /// islands cloned; its pipelines, which are workspace, new). Stepping the copy gives the
    /// same bits as stepping the original (`tests/settle_cache.rs`).
    pub fn duplicate(&self) -> Self {
        let p = &self.physics;
        let physics = PhysicsWorld {
            gravity: p.gravity,
            integration_parameters: p.integration_parameters,
            physics_pipeline: PhysicsPipeline::new(),
            collision_pipeline: CollisionPipeline::new(),
            islands: p.islands.clone(),
            broad_phase: p.broad_phase.clone(),
            narrow_phase: p.narrow_phase.clone(),
            bodies: p.bodies.clone(),
            colliders: p.colliders.clone(),
            impulse_joints: p.impulse_joints.clone(),
            multibody_joints: p.multibody_joints.clone(),
            soft_bodies: p.soft_bodies.clone(),
            ccd_solver: p.ccd_solver.clone(),
        };
        Self {
            physics,
            bodies: self.bodies.clone(),
            occupants: self.occupants.clone(),
            occupant_segments: self.occupant_segments,
            joints: self.joints.clone(),
            plates: self.plates.clone(),
            contact_state: self.contact_state.clone(),
            contact_out: self.contact_out.clone(),
            plate_bodies: self.plate_bodies.clone(),
            pairs: self.pairs.clone(),
            belts: self.belts.clone(),
            belt_fixed: self.belt_fixed.clone(),
            belt_body_force: self.belt_body_force.clone(),
            tethers: self.tethers.clone(),
            suspension: self.suspension.clone(),
            impactors: self.impactors.clone(),
            seat_load_n: self.seat_load_n,
            seat_belt_forces_n: self.seat_belt_forces_n.clone(),
            has_seat: self.has_seat,
            stepped: self.stepped,
            headrest_loaded_settling: self.headrest_loaded_settling,
            headrest_touched_settling: self.headrest_touched_settling,
            settled_headrest: self.settled_headrest.clone(),
            swept_m: self.swept_m.clone(),
            seat_belt_nodes: self.seat_belt_nodes.clone(),
            plate_force_n: self.plate_force_n.clone(),
            pulse: self.pulse.clone(),
            gravity: self.gravity,
            g_eff: self.g_eff,
            dt_crash_s: self.dt_crash_s,
            dt_settle_s: self.dt_settle_s,
            duration_s: self.duration_s,
            settle: self.settle.clone(),
            phase: self.phase,
            time_s: self.time_s,
            channels: self.channels.clone(),
            sample: self.sample.clone(),
            joint_force: self.joint_force.clone(),
            joint_moment: self.joint_moment.clone(),
            scratch_torque: Vec::with_capacity(self.bodies.len()),
            cancel: self.cancel.clone(),
            belt_hardware: self.belt_hardware.clone(),
            chest_contacts: Vec::new(),
            airbags: self.airbags.clone(),
            airbag_bodies: self.airbag_bodies.clone(),
            airbag_contacts: self.airbag_contacts.clone(),
        }
    }

    /// Takes a settled world's crash-only settings from `scene`: pulse, belts, headrest,
    /// suspension spring and damper (when the preload is automatic), duration. `scene` must equal
    /// the world's own scene in everything [`settling_key`] keeps and fit it
    /// ([`World::settling_fits`]); the crash that follows then has the bits of a world built and
    /// settled from `scene` itself.
    pub fn apply_crash_settings(&mut self, scene: &Scene, scene_path: &Path) -> Result<(), SimError> {
        let BeltSetup { belts, belt_fixed, seat_belt_nodes, belt_body_force } =
            build_belts(scene, scene_path, &self.bodies, &self.occupants)?;
        self.belts = belts;
        self.belt_fixed = belt_fixed;
        self.seat_belt_nodes = seat_belt_nodes;
        self.belt_body_force = belt_body_force;
        self.belt_hardware = self.compute_belt_hardware();
        self.pulse = Pulse::from_desc(&scene.pulse)?;
        self.duration_s = scene.simulation.duration_ms * 1e-3;
        let bags = airbags::build_airbags(scene, &self.bodies);
        (self.airbags, self.airbag_bodies, self.airbag_contacts) = (bags.airbags, bags.bodies, bags.contacts);
        if let Some(seat) = &scene.seat {
            if let Some(h) = &seat.headrest {
                // Rebuilt whole: a settled world may be reused with a headrest elsewhere (see
                // `settling_fits`); with the same headrest this is the plate it was built with.
                for o in &self.occupants {
                    let plate = headrest_plate(h, &o.headrest_anchor);
                    let Some(pi) =
                        self.plates.iter().position(|p| p.kind == PlateKind::Headrest && p.name == plate.name)
                    else {
                        continue;
                    };
                    if let Some(c) =
                        self.suspension.as_mut().and_then(|sp| sp.plate_centres.iter_mut().find(|c| c.0 == pi))
                    {
                        c.1 = plate.center_m;
                    }
                    self.plates[pi] = plate;
                }
                self.plate_bodies = plate_bodies(&self.plates, &self.bodies);
            }
            if let (Some(sp), Some(d)) = (self.suspension.as_mut(), &seat.suspension) {
                sp.stiffness_n_per_m = d.stiffness_n_per_m;
                sp.damping_n_s_per_m = d.damping_n_s_per_m;
            }
        }
        self.place_seat();
        if self.phase == Phase::Crash {
            // Settling is over: fit the new belts as `start_crash` fits them.
            for bi in 0..self.belts.len() {
                let pos = self.belt_node_positions(bi);
                self.belts[bi].fit(&pos);
            }
        }
        self.fill_sample(true);
        Ok(())
    }
}

impl World {
    /// Whether this settled world is, bit for bit, what `scene` settles to, given that their
    /// [`settling_key`]s are equal. They differ at most in the headrest: the same one; one in the
    /// same place with another law or friction while the head never loaded it; or one elsewhere
    /// that no body's swept bounding box came within 1 mm of while settling, the world's own headrest
    /// never reached into (a headrest nobody touches exerts nothing, so every settling step is the
    /// same). Not on a suspended seat, whose headrest moved while settling.
    pub fn settling_fits(&self, scene: &Scene) -> bool {
        use crate::scene::HeadrestDesc;
        let headrest = scene.seat.as_ref().and_then(|s| s.headrest.as_ref());
        let same_place = |a: &HeadrestDesc, b: &HeadrestDesc| {
            HeadrestDesc { law: b.law.clone(), friction: b.friction.clone(), ..a.clone() } == *b
        };
        match (headrest, self.settled_headrest.as_ref()) {
            (None, None) => true,
            (Some(h), Some(s)) if h == s => true,
            (Some(h), Some(s)) if same_place(h, s) => !self.headrest_loaded_settling,
            (Some(h), Some(_)) => {
                !self.headrest_touched_settling
                    && self.suspension.is_none()
                    && self.swept_m.len() == self.bodies.len()
                    && self.occupants.iter().all(|o| {
                        let plate = headrest_plate(h, &o.headrest_anchor);
                        self.bodies
                            .iter()
                            .zip(&self.swept_m)
                            .all(|(b, &(lo, hi))| !b.touches(&plate) || box_clear_of(&plate, lo, hi))
                    })
            }
            _ => false,
        }
    }
}

/// What the settled state of a scene depends on, as text: the scene without the settings that
/// act only after t = 0 (name, pulse, belts, airbags, crash duration, and the suspension's spring
/// and damper when its preload is automatic: the seat is held while settling) and without the
/// headrest's place, law and friction (only whether there is one). Scenes with equal keys settle
/// to the same bits where [`World::settling_fits`] says so of the headrest.
pub fn settling_key(scene: &Scene) -> String {
    key_of_settling(scene, false)
}

/// [`settling_key`] with the headrest's place kept (its law and friction still left out): the
/// settlings a headrest the head reaches cannot share with headrests elsewhere.
pub fn settling_key_with_headrest_place(scene: &Scene) -> String {
    key_of_settling(scene, true)
}

fn key_of_settling(scene: &Scene, keep_headrest_place: bool) -> String {
    let mut s = scene.clone();
    s.name = String::new();
    s.pulse = crate::scene::PulseDesc { direction: (1.0, 0.0, 0.0), shape: crate::scene::PulseShape::None };
    s.belts.clear();
    // Airbags act only after firing (t ≥ 0).
    s.airbags.clear();
    s.simulation.duration_ms = 0.0;
    if let Some(seat) = s.seat.as_mut() {
        if let Some(h) = seat.headrest.as_mut() {
            // Whether its law (and, without `keep_headrest_place`, its place) matters is
            // `World::settling_fits`'s to say. Every field is named, so a new one must be placed.
            let blank = ContactLaw::Linear { stiffness_n_per_m: 0.0, damping_n_s_per_m: 0.0 };
            *h = if keep_headrest_place {
                crate::scene::HeadrestDesc { law: blank, friction: FrictionDesc::default(), ..h.clone() }
            } else {
                crate::scene::HeadrestDesc {
                    backset_mm: 0.0,
                    height_mm: 0.0,
                    tilt_deg: 0.0,
                    face_height_mm: 0.0,
                    width_mm: 0.0,
                    law: blank,
                    friction: FrictionDesc::default(),
                    thickness_mm: 0.0,
                }
            };
        }
        if let Some(sp) = seat.suspension.as_mut().filter(|sp| sp.preload_n.is_none()) {
            sp.stiffness_n_per_m = 0.0;
            sp.damping_n_s_per_m = 0.0;
        }
    }
    serde_json::to_string(&s).unwrap_or_default()
}

/// A scene's belts built on the world's bodies (points on segments in their body frames).
pub(super) struct BeltSetup {
    pub(super) belts: Vec<Belt>,
    pub(super) belt_fixed: Vec<Vec<Option<DVec3>>>,
    pub(super) seat_belt_nodes: Vec<(usize, usize, DVec3)>,
    pub(super) belt_body_force: Vec<Vec<(usize, f64)>>,
}

pub(super) fn build_belts(
    scene: &Scene,
    scene_path: &Path,
    bodies: &[Body],
    occupants: &[OccupantSlot],
) -> Result<BeltSetup, SimError> {
    let body_index = |name: &str| bodies.iter().position(|b| b.name == name);
    let mut belts = Vec::new();
    let mut belt_fixed = Vec::new();
    let mut seat_belt_nodes: Vec<(usize, usize, DVec3)> = Vec::new();
    for (bi, b) in scene.belts.iter().enumerate() {
        let fixed = |a: &AnchorPoint| DVec3::from_array(scene.anchor_position_m(b.occupant, a));
        let prefix = occupants.get(b.occupant).map_or("", |o| o.prefix.as_str());
        let mut nodes: Vec<NodeKind> = Vec::new();
        let mut fixed_pos: Vec<Option<DVec3>> = Vec::new();
        let surface_point = |qi: usize, segment: &str, y_mm: f64, z_mm: f64| {
            let body = body_index(&format!("{prefix}{segment}")).or_else(|| body_index(segment));
            let (y, z) = (y_mm * 1e-3, z_mm * 1e-3);
            let point = body.and_then(|b| Some((b, bodies[b].shape.front_x(y, z)?)));
            point.map(|(b, x)| (b, DVec3::new(x, y, z))).ok_or_else(|| SimError::BeltPoint {
                file: scene_path.to_owned(),
                belt: bi,
                point: qi,
                segment: segment.to_owned(),
                y_mm,
                z_mm,
            })
        };
        let mut prev_body_point: Option<(usize, f64, f64)> = None;
        for (qi, node) in b.path.iter().enumerate() {
            if let BeltNodeDesc::Anchor(a @ AnchorPoint::Seat(_))
            | BeltNodeDesc::Retractor(a @ AnchorPoint::Seat(_))
            | BeltNodeDesc::Ring { at: a @ AnchorPoint::Seat(_), .. } = node
            {
                seat_belt_nodes.push((bi, nodes.len(), fixed(a)));
            }
            let (kind, pos) = match node {
                BeltNodeDesc::Anchor(a) | BeltNodeDesc::Retractor(a) => (NodeKind::Fixed, Some(fixed(a))),
                BeltNodeDesc::Ring { at, friction } => (NodeKind::Ring(*friction, None), Some(fixed(at))),
                BeltNodeDesc::BodyRing { segment, y_mm, z_mm, friction } => {
                    let (body, local) = surface_point(qi, segment, *y_mm, *z_mm)?;
                    (NodeKind::Ring(*friction, Some((body, local))), None)
                }
                BeltNodeDesc::Body { segment, y_mm, z_mm } => {
                    let (body, local) = surface_point(qi, segment, *y_mm, *z_mm)?;
                    // Belt fitting: between two points on the same segment the webbing is laid
                    // on the surface through intermediate surface points.
                    if let Some((_, py, pz)) = prev_body_point.filter(|p| p.0 == body) {
                        for s in 1..SURFACE_POINTS {
                            let f = s as f64 / SURFACE_POINTS as f64;
                            let (y, z) = (py + f * (y_mm - py), pz + f * (z_mm - pz));
                            if let Ok((_, l)) = surface_point(qi, segment, y, z) {
                                nodes.push(NodeKind::Body { body, local_m: l });
                                fixed_pos.push(None);
                            }
                        }
                    }
                    prev_body_point = Some((body, *y_mm, *z_mm));
                    nodes.push(NodeKind::Body { body, local_m: local });
                    fixed_pos.push(None);
                    continue;
                }
            };
            prev_body_point = None;
            nodes.push(kind);
            fixed_pos.push(pos);
        }
        belts.push(Belt::new(b, nodes));
        belt_fixed.push(fixed_pos);
    }
    let belt_body_force = belts
        .iter()
        .map(|b| {
            b.nodes
                .iter()
                .filter_map(|n| match n {
                    NodeKind::Body { body, .. } | NodeKind::Ring(_, Some((body, _))) => Some((*body, 0.0)),
                    _ => None,
                })
                .fold(Vec::new(), |mut acc: Vec<(usize, f64)>, e| {
                    if !acc.iter().any(|a| a.0 == e.0) {
                        acc.push(e);
                    }
                    acc
                })
        })
        .collect();
    Ok(BeltSetup { belts, belt_fixed, seat_belt_nodes, belt_body_force })
}

/// The seat's cushion and backrest, each occupant positioned on them (bodies, joints, own
/// headrest), the plates inserted first.
fn build_seat_and_occupants(
    scene: &Scene,
    seat: &crate::scene::SeatDesc,
    physics: &mut PhysicsWorld,
    plates: &mut Vec<Plate>,
    bodies: &mut Vec<Body>,
    joints: &mut Vec<JointElem>,
    occupants: &mut Vec<OccupantSlot>,
) -> Result<(), SimError> {
    let (cushion, backrest) = seat_plates(scene, seat);
    let multi = scene.occupants.len() > 1;
    for occ in &scene.occupants {
        let base = bodies.len();
        let prefix = if multi { format!("{}.", occ.name) } else { String::new() };
        let model = OccupantModel::load(occ.size, occ.stature_mm.map(|h| h * 1e-3), occ.mass_kg)?;
        let floor = plates.iter().find(|p| p.kind == PlateKind::Interior(InteriorPlate::Floor));
        let planes = positioning::SeatPlanes {
            cushion: &cushion,
            cushion_angle_deg: seat.cushion_angle_deg,
            backrest: &backrest,
            backrest_angle_deg: seat.backrest_angle_deg,
            floor,
        };
        let pose = positioning::position(&model, &occ.posture, &planes, occ.y_mm * 1e-3);
        let head = HEAD;
        let headrest_anchor = HeadrestAnchor::new(&model, &pose, head, &prefix, multi, occ.y_mm * 1e-3);
        if let Some(h) = &seat.headrest {
            plates.push(headrest_plate(h, &headrest_anchor));
        }

        for (i, seg) in model.segments.iter().enumerate() {
            let rot = pose.rotations[i];
            let fixed = occ.fixed_segments.contains(&seg.name);
            let builder = if fixed { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
            let rb = builder
                .pose(Pose::from_parts(to_f32(pose.centers_m[i]), rot.as_quat()))
                .additional_mass_properties(MassProperties::new(
                    Vec3::ZERO,
                    seg.mass_kg as f32,
                    to_f32(seg.inertia_kg_m2),
                ))
                .can_sleep(false)
                .build();
            let handle = physics.bodies.insert(rb);
            bodies.push(Body {
                name: format!("{prefix}{}", seg.name),
                segment: seg.name.clone(),
                handle,
                mass_kg: seg.mass_kg,
                inertia_local: seg.inertia_kg_m2,
                fixed,
                inverse_inertia_about_joint_local: inverse_inertia_about_joint(
                    seg.inertia_kg_m2,
                    seg.mass_kg,
                    seg.joint_in_child_m,
                    fixed || seg.parent.is_none(),
                ),
                shape: positioning::shape(&model, i),
                parent: seg.parent.map(|p| p + base),
                joint_in_child_m: seg.joint_in_child_m,
                pos: pose.centers_m[i],
                rot,
                rot_m: DMat3::from_quat(rot),
                radius_m: positioning::shape(&model, i).bounding_radius_m(),
                vel: DVec3::ZERO,
                angvel: DVec3::ZERO,
                f_ext: DVec3::ZERO,
                m_ext: DVec3::ZERO,
                f_ext_distal: DVec3::ZERO,
                acc: DVec3::ZERO,
                angacc: DVec3::ZERO,
            });
            if let Some(p) = seg.parent {
                let res = model.joints[i].clone();
                let mut sj = SphericalJointBuilder::new()
                    .local_anchor1(to_f32(seg.joint_in_parent_m))
                    .local_anchor2(to_f32(seg.joint_in_child_m))
                    .contacts_enabled(false);
                for (k, axis) in [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ].into_iter().enumerate() {
                    sj = sj.motor_model(axis, MotorModel::ForceBased).motor_velocity(
                        axis,
                        0.0,
                        res.axes[k].damping_nms_per_rad as f32,
                    );
                }
                let (h1, h2) = (bodies[base + p].handle, handle);
                physics.impulse_joints.insert(h1, h2, sj.build(), true);
                joints.push(JointElem {
                    child: base + i,
                    parent: base + p,
                    neutral: pose.rotations[p].inverse() * rot,
                    resistance: res,
                    torque_world: DVec3::ZERO,
                    angle_now_rad: DVec3::ZERO,
                    friction_spring_nm: DVec3::ZERO,
                });
            }
        }
        occupants.push(OccupantSlot {
            prefix,
            first: base,
            headrest_anchor,
            y_m: occ.y_mm * 1e-3,
            segment_contacts: occ.segment_contacts,
            head_pos0: DVec3::ZERO,
            head_rel_rot0: DQuat::IDENTITY,
            chest: Chest::new(model.chest.clone()),
            chest_belt_n: 0.0,
            chest_belt_k: 0.0,
        });
    }
    let (mut cushion, mut backrest) = (cushion, backrest);
    cushion.on_seat = true;
    backrest.on_seat = true;
    plates.insert(0, backrest);
    plates.insert(0, cushion);
    Ok(())
}

/// Where an occupant's headrest is placed from: the back and the top of its head as positioned.
#[derive(Clone, Debug)]
pub(super) struct HeadrestAnchor {
    back: DVec3,
    top_z: f64,
    prefix: String,
    multi: bool,
    y_m: f64,
}

impl HeadrestAnchor {
    fn new(
        model: &OccupantModel,
        pose: &positioning::SeatedPose,
        head: usize,
        prefix: &str,
        multi: bool,
        y_m: f64,
    ) -> Self {
        let hs = positioning::shape(model, head);
        let r = DMat3::from_quat(pose.rotations[head]);
        let back = pose.centers_m[head] + r * hs.support_point(r.transpose() * -DVec3::X);
        let top_z = pose.centers_m[head].z + hs.support(r.transpose() * DVec3::Z);
        Self { back, top_z, prefix: prefix.to_owned(), multi, y_m }
    }
}

/// An occupant's headrest: its face `backset` behind and `height` above the back and top of the
/// head as positioned, tilted forward by `tilt`; with several occupants only this one's segments touch it.
pub(super) fn headrest_plate(h: &crate::scene::HeadrestDesc, a: &HeadrestAnchor) -> Plate {
    let (back, top_z) = (a.back, a.top_z);
    let tilt = h.tilt_deg.to_radians();
    let face_top = top_z + h.height_mm * 1e-3;
    let zc = face_top - 0.5 * h.face_height_mm * 1e-3;
    let xc = back.x - h.backset_mm * 1e-3 + (zc - back.z) * tilt.tan();
    let only: Vec<String> =
        if a.multi { SEGMENT_NAMES.iter().map(|n| format!("{}{n}", a.prefix)).collect() } else { Vec::new() };
    let mut plate = Plate::new(
        format!("{}headrest", a.prefix),
        DVec3::new(xc, a.y_m, zc),
        DVec3::new(tilt.cos(), 0.0, -tilt.sin()),
        0.5 * h.face_height_mm * 1e-3,
        0.5 * h.width_mm * 1e-3,
        h.thickness_mm * 1e-3,
        h.law.clone(),
        h.friction.clone(),
        only,
    )
    .with_kind(PlateKind::Headrest);
    plate.on_seat = true;
    plate
}

/// Whether a box (min, max corners) and a plate's contact slab (its face rectangle and the
/// thickness behind it) are at least 1 mm apart along one of the box's or the plate's axes: then
/// nothing in the box can reach into the plate.
fn box_clear_of(plate: &Plate, lo: DVec3, hi: DVec3) -> bool {
    const MARGIN_M: f64 = 1e-3;
    if lo.cmpgt(hi).any() {
        return true; // nothing swept
    }
    let (c_box, half) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
    let th = 0.5 * plate.thickness_m;
    let c_plate = plate.center_m - plate.normal * th;
    [DVec3::X, DVec3::Y, DVec3::Z, plate.normal, plate.u, plate.w].iter().any(|&a| {
        let r_box = half.x * a.x.abs() + half.y * a.y.abs() + half.z * a.z.abs();
        let r_plate = plate.half_length_m * plate.u.dot(a).abs()
            + plate.half_width_m * plate.w.dot(a).abs()
            + th * plate.normal.dot(a).abs();
        (c_box - c_plate).dot(a).abs() > r_box + r_plate + MARGIN_M
    })
}

/// The scene's plain rigid bodies.
fn build_rigid_bodies(scene: &Scene, physics: &mut PhysicsWorld, bodies: &mut Vec<Body>) {
    for rbd in &scene.rigid_bodies {
        let shape = Superellipsoid { semi_axes_m: v3(rbd.semi_axes_mm) * 1e-3, exponent: rbd.exponent };
        let inertia = rbd.inertia_kg_m2.map_or_else(|| shape.solid_inertia_kg_m2(rbd.mass_kg), v3);
        let (rx, ry, rz) = rbd.rotation_deg;
        let rot = DQuat::from_euler(glam::EulerRot::ZYX, rz.to_radians(), ry.to_radians(), rx.to_radians());
        let pos = v3(rbd.position_mm) * 1e-3;
        let vel = v3(rbd.velocity_m_per_s);
        let rb = RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(to_f32(pos), rot.as_quat()))
            .additional_mass_properties(MassProperties::new(Vec3::ZERO, rbd.mass_kg as f32, to_f32(inertia)))
            .linvel(to_f32(vel))
            .can_sleep(false)
            .build();
        let handle = physics.bodies.insert(rb);
        bodies.push(Body {
            name: rbd.name.clone(),
            segment: rbd.name.clone(),
            handle,
            mass_kg: rbd.mass_kg,
            inertia_local: inertia,
            fixed: false,
            inverse_inertia_about_joint_local: DMat3::ZERO,
            shape,
            parent: None,
            joint_in_child_m: DVec3::ZERO,
            pos,
            rot,
            rot_m: DMat3::from_quat(rot),
            radius_m: shape.bounding_radius_m(),
            vel,
            angvel: DVec3::ZERO,
            f_ext: DVec3::ZERO,
            m_ext: DVec3::ZERO,
            f_ext_distal: DVec3::ZERO,
            acc: DVec3::ZERO,
            angacc: DVec3::ZERO,
        });
    }
}

/// Segment–segment contact between every two segments of an occupant that are not joined (less
/// [`UNCONTACTED_PAIRS`]), and between neighbours on a bench, with the force law of
/// [`segment_contact_law`]; each acts beyond the overlap the pair has in the positioned pose.
fn segment_pairs(bodies: &[Body], occupants: &[OccupantSlot]) -> Vec<PairElem> {
    let body_index = |name: &str| bodies.iter().position(|b| b.name == name);
    let excluded = |a: &str, b: &str| UNCONTACTED_PAIRS.iter().any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b));
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for o in occupants.iter().filter(|o| o.segment_contacts) {
        let n = SEGMENT_NAMES.len();
        for i in o.first..o.first + n {
            for j in i + 1..o.first + n {
                let joined = bodies[j].parent == Some(i) || bodies[i].parent == Some(j);
                if !joined && !excluded(&bodies[i].segment, &bodies[j].segment) {
                    pairs.push((i, j));
                }
            }
        }
    }
    // Between neighbours: the facing side of the occupant further left (+y) against the facing
    // side of the one to its right.
    for (i, a) in occupants.iter().enumerate() {
        for b in occupants[i + 1..].iter().filter(|b| a.segment_contacts && b.segment_contacts) {
            let (left, right) = if a.y_m >= b.y_m { (a, b) } else { (b, a) };
            for l in NEIGHBOUR_SEGMENTS.map(|s| s.replace("{side}", "R")) {
                for r in NEIGHBOUR_SEGMENTS.map(|s| s.replace("{side}", "L")) {
                    if let (Some(x), Some(y)) =
                        (body_index(&format!("{}{l}", left.prefix)), body_index(&format!("{}{r}", right.prefix)))
                    {
                        pairs.push((x, y));
                    }
                }
            }
        }
    }
    pairs
        .into_iter()
        .map(|(a, b)| {
            let (ba, bb) = (&bodies[a], &bodies[b]);
            // The head meets the chest with its chin: the rest of the head sits on the neck just
            // above the thorax ellipsoid, which the neck, not a contact, keeps apart.
            let b_part = (ba.segment == "thorax" && bb.segment == "head").then(|| chin(&bb.shape));
            let (shape_b, centre_b) = match &b_part {
                Some((s, c)) => (s, bb.pos + bb.rot_m * *c),
                None => (&bb.shape, bb.pos),
            };
            let (depth, _, _) = pair_penetration((&ba.shape, &ba.rot_m, ba.pos), (shape_b, &bb.rot_m, centre_b));
            let reach_b_m = match &b_part {
                Some((s, c)) => c.length() + s.bounding_radius_m(),
                None => bb.radius_m,
            };
            PairElem {
                a,
                b,
                allowance_m: depth.max(0.0),
                reach_m: ba.radius_m + reach_b_m,
                b_part,
                law: segment_contact_law(),
                friction: FrictionDesc { mu: 0.3, v0_m_per_s: 0.01 },
                state: ContactState::default(),
                hint: SeparatingAxisHint::default(),
                normal_n: 0.0,
                point_m: DVec3::ZERO,
                normal: DVec3::ZERO,
            }
        })
        .collect()
}

/// The chin of a head: a sphere of 0.25 × the head's half depth at the front and bottom of the
/// head, its surface inside the head's (centre 0.7 of the half depth forward, 0.55 of the half
/// height down) [A].
fn chin(head: &Superellipsoid) -> (Superellipsoid, DVec3) {
    let s = head.semi_axes_m;
    let r = 0.2 * s.x;
    (Superellipsoid { semi_axes_m: DVec3::splat(r), exponent: 2.0 }, DVec3::new(0.78 * s.x, 0.0, -0.45 * s.z))
}

/// Segment-on-segment contact: a progressive loading curve (skin and flesh on the dummy's
/// skeleton, stiffening to the rigid-plate stiffness of the head drop, 3–4.5 kN/mm, hybrid3.md
/// 4.3) with elastic unloading from the peak, so a contact returns part of its energy [A: no
/// published Hybrid III segment-on-segment curve was found]. 2 kN at 5 mm, 10 kN at 10 mm,
/// 30 kN at 15 mm, 60 kN at 20 mm: stiff enough that the torso folding onto the thighs and the
/// chin onto the chest stop within about 10 mm in a 56 km/h frontal pulse (`tests/contact_pairs.rs`).
fn segment_contact_law() -> ContactLaw {
    ContactLaw::Table {
        loading_mm_n: vec![(0.0, 0.0), (5.0, 2_000.0), (10.0, 10_000.0), (15.0, 30_000.0), (20.0, 60_000.0)],
        // The explicit step stays stable on the lightest segment (a hand, 0.59 kg): ω dt < 0.5.
        unloading_stiffness_n_per_m: 3.0e6,
        damping_n_s_per_m: 150.0,
    }
}

/// The scene's tethers (rest length: the initial distance unless given).
fn build_tethers(scene: &Scene, bodies: &[Body]) -> Vec<Tether> {
    let body_index = |name: &str| bodies.iter().position(|b| b.name == name);
    scene
        .tethers
        .iter()
        .map(|t| {
            let body = body_index(&t.body).unwrap_or(0);
            let anchor = v3(t.anchor_mm) * 1e-3;
            Tether {
                name: t.name.clone(),
                body,
                anchor_m: anchor,
                stiffness_n_per_m: t.stiffness_n_per_m,
                damping_n_s_per_m: t.damping_n_s_per_m,
                rest_length_m: t.rest_length_mm.map_or_else(|| (bodies[body].pos - anchor).length(), |l| l * 1e-3),
                tension_n: 0.0,
            }
        })
        .collect()
}

/// The seat's suspension, holding the seat plates' design centres.
fn build_suspension(scene: &Scene, plates: &[Plate]) -> Option<SeatSuspension> {
    scene.seat.as_ref().and_then(|st| st.suspension.as_ref()).map(|sp| SeatSuspension {
        axis: v3(sp.axis).normalize_or_zero(),
        mass_kg: sp.seat_mass_kg,
        stiffness_n_per_m: sp.stiffness_n_per_m,
        damping_n_s_per_m: sp.damping_n_s_per_m,
        preload_n: sp.preload_n.unwrap_or(0.0),
        auto_preload: sp.preload_n.is_none(),
        stroke_m: (sp.stroke_mm.0 * 1e-3, sp.stroke_mm.1 * 1e-3),
        stop_stiffness_n_per_m: sp.stop_stiffness_n_per_m,
        s_m: 0.0,
        v_m_per_s: 0.0,
        a_rel_m_per_s2: 0.0,
        held: sp.preload_n.is_none(),
        plate_centres: plates.iter().enumerate().filter(|(_, p)| p.on_seat).map(|(i, p)| (i, p.center_m)).collect(),
        axial_n: 0.0,
        guide_n: DVec3::ZERO,
        preload_sum: None,
    })
}

/// The seat's cushion and backrest plates (a bench is centred between its occupants).
fn seat_plates(scene: &Scene, seat: &crate::scene::SeatDesc) -> (Plate, Plate) {
    // A bench is centred between its occupants.
    let n_occ = scene.occupants.len().max(1) as f64;
    let y_m = scene.occupants.iter().map(|o| o.y_mm * 1e-3).sum::<f64>() / n_occ;
    let bight = DVec3::new(seat.bight_mm.0 * 1e-3, y_m, seat.bight_mm.1 * 1e-3);
    let (ca, ba) = (seat.cushion_angle_deg.to_radians(), seat.backrest_angle_deg.to_radians());
    let corner = 0.03;
    // A seat plate from the bight along `u` for `length_m`, facing `normal`.
    let plate = |name: &str, kind: PlateKind, u: DVec3, normal: DVec3, length_m: f64, law: &ContactLaw| {
        Plate::new(
            name.into(),
            bight + u * (0.5 * length_m - corner),
            normal,
            0.5 * length_m + corner,
            0.5 * seat.width_mm * 1e-3,
            seat.foam_thickness_mm * 1e-3,
            law.clone(),
            seat.friction.clone(),
            Vec::new(),
        )
        .with_kind(kind)
    };
    let cushion = plate(
        "cushion",
        PlateKind::Cushion,
        DVec3::new(ca.cos(), 0.0, ca.sin()),
        DVec3::new(-ca.sin(), 0.0, ca.cos()),
        seat.cushion_length_mm * 1e-3,
        &seat.cushion_law,
    );
    let backrest = plate(
        "backrest",
        PlateKind::Backrest,
        DVec3::new(-ba.sin(), 0.0, ba.cos()),
        DVec3::new(ba.cos(), 0.0, ba.sin()),
        seat.backrest_height_mm * 1e-3,
        &seat.backrest_law,
    );
    (cushion, backrest)
}
