//! [`McapReadError`]: what is wrong with an MCAP log, with the file, offset, topic or message
//! in every message.

// The error type carries file, topic, schema and field names by value; error paths are cold.
#![allow(clippy::result_large_err)]

use crate::IoError;

/// What is wrong with an MCAP log.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum McapReadError {
    /// The file cannot be opened or mapped.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// What the operating system said.
        #[source]
        source: IoError,
    },
    /// The file stops in the middle (a logger that was killed, an incomplete copy).
    #[error("{file}: truncated MCAP: {message} (the file ends in the middle of a record; was the logger stopped cleanly?)")]
    Truncated {
        /// The file, as given.
        file: String,
        /// What the MCAP parser or decoder said.
        message: String,
    },
    /// A text file (a CSV export, say) given with an MCAP layout.
    #[error("{file}: not an MCAP file but text (it starts with `{head}`), and the layout `{layout}` has source = \"mcap\": for a CSV export use a layout with source = \"csv\" and its columns")]
    TextNotMcap {
        /// The file, as given.
        file: String,
        /// The layout file, which says source = "mcap".
        layout: String,
        /// The file's first line.
        head: String,
    },
    /// Not an MCAP file, or a broken record.
    #[error("{file}: not a readable MCAP file: {message}")]
    Format {
        /// The file, as given.
        file: String,
        /// What the MCAP parser or decoder said.
        message: String,
    },
    /// A topic the layout names is not in the file.
    #[error(
        "{file}: no topic `{topic}` (the layout's {key}; topics in the file: {available}){torn}"
    )]
    MissingTopic {
        /// The file, as given.
        file: String,
        /// The topic.
        topic: String,
        /// The layout key that names the topic.
        key: String,
        /// The topics in the file, comma-separated.
        available: String,
        /// Empty, or `; the file is truncated at ...` when the topic may be in the lost part.
        torn: String,
    },
    /// The topic's schema or encoding does not carry the field the layout asks for.
    #[error("{file}: topic `{topic}` has schema `{schema}` in encoding `{encoding}`, but field `{field}` needs {expected}")]
    WrongSchema {
        /// The file, as given.
        file: String,
        /// The topic.
        topic: String,
        /// The topic's schema name.
        schema: String,
        /// The topic's message encoding.
        encoding: String,
        /// The layout's field.
        field: String,
        /// What the field needs.
        expected: String,
    },
    /// A message that does not decode.
    #[error("{file}: topic `{topic}`, message {index} (log_time {log_time_ns} ns): {message}")]
    BadMessage {
        /// The file, as given.
        file: String,
        /// The topic.
        topic: String,
        /// The message's number on its topic, 0-based.
        index: usize,
        /// The message's log time, ns.
        log_time_ns: u64,
        /// What the MCAP parser or decoder said.
        message: String,
    },
    /// Two samples of one topic at one time.
    #[error("{file}: topic `{topic}`: two samples at {t_ns} ns (time must increase strictly)")]
    DuplicateTime {
        /// The file, as given.
        file: String,
        /// The topic.
        topic: String,
        /// The time, ns.
        t_ns: i64,
    },
    /// A chunk whose records do not have the CRC stored in it (a damaged file).
    #[error("{file}: the chunk at byte {offset} (messages {start_ns} .. {end_ns} ns) is damaged: chunk CRC failed (expected {expected:08X}, got {actual:08X})")]
    ChunkCrc {
        /// The file, as given.
        file: String,
        /// Byte offset of the chunk in the file.
        offset: u64,
        /// Log time of the chunk's first message, ns.
        start_ns: u64,
        /// Log time of its last message, ns.
        end_ns: u64,
        /// The CRC stored in the chunk.
        expected: u32,
        /// The CRC computed.
        actual: u32,
    },
    /// The layout names a topic with no messages.
    #[error("{file}: topic `{topic}` has no messages{torn}")]
    Empty {
        /// The file, as given.
        file: String,
        /// The topic.
        topic: String,
        /// Empty, or `; the file is truncated at ...` when its messages may be in the lost part.
        torn: String,
    },
}
