//! What a read that stopped before the end of its file says ([`Truncation`]): a file cut short
//! (a logger that lost power, a copy cut short), an MCAP log cut in its closing magic, or one
//! whose reading stopped at a damaged record length; the readers return what came before.

/// Why a read stopped before the end of its file ([`Truncation::kind`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum TruncationKind {
    /// The file ends inside a record (MCAP) or row (CSV), or between two records before the
    /// footer: it was cut short.
    Cut,
    /// MCAP: the file ends inside its closing magic bytes, after a complete footer: every
    /// record was read.
    ClosingMagic,
    /// MCAP: a record claims more bytes than the file holds, in a file that is not short (it
    /// ends with a complete footer and closing magic, `ends_complete`), or claims more than any
    /// record may have after the data section: its length field is damaged. The read stops
    /// there.
    DamagedLength {
        /// The file ends with a complete footer and closing magic.
        ends_complete: bool,
    },
}

/// A recording that stops before its end (a logger that lost power on site, a copy cut short),
/// or whose reading stopped at a damaged record: the readers return everything up to the last
/// complete record (MCAP) or row (CSV), and this.
#[derive(Debug, Clone, PartialEq)]
pub struct Truncation {
    /// Cut short, cut in its closing magic, or a damaged length.
    pub kind: TruncationKind,
    /// MCAP: the data section was read in full (the read stopped after its Data End record, in
    /// the summary or the footer, which the reader does not need); false for CSV.
    pub data_complete: bool,
    /// Bytes at the end of the file that could not be read: the torn record or row.
    pub bytes_unread: u64,
    /// MCAP: the bytes the torn record lacks by its own length field (`None` when even its
    /// length is cut off, when the file ends between records, and for CSV).
    pub bytes_missing: Option<u64>,
    /// Where the readable part ends, e.g. ``byte 6830012 (a chunk record)`` or ``line 38403``.
    pub at: String,
    /// Time of the last sample read, s on the recording's axis (`None` when nothing was read).
    pub last_complete_s: Option<f64>,
    /// MCAP: the torn chunk's last message time (its `message_end_time`, a log time), s on the
    /// recording's axis, when the chunk's header survived: the data lost runs up to about here.
    pub lost_until_s: Option<f64>,
}

impl Truncation {
    /// `truncated`, or `damaged` for a damaged record length: the word a listing labels it with.
    pub fn what(&self) -> &'static str {
        match self.kind {
            TruncationKind::DamagedLength { .. } => "damaged",
            _ => "truncated",
        }
    }
}

impl std::fmt::Display for Truncation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let last = |f: &mut std::fmt::Formatter<'_>| match self.last_complete_s {
            Some(t) => write!(f, "read up to the last complete record, t = {t:.4} s"),
            None => write!(f, "no complete sample before it"),
        };
        match self.kind {
            TruncationKind::ClosingMagic => {
                write!(
                    f,
                    "the file is truncated at {}; every record before it is complete and was read",
                    self.at
                )?;
                if let Some(t) = self.last_complete_s {
                    write!(f, ", up to t = {t:.4} s")?;
                }
                return Ok(());
            }
            TruncationKind::DamagedLength { ends_complete } => {
                write!(
                    f,
                    "the file is damaged at {}: its length field claims ",
                    self.at
                )?;
                match self.bytes_missing {
                    Some(m) => write!(f, "{m} bytes more than the file holds")?,
                    None => write!(f, "more bytes than the file holds")?,
                }
                if ends_complete {
                    write!(
                        f,
                        ", but the file ends with its footer and closing magic, so it is not \
                         short: the length is damaged"
                    )?;
                }
                if self.data_complete {
                    return write!(
                        f,
                        "; the data section before it is complete and was read in full (a \
                         linear scan: the summary and its index are not needed)"
                    );
                }
                write!(f, "; ")?;
                last(f)?;
                return write!(f, "; the records after it are not read");
            }
            TruncationKind::Cut => {}
        }
        write!(
            f,
            "the file is truncated at {}: the last {} bytes are an incomplete record",
            self.at, self.bytes_unread
        )?;
        if let Some(m) = self.bytes_missing {
            write!(f, " ({m} bytes of it are missing)")?;
        }
        write!(f, "; ")?;
        last(f)?;
        if let (Some(to), Some(from)) = (self.lost_until_s, self.last_complete_s) {
            if to > from {
                write!(
                    f,
                    "; about {:.3} s of data after it are lost (up to t = {to:.4} s)",
                    to - from
                )?;
            }
        }
        if self.data_complete {
            write!(
                f,
                "; the data section is complete (the cut is in the summary after it, which is \
                 not needed)"
            )?;
        }
        Ok(())
    }
}
