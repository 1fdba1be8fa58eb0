//! The record walk under both MCAP passes (the reader's and inspect's): top-level records cut
//! with checked lengths, chunks decompressed with a size bound and their CRCs checked, and where
//! a file that stops early stopped ([`Torn`]: cut short, cut in its closing magic, or a damaged
//! length). Never the summary or its index: a linear scan reads a truncated log too.

// The error type carries file, topic, schema and field names by value; error paths are cold.
#![allow(clippy::result_large_err)]

use super::{map_mcap_error, ns_i64, truncate, McapReadError};
use crate::recording::TruncationKind;

/// Chunks larger than this uncompressed are refused (the ROS 2 logger writes about 1 MiB).
pub const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// A message with its channel's facts.
pub(crate) struct Msg<'a> {
    pub topic: &'a str,
    pub schema: &'a str,
    pub encoding: &'a str,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: &'a [u8],
}

pub(crate) struct ChannelMeta {
    pub topic: String,
    pub schema: String,
    pub encoding: String,
}

/// What a pass over the file found besides the messages.
#[derive(Default)]
pub(crate) struct Channels {
    schemas: std::collections::HashMap<u16, String>,
    pub channels: std::collections::HashMap<u16, ChannelMeta>,
    /// `name.key` / value of every metadata record.
    pub metadata: Vec<(String, String)>,
    /// Where the file stops, when it stops before its footer (truncated).
    pub torn: Option<Torn>,
}

/// Top-level records longer than this are refused as corrupt (not taken for a torn record at
/// the end of the file): a chunk is at most [`MAX_CHUNK_BYTES`] uncompressed.
pub const MAX_RECORD_BYTES: u64 = 2 * MAX_CHUNK_BYTES;

/// The records [`walk_messages`] parses: footer, schema, channel, message, chunk, metadata
/// (the others are skipped by their length).
const USED_OPCODES: [u8; 6] = [0x02, 0x03, 0x04, 0x05, 0x06, 0x0C];

/// Opcodes of the records [`walk_messages`] looks for by number.
const FOOTER: u8 = 0x02;
const DATA_END: u8 = 0x0F;

/// The footer record's size (opcode, length, 20 bytes of body) and the closing magic's.
const FOOTER_AND_MAGIC: usize = 9 + 20 + 8;

/// True when `data` ends with a complete footer record and the closing magic bytes: a file that
/// was written to its end and not cut afterwards.
fn ends_complete(data: &[u8]) -> bool {
    let Some(tail) = data
        .len()
        .checked_sub(FOOTER_AND_MAGIC)
        .map(|at| &data[at..])
    else {
        return false;
    };
    tail[0] == FOOTER && tail[1..9] == 20u64.to_le_bytes() && tail.ends_with(::mcap::MAGIC)
}

/// Where a read stops before the end of the file ([`walk_messages`]): a truncated file, its
/// closing magic cut, or a damaged record length.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Torn {
    /// Cut short, cut in the closing magic, or a damaged length.
    pub kind: crate::recording::TruncationKind,
    /// The read stopped after the Data End record: every message was read.
    pub data_complete: bool,
    /// Byte offset of the first byte not read (the torn record's opcode, or the end).
    pub offset: u64,
    /// Bytes from there to the end of the file.
    pub bytes_unread: u64,
    /// Bytes the torn record lacks by its length field.
    pub bytes_missing: Option<u64>,
    /// The torn record's opcode, when it is in the file.
    pub opcode: Option<u8>,
    /// The torn chunk's `message_end_time` (log time, ns), when its header is in the file.
    pub lost_until_log_ns: Option<u64>,
}

impl Torn {
    /// The reader-neutral note, times relative to `origin_ns` (`last_ns`: the last sample read).
    pub(crate) fn note(&self, origin_ns: i64, last_ns: Option<i64>) -> crate::Truncation {
        let rel = |t: i64| (t as i128 - origin_ns as i128) as f64 * 1e-9;
        let section = if self.data_complete {
            ", in the summary section"
        } else {
            ""
        };
        let what = match self.opcode {
            _ if self.kind == crate::recording::TruncationKind::ClosingMagic => format!(
                " (the closing magic bytes, {} of {})",
                self.bytes_unread,
                ::mcap::MAGIC.len()
            ),
            Some(0x06) => " (a chunk record)".to_string(),
            Some(op) => format!(" (a record with opcode {op:#04x}{section})"),
            None if self.bytes_unread == 0 => {
                " (after a complete record, without the footer)".to_string()
            }
            None => " (a record header)".to_string(),
        };
        crate::Truncation {
            kind: self.kind,
            data_complete: self.data_complete,
            bytes_unread: self.bytes_unread,
            bytes_missing: self.bytes_missing,
            at: format!("byte {}{what}", self.offset),
            last_complete_s: last_ns.map(rel),
            lost_until_s: self.lost_until_log_ns.map(|t| rel(ns_i64(t))),
        }
    }
}

/// Calls `f` on every message of the file, in file order, chunks decompressed and their CRCs
/// checked; returns the channels, the metadata records and, for a file that stops before its
/// footer, where it stops ([`Channels::torn`]).
///
/// Not `mcap::MessageStream`, `mcap::read::LinearReader` nor `mcap::Summary::read`: on corrupt
/// input the crate's record readers run without a record length limit, and a huge record length
/// overflows (or underflows) their arithmetic (a panic with overflow checks, a slice-index panic
/// without); and they refuse a truncated file outright.
/// Here the records are cut with checked lengths (at most [`MAX_RECORD_BYTES`], else an error),
/// those it uses ([`USED_OPCODES`]) parsed by `mcap::parse_record`; chunks are decompressed with a size bound
/// ([`MAX_CHUNK_BYTES`]) and their records' CRC-32 compared with the chunk's `uncompressed_crc`
/// (0 means "not computed" in the MCAP spec and is accepted). A record that runs past the end
/// of the file (a logger that lost power tears its last chunk) ends the walk: everything before
/// it is read, and [`Torn`] says what was not. The summary is never needed (a linear scan).
pub(crate) fn walk_messages(
    data: &[u8],
    file: &str,
    mut f: impl FnMut(&Msg) -> Result<(), McapReadError>,
) -> Result<Channels, McapReadError> {
    let format = |message: String| McapReadError::Format {
        file: file.to_string(),
        message,
    };
    if !data.starts_with(::mcap::MAGIC) {
        return Err(format(
            "does not start with the MCAP magic bytes".to_string(),
        ));
    }
    let mut channels = Channels::default();
    let mut pos = ::mcap::MAGIC.len();
    // A record that claims more than the file holds is a torn last record only in a file that
    // is short: one that ends with its footer and closing magic has a damaged length there.
    let complete = ends_complete(data);
    // After the Data End record comes the summary (copies of the schemas and channels, the
    // indexes, the statistics): not needed, so not parsed, and damage there loses no data.
    let mut data_ended = false;
    loop {
        let rest = &data[pos..];
        let torn = |bytes_missing: Option<u64>, opcode: Option<u8>, lost: Option<u64>| Torn {
            kind: TruncationKind::Cut,
            data_complete: data_ended,
            offset: pos as u64,
            bytes_unread: rest.len() as u64,
            bytes_missing,
            opcode,
            lost_until_log_ns: lost,
        };
        let Some((&[opcode], after)) = rest.split_first_chunk::<1>() else {
            channels.torn = Some(torn(None, None, None));
            break;
        };
        let Some((len, after)) = after.split_first_chunk::<8>() else {
            channels.torn = Some(torn(None, Some(opcode), None));
            break;
        };
        let len = u64::from_le_bytes(*len);
        let past_end = len > after.len() as u64;
        let too_long = len > MAX_RECORD_BYTES;
        if too_long && !data_ended {
            return Err(format(format!(
                "the record at byte {pos} (opcode {opcode:#04x}) claims {len} bytes (more than {MAX_RECORD_BYTES}): the file is damaged"
            )));
        }
        if (past_end && complete) || too_long {
            let lost = (opcode == ::mcap::records::op::CHUNK)
                .then(|| after.get(8..16))
                .flatten()
                .map(|b| u64::from_le_bytes(b.try_into().unwrap_or_default()));
            channels.torn = Some(Torn {
                kind: TruncationKind::DamagedLength {
                    ends_complete: complete,
                },
                ..torn(Some(len - after.len() as u64), Some(opcode), lost)
            });
            break;
        }
        let Some(body) = after.get(..len as usize) else {
            // Runs past the end of the file: the torn last record.
            let lost = (opcode == ::mcap::records::op::CHUNK)
                .then(|| after.get(8..16))
                .flatten()
                .map(|b| u64::from_le_bytes(b.try_into().unwrap_or_default()));
            channels.torn = Some(torn(Some(len - after.len() as u64), Some(opcode), lost));
            break;
        };
        let offset = pos;
        pos += 9 + body.len();
        if opcode == DATA_END {
            data_ended = true;
        }
        if !USED_OPCODES.contains(&opcode) || (data_ended && opcode != FOOTER) {
            // Attachments, indexes, statistics, summary offsets, data end, the summary: not
            // needed, and not parsed (mcap's attachment parser panics on a short body).
            continue;
        }
        let record = ::mcap::parse_record(opcode, body).map_err(|e| {
            format(format!(
                "the record at byte {offset} (opcode {opcode:#04x}): {e}"
            ))
        })?;
        match record {
            ::mcap::records::Record::Footer(_) => {
                let tail = &data[pos..];
                if tail != ::mcap::MAGIC {
                    if !::mcap::MAGIC.starts_with(tail) {
                        return Err(format(format!(
                            "{} bytes after the footer at byte {offset} (expected the closing magic bytes)",
                            tail.len()
                        )));
                    }
                    // A copy cut short by a few bytes: every record is there.
                    channels.torn = Some(Torn {
                        kind: TruncationKind::ClosingMagic,
                        data_complete: true,
                        offset: pos as u64,
                        bytes_unread: tail.len() as u64,
                        bytes_missing: Some((::mcap::MAGIC.len() - tail.len()) as u64),
                        opcode: None,
                        lost_until_log_ns: None,
                    });
                }
                break;
            }
            ::mcap::records::Record::Chunk { header, data } => {
                let bytes = decompress_chunk(file, &header, &data)?;
                if header.uncompressed_crc != 0 {
                    let actual = crc32fast::hash(&bytes);
                    if actual != header.uncompressed_crc {
                        return Err(McapReadError::ChunkCrc {
                            file: file.to_string(),
                            offset: offset as u64,
                            start_ns: header.message_start_time,
                            end_ns: header.message_end_time,
                            expected: header.uncompressed_crc,
                            actual,
                        });
                    }
                }
                walk_chunk(file, &header, &bytes, &mut channels, &mut f)?;
            }
            other => on_record(file, &mut channels, other, &mut f)?,
        }
    }
    Ok(channels)
}

/// The records of a decompressed chunk, cut with checked lengths.
fn walk_chunk(
    file: &str,
    header: &::mcap::records::ChunkHeader,
    bytes: &[u8],
    channels: &mut Channels,
    f: &mut impl FnMut(&Msg) -> Result<(), McapReadError>,
) -> Result<(), McapReadError> {
    let format = |message: String| McapReadError::Format {
        file: file.to_string(),
        message,
    };
    let mut rest: &[u8] = bytes;
    while let Some((&[opcode], after)) = rest.split_first_chunk::<1>() {
        let Some((len, after)) = after.split_first_chunk::<8>() else {
            return Err(format(format!(
                "a chunk (messages from {} ns) ends inside a record header",
                header.message_start_time
            )));
        };
        let len = u64::from_le_bytes(*len);
        let Some(body) = usize::try_from(len).ok().and_then(|l| after.get(..l)) else {
            return Err(format(format!(
                "a record of {len} bytes (opcode {opcode:#04x}) runs past the end of its chunk ({} bytes left)",
                after.len()
            )));
        };
        rest = &after[body.len()..];
        if !USED_OPCODES.contains(&opcode) {
            continue;
        }
        let inner = ::mcap::parse_record(opcode, body).map_err(|e| map_mcap_error(file, e))?;
        if matches!(inner, ::mcap::records::Record::Chunk { .. }) {
            return Err(format("a chunk inside a chunk".to_string()));
        }
        on_record(file, channels, inner, f)?;
    }
    Ok(())
}

/// Keeps schemas and channels; hands messages to `f`.
fn on_record(
    file: &str,
    channels: &mut Channels,
    record: ::mcap::records::Record<'_>,
    f: &mut impl FnMut(&Msg) -> Result<(), McapReadError>,
) -> Result<(), McapReadError> {
    use ::mcap::records::Record;
    let format = |message: String| McapReadError::Format {
        file: file.to_string(),
        message,
    };
    match record {
        Record::Schema { header, .. } => {
            channels.schemas.insert(header.id, header.name);
        }
        Record::Channel(c) => {
            let schema = if c.schema_id == 0 {
                String::new()
            } else {
                channels.schemas.get(&c.schema_id).cloned().ok_or_else(|| {
                    format(format!(
                        "channel {} (`{}`) names schema {}, which is not defined before it",
                        c.id,
                        truncate(&c.topic),
                        c.schema_id
                    ))
                })?
            };
            channels.channels.insert(
                c.id,
                ChannelMeta {
                    topic: c.topic,
                    schema,
                    encoding: c.message_encoding,
                },
            );
        }
        Record::Message { header, data } => {
            let meta = channels.channels.get(&header.channel_id).ok_or_else(|| {
                format(format!(
                    "a message (log_time {} ns) on channel {}, which is not defined before it",
                    header.log_time, header.channel_id
                ))
            })?;
            f(&Msg {
                topic: &meta.topic,
                schema: &meta.schema,
                encoding: &meta.encoding,
                log_time: header.log_time,
                publish_time: header.publish_time,
                data: &data,
            })?;
        }
        Record::Metadata(m) => {
            for (k, v) in m.metadata {
                channels.metadata.push((format!("{}.{}", m.name, k), v));
            }
        }
        _ => {}
    }
    Ok(())
}

/// A chunk's records, decompressed (bounded by its header's `uncompressed_size`).
fn decompress_chunk<'a>(
    file: &str,
    header: &::mcap::records::ChunkHeader,
    data: &'a [u8],
) -> Result<std::borrow::Cow<'a, [u8]>, McapReadError> {
    use std::io::Read;
    let format = |message: String| McapReadError::Format {
        file: file.to_string(),
        message,
    };
    let size = header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Err(format(format!(
            "a chunk of {size} bytes uncompressed (more than {MAX_CHUNK_BYTES})"
        )));
    }
    let out = match header.compression.as_str() {
        "" => return Ok(std::borrow::Cow::Borrowed(data)),
        "zstd" => zstd::bulk::decompress(data, size as usize)
            .map_err(|e| format(format!("a zstd chunk does not decompress: {e}")))?,
        "lz4" => {
            let mut out = Vec::new();
            lz4::Decoder::new(data)
                .and_then(|d| d.take(size + 1).read_to_end(&mut out))
                .map_err(|e| format(format!("an lz4 chunk does not decompress: {e}")))?;
            out
        }
        other => {
            return Err(format(format!(
                "chunk compression `{}` (expected zstd, lz4 or none)",
                truncate(other)
            )))
        }
    };
    if out.len() as u64 != size {
        return Err(format(format!(
            "a chunk decompresses to {} bytes, but its header says {size}",
            out.len()
        )));
    }
    Ok(std::borrow::Cow::Owned(out))
}
