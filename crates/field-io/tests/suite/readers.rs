//! Reader tests on fixtures built in memory: every error case checks its message.

use std::collections::BTreeMap;
use std::io::Cursor;

use field_io::csv::CsvReader;
use field_io::mcap::McapReader;
use field_io::{Error, Layout, Reader, Recording};

/// The layout unit tests' CSV layout (`tests/data/csv_layout.toml`, also `src/layout.rs`'s), as
/// the export below needs it: time column `Zeit`, the frame sensor mounted upside down, no ring
/// offset, the load cell's unit from the units row.
fn csv_layout_text() -> String {
    let text = include_str!("../data/csv_layout.toml")
        .replace("time_column = \"t\"", "time_column = \"Zeit\"")
        .replace(
            "vertical = { column = \"F_Z\", unit = \"g\" }",
            "vertical = { column = \"F_Z\", sign = -1 }",
        )
        .replace("offset_deg = 10.0", "offset_deg = 0.0")
        .replace("column = \"LC\"\nunit = \"kN\"\n", "column = \"LC\"\n");
    assert!(
        text.contains("\"Zeit\"") && text.contains("sign = -1") && !text.contains("kN"),
        "tests/data/csv_layout.toml changed: {text}"
    );
    text
}

const CSV_OK: &str = "Zeit;A_Z;B_Z;C_Z;F_Z;P1;LC;extra\r\n\
s;g;g;g;g;V;kN;-\r\n\
0,0000;1,0;1,0;1,0;-1,0;0,5;2,5;x\r\n\
0,0005;1,1;;1,0;-1,0;0,6;2,6;x\r\n\
0,0010;1,2;1,0;1,0;-1,0;0,7;2,7;x\r\n";

fn csv_layout() -> Layout {
    Layout::from_toml_str(&csv_layout_text(), "t.toml").unwrap()
}

fn read_csv(text: &str) -> Result<Recording, Error> {
    let l = csv_layout();
    let raw = CsvReader::new(text.as_bytes(), "rec.csv").read(&l)?;
    Recording::assemble(raw, &l, "rec.csv")
}

fn csv_err(text: &str) -> String {
    read_csv(text).unwrap_err().to_string()
}

#[test]
fn csv_reads_decimal_comma_crlf_units_gaps_and_signs() {
    let r = read_csv(CSV_OK).unwrap();
    assert_eq!(r.series.time_s(), &[0.0, 0.0005, 0.001]);
    let a = r.series.values("A.up").unwrap();
    assert!((a[2] - 1.2 * 9.80665).abs() < 1e-12);
    assert!(r.series.values("B.up").unwrap()[1].is_nan());
    assert!(
        (r.series.values("F.up").unwrap()[0] - 9.80665).abs() < 1e-12,
        "sign = -1"
    );
    assert_eq!(r.series.values("load_cell").unwrap()[1], 2600.0);
    assert_eq!(r.unmapped, vec!["column `extra`".to_string()]);
    // LF line endings and a units row in brackets read the same.
    let lf = CSV_OK.replace("\r\n", "\n").replace("s;g;g", "[s];[g];g");
    let r2 = read_csv(&lf).unwrap();
    assert_eq!(r2.series.time_s(), r.series.time_s());
    assert_eq!(r2.series.values("A.up"), r.series.values("A.up"));
}

#[test]
fn csv_time_in_ms_and_by_sample_index() {
    let ms = CSV_OK
        .replace("s;g;g", "ms;g;g")
        .replace("0,0005;", "0,5;")
        .replace("0,0010;", "1,0;");
    let r = read_csv(&ms).unwrap();
    assert_eq!(r.series.time_s(), &[0.0, 0.0005, 0.001]);
    let text = csv_layout_text().replace("time_column = \"Zeit\"", "sample_rate_hz = 2000.0");
    let l = Layout::from_toml_str(&text, "t.toml").unwrap();
    let raw = CsvReader::new(CSV_OK.as_bytes(), "rec.csv")
        .read(&l)
        .unwrap();
    let r = Recording::assemble(raw, &l, "rec.csv").unwrap();
    assert_eq!(r.series.time_s(), &[0.0, 0.0005, 0.001]);
}

#[test]
fn csv_bad_number_names_file_line_column_and_expectation() {
    let e = csv_err(&CSV_OK.replace("1,1;;", "1.1;;"));
    assert_eq!(
        e,
        "rec.csv:4: column `A_Z` (field 2): `1.1` is not a number (expected a number with a decimal comma, such as 1,25)"
    );
}

#[test]
fn csv_missing_column_lists_the_columns() {
    let e = csv_err(&CSV_OK.replace("B_Z", "B_z"));
    assert!(e.starts_with("rec.csv:1: no column `B_Z` in the header row (the layout's accelerometer B vertical; columns: Zeit, A_Z, B_z"), "{e}");
}

#[test]
fn csv_unknown_unit_and_unit_of_the_wrong_kind() {
    let e = csv_err(&CSV_OK.replace("V;kN", "V;lbf"));
    assert!(
        e.starts_with("rec.csv:2: column `LC`: unit `lbf`: expected one of g, m/s^2"),
        "{e}"
    );
    let e = csv_err(&CSV_OK.replace("V;kN", "V;g"));
    assert_eq!(
        e,
        "rec.csv:2: column `LC`: unit `g`: expected a unit of a force"
    );
    let text = csv_layout_text().replace("column = \"LC\"", "column = \"LC\"\nunit = \"N\"");
    let l = Layout::from_toml_str(&text, "t.toml").unwrap();
    let e = CsvReader::new(CSV_OK.as_bytes(), "rec.csv")
        .read(&l)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "rec.csv:2: column `LC`: the units row says `kN` but the layout says `N`"
    );
}

#[test]
fn csv_time_going_backwards_and_empty_time() {
    let e = csv_err(&CSV_OK.replace("0,0010;", "0,0004;"));
    assert_eq!(
        e,
        "rec.csv:5: time 0.0004 s does not come after 0.0005 s on the line before (time must increase strictly)"
    );
    let e = csv_err(&CSV_OK.replace("0,0010;", ";"));
    assert_eq!(
        e,
        "rec.csv:5: column `Zeit`: empty time (expected a time in s)"
    );
}

#[test]
fn csv_short_rows_and_short_files() {
    let e = csv_err(&CSV_OK.replace("0,7;2,7;x", "0,7"));
    assert_eq!(e, "rec.csv:5: 6 fields, but column `LC` is field 7");
    let e = csv_err("Zeit;A_Z\r\n");
    assert!(
        e.starts_with("rec.csv: ends at line 1, before the header row (line 1) and units row"),
        "{e}"
    );
}

// ------------------------------------------------------------------------------------ MCAP

const MCAP_LAYOUT: &str = r#"
source = "mcap"
[machine]
scenario = "frame2"
[[accelerometer]]
name = "A"
part = "plate"
x_m = 0.3
y_m = 0.2
vertical = { topic = "/a", field = "linear_acceleration.z", unit = "m/s^2" }
longitudinal = { topic = "/a", field = "linear_acceleration.x", unit = "m/s^2" }
[[accelerometer]]
name = "B"
part = "plate"
x_m = -0.3
y_m = 0.2
vertical = { topic = "/b", field = "linear_acceleration.z", unit = "m/s^2" }
[[accelerometer]]
name = "C"
part = "plate"
x_m = 0.0
y_m = -0.2
vertical = { topic = "/c", field = "linear_acceleration.z", unit = "m/s^2" }
[[accelerometer]]
name = "F"
part = "frame"
x_m = 0.0
vertical = { topic = "/f", field = "linear_acceleration.z", unit = "g" }
[proximity]
offset_deg = 0.0
sensors = [
  { name = "P1", angle_deg = 0.0, topic = "/prox", field = "volts[0]", time = "t", unit = "V" },
  { name = "P2", angle_deg = 90.0, topic = "/prox", field = "volts[1]", time = "t", unit = "V" },
]
[load_cell]
topic = "/lc"
field = "data"
unit = "N"
"#;

/// CDR little-endian Imu with the given stamp and acceleration.
fn imu_cdr(stamp_ns: i64, frame: &str, acc: [f64; 3]) -> Vec<u8> {
    let mut b: Vec<u8> = vec![0, 1, 0, 0];
    let align = |b: &mut Vec<u8>, n: usize| {
        while !(b.len() - 4).is_multiple_of(n) {
            b.push(0);
        }
    };
    b.extend_from_slice(&((stamp_ns / 1_000_000_000) as i32).to_le_bytes());
    b.extend_from_slice(&((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    b.extend_from_slice(&(frame.len() as u32 + 1).to_le_bytes());
    b.extend_from_slice(frame.as_bytes());
    b.push(0);
    let f = |b: &mut Vec<u8>, v: f64| {
        align(b, 8);
        b.extend_from_slice(&v.to_le_bytes());
    };
    for v in [0.0, 0.0, 0.0, 1.0] {
        f(&mut b, v);
    }
    for _ in 0..9 {
        f(&mut b, -1.0);
    }
    for _ in 0..3 {
        f(&mut b, 0.0);
    }
    for _ in 0..9 {
        f(&mut b, -1.0);
    }
    for v in acc {
        f(&mut b, v);
    }
    for _ in 0..9 {
        f(&mut b, 0.0);
    }
    b
}

struct Fixture {
    imu_schema: &'static str,
    extra_topic: bool,
    compression: bool,
}

const T0: u64 = 1_783_502_067_500_000_000;

fn build(fx: &Fixture) -> Vec<u8> {
    let opts = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(if fx.compression {
            Some(mcap::Compression::Zstd)
        } else {
            None
        })
        .chunk_size(Some(4096));
    let mut w = opts.create(Cursor::new(Vec::new())).unwrap();
    fill(&mut w, fx);
    w.finish().unwrap();
    w.into_inner().into_inner()
}

fn fill(w: &mut mcap::Writer<Cursor<Vec<u8>>>, fx: &Fixture) {
    let imu = w.add_schema(fx.imu_schema, "ros2msg", b"# Imu").unwrap();
    let f64s = w
        .add_schema("std_msgs/msg/Float64", "ros2msg", b"float64 data")
        .unwrap();
    let js = w
        .add_schema("compactor_msgs/ProximitySample", "jsonschema", b"{}")
        .unwrap();
    let meta = BTreeMap::new();
    let mut ch = BTreeMap::new();
    for t in ["/a", "/b", "/c", "/f"] {
        ch.insert(t, w.add_channel(imu, t, "cdr", &meta).unwrap());
    }
    ch.insert("/lc", w.add_channel(f64s, "/lc", "cdr", &meta).unwrap());
    ch.insert("/prox", w.add_channel(js, "/prox", "json", &meta).unwrap());
    if fx.extra_topic {
        ch.insert(
            "/diagnostics",
            w.add_channel(0, "/diagnostics", "json", &meta).unwrap(),
        );
    }
    let dt_ns = 312_500u64;
    let mut seq = 0u32;
    let mut put = |w: &mut mcap::Writer<Cursor<Vec<u8>>>, topic: &str, log: u64, data: &[u8]| {
        seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: ch[topic],
            sequence: seq,
            log_time: log,
            publish_time: log,
        };
        w.write_to_known_channel(&header, data).unwrap();
    };
    for k in 0..64u64 {
        let stamp = T0 + k * dt_ns;
        let late = 300_000 + (k % 7) * 100_000;
        for (i, t) in ["/a", "/b", "/c"].iter().enumerate() {
            let acc = [0.5, 0.0, 9.81 + i as f64 + k as f64 * 0.01];
            put(w, t, stamp + late, &imu_cdr(stamp as i64, "imu", acc));
        }
        put(
            w,
            "/f",
            stamp + late,
            &imu_cdr(stamp as i64, "frame_imu", [0.0, 0.0, 1.0]),
        );
        let t_s = stamp as f64 * 1e-9;
        let json = format!(
            "{{\"t\":{t_s:.7},\"volts\":[{},{}]}}",
            k as f64,
            2.0 * k as f64
        );
        put(w, "/prox", stamp, json.as_bytes());
        if fx.extra_topic {
            put(w, "/diagnostics", stamp, b"{}");
        }
    }
    for k in 0..21u64 {
        let t = T0 + k * 1_000_000;
        let mut b = vec![0u8, 1, 0, 0];
        b.extend_from_slice(&(1000.0 * k as f64).to_le_bytes());
        put(w, "/lc", t, &b);
    }
}

const GOOD: Fixture = Fixture {
    imu_schema: "sensor_msgs/msg/Imu",
    extra_topic: true,
    compression: true,
};

fn read_mcap(bytes: Vec<u8>, layout: &str) -> Result<Recording, Error> {
    let l = Layout::from_toml_str(layout, "m.toml").unwrap();
    let raw = McapReader::from_bytes(bytes, "rec.mcap").read(&l)?;
    Recording::assemble(raw, &l, "rec.mcap")
}

#[test]
fn mcap_reads_cdr_imu_float64_and_json_onto_the_imu_axis() {
    for compression in [true, false] {
        let fx = Fixture {
            compression,
            ..GOOD
        };
        let r = read_mcap(build(&fx), MCAP_LAYOUT).unwrap();
        // Load cell covers 0..20 ms; the IMU axis is 3200 Hz from the stamps (not log_time).
        assert!((r.dt_s - 312.5e-6).abs() < 1e-12);
        assert_eq!(r.series.len(), 64);
        assert_eq!(r.start_unix_s, Some(T0 as f64 * 1e-9));
        let a = r.series.values("A.up").unwrap();
        assert!(
            (a[10] - (9.81 + 0.1)).abs() < 1e-12,
            "header.stamp axis, no interpolation"
        );
        assert_eq!(r.series.values("A.fwd").unwrap()[3], 0.5);
        assert!(
            (r.series.values("F.up").unwrap()[0] - 9.80665).abs() < 1e-12,
            "unit g"
        );
        // 1000 Hz load cell linearly interpolated: at t = k * 312.5 us it is 1e6 N/s * t.
        let lc = r.series.values("load_cell").unwrap();
        assert!((lc[5] - 1562.5).abs() < 1e-6, "{}", lc[5]);
        let p2 = r.series.values("prox.P2").unwrap();
        // JSON "t" is Unix time (~1.78e9 s): an f64 there resolves 2.4e-7 s (its ulp), which at
        // this ramp's 6400 V/s is up to 1.5e-3 V. The bound follows from that, not from the
        // 0.1 us of the text (which an f64 cannot hold at this magnitude).
        let ulp_s = 1.78e9f64.next_up() - 1.78e9;
        assert!((p2[7] - 14.0).abs() <= 6400.0 * ulp_s + 1e-9, "{}", p2[7]);
        assert_eq!(r.unmapped, vec!["topic `/diagnostics` ()".to_string()]);
    }
}

#[test]
fn mcap_truncated_file_is_a_clear_error() {
    // Since issue 12 a truncated file is read up to its last complete record; this one's only
    // chunk is torn, so nothing of a topic is left, and the error says why.
    let bytes = build(&GOOD);
    let cut = bytes[..bytes.len() * 2 / 3].to_vec();
    let e = read_mcap(cut, MCAP_LAYOUT).unwrap_err().to_string();
    assert!(
        e.starts_with("rec.mcap: topic `/lc` has no messages; the file is truncated at byte "),
        "{e}"
    );
    assert!(
        e.contains("bytes of an incomplete record at its end)"),
        "{e}"
    );
    let e = read_mcap(b"not an mcap file at all, just text".to_vec(), MCAP_LAYOUT)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "rec.mcap: not an MCAP file but text (it starts with `not an mcap file at all, just text`)"
        ),
        "{e}"
    );
    let e = read_mcap(b"\x00\x01binary".to_vec(), MCAP_LAYOUT)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("rec.mcap: not a readable MCAP file"), "{e}");
}

#[test]
fn mcap_wrong_schema_names_topic_schema_and_field() {
    let fx = Fixture {
        imu_schema: "geometry_msgs/msg/Vector3Stamped",
        ..GOOD
    };
    let e = read_mcap(build(&fx), MCAP_LAYOUT).unwrap_err().to_string();
    assert_eq!(
        e,
        "rec.mcap: topic `/a` has schema `geometry_msgs/msg/Vector3Stamped` in encoding `cdr`, but field `linear_acceleration.z` needs sensor_msgs/msg/Imu or std_msgs/msg/Float64 (the CDR types this reader decodes)"
    );
    let bad_field = MCAP_LAYOUT.replace(
        "topic = \"/lc\"\nfield = \"data\"",
        "topic = \"/lc\"\nfield = \"value\"",
    );
    let e = read_mcap(build(&GOOD), &bad_field).unwrap_err().to_string();
    assert!(e.contains("field `value` needs field = \"data\""), "{e}");
    let bad_imu = MCAP_LAYOUT.replace("linear_acceleration.x", "linear_acceleration.q");
    let e = read_mcap(build(&GOOD), &bad_imu).unwrap_err().to_string();
    assert!(
        e.contains("needs one of the Imu fields linear_acceleration.{x,y,z}"),
        "{e}"
    );
}

#[test]
fn mcap_missing_topic_and_missing_json_field() {
    let l = MCAP_LAYOUT.replace("topic = \"/lc\"", "topic = \"/load_cell\"");
    let e = read_mcap(build(&GOOD), &l).unwrap_err().to_string();
    assert!(e.starts_with("rec.mcap: no topic `/load_cell` (the layout's load_cell; topics in the file: /a, /b, /c, /diagnostics, /f, /lc, /prox)"), "{e}");
    let l = MCAP_LAYOUT.replace("volts[1]", "volts[5]");
    let e = read_mcap(build(&GOOD), &l).unwrap_err().to_string();
    assert!(e.starts_with("rec.mcap: topic `/prox`, message 0 (log_time 1783502067500000000 ns): no field `volts[5]`"), "{e}");
}
