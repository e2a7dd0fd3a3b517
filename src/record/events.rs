//! Events found in the channel stream: retractor state changes, pretensioner fired, contact
//! start and end — the same list for a live run and a recording.

use serde::Serialize;

use crate::channels::{AirbagQuantity, Channel, ContactForce};

/// One event.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Event {
    /// Crash time, s.
    pub time_s: f64,
    /// Kind: `settled`, `retractor`, `pretensioner_fired`, `contact_start`, `contact_end`,
    /// `airbag_fired`, `airbag_deployed`, `airbag_vent_open`.
    pub kind: String,
    /// What it is about (belt, or `plate/body`).
    pub subject: String,
    /// Human-readable text.
    pub text: String,
}

enum Watch {
    Retractor {
        belt: String,
    },
    /// A body against a plate or an airbag: the event's subject, the body, what it touches.
    Contact {
        subject: String,
        body: String,
        against: String,
    },
    AirbagState {
        bag: String,
    },
    AirbagVent {
        bag: String,
    },
}

/// Turns samples into events by watching state codes and contact forces.
pub struct EventDetector {
    watches: Vec<(usize, Watch)>,
    previous: Vec<f64>,
    pretensioner_fired: Vec<bool>,
    first: bool,
}

fn retractor_state_name(code: f64) -> &'static str {
    match code.round() as i64 {
        0 => "unlocked",
        1 => "locked",
        2 => "load limiter paying out",
        3 => "pretensioner pulling in",
        4 => "constant-force actuator",
        _ => "unknown state",
    }
}

/// `contact.PLATE.BODY.normal`, or `OCCUPANT.contact.PLATE.SEGMENT.normal` with several
/// occupants: (the `OCCUPANT.` prefix or "", plate, body).
fn contact_channel(name: &str) -> Option<(&str, &str, &str)> {
    let i = name.find("contact.")?;
    let (who, rest) = name.split_at(i);
    if !(who.is_empty() || (who.ends_with('.') && !who[..who.len() - 1].contains('.'))) {
        return None;
    }
    match Channel::parse(rest)? {
        Channel::Contact { plate, segment, force: ContactForce::Normal } => Some((who, plate, segment)),
        _ => None,
    }
}

/// `airbag.BAG.force.BODY`, or `OCCUPANT.airbag.BAG.force.SEGMENT`: (prefix or "", bag, body).
fn airbag_force_channel(name: &str) -> Option<(&str, &str, &str)> {
    let i = name.find("airbag.")?;
    let (who, rest) = name.split_at(i);
    if !(who.is_empty() || (who.ends_with('.') && !who[..who.len() - 1].contains('.'))) {
        return None;
    }
    match Channel::parse(rest)? {
        Channel::AirbagForce { name, body } => Some((who, name, body)),
        _ => None,
    }
}

impl EventDetector {
    /// A detector for a run with these channel names.
    pub fn new(channels: &[&str]) -> Self {
        let mut watches = Vec::new();
        for (i, name) in channels.iter().enumerate() {
            if let Some(Channel::BeltRetractorState(belt)) = Channel::parse(name) {
                watches.push((i, Watch::Retractor { belt: belt.to_owned() }));
            } else if let Some(Channel::Airbag { name: bag, quantity }) = Channel::parse(name) {
                let bag = bag.to_owned();
                match quantity {
                    AirbagQuantity::State => watches.push((i, Watch::AirbagState { bag })),
                    AirbagQuantity::VentOpen => watches.push((i, Watch::AirbagVent { bag })),
                    _ => {}
                }
            } else if let Some((who, bag, body)) = airbag_force_channel(name) {
                let body = format!("{who}{body}");
                let (subject, against) = (format!("airbag.{bag}/{body}"), format!("airbag {bag}"));
                watches.push((i, Watch::Contact { subject, body, against }));
            } else if let Some((who, plate, body)) = contact_channel(name) {
                // With several occupants the body is named `occupant.segment`.
                let body = format!("{who}{body}");
                watches
                    .push((i, Watch::Contact { subject: format!("{plate}/{body}"), body, against: plate.to_owned() }));
            }
        }
        let n = watches.len();
        Self { watches, previous: vec![0.0; n], pretensioner_fired: vec![false; n], first: true }
    }

    /// Events at the sample stamped `time_s`.
    pub fn push(&mut self, time_s: f64, sample: &[f64], out: &mut Vec<Event>) {
        for (w, (idx, watch)) in self.watches.iter().enumerate() {
            let Some(&v) = sample.get(*idx) else { continue };
            let before = self.previous[w];
            match watch {
                Watch::Retractor { belt } => {
                    if (self.first && v != 0.0) || (!self.first && v != before) {
                        out.push(Event {
                            time_s,
                            kind: "retractor".to_owned(),
                            subject: belt.clone(),
                            text: format!("belt {belt}: retractor {}", retractor_state_name(v)),
                        });
                    }
                    if v.round() == 3.0 && !self.pretensioner_fired[w] {
                        self.pretensioner_fired[w] = true;
                        out.push(Event {
                            time_s,
                            kind: "pretensioner_fired".to_owned(),
                            subject: belt.clone(),
                            text: format!("belt {belt}: pretensioner fired"),
                        });
                    }
                }
                Watch::AirbagState { bag } => {
                    let text = match (before.round() as i64, v.round() as i64) {
                        (0, 1 | 2) => Some(("airbag_fired", format!("airbag {bag} fired"))),
                        (1, 2) => Some(("airbag_deployed", format!("airbag {bag} fully deployed"))),
                        _ => None,
                    };
                    if let Some((kind, text)) = text {
                        out.push(Event { time_s, kind: kind.to_owned(), subject: bag.clone(), text });
                    }
                    if before.round() == 0.0 && v.round() == 2.0 {
                        out.push(Event {
                            time_s,
                            kind: "airbag_deployed".to_owned(),
                            subject: bag.clone(),
                            text: format!("airbag {bag} fully deployed"),
                        });
                    }
                }
                Watch::AirbagVent { bag } => {
                    if before == 0.0 && v != 0.0 {
                        out.push(Event {
                            time_s,
                            kind: "airbag_vent_open".to_owned(),
                            subject: bag.clone(),
                            text: format!("airbag {bag}: vents open"),
                        });
                    }
                }
                Watch::Contact { subject, body, against } => {
                    let (was, is) = (before > 0.0, v > 0.0);
                    if was != is {
                        out.push(Event {
                            time_s,
                            kind: if is { "contact_start" } else { "contact_end" }.to_owned(),
                            subject: subject.clone(),
                            text: format!("{body} {} {against}", if is { "touches" } else { "leaves" }),
                        });
                    }
                }
            }
            self.previous[w] = v;
        }
        self.first = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_and_contacts() {
        let mut d = EventDetector::new(&["belt.b.retractor_state", "contact.headrest.head.normal", "x"]);
        let mut ev = Vec::new();
        d.push(0.0, &[0.0, 0.0, 1.0], &mut ev);
        assert!(ev.is_empty());
        d.push(0.001, &[3.0, 0.0, 1.0], &mut ev);
        d.push(0.002, &[1.0, 5.0, 1.0], &mut ev);
        d.push(0.003, &[1.0, 0.0, 1.0], &mut ev);
        let kinds: Vec<&str> = ev.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(kinds, ["retractor", "pretensioner_fired", "retractor", "contact_start", "contact_end"]);
        assert_eq!(ev[3].subject, "headrest/head");
        assert_eq!(ev[4].time_s, 0.003);
    }

    #[test]
    fn airbag_fires_deploys_vents_and_meets_the_head() {
        let mut d = EventDetector::new(&["airbag.driver.state", "airbag.driver.vent_open", "airbag.driver.force.head"]);
        let mut ev = Vec::new();
        for (k, s) in
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [2.0, 1.0, 300.0], [2.0, 1.0, 0.0]]
                .iter()
                .enumerate()
        {
            d.push(k as f64 * 1e-3, s, &mut ev);
        }
        let kinds: Vec<&str> = ev.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(kinds, ["airbag_fired", "airbag_vent_open", "airbag_deployed", "contact_start", "contact_end"]);
        assert_eq!(ev[0].time_s, 0.001);
        assert_eq!(ev[3].subject, "airbag.driver/head");
    }

    #[test]
    fn contact_channels_of_one_or_several_occupants() {
        assert_eq!(contact_channel("contact.headrest.head.normal"), Some(("", "headrest", "head")));
        assert_eq!(
            contact_channel("rear_left.contact.cushion.pelvis.normal"),
            Some(("rear_left.", "cushion", "pelvis"))
        );
        assert_eq!(contact_channel("contact.cushion.pelvis.friction"), None);
        assert_eq!(contact_channel("a.b.contact.cushion.pelvis.normal"), None);
        let mut d = EventDetector::new(&["rear_left.contact.headrest.head.normal"]);
        let mut ev = Vec::new();
        d.push(0.0, &[0.0], &mut ev);
        d.push(0.001, &[5.0], &mut ev);
        assert_eq!(ev.len(), 1);
        assert_eq!(ev[0].subject, "headrest/rear_left.head");
    }
}
