//! Every crash the fuzz targets (`fuzz/`, `fuzz/run.sh`) found, kept as a regression test: the
//! inputs in `tests/data/fuzz/` run through the same entry points as the targets
//! (`field_io::fuzzing`), which must return (an error is fine) and never panic. A file's name
//! starts with its target: `layout_toml-`, `csv-` or `mcap-`; a large one is kept
//! zstd-compressed (`.zst`, unpacked here before it runs).

use std::path::PathBuf;

use field_io::fuzzing;

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz")
}

/// A kept reproducer, unpacked if it is `.zst`.
fn read(name: &str) -> Vec<u8> {
    let bytes = std::fs::read(data_dir().join(name)).unwrap();
    if name.ends_with(".zst") {
        zstd::decode_all(bytes.as_slice()).unwrap()
    } else {
        bytes
    }
}

/// Runs one reproducer through its target; returns the reader's verdict as text.
fn run(name: &str, bytes: &[u8]) -> String {
    if name.starts_with("layout_toml-") {
        format!("{:?}", fuzzing::layout_toml(bytes).map(|_| ()))
    } else if name.starts_with("csv-") {
        format!("{:?}", fuzzing::csv(bytes).map(|r| r.series.len()))
    } else if name.starts_with("mcap-") {
        match fuzzing::mcap(bytes) {
            Ok(r) => format!("Ok({})", r.series.len()),
            Err(e) => format!("Err({e})"),
        }
    } else {
        panic!("{name}: a reproducer's name starts with its target (layout_toml-, csv-, mcap-)");
    }
}

#[test]
fn every_kept_reproducer_returns_without_panicking() {
    let mut names: Vec<String> = std::fs::read_dir(data_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert!(!names.is_empty());
    for name in names {
        let bytes = read(&name);
        let verdict = run(&name, &bytes);
        println!("{name}: {verdict}");
    }
}

/// MCAP magic and a header record (profile "", library "").
fn mcap_start() -> Vec<u8> {
    let mut b = b"\x89MCAP0\r\n".to_vec();
    b.push(0x01);
    b.extend_from_slice(&8u64.to_le_bytes());
    b.extend_from_slice(&[0u8; 8]);
    b
}

#[test]
fn mcap_record_with_a_length_near_u64_max_is_an_error_not_a_panic() {
    // Found by the mcap target (tests/data/fuzz/mcap-record-length-overflow.mcap): a record whose
    // length is u64::MAX made the mcap crate's MessageStream compute 9 + len (overflow). The
    // reader now walks the records itself with lengths bounded by the file.
    let mut b = mcap_start();
    b.push(0xff);
    b.extend_from_slice(&u64::MAX.to_le_bytes());
    b.extend_from_slice(&[0u8; 16]);
    let e = fuzzing::mcap(&b).unwrap_err().to_string();
    assert!(e.starts_with("fuzz.mcap: not a readable MCAP file"), "{e}");
    let kept = read("mcap-record-length-overflow.mcap");
    let e = fuzzing::mcap(&kept).unwrap_err().to_string();
    assert!(e.starts_with("fuzz.mcap:"), "{e}");
}

#[test]
fn mcap_chunk_records_are_cut_with_checked_lengths() {
    // An uncompressed chunk whose one record claims more bytes than the chunk holds.
    let mut chunk = Vec::new();
    chunk.extend_from_slice(&0u64.to_le_bytes()); // message_start_time
    chunk.extend_from_slice(&0u64.to_le_bytes()); // message_end_time
    let records: Vec<u8> = [0x05u8]
        .into_iter()
        .chain(1000u64.to_le_bytes())
        .chain([0u8; 4])
        .collect();
    chunk.extend_from_slice(&(records.len() as u64).to_le_bytes()); // uncompressed_size
    chunk.extend_from_slice(&0u32.to_le_bytes()); // uncompressed_crc
    chunk.extend_from_slice(&0u32.to_le_bytes()); // compression ""
    chunk.extend_from_slice(&(records.len() as u64).to_le_bytes()); // compressed_size
    chunk.extend_from_slice(&records);
    let mut b = mcap_start();
    b.push(0x06);
    b.extend_from_slice(&(chunk.len() as u64).to_le_bytes());
    b.extend_from_slice(&chunk);
    let e = fuzzing::mcap(&b).unwrap_err().to_string();
    assert!(
        e.contains(
            "a record of 1000 bytes (opcode 0x05) runs past the end of its chunk (4 bytes left)"
        ),
        "{e}"
    );
    // A zstd chunk that claims 2 GiB uncompressed is refused before anything is allocated.
    let mut big = b.clone();
    let at = 8 + 17 + 9 + 16; // magic, header record, chunk opcode+len, the two times
    big[at..at + 8].copy_from_slice(&(2u64 << 30).to_le_bytes());
    let e = fuzzing::mcap(&big).unwrap_err().to_string();
    assert!(
        e.contains("a chunk of 2147483648 bytes uncompressed"),
        "{e}"
    );
}

#[test]
fn mcap_json_time_beyond_i64_nanoseconds_is_an_error_not_a_panic() {
    // Found by the mcap target (tests/data/fuzz/mcap-json-time-overflow.mcap.zst): a proximity
    // sample with "t": 17835020675502101.00 (a mutated digit) overflowed t * 1e9 in i64.
    // Since chunk CRCs are checked (issue 12), the mutated chunk is caught by its CRC first; with
    // the chunks' CRCs set to 0 ("not computed", MCAP spec) the time field is reached as before.
    let mut b = read("mcap-json-time-overflow.mcap.zst");
    let e = fuzzing::mcap(&b).unwrap_err().to_string();
    assert!(
        e.starts_with("fuzz.mcap: the chunk at byte 17745 ")
            && e.contains("chunk CRC failed (expected 368004EB, got D5DBE3EF)"),
        "{e}"
    );
    let mut pos = 8;
    while pos + 9 <= b.len() {
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if b[pos] == 0x06 {
            // After the opcode and length: start and end times, uncompressed size, then the CRC.
            let crc_at = pos + 9 + 24;
            b[crc_at..crc_at + 4].copy_from_slice(&[0; 4]);
        }
        pos += 9 + len;
    }
    let e = fuzzing::mcap(&b).unwrap_err().to_string();
    assert!(
        e.contains("time field `t` = 17835020675502100 is not a Unix time in seconds (expected within ±9.2e9 s)"),
        "{e}"
    );
}

#[test]
fn times_far_apart_are_errors_not_overflows() {
    // Not found by the fuzzer yet, but the same arithmetic: CSV times at the ends of the i64
    // nanosecond range, and a time column whose jumps would need a huge common axis.
    let head = "Zeit;BP_VL_X;BP_VL_Z;BP_VR_X;BP_VR_Z;BP_HL_X;BP_HL_Z;BP_HR_X;BP_HR_Z;Rahmen_X;Rahmen_Z;Ini_1;Ini_2;Ini_3;Ini_4;Kraftmessdose\r\n\
                s;g;g;g;g;g;g;g;g;g;g;V;V;V;V;kN\r\n";
    let row = |t: &str| format!("{t};0;1;0;1;0;1;0;1;0;1;0,5;0,5;0,5;0,5;2,5\r\n");
    let csv = |times: &[&str]| {
        let mut b = vec![0u8];
        b.extend_from_slice(head.as_bytes());
        for t in times {
            b.extend_from_slice(row(t).as_bytes());
        }
        fuzzing::csv(&b).unwrap_err().to_string()
    };
    let e = csv(&["-9000000000", "9000000000"]);
    assert_eq!(e, "fuzz.csv: the signals span more than 292 years");
    let e = csv(&["-1e300", "0"]);
    assert!(e.contains("expected a time within ±9.2e9 s"), "{e}");
    let e = csv(&["0", "0,0003125", "0,000625", "1000000"]);
    assert!(e.contains("the common time axis would need"), "{e}");
}

#[test]
fn mcap_summary_with_a_corrupt_chunk_is_not_read_by_the_panicking_summary_reader() {
    // Found by the mcap target (tests/data/fuzz/mcap-summary-chunk-underflow.mcap.zst):
    // mcap::Summary::read underflowed `compressed_remaining -= 9 + len` in its chunk reader. The
    // reader no longer reads the summary; channels and metadata come from its single pass.
    let e = fuzzing::mcap(&read("mcap-summary-chunk-underflow.mcap.zst"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("fuzz.mcap: not a readable MCAP file:"), "{e}");
}

#[test]
fn mcap_attachment_with_a_short_body_is_skipped_not_a_panic() {
    // Found by the mcap target after issue 12 (tests/data/fuzz/mcap-attachment-short-body.mcap):
    // mcap::parse_record slices an attachment's body as `[header_len..len - 4]`, which panics
    // when the body is shorter than its header and CRC ("slice index starts at 32 but ends at
    // 29"). The reader's own record walk reached it; it now skips the records it does not use.
    let mut b = mcap_start();
    b.push(0x09);
    b.extend_from_slice(&33u64.to_le_bytes());
    b.extend_from_slice(&[0u8; 33]); // times, empty name and media type, data_len 0, 1 byte
    let e = fuzzing::mcap(&b).unwrap_err().to_string();
    assert!(e.starts_with("fuzz.mcap: no topic `"), "{e}");
    let kept = read("mcap-attachment-short-body.mcap");
    let e = fuzzing::mcap(&kept).unwrap_err().to_string();
    assert!(e.starts_with("fuzz.mcap:"), "{e}");
}
