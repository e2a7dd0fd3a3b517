//! Recovery of a truncated recording: every complete chunk, attachment and metadata record
//! before the damage is copied into a new, indexed MCAP file.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;

use mcap::records::Record;

use super::RecordError;

/// What a recovery found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recovery {
    /// Complete chunks read.
    pub chunks: usize,
    /// Messages recovered.
    pub messages: usize,
    /// Attachments recovered.
    pub attachments: usize,
    /// Log time of the last recovered message, s.
    pub last_time_s: f64,
    /// Bytes of the damaged file that were usable.
    pub bytes_used: u64,
    /// Size of the damaged file.
    pub bytes_total: u64,
    /// Why reading stopped (None when the data section ended cleanly).
    pub stopped_by: Option<String>,
}

impl std::fmt::Display for Recovery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "recovered {} messages in {} complete chunks (up to t = {:.1} ms), {} attachments; {} of {} bytes usable",
            self.messages,
            self.chunks,
            self.last_time_s * 1e3,
            self.attachments,
            self.bytes_used,
            self.bytes_total
        )?;
        if let Some(why) = &self.stopped_by {
            write!(f, "; stopped at: {why}")?;
        }
        Ok(())
    }
}

struct Schema {
    name: String,
    encoding: String,
    data: Vec<u8>,
}

struct Channel {
    schema_id: u16,
    topic: String,
    encoding: String,
    metadata: std::collections::BTreeMap<String, String>,
}

/// Recovers `bytes` (named `path` in errors) into a valid MCAP file held in memory.
pub fn recover_bytes(path: &Path, bytes: &[u8]) -> Result<(Vec<u8>, Recovery), RecordError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordError::invalid(path, "not an MCAP file (no MCAP magic at the start)"));
    }
    let err = |source| RecordError::Mcap { path: path.to_owned(), source };
    let mut rec = Recovery { bytes_total: bytes.len() as u64, ..Recovery::default() };
    let mut schemas: HashMap<u16, Schema> = HashMap::new();
    let mut channels: HashMap<u16, Channel> = HashMap::new();
    let mut out = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Lz4))
        .chunk_size(Some(1 << 20))
        .compression_threads(0)
        .profile("")
        .library(format!("seatlab {} (recovered)", env!("CARGO_PKG_VERSION")))
        .create(Cursor::new(Vec::new()))
        .map_err(err)?;
    let mut written_schemas: HashMap<u16, u16> = HashMap::new();
    let mut written_channels: HashMap<u16, u16> = HashMap::new();
    let reader =
        mcap::read::LinearReader::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into()).map_err(err)?;
    let mut used: u64 = 8;
    for record in reader {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                rec.stopped_by = Some(e.to_string());
                break;
            }
        };
        let mut inner: Vec<Record<'_>> = Vec::new();
        match record {
            Record::Chunk { header, data } => {
                let len = 9 + 8 + 8 + 8 + 4 + 4 + header.compression.len() as u64 + 8 + data.len() as u64;
                let records: Result<Vec<_>, _> = match mcap::read::ChunkReader::new(header, &data) {
                    Ok(r) => r.collect(),
                    Err(e) => Err(e),
                };
                match records {
                    Ok(rs) => {
                        rec.chunks += 1;
                        used += len;
                        inner.extend(rs.into_iter().map(owned));
                    }
                    Err(e) => {
                        rec.stopped_by = Some(format!("damaged chunk: {e}"));
                        break;
                    }
                }
            }
            Record::DataEnd(_) | Record::Footer(_) => break,
            other => inner.push(owned(other)),
        }
        for r in inner {
            match r {
                Record::Schema { header, data } => {
                    schemas.insert(
                        header.id,
                        Schema { name: header.name, encoding: header.encoding, data: data.into_owned() },
                    );
                }
                Record::Channel(c) => {
                    channels.insert(
                        c.id,
                        Channel {
                            schema_id: c.schema_id,
                            topic: c.topic,
                            encoding: c.message_encoding,
                            metadata: c.metadata,
                        },
                    );
                }
                Record::Message { header, data } => {
                    let Some(ch) = channels.get(&header.channel_id) else { continue };
                    let sid = match (ch.schema_id, written_schemas.get(&ch.schema_id)) {
                        (0, _) => 0,
                        (_, Some(&id)) => id,
                        (s, None) => {
                            let Some(sc) = schemas.get(&s) else { continue };
                            let id = out.add_schema(&sc.name, &sc.encoding, &sc.data).map_err(err)?;
                            written_schemas.insert(s, id);
                            id
                        }
                    };
                    let cid = match written_channels.get(&header.channel_id) {
                        Some(&id) => id,
                        None => {
                            let id = out.add_channel(sid, &ch.topic, &ch.encoding, &ch.metadata).map_err(err)?;
                            written_channels.insert(header.channel_id, id);
                            id
                        }
                    };
                    let h = mcap::records::MessageHeader { channel_id: cid, ..header };
                    out.write_to_known_channel(&h, &data).map_err(err)?;
                    rec.messages += 1;
                    rec.last_time_s = rec.last_time_s.max(header.log_time as f64 * 1e-9);
                }
                Record::Attachment { header, data, .. } => {
                    out.attach(&mcap::Attachment {
                        log_time: header.log_time,
                        create_time: header.create_time,
                        name: header.name,
                        media_type: header.media_type,
                        data: Cow::Owned(data.into_owned()),
                    })
                    .map_err(err)?;
                    rec.attachments += 1;
                }
                Record::Metadata(m) => out.write_metadata(&m).map_err(err)?,
                _ => {}
            }
        }
    }
    rec.bytes_used = used.min(rec.bytes_total);
    out.finish().map_err(err)?;
    Ok((out.into_inner().into_inner(), rec))
}

fn owned(r: Record<'_>) -> Record<'static> {
    match r {
        Record::Schema { header, data } => Record::Schema { header, data: Cow::Owned(data.into_owned()) },
        Record::Message { header, data } => Record::Message { header, data: Cow::Owned(data.into_owned()) },
        Record::Attachment { header, data, crc } => {
            Record::Attachment { header, data: Cow::Owned(data.into_owned()), crc }
        }
        Record::Channel(c) => Record::Channel(c),
        Record::Metadata(m) => Record::Metadata(m),
        _ => Record::Unknown { opcode: 0, data: Cow::Owned(Vec::new()) },
    }
}

/// Recovers the file at `input` into `output`; says what it recovered.
pub fn recover_file(input: &Path, output: &Path) -> Result<Recovery, RecordError> {
    let bytes = std::fs::read(input).map_err(|source| RecordError::Io { path: input.to_owned(), source })?;
    let (fixed, rec) = recover_bytes(input, &bytes)?;
    std::fs::write(output, fixed).map_err(|source| RecordError::Io { path: output.to_owned(), source })?;
    Ok(rec)
}
