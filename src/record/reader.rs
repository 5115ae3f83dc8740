//! Reading a recording back in file order, tolerant of damage: a file cut short is read to its last whole chunk,
//! and a chunk or record declaring an implausible size ends the read there instead of being allocated.

use super::scene::{RecordedScene, SCENE_METADATA};
use std::collections::BTreeMap;
use std::path::Path;

/// One recorded message.
#[derive(Clone, Debug)]
pub struct Recorded {
    pub topic: String,
    pub log_time_ns: u64,
    pub data: Vec<u8>,
}

/// A recording read back, in file order.
#[derive(Clone, Debug)]
pub struct Recording {
    pub scene: Option<RecordedScene>,
    pub messages: Vec<Recorded>,
    /// Attachments (name, bytes): the scene file and the files it names (its paddle time series).
    pub attachments: Vec<(String, Vec<u8>)>,
    /// Why reading stopped before the end (a file cut short by a killed process), if it did.
    pub truncated: Option<String>,
}

/// Read every message of an MCAP file in file order; a file cut short is read up to its last whole chunk.
pub fn read(path: &Path) -> Result<Recording, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    read_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Largest uncompressed chunk a recording may declare: over 1024 × its compressed size, or over 1 GiB, it is
/// taken as damage (the MCAP reader would allocate what the chunk declares before decompressing).
pub const MAX_CHUNK_EXPANSION: u64 = 1024;
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// The longest prefix of `bytes` whose chunks declare plausible sizes, and why it stops short, if it does.
/// Records are walked as MCAP frames them (opcode u8, length u64 LE); a chunk's header is
/// start u64, end u64, uncompressed size u64, crc u32, compression (u32 length + text), records length u64.
fn plausible_prefix(bytes: &[u8]) -> (&[u8], Option<String>) {
    let u64_at = |b: &[u8], i: usize| -> Option<u64> {
        Some(u64::from_le_bytes(b.get(i..i + 8)?.try_into().ok()?))
    };
    let mut pos = 8usize.min(bytes.len());
    while let Some(len) = u64_at(bytes, pos + 1) {
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|l| (pos + 9).checked_add(l))
            .filter(|&e| e <= bytes.len())
        else {
            break; // cut short: the reader reports it
        };
        if bytes[pos] == 0x06 {
            let body = &bytes[pos + 9..end];
            let uncompressed = u64_at(body, 16).unwrap_or(u64::MAX);
            let compressed = body.len() as u64;
            if uncompressed > MAX_CHUNK_BYTES
                || uncompressed > compressed.saturating_mul(MAX_CHUNK_EXPANSION).max(1 << 20)
            {
                return (
                    &bytes[..pos],
                    Some(format!(
                        "a chunk at byte {pos} declares {uncompressed} bytes uncompressed from {compressed}: damaged"
                    )),
                );
            }
        }
        pos = end;
    }
    (bytes, None)
}

/// The records of an MCAP file held in memory, chunks flattened (as `mcap::read::ChunkFlattener`, with a bound
/// on every record's length).
struct BoundedRecords<'a> {
    buf: &'a [u8],
    reader: mcap::sans_io::LinearReader,
}

impl<'a> Iterator for BoundedRecords<'a> {
    type Item = Result<mcap::records::Record<'a>, mcap::McapError>;

    fn next(&mut self) -> Option<Self::Item> {
        use mcap::sans_io::LinearReadEvent;
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let n = need.min(self.buf.len());
                    self.reader.insert(n).copy_from_slice(&self.buf[..n]);
                    self.reader.notify_read(n);
                    self.buf = &self.buf[n..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    return Some(mcap::parse_record(opcode, data).map(|r| r.into_owned()))
                }
                Err(e) => return Some(Err(e)),
            }
        }
        None
    }
}

/// As [`read`], from the file's bytes. Never panics, whatever the bytes.
pub fn read_bytes(bytes: &[u8]) -> Result<Recording, String> {
    let mut rec = Recording {
        scene: None,
        messages: Vec::new(),
        attachments: Vec::new(),
        truncated: None,
    };
    let (bytes, damaged) = plausible_prefix(bytes);
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    // The records of the file with those of its chunks, every record's declared length bounded (a damaged
    // length would otherwise be allocated before it is found to be short).
    let limit = bytes
        .len()
        .saturating_mul(64)
        .clamp(4 << 20, MAX_CHUNK_BYTES as usize);
    let reader = BoundedRecords {
        buf: bytes,
        reader: mcap::sans_io::LinearReader::new_with_options(
            mcap::sans_io::LinearReaderOptions::default()
                .with_skip_end_magic(true)
                .with_record_length_limit(limit),
        ),
    };
    for (k, r) in reader.enumerate() {
        match r {
            Err(e) if k == 0 => return Err(format!("not an MCAP file: {e}")),
            Ok(mcap::records::Record::Channel(c)) => {
                topics.insert(c.id, c.topic.clone());
            }
            Ok(mcap::records::Record::Message { header, data }) => {
                let topic = topics
                    .get(&header.channel_id)
                    .cloned()
                    .unwrap_or_else(|| format!("<channel {}>", header.channel_id));
                rec.messages.push(Recorded {
                    topic,
                    log_time_ns: header.log_time,
                    data: data.into_owned(),
                });
            }
            Ok(mcap::records::Record::Metadata(m)) if m.name == SCENE_METADATA => {
                let g = |k: &str| m.metadata.get(k).cloned().unwrap_or_default();
                rec.scene = Some(RecordedScene {
                    source: g("source"),
                    text: g("text"),
                    overrides: serde_json::from_str(&g("overrides")).unwrap_or_default(),
                    fingerprint: g("fingerprint"),
                    id: g("id"),
                    mode: g("mode"),
                    version: g("version"),
                });
            }
            Ok(mcap::records::Record::Attachment { header, data, .. }) => {
                rec.attachments.push((header.name, data.into_owned()));
            }
            Ok(mcap::records::Record::DataEnd(_)) => break,
            Ok(_) => {}
            Err(e) => {
                rec.truncated = Some(e.to_string());
                break;
            }
        }
    }
    if let Some(d) = damaged {
        rec.truncated.get_or_insert(d);
    }
    Ok(rec)
}
