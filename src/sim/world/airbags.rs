//! Airbags in the world: built with their body lists, stepped (trigger, contacts, gas) in the crash phase, their channels; the steering wheel's hub and rim faces.

use super::sensors::Sink;
use super::*;
use crate::channels::{AirbagQuantity as AirbagQ, Axis, Channel, prefixed};
use crate::sim::airbag::{Airbag, BagContact, BodyPose};

/// What the world keeps of its airbags: the bags, the bodies each contacts, and each one's
/// latest contacts (one entry per listed body).
pub(super) struct AirbagSetup {
    pub(super) airbags: Vec<Airbag>,
    pub(super) bodies: Vec<Vec<usize>>,
    pub(super) contacts: Vec<Vec<Option<BagContact>>>,
}

/// The scene's airbags on the world's bodies.
pub(super) fn build_airbags(scene: &Scene, bodies: &[Body]) -> AirbagSetup {
    let airbags: Vec<Airbag> = scene.airbags.iter().map(Airbag::from_desc).collect();
    let lists: Vec<Vec<usize>> = airbags
        .iter()
        .map(|a| {
            (0..bodies.len())
                .filter(|&i| {
                    a.bodies.is_empty() || a.bodies.iter().any(|n| *n == bodies[i].name || *n == bodies[i].segment)
                })
                .collect()
        })
        .collect();
    let contacts = lists.iter().map(|l| vec![None; l.len()]).collect();
    AirbagSetup { airbags, bodies: lists, contacts }
}

/// The steering wheel's faces towards the driver: the hub (a disc) and the rim (a ring), in
/// the wheel plane.
pub(super) fn steering_wheel_plates(scene: &Scene) -> Vec<Plate> {
    let Some(w) = &scene.steering_wheel else { return Vec::new() };
    let centre = v3(w.center_mm) * 1e-3;
    let normal = v3(w.axis).normalize_or(DVec3::NEG_X);
    let (rim, section, hub) = (w.rim_radius_mm * 1e-3, w.rim_section_mm * 1e-3, w.hub_radius_mm * 1e-3);
    let plate = |name: &str, inner: f64, outer: f64, thickness: f64| {
        let mut p = Plate::new(
            name.to_owned(),
            centre,
            normal,
            outer,
            outer,
            thickness,
            w.law.clone(),
            w.friction.clone(),
            Vec::new(),
        )
        .with_kind(PlateKind::SteeringWheel);
        p.ring_m = Some((inner, outer));
        p
    };
    vec![plate("steering_hub", 0.0, hub, 0.06), plate("steering_rim", rim - section, rim + section, 2.0 * section)]
}

impl World {
    /// Each airbag's contacts: fire on its trigger, the gas at the new volume, the forces on
    /// the bodies pressed into it; a pressure on the front of a chest is held back for the
    /// sternum's solve (its bottoming acts at once).
    pub(super) fn airbag_contacts(&mut self, crash: bool) {
        if !crash {
            return;
        }
        let t = self.time_s;
        let decel_g = self.pulse.decel_g(t);
        for k in 0..self.airbags.len() {
            let bag = &mut self.airbags[k];
            bag.update_trigger(t, decel_g);
            let poses: Vec<Option<BodyPose<'_>>> = self.airbag_bodies[k]
                .iter()
                .map(|&i| {
                    let b = &self.bodies[i];
                    Some(BodyPose { shape: &b.shape, rot: &b.rot_m, pos: b.pos })
                })
                .collect();
            let contacts = &mut self.airbag_contacts[k];
            bag.contacts(&poses, contacts);
            let gauge = bag.gauge_pa().max(0.0);
            for (j, (&i, c)) in self.airbag_bodies[k].iter().zip(contacts.iter()).enumerate() {
                let Some(c) = c else { continue };
                let b = &self.bodies[i];
                let chest = self.occupants.iter().position(|o| o.thorax() == i).and_then(|oi| {
                    let front = b.rot_m * DVec3::X;
                    let local = b.rot_m.transpose() * (c.point_m - b.pos);
                    let cos = (-c.normal.dot(front)).max(0.0) * self.occupants[oi].chest.share(local);
                    (cos > 0.0).then_some((oi, cos))
                });
                if let Some((oi, cos)) = chest {
                    self.chest_contacts.push(ChestContact {
                        pair: None,
                        bag: Some((k, j, gauge)),
                        plate: 0,
                        body: i,
                        occupant: oi,
                        depth_m: c.depth_m,
                        rate_m_per_s: 0.0,
                        cos,
                        at: c.point_m,
                        surface_m: DVec3::ZERO,
                        normal: c.normal,
                        v_m_per_s: DVec3::ZERO,
                        geom: c.cap,
                    });
                    self.bodies[i].apply(c.bottoming_n, c.point_m);
                } else {
                    self.bodies[i].apply(c.force_n, c.point_m);
                }
            }
        }
    }

    /// Each airbag's gas flows over the step (inflator, vents, fabric).
    pub(super) fn airbag_flow(&mut self, crash: bool, dt: f64) {
        if crash {
            let t = self.time_s;
            for bag in &mut self.airbags {
                bag.flow(t, dt);
            }
        }
    }

    /// Each airbag's gas state, flows, state codes, mount reaction and force on each body.
    pub(super) fn airbag_sensors(&self, s: &mut Sink) {
        for (k, bag) in self.airbags.iter().enumerate() {
            let name = bag.name.as_str();
            let q = |quantity| Channel::Airbag { name, quantity }.to_string();
            for (quantity, v) in [
                (AirbagQ::Pressure, bag.gauge_pa()),
                (AirbagQ::Temperature, bag.temperature_k),
                (AirbagQ::Volume, bag.volume_m3),
                (AirbagQ::Mass, bag.mass_kg),
                (AirbagQ::Inflow, bag.inflow_kg_per_s),
                (AirbagQ::VentFlow, bag.vent_kg_per_s),
                (AirbagQ::LeakFlow, bag.leak_kg_per_s),
                (AirbagQ::State, bag.state.code()),
                (AirbagQ::VentOpen, f64::from(u8::from(bag.vents_open()))),
            ] {
                s.push(|| q(quantity), quantity.unit(), v);
            }
            for (axis, v) in Axis::ALL.into_iter().zip(bag.mount_force_n.to_array()) {
                s.push(|| Channel::AirbagMountForce { name, axis }.to_string(), "N", v);
            }
            for (&i, c) in self.airbag_bodies[k].iter().zip(&self.airbag_contacts[k]) {
                let b = &self.bodies[i];
                // An occupant's segments carry its prefix in front, as its contacts do.
                let p = b.name.strip_suffix(b.segment.as_str()).unwrap_or("");
                let f = c.map_or(0.0, |c| c.force_n.length());
                s.push(|| prefixed(p, Channel::AirbagForce { name, body: &b.segment }), "N", f);
            }
        }
    }
}
