//! The interior's plates as a kind (`InteriorPlate`) and the one list of them every consumer iterates (`InteriorDesc::plates`).

use super::{InteriorDesc, PlateDesc};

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
