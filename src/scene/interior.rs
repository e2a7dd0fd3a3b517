//! The interior's plates as a kind (`InteriorPlate`) and the one list of them every consumer iterates (`InteriorDesc::plates`).

use super::{ContactLaw, FrictionDesc, InteriorDesc, PlateDesc, Scene};

/// One of the interior's plates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InteriorPlate {
    /// Floor / toe pan.
    Floor,
    /// Foot stop.
    FootStop,
    /// Knee bolster.
    KneeBolster,
    /// Dashboard / instrument panel.
    Dashboard,
    /// Seatback of the seat in front.
    FrontSeatback,
}

impl InteriorPlate {
    /// Every interior plate, in the order plates are built and listed.
    pub const ALL: [Self; 5] = [Self::Floor, Self::FootStop, Self::KneeBolster, Self::Dashboard, Self::FrontSeatback];

    /// The field name in `interior` (and the plate's name in channels).
    pub fn field(self) -> &'static str {
        match self {
            Self::Floor => "floor",
            Self::FootStop => "foot_stop",
            Self::KneeBolster => "knee_bolster",
            Self::Dashboard => "dashboard",
            Self::FrontSeatback => "front_seatback",
        }
    }

    /// A label for people ("knee bolster").
    pub fn label(self) -> &'static str {
        match self {
            Self::Floor => "floor",
            Self::FootStop => "foot stop",
            Self::KneeBolster => "knee bolster",
            Self::Dashboard => "dashboard",
            Self::FrontSeatback => "front seatback",
        }
    }
}

impl InteriorPlate {
    /// The segments a plate of this kind is placed in front of (see [`Self::default_plate`]).
    pub fn faces_segments(self) -> &'static [&'static str] {
        match self {
            Self::Floor => &[],
            Self::FootStop => &["L_foot", "R_foot"],
            Self::KneeBolster => &["L_thigh", "R_thigh"],
            Self::Dashboard | Self::FrontSeatback => &["head"],
        }
    }

    /// A plate of this kind for a scene that has none (the app's "add"). `front_m`: the most
    /// forward point of [`Self::faces_segments`] in the seated posture, vehicle frame; the plate's
    /// face is put a gap ahead of it, centred on it: knee bolster 30 mm, foot stop 40 mm,
    /// dashboard and front seatback 350 mm [A]. Without it, a place ahead of the seat's bight.
    /// Stiffnesses: floor and foot stop as the shipped floor; knee bolster 200 kN/m and
    /// dashboard 100 kN/m, the middle of hybrid3.md's ranges [GK]; front seatback 60 kN/m as
    /// seed 003 [A].
    pub fn default_plate(self, scene: &Scene, front_m: Option<[f64; 3]>) -> PlateDesc {
        let (bx, bz) = scene.seat.as_ref().map_or((0.0, 250.0), |s| s.bight_mm);
        // (normal, gap mm, fallback point mm, half length, half width, thickness, k, c, mu)
        let (normal, gap, fallback, half_length_mm, half_width_mm, thickness_mm, k, c, mu) = match self {
            Self::Floor => ((0.0, 0.0, 1.0), 0.0, (bx + 500.0, 0.0, 0.0), 600.0, 500.0, 100.0, 200e3, 400.0, 0.2),
            // An inclined toe pan ahead of the feet.
            Self::FootStop => ((-0.7, 0.0, 0.7), 40.0, (bx + 900.0, 0.0, 120.0), 150.0, 400.0, 80.0, 200e3, 400.0, 0.3),
            Self::KneeBolster => {
                ((-1.0, 0.0, 0.0), 30.0, (bx + 590.0, 0.0, bz + 170.0), 150.0, 300.0, 80.0, 200e3, 400.0, 0.3)
            }
            Self::Dashboard => {
                ((-0.9, 0.0, -0.44), 350.0, (bx + 800.0, 0.0, bz + 600.0), 150.0, 450.0, 120.0, 100e3, 300.0, 0.3)
            }
            Self::FrontSeatback => {
                ((-0.97, 0.0, -0.26), 350.0, (bx + 750.0, 0.0, bz + 600.0), 300.0, 450.0, 150.0, 60e3, 300.0, 0.3)
            }
        };
        let center_mm = match front_m.filter(|_| self != Self::Floor) {
            Some([x, y, z]) => {
                let len = f64::hypot(normal.0, normal.2);
                let (nx, nz) = (normal.0 / len, normal.2 / len);
                // The face `gap` beyond the point, against its normal.
                ((x * 1e3 - nx * gap).round(), (y * 1e3).round(), (z * 1e3 - nz * gap).round())
            }
            None => fallback,
        };
        PlateDesc {
            name: None,
            center_mm,
            normal,
            half_length_mm,
            half_width_mm,
            thickness_mm,
            law: ContactLaw::Linear { stiffness_n_per_m: k, damping_n_s_per_m: c },
            friction: FrictionDesc { mu, v0_m_per_s: 0.01 },
            bodies: Vec::new(),
        }
    }
}

impl InteriorDesc {
    /// Every interior plate with its description (None where the scene has none), in
    /// [`InteriorPlate::ALL`] order: the one list every consumer iterates.
    pub fn plates(&self) -> [(InteriorPlate, Option<&PlateDesc>); 5] {
        InteriorPlate::ALL.map(|k| (k, self.plate(k).as_ref()))
    }

    /// One interior plate's slot.
    pub fn plate(&self, kind: InteriorPlate) -> &Option<PlateDesc> {
        match kind {
            InteriorPlate::Floor => &self.floor,
            InteriorPlate::FootStop => &self.foot_stop,
            InteriorPlate::KneeBolster => &self.knee_bolster,
            InteriorPlate::Dashboard => &self.dashboard,
            InteriorPlate::FrontSeatback => &self.front_seatback,
        }
    }

    /// One interior plate's slot, to edit.
    pub fn plate_mut(&mut self, kind: InteriorPlate) -> &mut Option<PlateDesc> {
        match kind {
            InteriorPlate::Floor => &mut self.floor,
            InteriorPlate::FootStop => &mut self.foot_stop,
            InteriorPlate::KneeBolster => &mut self.knee_bolster,
            InteriorPlate::Dashboard => &mut self.dashboard,
            InteriorPlate::FrontSeatback => &mut self.front_seatback,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_plate_is_valid_and_faces_the_point_it_is_given() {
        let (base, path) = super::super::default_scene_for_tests();
        for kind in InteriorPlate::ALL {
            for front in [None, Some([0.5, 0.0, 0.42])] {
                let mut s = base.clone();
                let plate = kind.default_plate(&s, front);
                *s.interior.plate_mut(kind) = Some(plate.clone());
                super::super::validate(&s, &path).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
                if let (Some([x, _, z]), false) = (front, kind == InteriorPlate::Floor) {
                    // The face lies ahead of the point, the point on its inner side.
                    let (c, n) = (plate.center_mm, plate.normal);
                    let height = n.0 * (x * 1e3 - c.0) + n.2 * (z * 1e3 - c.2);
                    assert!(height > 20.0 && height < 400.0, "{kind:?}: {height} mm");
                }
            }
        }
    }
}
