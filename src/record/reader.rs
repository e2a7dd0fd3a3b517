//! `Recording`: opens an MCAP run (recovering a truncated one), lists its topics, seeks to any
//! time and rebuilds the renderer's `Frame` and the channel values there.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use foxglove::Decode;
use foxglove::messages::{FrameTransform, FrameTransforms, Log, SceneUpdate};

use super::proto::ChannelSchema;
use super::recover::Recovery;
use super::scan::{self, Scan};
use super::{RecordError, TOPIC_CHANNELS, TOPIC_DYNAMIC, TOPIC_EVENTS, TOPIC_GEOMETRY, TOPIC_TF, events::Event};
use crate::criteria::ChannelTable;
use crate::frame::{Frame, FrameStatics, History, Snapshot};

/// One topic of a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    /// Topic name.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Message encoding.
    pub encoding: String,
    /// Messages on it.
    pub messages: u64,
}

/// An opened recording (held in memory).
pub struct Recording {
    path: PathBuf,
    bytes: Vec<u8>,
    scan: Scan,
    metadata: BTreeMap<String, String>,
    statics: FrameStatics,
    channel_names: Vec<String>,
    channel_units: Vec<String>,
    schema: ChannelSchema,
    tf: Option<u16>,
    dynamic: Option<u16>,
    channels: Option<u16>,
    dt_ns: u64,
    last_step: u64,
    last_sample_step: Option<u64>,
    recovery: Option<Recovery>,
}

fn chan_id(scan: &Scan, topic: &str) -> Option<u16> {
    scan.channels.values().filter(|c| c.topic == topic).map(|c| c.id).min()
}

impl Recording {
    /// Opens a recording file.
    pub fn open(path: &Path) -> Result<Self, RecordError> {
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io { path: path.to_owned(), source })?;
        Self::from_bytes(path, bytes)
    }

    /// Opens a recording from its bytes (`path` names it in errors). The file is read in one
    /// bounded pass ([`scan`]); a damaged or cut file (a run killed mid-recording) is read from its
    /// intact chunks, and `recovery` says what was kept and lost.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Self, RecordError> {
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(RecordError::invalid(path, "not an MCAP file (no MCAP magic at the start)"));
        }
        let scan = scan::scan(&bytes);
        let recovery = (!scan.is_complete()).then(|| super::recover::Recovery::of_scan(&scan, bytes.len()));
        let mut metadata = BTreeMap::new();
        for m in scan.metadata.iter().filter(|m| m.name == "seatlab") {
            metadata.extend(m.metadata.clone());
        }
        let note = recovery.as_ref().map(ToString::to_string);
        let damaged = |what: &str| match &note {
            Some(r) => RecordError::invalid(path, format!("damaged recording: {r}; {what}")),
            None => RecordError::invalid(path, what.to_owned()),
        };
        let dt_s: f64 = metadata
            .get("dt_s")
            .and_then(|v| v.parse().ok())
            .filter(|v: &f64| v.is_finite() && *v > 0.0 && *v < 1.0)
            .ok_or_else(|| damaged("not a SeatLab recording (no `seatlab` metadata with dt_s)"))?;
        let channels = chan_id(&scan, TOPIC_CHANNELS);
        let (mut channel_names, mut channel_units) = (Vec::new(), Vec::new());
        if let Some(index) =
            channels.and_then(|id| scan.channels.get(&id)).and_then(|c| c.metadata.get("channels").cloned())
        {
            let list: Vec<serde_json::Value> =
                serde_json::from_str(&index).map_err(|e| RecordError::invalid(path, format!("channel index: {e}")))?;
            for v in list {
                channel_names.push(v["name"].as_str().unwrap_or_default().to_owned());
                channel_units.push(v["unit"].as_str().unwrap_or_default().to_owned());
            }
        }
        let schema = ChannelSchema::new(channel_names.iter().map(String::as_str));
        let mut rec = Self {
            path: path.to_owned(),
            bytes,
            tf: chan_id(&scan, TOPIC_TF),
            dynamic: chan_id(&scan, TOPIC_DYNAMIC),
            channels,
            scan,
            metadata,
            statics: FrameStatics::default(),
            channel_names,
            channel_units,
            schema,
            dt_ns: (dt_s * 1e9).round().max(1.0) as u64,
            last_step: 0,
            last_sample_step: None,
            recovery,
        };
        let mut geometry = None;
        rec.for_each(&[TOPIC_GEOMETRY], 0, u64::MAX, |_, _, data| {
            geometry = Some(data.to_vec());
            Ok(false)
        })?;
        let geometry = geometry.ok_or_else(|| damaged("no /seatlab/geometry message"))?;
        rec.statics = serde_json::from_slice(&geometry)
            .map_err(|e| RecordError::invalid(path, format!("/seatlab/geometry: {e}")))?;
        let end_of = |id: Option<u16>| {
            id.and_then(|id| rec.scan.units.iter().filter(|u| u.counts.contains_key(&id)).map(|u| u.end_time).max())
        };
        rec.last_step =
            end_of(rec.tf).map(|t| t / rec.dt_ns).ok_or_else(|| damaged("no /tf messages (no poses recorded)"))?;
        rec.last_sample_step = end_of(rec.channels).map(|t| t / rec.dt_ns);
        Ok(rec)
    }

    /// Calls `f(channel id, log time, data)` for the messages on `topics` in [start, end] ns, in
    /// log-time order (file order among equal times), until it returns false.
    fn for_each(
        &self,
        topics: &[&str],
        start_ns: u64,
        end_ns: u64,
        mut f: impl FnMut(u16, u64, &[u8]) -> Result<bool, RecordError>,
    ) -> Result<(), RecordError> {
        let ids: Vec<u16> =
            self.scan.channels.values().filter(|c| topics.contains(&c.topic.as_str())).map(|c| c.id).collect();
        let mut units: Vec<&scan::UnitInfo> = self
            .scan
            .units
            .iter()
            .filter(|u| {
                u.start_time <= end_ns && u.end_time >= start_ns && ids.iter().any(|id| u.counts.contains_key(id))
            })
            .collect();
        units.sort_by_key(|u| u.start_time);
        // Units whose time ranges overlap are merged before sorting by log time.
        let mut k = 0;
        while k < units.len() {
            let mut last = k + 1;
            let mut end = units[k].end_time;
            while last < units.len() && units[last].start_time < end {
                end = end.max(units[last].end_time);
                last += 1;
            }
            let mut buffers: Vec<Vec<u8>> = vec![Vec::new(); last - k];
            let mut msgs = Vec::new();
            for (u, buf) in units[k..last].iter().zip(buffers.iter_mut()) {
                let m = scan::unit_messages(&self.bytes, &u.unit, buf)
                    .map_err(|e| RecordError::invalid(&self.path, format!("chunk read again: {e}")))?;
                msgs.extend(
                    m.into_iter()
                        .filter(|(h, _)| ids.contains(&h.channel_id) && h.log_time >= start_ns && h.log_time <= end_ns),
                );
            }
            msgs.sort_by_key(|(h, _)| h.log_time);
            for (h, data) in msgs {
                if !f(h.channel_id, h.log_time, data)? {
                    return Ok(());
                }
            }
            k = last;
        }
        Ok(())
    }

    /// The file this was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// How the file was recovered, if it was truncated.
    pub fn recovery(&self) -> Option<&Recovery> {
        self.recovery.as_ref()
    }

    /// The `seatlab` metadata.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// Shapes and plates.
    pub fn statics(&self) -> &FrameStatics {
        &self.statics
    }

    /// Channel names and units, in sample order.
    pub fn channels(&self) -> impl Iterator<Item = (&str, &str)> {
        self.channel_names.iter().map(String::as_str).zip(self.channel_units.iter().map(String::as_str))
    }

    /// Crash-phase step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_ns as f64 * 1e-9
    }

    /// Time of the last recorded pose, s.
    pub fn duration_s(&self) -> f64 {
        (self.last_step * self.dt_ns) as f64 * 1e-9
    }

    /// Steps with a pose (k = 0..=last).
    pub fn last_step(&self) -> u64 {
        self.last_step
    }

    /// Topics with schema, encoding and message count (in the intact part of the file).
    pub fn topics(&self) -> Vec<TopicInfo> {
        let mut out: Vec<TopicInfo> = self
            .scan
            .channels
            .values()
            .map(|c| TopicInfo {
                topic: c.topic.clone(),
                schema: self.scan.schemas.get(&c.schema_id).map(|s| s.name.clone()).unwrap_or_default(),
                encoding: c.encoding.clone(),
                messages: self.scan.units.iter().filter_map(|u| u.counts.get(&c.id)).sum(),
            })
            .collect();
        out.sort_by(|a, b| a.topic.cmp(&b.topic));
        out
    }

    /// An attachment's bytes by name (the last of that name).
    pub fn attachment(&self, name: &str) -> Option<Vec<u8>> {
        let a = self.scan.attachments.iter().rfind(|a| a.name == name)?;
        self.bytes.get(a.data.clone()).map(<[u8]>::to_vec)
    }

    /// Names of all attachments.
    pub fn attachment_names(&self) -> Vec<String> {
        self.scan.attachments.iter().map(|a| a.name.clone()).collect()
    }

    /// The embedded scene (RON text).
    pub fn scene_ron(&self) -> Option<String> {
        self.attachment(super::SCENE_ATTACHMENT).and_then(|b| String::from_utf8(b).ok())
    }

    /// The report written at the end of the run (JSON), if the run finished.
    pub fn report_json(&self) -> Option<String> {
        self.attachment(super::REPORT_ATTACHMENT).and_then(|b| String::from_utf8(b).ok())
    }

    /// Writes the embedded scene and the files it names into `dir`; returns the scene's path.
    pub fn extract_scene(&self, dir: &Path) -> Result<PathBuf, RecordError> {
        let io = |p: &Path| {
            let p = p.to_owned();
            move |source| RecordError::Io { path: p.clone(), source }
        };
        let text = self.scene_ron().ok_or_else(|| RecordError::invalid(&self.path, "no scene.ron attachment"))?;
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        for name in self.attachment_names() {
            if let Some(file) = name.strip_prefix(super::FILE_ATTACHMENT_PREFIX) {
                let safe = Path::new(file).file_name().map(PathBuf::from).unwrap_or_else(|| PathBuf::from("file"));
                let p = dir.join(safe);
                std::fs::write(&p, self.attachment(&name).unwrap_or_default()).map_err(io(&p))?;
            }
        }
        let p = dir.join("scene.ron");
        std::fs::write(&p, text).map_err(io(&p))?;
        Ok(p)
    }

    /// The step nearest to `t_s`, clamped to the recording.
    pub fn step_at(&self, t_s: f64) -> u64 {
        let k = (t_s.max(0.0) / self.dt_s()).round();
        (k as u64).min(self.last_step)
    }

    /// The full-precision state at the step nearest to `t_s`.
    pub fn snapshot_at(&self, t_s: f64) -> Result<Snapshot, RecordError> {
        let t_ns = self.step_at(t_s) * self.dt_ns;
        let mut snap = Snapshot::default();
        let (mut got_tf, mut got_dyn) = (false, false);
        self.for_each(&[TOPIC_TF, TOPIC_DYNAMIC], t_ns, t_ns, |id, _, data| {
            if Some(id) == self.tf {
                self.decode_tf(data, &mut snap)?;
                got_tf = true;
            } else if Some(id) == self.dynamic {
                self.decode_dynamic(data, &mut snap)?;
                got_dyn = true;
            }
            Ok(!(got_tf && got_dyn))
        })?;
        if !got_tf {
            return Err(RecordError::invalid(&self.path, format!("no pose at t = {} s", t_ns as f64 * 1e-9)));
        }
        Ok(snap)
    }

    /// The renderer's frame at the step nearest to `t_s` (no trail or caption).
    pub fn frame_at(&self, t_s: f64) -> Result<Frame, RecordError> {
        Ok(self.statics.frame(&self.snapshot_at(t_s)?))
    }

    /// The channel sample stamped at the step nearest to `t_s` (None after the last sample).
    pub fn sample_at(&self, t_s: f64) -> Result<Option<(f64, Vec<f64>)>, RecordError> {
        let t_ns = self.step_at(t_s) * self.dt_ns;
        let mut out = None;
        self.for_each(&[TOPIC_CHANNELS], t_ns, t_ns, |_, _, data| {
            out = Some(self.decode_sample(data)?);
            Ok(false)
        })?;
        Ok(out)
    }

    /// Every channel sample as a table (t0 = 0).
    pub fn channel_table(&self) -> Result<ChannelTable, RecordError> {
        let mut columns = vec![Vec::new(); self.channel_names.len()];
        self.for_each(&[TOPIC_CHANNELS], 0, u64::MAX, |_, _, data| {
            let (_, values) = self.decode_sample(data)?;
            for (c, v) in columns.iter_mut().zip(values) {
                c.push(v);
            }
            Ok(true)
        })?;
        Ok(ChannelTable { dt_s: self.dt_s(), t0_s: 0.0, names: self.channel_names.clone(), columns })
    }

    /// The events, in time order.
    pub fn events(&self) -> Result<Vec<Event>, RecordError> {
        let mut out = Vec::new();
        self.for_each(&[TOPIC_EVENTS], 0, u64::MAX, |_, t_ns, data| {
            let log = Log::decode(data).map_err(|e| RecordError::invalid(&self.path, format!("/events: {e}")))?;
            let (kind, subject) = log.name.strip_prefix("seatlab.").and_then(|n| n.split_once(':')).unwrap_or(("", ""));
            out.push(Event {
                time_s: t_ns as f64 * 1e-9,
                kind: kind.to_owned(),
                subject: subject.to_owned(),
                text: log.message,
            });
            Ok(true)
        })?;
        Ok(out)
    }

    /// Frames at `times_s` (nearest steps) with the head trail and running peaks, as a live
    /// player draws them; one pass over the recording up to the latest time.
    pub fn frames_with_history(&self, times_s: &[f64]) -> Result<Vec<Frame>, RecordError> {
        let wanted: Vec<u64> = times_s.iter().map(|t| self.step_at(*t)).collect();
        let last = wanted.iter().copied().max().unwrap_or(0);
        let names: Vec<&str> = self.channel_names.iter().map(String::as_str).collect();
        let mut history = History::new(self.statics.bodies.iter().map(|b| b.name.as_str()), &names);
        let mut out: Vec<Option<Frame>> = vec![None; wanted.len()];
        let mut snap = Snapshot::default();
        let mut pending: Option<(u64, Vec<f64>)> = None;
        let mut step_of_snap = None;
        // Messages of step k: pose and dynamics (state at t_k), then the sample stamped t_k,
        // which belongs to the history only after frame k is taken.
        let mut finish_step = |k: u64, snap: &Snapshot, history: &mut History, sample: Option<Vec<f64>>| {
            let frame = self.statics.frame(snap);
            history.push_frame(&frame);
            for (slot, _) in out.iter_mut().zip(&wanted).filter(|(_, w)| **w == k) {
                *slot = Some(history.decorate(&frame));
            }
            if let Some(s) = sample {
                history.push_sample(&s);
            }
        };
        self.for_each(&[TOPIC_TF, TOPIC_DYNAMIC, TOPIC_CHANNELS], 0, last * self.dt_ns, |id, t_ns, data| {
            let k = t_ns / self.dt_ns;
            if step_of_snap.is_some_and(|s| s != k) {
                let s = step_of_snap.unwrap_or(0);
                let sample = pending.take().filter(|(ps, _)| *ps == s).map(|(_, v)| v);
                finish_step(s, &snap, &mut history, sample);
                snap = Snapshot::default();
            }
            step_of_snap = Some(k);
            if Some(id) == self.tf {
                self.decode_tf(data, &mut snap)?;
            } else if Some(id) == self.dynamic {
                self.decode_dynamic(data, &mut snap)?;
            } else if Some(id) == self.channels {
                pending = Some((k, self.decode_sample(data)?.1));
            }
            Ok(true)
        })?;
        if let Some(s) = step_of_snap {
            let sample = pending.take().filter(|(ps, _)| *ps == s).map(|(_, v)| v);
            finish_step(s, &snap, &mut history, sample);
        }
        out.into_iter()
            .zip(times_s)
            .map(|(f, t)| f.ok_or_else(|| RecordError::invalid(&self.path, format!("no frame at t = {t} s"))))
            .collect()
    }

    fn decode_tf(&self, data: &[u8], snap: &mut Snapshot) -> Result<(), RecordError> {
        let tf = FrameTransforms::decode(data).map_err(|e| RecordError::invalid(&self.path, format!("/tf: {e}")))?;
        let pose = |t: &FrameTransform| {
            let c = t.translation.as_ref().map_or([0.0; 3], |v| [v.x, v.y, v.z]);
            let q = t.rotation.as_ref().map_or([0.0, 0.0, 0.0, 1.0], |q| [q.x, q.y, q.z, q.w]);
            (c, q)
        };
        let n = self.statics.bodies.len().min(tf.transforms.len());
        snap.poses = tf.transforms[..n].iter().map(pose).collect();
        snap.seat_offset_m =
            tf.transforms[n..].iter().find(|t| t.child_frame_id == super::SEAT_FRAME).map_or([0.0; 3], |t| pose(t).0);
        Ok(())
    }

    fn decode_dynamic(&self, data: &[u8], snap: &mut Snapshot) -> Result<(), RecordError> {
        let bad = |what: &str| RecordError::invalid(&self.path, format!("/scene/dynamic: {what}"));
        let update = SceneUpdate::decode(data).map_err(|e| bad(&e.to_string()))?;
        let num = |s: &str| s.parse::<f64>().map_err(|_| bad(&format!("number `{s}`")));
        for e in &update.entities {
            if e.id.starts_with("belt/") {
                let pts =
                    e.lines.first().map(|l| l.points.iter().map(|p| [p.x, p.y, p.z]).collect()).unwrap_or_default();
                let t = e.metadata.iter().find(|m| m.key == "tension_n").map(|m| num(&m.value)).transpose()?;
                snap.belt_points.push(pts);
                snap.belt_tensions_n.push(t.unwrap_or(0.0));
            } else if e.id.starts_with("airbag/") {
                let bits =
                    e.metadata.iter().find(|m| m.key == "state_bits").ok_or_else(|| bad("airbag without state"))?;
                let v: Vec<f64> = bits
                    .value
                    .split(',')
                    .map(|h| {
                        u64::from_str_radix(h, 16).map(f64::from_bits).map_err(|_| bad(&format!("airbag bits `{h}`")))
                    })
                    .collect::<Result<_, _>>()?;
                let [cx, cy, cz, qx, qy, qz, qw, ax, ay, az, gauge] = v[..] else {
                    return Err(bad("an airbag state needs 11 numbers"));
                };
                snap.airbags.push(crate::frame::AirbagPose {
                    center_m: [cx, cy, cz],
                    rotation_xyzw: [qx, qy, qz, qw],
                    semi_axes_m: [ax, ay, az],
                    gauge_pa: gauge,
                });
            } else if e.id == "contacts" {
                for m in &e.metadata {
                    if m.key == "time_s" {
                        snap.time_s = num(&m.value)?;
                    }
                }
                let forces = e.metadata.iter().filter(|m| m.key.starts_with("force_n."));
                for (arrow, m) in e.arrows.iter().zip(forces) {
                    let bits: Vec<u64> = m
                        .value
                        .split(',')
                        .map(|h| u64::from_str_radix(h, 16).map_err(|_| bad(&format!("force bits `{h}`"))))
                        .collect::<Result<_, _>>()?;
                    let [fx, fy, fz] = bits[..] else { return Err(bad("a contact force needs 3 components")) };
                    let p = arrow
                        .pose
                        .as_ref()
                        .and_then(|p| p.position.as_ref())
                        .ok_or_else(|| bad("arrow without position"))?;
                    snap.contacts.push(([p.x, p.y, p.z], [f64::from_bits(fx), f64::from_bits(fy), f64::from_bits(fz)]));
                }
            }
        }
        Ok(())
    }

    fn decode_sample(&self, data: &[u8]) -> Result<(f64, Vec<f64>), RecordError> {
        self.schema.decode(data).map_err(|e| RecordError::invalid(&self.path, format!("/channels: {e}")))
    }

    /// The last step that has a channel sample.
    pub fn last_sample_step(&self) -> Option<u64> {
        self.last_sample_step
    }
}
