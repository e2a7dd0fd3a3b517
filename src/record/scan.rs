//! Bounded MCAP reading: one pass over a file's records in which every length is checked against the bytes that hold it, damaged chunks skipped with a resync, and an index of what survived.
//!
//! Nothing here trusts a length field: a record, string, map or chunk is used only after its
//! length has been checked against the bytes that hold it, and a chunk is decompressed by a
//! streaming decoder into a buffer that grows with the bytes actually produced (capped at the
//! chunk's declared size), so a damaged file can never make SeatLab allocate more than it holds
//! plus what its chunks really decompress to. The `mcap` crate is used for writing only.

use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::ops::Range;

/// MCAP opcodes (MCAP specification, "Records").
pub(crate) mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const ATTACHMENT: u8 = 0x09;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const DATA_END: u8 = 0x0F;
    /// Largest opcode the specification defines.
    pub const LAST_DEFINED: u8 = 0x0F;
    /// Opcodes from here on are private records.
    pub const FIRST_PRIVATE: u8 = 0x80;
}

/// Size of a record's opcode and length prefix.
const PREFIX: usize = 9;

/// A little-endian reader over a slice that fails, never panics, past its end.
struct Cur<'a> {
    b: &'a [u8],
    pos: usize,
}

type Res<T> = Result<T, String>;

impl<'a> Cur<'a> {
    fn new(b: &'a [u8]) -> Self {
        Self { b, pos: 0 }
    }
    fn take(&mut self, n: usize, what: &str) -> Res<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.b.len()).ok_or_else(|| {
            format!("{what} needs {n} bytes at +{}, only {} remain", self.pos, self.b.len() - self.pos)
        })?;
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u16(&mut self, what: &str) -> Res<u16> {
        let s = self.take(2, what)?;
        Ok(u16::from_le_bytes([s[0], s[1]]))
    }
    fn u32(&mut self, what: &str) -> Res<u32> {
        let s = self.take(4, what)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn u64(&mut self, what: &str) -> Res<u64> {
        let s = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(u64::from_le_bytes(a))
    }
    fn len_prefixed(&mut self, n: u64, what: &str) -> Res<&'a [u8]> {
        let n = usize::try_from(n).map_err(|_| format!("{what}: length {n} does not fit"))?;
        self.take(n, what)
    }
    fn bytes32(&mut self, what: &str) -> Res<&'a [u8]> {
        let n = self.u32(what)?;
        self.len_prefixed(u64::from(n), what)
    }
    fn bytes64(&mut self, what: &str) -> Res<&'a [u8]> {
        let n = self.u64(what)?;
        self.len_prefixed(n, what)
    }
    fn string(&mut self, what: &str) -> Res<&'a str> {
        std::str::from_utf8(self.bytes32(what)?).map_err(|_| format!("{what} is not UTF-8"))
    }
    fn string_map(&mut self, what: &str) -> Res<BTreeMap<String, String>> {
        let mut inner = Cur::new(self.bytes32(what)?);
        let mut m = BTreeMap::new();
        while inner.pos < inner.b.len() {
            let k = inner.string(what)?;
            let v = inner.string(what)?;
            m.insert(k.to_owned(), v.to_owned());
        }
        Ok(m)
    }
}

/// A schema record.
#[derive(Clone, Debug, PartialEq)]
pub struct SchemaRec {
    /// Schema id.
    pub id: u16,
    /// Name.
    pub name: String,
    /// Encoding.
    pub encoding: String,
    /// Schema data.
    pub data: Vec<u8>,
}

/// A channel record.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelRec {
    /// Channel id.
    pub id: u16,
    /// Its schema (0: none).
    pub schema_id: u16,
    /// Topic.
    pub topic: String,
    /// Message encoding.
    pub encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
}

/// A message's header; its data is a range of the chunk (or file) that holds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MessageHead {
    /// Channel id.
    pub channel_id: u16,
    /// Sequence number.
    pub sequence: u32,
    /// Log time, ns.
    pub log_time: u64,
    /// Publish time, ns.
    pub publish_time: u64,
}

/// An attachment record (data as a range of the file).
#[derive(Clone, Debug, PartialEq)]
pub struct AttachmentRec {
    /// Log time, ns.
    pub log_time: u64,
    /// Creation time, ns.
    pub create_time: u64,
    /// Name.
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Where its bytes lie in the file.
    pub data: Range<usize>,
}

/// A metadata record.
#[derive(Clone, Debug, PartialEq)]
pub struct MetadataRec {
    /// Name.
    pub name: String,
    /// Key–value pairs.
    pub metadata: BTreeMap<String, String>,
}

/// The header of a chunk record and where its compressed records lie in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct ChunkHead {
    /// Earliest message log time, ns.
    pub start_time: u64,
    /// Latest message log time, ns.
    pub end_time: u64,
    /// Declared size of the decompressed records.
    pub uncompressed_size: u64,
    /// CRC-32 of the decompressed records (0: not given).
    pub uncompressed_crc: u32,
    /// "" (none), "lz4" or "zstd".
    pub compression: String,
    /// The compressed records, as a range of the file.
    pub data: Range<usize>,
}

/// One inner record of a decoded chunk.
pub enum Inner {
    /// Schema.
    Schema(SchemaRec),
    /// Channel.
    Channel(ChannelRec),
    /// Message: header and the range of its data in the decoded chunk.
    Message(MessageHead, Range<usize>),
}

fn parse_schema(body: &[u8]) -> Res<SchemaRec> {
    let mut c = Cur::new(body);
    Ok(SchemaRec {
        id: c.u16("schema id")?,
        name: c.string("schema name")?.to_owned(),
        encoding: c.string("schema encoding")?.to_owned(),
        data: c.bytes32("schema data")?.to_vec(),
    })
}

fn parse_channel(body: &[u8]) -> Res<ChannelRec> {
    let mut c = Cur::new(body);
    Ok(ChannelRec {
        id: c.u16("channel id")?,
        schema_id: c.u16("channel schema id")?,
        topic: c.string("channel topic")?.to_owned(),
        encoding: c.string("channel message encoding")?.to_owned(),
        metadata: c.string_map("channel metadata")?,
    })
}

/// A message record's header and the offset of its data within `body`.
fn parse_message(body: &[u8]) -> Res<(MessageHead, usize)> {
    let mut c = Cur::new(body);
    let head = MessageHead {
        channel_id: c.u16("message channel id")?,
        sequence: c.u32("message sequence")?,
        log_time: c.u64("message log time")?,
        publish_time: c.u64("message publish time")?,
    };
    Ok((head, c.pos))
}

/// A chunk record's header; `base` is the body's offset in the file.
fn parse_chunk(body: &[u8], base: usize) -> Res<ChunkHead> {
    let mut c = Cur::new(body);
    let start_time = c.u64("chunk start time")?;
    let end_time = c.u64("chunk end time")?;
    let uncompressed_size = c.u64("chunk uncompressed size")?;
    let uncompressed_crc = c.u32("chunk CRC")?;
    let compression = c.string("chunk compression")?.to_owned();
    let records = c.bytes64("chunk records")?;
    let start = base + (c.pos - records.len());
    Ok(ChunkHead {
        start_time,
        end_time,
        uncompressed_size,
        uncompressed_crc,
        compression,
        data: start..start + records.len(),
    })
}

fn parse_attachment(body: &[u8], base: usize) -> Res<AttachmentRec> {
    let mut c = Cur::new(body);
    let log_time = c.u64("attachment log time")?;
    let create_time = c.u64("attachment create time")?;
    let name = c.string("attachment name")?.to_owned();
    let media_type = c.string("attachment media type")?.to_owned();
    let data = c.bytes64("attachment data")?;
    let covered = c.pos;
    let crc = c.u32("attachment CRC")?;
    if crc != 0 {
        let got = crc32fast::hash(&body[..covered]);
        if got != crc {
            return Err(format!("attachment `{name}`: CRC {got:08x}, expected {crc:08x}"));
        }
    }
    let start = base + (covered - data.len());
    Ok(AttachmentRec { log_time, create_time, name, media_type, data: start..start + data.len() })
}

fn parse_metadata(body: &[u8]) -> Res<MetadataRec> {
    let mut c = Cur::new(body);
    Ok(MetadataRec { name: c.string("metadata name")?.to_owned(), metadata: c.string_map("metadata")? })
}

/// Decompresses a chunk's records. The output buffer grows only with the bytes the decoder
/// produces and never past the declared size; the CRC, when given, is checked.
pub fn decode_chunk(file: &[u8], head: &ChunkHead) -> Res<Vec<u8>> {
    let src = file.get(head.data.clone()).ok_or("chunk data lies past the end of the file")?;
    let declared = head.uncompressed_size;
    let mut out = Vec::new();
    let read = |r: &mut dyn Read, out: &mut Vec<u8>| -> Res<()> {
        r.take(declared).read_to_end(out).map_err(|e| format!("{} decompression: {e}", head.compression))?;
        let mut extra = [0u8; 1];
        if (out.len() as u64) == declared && r.read(&mut extra).unwrap_or(0) > 0 {
            return Err(format!("decompresses to more than the declared {declared} bytes"));
        }
        Ok(())
    };
    match head.compression.as_str() {
        "" => out.extend_from_slice(src.get(..usize::try_from(declared).unwrap_or(usize::MAX)).unwrap_or(src)),
        "lz4" => {
            let mut d = lz4::Decoder::new(src).map_err(|e| format!("lz4: {e}"))?;
            read(&mut d, &mut out)?;
        }
        "zstd" => {
            let mut d = zstd::stream::read::Decoder::new(src).map_err(|e| format!("zstd: {e}"))?;
            read(&mut d, &mut out)?;
        }
        other => return Err(format!("unknown chunk compression `{}`", crate::clip(other))),
    }
    if out.len() as u64 != declared {
        return Err(format!("decompresses to {} bytes, the header declares {declared}", out.len()));
    }
    if head.uncompressed_crc != 0 {
        let got = crc32fast::hash(&out);
        if got != head.uncompressed_crc {
            return Err(format!("CRC {got:08x} of the decompressed records, expected {:08x}", head.uncompressed_crc));
        }
    }
    Ok(out)
}

/// The inner records of a decoded chunk (an error if any is damaged).
pub fn chunk_records(records: &[u8]) -> Res<Vec<Inner>> {
    let mut out = Vec::new();
    let mut pos = 0;
    while pos < records.len() {
        let (opcode, body, next) = record_at(records, pos).map_err(|e| format!("inner record at +{pos}: {e}"))?;
        let at = |e: String| format!("inner record at +{pos}: {e}");
        match opcode {
            op::SCHEMA => out.push(Inner::Schema(parse_schema(body).map_err(at)?)),
            op::CHANNEL => out.push(Inner::Channel(parse_channel(body).map_err(at)?)),
            op::MESSAGE => {
                let (head, off) = parse_message(body).map_err(at)?;
                out.push(Inner::Message(head, pos + PREFIX + off..next));
            }
            _ => {}
        }
        pos = next;
    }
    Ok(out)
}

/// The record at `pos`: opcode, body and the offset after it.
fn record_at(b: &[u8], pos: usize) -> Res<(u8, &[u8], usize)> {
    let mut c = Cur::new(b.get(pos..).unwrap_or_default());
    let opcode = *c.take(1, "record opcode")?.first().unwrap_or(&0);
    let len = c.u64("record length")?;
    let body = c.len_prefixed(len, &format!("record (opcode 0x{opcode:02x}) claiming {len} bytes"))?;
    Ok((opcode, body, pos + PREFIX + body.len()))
}

/// A stretch of the file that could not be used.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    /// Byte offset where it starts.
    pub offset: usize,
    /// Bytes skipped until the next usable record (or the end).
    pub skipped: usize,
    /// What was wrong.
    pub why: String,
    /// Whether a chunk record was lost (its header was readable).
    pub chunk_lost: bool,
}

/// Where a message-bearing unit of the data section lies.
#[derive(Clone, Debug, PartialEq)]
pub enum Unit {
    /// An intact chunk (its records decoded once during the scan).
    Chunk(ChunkHead),
    /// A message outside any chunk: header and data range in the file.
    Loose(MessageHead, Range<usize>),
}

/// An intact unit with the time range and channels of its messages.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitInfo {
    /// The unit.
    pub unit: Unit,
    /// Earliest message log time, ns.
    pub start_time: u64,
    /// Latest message log time, ns.
    pub end_time: u64,
    /// Messages per channel id.
    pub counts: BTreeMap<u16, u64>,
}

/// Everything one pass over an MCAP file found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scan {
    /// Intact units in file order.
    pub units: Vec<UnitInfo>,
    /// Schemas by id (data section first, then the summary's).
    pub schemas: HashMap<u16, SchemaRec>,
    /// Channels by id (data section first, then the summary's).
    pub channels: HashMap<u16, ChannelRec>,
    /// Attachments in file order.
    pub attachments: Vec<AttachmentRec>,
    /// Metadata records in file order.
    pub metadata: Vec<MetadataRec>,
    /// Damaged stretches, in file order.
    pub damage: Vec<Damage>,
    /// The data section ended with a Data End record or a footer.
    pub clean_end: bool,
    /// The footer and the closing magic were found (a complete file).
    pub footer: bool,
    /// The summary's message count, if its Statistics record survived.
    pub summary_messages: Option<u64>,
    /// Bytes in usable records.
    pub bytes_used: usize,
}

impl Scan {
    /// Messages in the intact units.
    pub fn messages(&self) -> u64 {
        self.units.iter().map(|u| u.counts.values().sum::<u64>()).sum()
    }

    /// Chunks known lost (a readable chunk header whose data was damaged, or a stretch skipped).
    pub fn chunks_lost(&self) -> usize {
        self.damage.iter().filter(|d| d.chunk_lost).count()
    }

    /// Whether the file was read without damage and to its footer.
    pub fn is_complete(&self) -> bool {
        self.damage.is_empty() && self.footer
    }
}

/// What the record at `pos` gave.
enum Step {
    /// Usable; continue at the offset.
    Next(usize),
    /// The data section ended (Data End or footer); the summary starts at the offset.
    End(usize, bool),
    /// Damaged: why, and whether it was a chunk.
    Bad(String, bool),
}

/// Scans `bytes` (which start with the MCAP magic).
pub fn scan(bytes: &[u8]) -> Scan {
    let mut s = Scan::default();
    let mut pos = mcap::MAGIC.len().min(bytes.len());
    s.bytes_used = pos;
    loop {
        if pos >= bytes.len() {
            break;
        }
        match step(bytes, pos, &mut s) {
            Step::Next(next) => {
                s.bytes_used += next - pos;
                pos = next;
            }
            Step::End(next, footer) => {
                s.bytes_used += next - pos;
                s.clean_end = true;
                s.footer = footer;
                let end = if footer { next } else { read_summary(bytes, next, &mut s) };
                s.footer = s.footer && bytes.get(end..) == Some(mcap::MAGIC);
                break;
            }
            Step::Bad(why, chunk_lost) => {
                let resume = resync(bytes, pos + 1);
                let skipped = resume.unwrap_or(bytes.len()) - pos;
                s.damage.push(Damage { offset: pos, skipped, why, chunk_lost });
                match resume {
                    Some(r) => pos = r,
                    None => break,
                }
            }
        }
    }
    s
}

fn step(bytes: &[u8], pos: usize, s: &mut Scan) -> Step {
    let (opcode, body, next) = match record_at(bytes, pos) {
        Ok(r) => r,
        Err(e) => {
            // A chunk whose length runs past the end (a cut file) is a lost chunk.
            let chunk = bytes.get(pos) == Some(&op::CHUNK);
            return Step::Bad(e, chunk);
        }
    };
    let base = pos + PREFIX;
    match opcode {
        op::HEADER => Step::Next(next),
        op::FOOTER => Step::End(next, true),
        op::DATA_END => Step::End(next, false),
        op::SCHEMA => match parse_schema(body) {
            Ok(r) => {
                s.schemas.entry(r.id).or_insert(r);
                Step::Next(next)
            }
            Err(e) => Step::Bad(e, false),
        },
        op::CHANNEL => match parse_channel(body) {
            Ok(r) => {
                s.channels.entry(r.id).or_insert(r);
                Step::Next(next)
            }
            Err(e) => Step::Bad(e, false),
        },
        op::MESSAGE => match parse_message(body) {
            Ok((h, off)) => {
                s.units.push(UnitInfo {
                    unit: Unit::Loose(h, base + off..next),
                    start_time: h.log_time,
                    end_time: h.log_time,
                    counts: BTreeMap::from([(h.channel_id, 1)]),
                });
                Step::Next(next)
            }
            Err(e) => Step::Bad(e, false),
        },
        op::CHUNK => match read_chunk(bytes, body, base, s) {
            Ok(info) => {
                s.units.push(info);
                Step::Next(next)
            }
            Err(e) => Step::Bad(format!("damaged chunk: {e}"), true),
        },
        op::ATTACHMENT => match parse_attachment(body, base) {
            Ok(a) => {
                s.attachments.push(a);
                Step::Next(next)
            }
            Err(e) => Step::Bad(e, false),
        },
        op::METADATA => match parse_metadata(body) {
            Ok(m) => {
                s.metadata.push(m);
                Step::Next(next)
            }
            Err(e) => Step::Bad(e, false),
        },
        o if o > op::LAST_DEFINED && o < op::FIRST_PRIVATE => Step::Bad(format!("unknown opcode 0x{o:02x}"), false),
        // Message indexes, chunk and attachment indexes in the data section, private records.
        _ => Step::Next(next),
    }
}

/// Decodes a chunk record and takes its schemas and channels into `s`.
fn read_chunk(bytes: &[u8], body: &[u8], base: usize, s: &mut Scan) -> Res<UnitInfo> {
    let head = parse_chunk(body, base)?;
    let records = decode_chunk(bytes, &head)?;
    let inner = chunk_records(&records)?;
    let mut counts = BTreeMap::new();
    let (mut start, mut end) = (u64::MAX, 0);
    for r in inner {
        match r {
            Inner::Schema(x) => {
                s.schemas.entry(x.id).or_insert(x);
            }
            Inner::Channel(x) => {
                s.channels.entry(x.id).or_insert(x);
            }
            Inner::Message(h, _) => {
                *counts.entry(h.channel_id).or_insert(0) += 1;
                start = start.min(h.log_time);
                end = end.max(h.log_time);
            }
        }
    }
    if counts.is_empty() {
        (start, end) = (head.start_time, head.end_time);
    }
    Ok(UnitInfo { unit: Unit::Chunk(head), start_time: start, end_time: end, counts })
}

/// The next offset from `from` where a record that is worth keeping starts intact: a chunk that
/// decodes, an attachment whose CRC holds, a metadata record, a Data End or footer.
fn resync(bytes: &[u8], from: usize) -> Option<usize> {
    let mut probe = Scan::default();
    (from..bytes.len()).find(|&p| {
        let o = bytes[p];
        if !matches!(o, op::CHUNK | op::ATTACHMENT | op::METADATA | op::DATA_END | op::FOOTER) {
            return false;
        }
        let Ok((opcode, body, _)) = record_at(bytes, p) else { return false };
        match opcode {
            op::CHUNK => {
                // Cheap checks before decompressing: the header parses and fills the record.
                let Ok(h) = parse_chunk(body, p + PREFIX) else { return false };
                h.data.end == p + PREFIX + body.len()
                    && matches!(h.compression.as_str(), "" | "lz4" | "zstd")
                    && read_chunk(bytes, body, p + PREFIX, &mut probe).is_ok()
            }
            op::ATTACHMENT => parse_attachment(body, p + PREFIX).is_ok(),
            op::METADATA => parse_metadata(body).is_ok_and(|m| !m.name.is_empty()),
            op::DATA_END => body.len() == 4,
            _ => body.len() == 20 && p + PREFIX + 20 + mcap::MAGIC.len() == bytes.len(),
        }
    })
}

/// Reads what the summary section offers: schemas and channels not seen in the data section
/// (their chunks may be lost) and the Statistics record's message count. Damage here only
/// means the summary is not used. Returns the offset after the footer (or where reading stopped).
fn read_summary(bytes: &[u8], mut pos: usize, s: &mut Scan) -> usize {
    while let Ok((opcode, body, next)) = record_at(bytes, pos) {
        match opcode {
            op::SCHEMA => {
                if let Ok(r) = parse_schema(body) {
                    s.schemas.entry(r.id).or_insert(r);
                }
            }
            op::CHANNEL => {
                if let Ok(r) = parse_channel(body) {
                    s.channels.entry(r.id).or_insert(r);
                }
            }
            op::STATISTICS => {
                let mut c = Cur::new(body);
                s.summary_messages = c.u64("statistics").ok();
            }
            op::FOOTER => {
                s.bytes_used += next - pos;
                s.footer = true;
                return next;
            }
            _ => {}
        }
        s.bytes_used += next - pos;
        pos = next;
    }
    pos
}

/// The messages of one unit: (header, data) in record order.
pub fn unit_messages<'a>(bytes: &'a [u8], unit: &Unit, decoded: &'a mut Vec<u8>) -> Res<Vec<(MessageHead, &'a [u8])>> {
    match unit {
        Unit::Loose(h, r) => Ok(vec![(*h, bytes.get(r.clone()).unwrap_or_default())]),
        Unit::Chunk(head) => {
            *decoded = decode_chunk(bytes, head)?;
            let d: &'a [u8] = decoded;
            Ok(chunk_records(d)?
                .into_iter()
                .filter_map(|r| match r {
                    Inner::Message(h, range) => Some((h, d.get(range).unwrap_or_default())),
                    _ => None,
                })
                .collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(opcode: u8, body: &[u8]) -> Vec<u8> {
        let mut v = vec![opcode];
        v.extend_from_slice(&(body.len() as u64).to_le_bytes());
        v.extend_from_slice(body);
        v
    }

    #[test]
    fn lengths_past_the_end_are_errors_not_allocations() {
        let mut inner = vec![op::SCHEMA];
        inner.extend_from_slice(&(1u64 << 62).to_le_bytes());
        inner.extend_from_slice(&[0; 16]);
        assert!(chunk_records(&inner).is_err());
        let mut c = Cur::new(&[0xff, 0xff, 0xff, 0xff, 1, 2]);
        assert!(c.bytes32("x").is_err());
        assert!(record_at(&[op::CHUNK, 0xf0, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff], 0).is_err());
    }

    #[test]
    fn a_chunk_declaring_a_huge_size_is_refused_after_its_real_output() {
        let head = ChunkHead {
            start_time: 0,
            end_time: 0,
            uncompressed_size: 1 << 62,
            uncompressed_crc: 0,
            compression: String::new(),
            data: 0..3,
        };
        let e = decode_chunk(&[1, 2, 3], &head).err().unwrap_or_default();
        assert!(e.contains("declares"), "{e}");
    }

    #[test]
    fn scan_skips_garbage_and_finds_the_next_record() {
        let mut file = mcap::MAGIC.to_vec();
        file.extend(rec(op::HEADER, &[0; 8]));
        file.extend([0x42; 40]);
        let mut meta = Vec::new();
        meta.extend_from_slice(&4u32.to_le_bytes());
        meta.extend_from_slice(b"name");
        meta.extend_from_slice(&0u32.to_le_bytes());
        file.extend(rec(op::METADATA, &meta));
        let s = scan(&file);
        assert_eq!(s.damage.len(), 1, "{:?}", s.damage);
        assert_eq!(s.damage[0].skipped, 40);
        assert_eq!(s.metadata.len(), 1);
        assert!(!s.clean_end);
    }
}
