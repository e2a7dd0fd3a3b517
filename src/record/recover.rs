//! Recovery of a damaged recording: every intact chunk, attachment and metadata record (damaged stretches skipped, reading resumed at the next intact record) copied into a new, indexed MCAP file.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;

use super::RecordError;
use super::scan::{self, Scan, Unit};

/// What a recovery found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recovery {
    /// Intact chunks kept.
    pub chunks: usize,
    /// Chunks lost (a chunk record found damaged or cut).
    pub chunks_lost: usize,
    /// Messages recovered.
    pub messages: usize,
    /// Messages lost, where the file's summary still says how many it held.
    pub messages_lost: Option<u64>,
    /// Messages kept out because their channel's definition was lost with a damaged chunk.
    pub messages_orphaned: usize,
    /// Attachments recovered.
    pub attachments: usize,
    /// Log time of the last recovered message, s.
    pub last_time_s: f64,
    /// Bytes of the damaged file that were usable.
    pub bytes_used: u64,
    /// Size of the damaged file.
    pub bytes_total: u64,
    /// The damaged stretches: byte offset, bytes skipped, what was wrong (in file order).
    pub damage: Vec<(u64, u64, String)>,
    /// Whether the data section ended cleanly (else the file was cut).
    pub clean_end: bool,
}

impl Recovery {
    pub(crate) fn of_scan(s: &Scan, bytes_total: usize) -> Self {
        let messages = s.messages() as usize;
        Self {
            chunks: s.units.iter().filter(|u| matches!(u.unit, Unit::Chunk(_))).count(),
            chunks_lost: s.chunks_lost(),
            messages,
            messages_lost: s.summary_messages.map(|n| n.saturating_sub(messages as u64)),
            messages_orphaned: 0,
            attachments: s.attachments.len(),
            last_time_s: s.units.iter().filter(|u| !u.counts.is_empty()).map(|u| u.end_time).max().unwrap_or(0) as f64
                * 1e-9,
            bytes_used: s.bytes_used as u64,
            bytes_total: bytes_total as u64,
            damage: s.damage.iter().map(|d| (d.offset as u64, d.skipped as u64, d.why.clone())).collect(),
            clean_end: s.clean_end,
        }
    }

    /// Whether anything worth a file survived.
    pub fn is_empty(&self) -> bool {
        self.messages == 0 && self.attachments == 0
    }
}

impl std::fmt::Display for Recovery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "kept {} messages in {} chunks (up to t = {:.1} ms) and {} attachments; lost {} chunks",
            self.messages,
            self.chunks,
            self.last_time_s * 1e3,
            self.attachments,
            self.chunks_lost,
        )?;
        match self.messages_lost {
            Some(n) => write!(f, " and {n} messages")?,
            None => write!(f, " (messages lost: unknown, the summary did not survive)")?,
        }
        if self.messages_orphaned > 0 {
            write!(f, "; {} messages dropped (their channel was defined in a lost chunk)", self.messages_orphaned)?;
        }
        write!(f, "; {} of {} bytes usable", self.bytes_used, self.bytes_total)?;
        if !self.clean_end {
            write!(f, "; the file is cut short")?;
        }
        for (offset, skipped, why) in self.damage.iter().take(3) {
            write!(f, "; at byte {offset}: {} ({skipped} bytes skipped)", crate::clip(why))?;
        }
        if self.damage.len() > 3 {
            write!(f, "; {} more damaged stretches", self.damage.len() - 3)?;
        }
        Ok(())
    }
}

/// Recovers `bytes` (named `path` in errors) into a valid MCAP file held in memory. Fails when
/// the file is not MCAP or nothing at all could be recovered.
pub fn recover_bytes(path: &Path, bytes: &[u8]) -> Result<(Vec<u8>, Recovery), RecordError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordError::invalid(path, "not an MCAP file (no MCAP magic at the start)"));
    }
    let s = scan::scan(bytes);
    let mut rec = Recovery::of_scan(&s, bytes.len());
    let fixed = rewrite(path, bytes, &s, &mut rec)?;
    if rec.is_empty() {
        return Err(RecordError::invalid(path, format!("nothing could be recovered: {rec}")));
    }
    Ok((fixed, rec))
}

/// Writes the intact parts of a scanned file as a new MCAP file.
fn rewrite(path: &Path, bytes: &[u8], s: &Scan, rec: &mut Recovery) -> Result<Vec<u8>, RecordError> {
    let err = |source| RecordError::Mcap { path: path.to_owned(), source };
    let mut out = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Lz4))
        .chunk_size(Some(1 << 20))
        .compression_threads(0)
        .profile("")
        .library(format!("seatlab {} (recovered)", env!("CARGO_PKG_VERSION")))
        .create(Cursor::new(Vec::new()))
        .map_err(err)?;
    let mut schemas: HashMap<u16, u16> = HashMap::new();
    let mut channels: HashMap<u16, u16> = HashMap::new();
    let mut decoded = Vec::new();
    for unit in &s.units {
        let msgs = scan::unit_messages(bytes, &unit.unit, &mut decoded)
            .map_err(|e| RecordError::invalid(path, format!("a chunk decoded in the scan failed again: {e}")))?;
        for (h, data) in msgs {
            let Some(ch) = s.channels.get(&h.channel_id) else {
                rec.messages_orphaned += 1;
                continue;
            };
            let cid = match channels.get(&h.channel_id) {
                Some(&id) => id,
                None => {
                    let sid = match (ch.schema_id, schemas.get(&ch.schema_id)) {
                        (0, _) => 0,
                        (_, Some(&id)) => id,
                        (sid, None) => {
                            let Some(sc) = s.schemas.get(&sid) else {
                                rec.messages_orphaned += 1;
                                continue;
                            };
                            let id = out.add_schema(&sc.name, &sc.encoding, &sc.data).map_err(err)?;
                            schemas.insert(sid, id);
                            id
                        }
                    };
                    let id = out.add_channel(sid, &ch.topic, &ch.encoding, &ch.metadata).map_err(err)?;
                    channels.insert(h.channel_id, id);
                    id
                }
            };
            let header = mcap::records::MessageHeader {
                channel_id: cid,
                sequence: h.sequence,
                log_time: h.log_time,
                publish_time: h.publish_time,
            };
            out.write_to_known_channel(&header, data).map_err(err)?;
        }
    }
    rec.messages -= rec.messages_orphaned;
    for a in &s.attachments {
        out.attach(&mcap::Attachment {
            log_time: a.log_time,
            create_time: a.create_time,
            name: a.name.clone(),
            media_type: a.media_type.clone(),
            data: Cow::Borrowed(bytes.get(a.data.clone()).unwrap_or_default()),
        })
        .map_err(err)?;
    }
    for m in &s.metadata {
        out.write_metadata(&mcap::records::Metadata { name: m.name.clone(), metadata: m.metadata.clone() })
            .map_err(err)?;
    }
    out.finish().map_err(err)?;
    Ok(out.into_inner().into_inner())
}

/// Recovers the file at `input` into `output` (written to a temporary file beside it and
/// renamed into place, so a failure leaves an existing `output` whole); says what it recovered.
pub fn recover_file(input: &Path, output: &Path) -> Result<Recovery, RecordError> {
    let bytes = std::fs::read(input).map_err(|source| RecordError::Io { path: input.to_owned(), source })?;
    let (fixed, rec) = recover_bytes(input, &bytes)?;
    crate::outputs::write_atomic(output, &fixed)
        .map_err(|source| RecordError::Io { path: output.to_owned(), source })?;
    Ok(rec)
}
