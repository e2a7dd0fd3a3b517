//! The `seatlab.Channels` protobuf message: one `double` field per sensor channel, built at run
//! time with its descriptor (so Foxglove decodes and plots it), encoded and decoded by hand.

use prost::Message as _;

/// Field names and numbers of one run's channel message.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelSchema {
    /// Protobuf field names, one per channel (field number = index + 2; 1 is `time_s`).
    pub fields: Vec<String>,
}

/// Full name of the message.
pub const MESSAGE_NAME: &str = "seatlab.Channels";

/// A protobuf identifier for a channel name: `head.acc.vehicle.x` → `head_acc_vehicle_x`.
pub fn field_name(channel: &str) -> String {
    let mut s: String = channel.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

impl ChannelSchema {
    /// The schema for these channel names (made unique with a numeric suffix where needed).
    pub fn new<'a>(channels: impl IntoIterator<Item = &'a str>) -> Self {
        let mut seen = std::collections::HashSet::new();
        seen.insert("time_s".to_owned());
        let mut fields = Vec::new();
        for c in channels {
            let base = field_name(c);
            let mut name = base.clone();
            let mut k = 2;
            while !seen.insert(name.clone()) {
                name = format!("{base}_{k}");
                k += 1;
            }
            fields.push(name);
        }
        Self { fields }
    }

    /// The serialised `FileDescriptorSet` (the MCAP schema data).
    pub fn descriptor_set(&self) -> Vec<u8> {
        use prost_types::field_descriptor_proto::{Label, Type};
        use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};
        let field = |name: &str, number: i32| FieldDescriptorProto {
            name: Some(name.to_owned()),
            number: Some(number),
            label: Some(Label::Optional as i32),
            r#type: Some(Type::Double as i32),
            json_name: Some(name.to_owned()),
            ..Default::default()
        };
        let mut fields = vec![field("time_s", 1)];
        fields.extend(self.fields.iter().enumerate().map(|(i, f)| field(f, i as i32 + 2)));
        let set = FileDescriptorSet {
            file: vec![FileDescriptorProto {
                name: Some("seatlab/Channels.proto".to_owned()),
                package: Some("seatlab".to_owned()),
                message_type: vec![DescriptorProto {
                    name: Some("Channels".to_owned()),
                    field: fields,
                    ..Default::default()
                }],
                syntax: Some("proto3".to_owned()),
                ..Default::default()
            }],
        };
        set.encode_to_vec()
    }

    /// Encodes one sample into `out` (a reusable buffer) and returns the message. Fields equal to
    /// +0.0 are left out (proto3's default, read back as +0.0); every other value, −0.0 included,
    /// is written, so decoding returns the same bits.
    pub fn encode<'a>(&self, time_s: f64, sample: &[f64], out: &'a mut Vec<u8>) -> &'a [u8] {
        // Written into a buffer with room for the longest message (every field present), kept
        // at that length between samples; the message is the part written.
        let room = put_double_max(sample.len() as u64 + 1) * (sample.len() + 1);
        if out.len() < room {
            out.resize(room, 0);
        }
        let mut at = put_double(out, 0, 1, time_s);
        for (i, v) in sample.iter().enumerate() {
            if v.to_bits() != 0 {
                at = put_double(out, at, i as u64 + 2, *v);
            }
        }
        &out[..at]
    }

    /// Decodes one sample: (time, values in channel order); absent fields are 0.
    pub fn decode(&self, data: &[u8]) -> Result<(f64, Vec<f64>), String> {
        let mut values = vec![0.0; self.fields.len()];
        let mut time_s = 0.0;
        let mut at = 0usize;
        while at < data.len() {
            let key = varint(data, &mut at)?;
            let (number, wire) = (key >> 3, key & 7);
            match wire {
                1 => {
                    let bytes: [u8; 8] = data
                        .get(at..at + 8)
                        .and_then(|b| b.try_into().ok())
                        .ok_or("channel message: truncated double")?;
                    at += 8;
                    let v = f64::from_le_bytes(bytes);
                    if number == 1 {
                        time_s = v;
                    } else if let Some(slot) = (number as usize).checked_sub(2).and_then(|i| values.get_mut(i)) {
                        *slot = v;
                    }
                }
                0 => {
                    varint(data, &mut at)?;
                }
                2 => {
                    let len = varint(data, &mut at)? as usize;
                    at = at.checked_add(len).filter(|&e| e <= data.len()).ok_or("channel message: bad length")?;
                }
                5 => at += 4,
                _ => return Err(format!("channel message: unsupported wire type {wire}")),
            }
        }
        Ok((time_s, values))
    }
}

/// The most bytes a `double` field numbered up to `number` takes (key varint and 8 bytes).
fn put_double_max(number: u64) -> usize {
    prost::encoding::encoded_len_varint(number << 3) + 8
}

/// Writes a `double` field (its key, a varint, then the 8 little-endian bytes) at `out[at..]`,
/// which has room for it; returns where the next field goes.
#[inline]
fn put_double(out: &mut [u8], mut at: usize, number: u64, v: f64) -> usize {
    let mut key = (number << 3) | 1;
    if key < 0x80 {
        out[at] = key as u8;
        at += 1;
    } else if key < 0x4000 {
        // Field numbers 16 to 2047, most of a run's channels: the key's two varint bytes at once.
        out[at..at + 2].copy_from_slice(&[(key as u8) | 0x80, (key >> 7) as u8]);
        at += 2;
    } else {
        while key >= 0x80 {
            out[at] = (key as u8) | 0x80;
            key >>= 7;
            at += 1;
        }
        out[at] = key as u8;
        at += 1;
    }
    out[at..at + 8].copy_from_slice(&v.to_le_bytes());
    at + 8
}

fn varint(data: &[u8], at: &mut usize) -> Result<u64, String> {
    let mut buf = data.get(*at..).unwrap_or_default();
    let before = buf.len();
    let v = prost::encoding::decode_varint(&mut buf).map_err(|e| format!("channel message: {e}"))?;
    *at += before - buf.len();
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_identifiers_and_unique() {
        let s = ChannelSchema::new(["head.acc.x", "head_acc_x", "1x", "time_s"]);
        assert_eq!(s.fields, ["head_acc_x", "head_acc_x_2", "_1x", "time_s_2"]);
    }

    #[test]
    fn round_trip_keeps_bits() {
        let s = ChannelSchema::new(["a", "b", "c", "d"]);
        let vals = [-0.0, f64::MIN_POSITIVE, 0.0, -1e300];
        let mut buf = Vec::new();
        let msg = s.encode(0.0123, &vals, &mut buf).to_vec();
        let (t, back) = s.decode(&msg).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(t.to_bits(), 0.0123f64.to_bits());
        assert!(vals.iter().zip(&back).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(s.decode(&msg[..msg.len() - 3]).is_err());
        // The buffer is reused: a shorter message after a longer one is still exact.
        let short = s.encode(1.0, &[0.0, 0.0, 0.0, 2.0], &mut buf).to_vec();
        assert_eq!(s.decode(&short).ok(), Some((1.0, vec![0.0, 0.0, 0.0, 2.0])));
        assert_eq!(short.len(), 18);
    }

    #[test]
    fn fields_are_prosts_encoding_for_every_key_length() {
        for number in [1u64, 15, 16, 2047, 2048, 300_000] {
            let mut ours = vec![0; put_double_max(number)];
            let end = put_double(&mut ours, 0, number, -2.5);
            ours.truncate(end);
            let mut theirs = Vec::new();
            prost::encoding::double::encode(number as u32, &-2.5, &mut theirs);
            assert_eq!(ours, theirs, "field {number}");
        }
    }

    #[test]
    fn descriptor_decodes_with_prost() {
        let s = ChannelSchema::new(["head.acc.x"]);
        let set =
            prost_types::FileDescriptorSet::decode(s.descriptor_set().as_slice()).unwrap_or_else(|e| panic!("{e}"));
        let msg = &set.file[0].message_type[0];
        assert_eq!(msg.field.len(), 2);
        assert_eq!(msg.field[1].name.as_deref(), Some("head_acc_x"));
    }
}
