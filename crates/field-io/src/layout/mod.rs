//! Sensor layout files: which column or topic is which sensor, in which unit, where it sits.
//!
//! A layout is TOML. It is read into wire structs with `deny_unknown_fields` (a typo is an error
//! that names the key and its line), then checked and converted into a [`Layout`]. Every error
//! names the file, the key and what was expected. A full example, with every key:
//!
//! ```toml
//! description = "WBB 530, lane 2, pass 1 (DAQ export)"
//! source = "csv"                   # "csv" or "mcap"
//!
//! [csv]                            # only for source = "csv"; every key has a default
//! delimiter = ";"                  # one ASCII character; default ","
//! decimal = ","                    # "." (default) or ","
//! header_row = 1                   # line with the column names (1-based); default 1
//! units_row = 2                    # line with the units; default: none
//! time_column = "Zeit"             # the time column; without it, t = row index / sample_rate_hz
//! time_unit = "s"                  # "s" or "ms"; default: the units row, else "s"
//! # sample_rate_hz = 3200.0        # only without time_column
//!
//! [machine]
//! scenario = "frame1"              # take the machine of a bundled scenario ...
//! # eccentric_mass_kg = 20.0       # ... and/or give (override) any field of the core's Machine
//! # added_mass_kg = 0.0            # m_a, used only when there is no [load_cell]; default 0 (also
//!                                  # with a scenario: its m_a is a model input, not this machine's
//!                                  # hold-down); forces, compare and fit note the default
//!
//! [[accelerometer]]                # one per sensor; at least 3 on the plate, 1 on the frame
//! name = "BP_VL"
//! part = "plate"                   # "plate" or "frame"
//! x_m = 0.300                      # forward of the exciter axis, m
//! y_m = 0.230                      # left of the longitudinal centre line, m; default 0
//! vertical = { column = "BP_VL_Z", unit = "g" }      # the axis that points up (sign = -1 if down)
//! longitudinal = { column = "BP_VL_X", unit = "g" }  # the axis that points forward; optional
//! range_g = 200.0                  # the sensor's range, ±g (both axes); optional. Samples within
//!                                  # 0.5 % of it count as clipped (inspect, forces warn)
//!
//! [proximity]
//! rotation = "auto"                # "auto" (from the pulse order), "increasing" or "decreasing"
//! threshold_v = "auto"             # pulse threshold, V, or "auto" (half-way baseline to peak)
//! offset_deg = "auto"              # ring offset, deg, or "auto" (calibrated from the data)
//! sensors = [
//!   { name = "Ini_1", angle_deg = 0.0, column = "Ini_1", unit = "V" },
//!   { name = "Ini_2", angle_deg = 90.0, column = "Ini_2", unit = "V" },
//! ]
//!
//! [load_cell]                      # optional: hold-down force on the frame, compression positive
//! column = "Kraftmessdose"
//! unit = "kN"
//! ```
//!
//! For `source = "mcap"` a channel names a `topic` and a `field` instead of a `column`:
//! `field = "linear_acceleration.z"` (ROS 2 `sensor_msgs/msg/Imu`), `field = "data"`
//! (`std_msgs/msg/Float64`) or a JSON path such as `field = "volts[0]"`. `time` picks the sample
//! time: `"header.stamp"` (default for Imu), `"log_time"` (default otherwise), `"publish_time"`, or
//! a JSON field holding seconds such as `"t"`.
//!
//! **Angles.** The exciter angle ψ is measured in the vertical x–z plane from the forward
//! horizontal (+x) towards up (+z): 0° forward, 90° top, 180° rear, 270° bottom. The unbalance's
//! centrifugal force points along ψ, so its upward component is `m_e e θ² sin ψ` (MODEL.md's
//! `F_ex`). A proximity sensor's `angle_deg` is where it sits in that frame (nominally); the ring
//! offset is added to all of them: at the centre of sensor k's pulse the unbalance is at
//! `angle_deg_k + offset_deg`.

use std::path::Path;

use compactor_core::{Machine, Scenario};
use serde::Deserialize;
use thiserror::Error;

use crate::units::{Quantity, Unit};

mod check;
mod wire;

use check::*;
use wire::*;

/// What is wrong with a layout; `origin` is the file path (or the name given to
/// [`Layout::from_toml_str`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LayoutError {
    /// The file cannot be read.
    #[error("{origin}: cannot read the layout: {source}")]
    Io {
        /// The layout file.
        origin: String,
        /// What the operating system said.
        #[source]
        source: crate::IoError,
    },
    /// Not TOML, an unknown key, a missing key or a value of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// What the TOML parser said.
        message: String,
    },
    /// One column (CSV) or topic field (MCAP) mapped to two signals.
    #[error("{origin}: {channel} is mapped twice: to {first} and to {second} (a column or topic field carries one sensor's signal)")]
    Duplicate {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// The column or topic field.
        channel: String,
        /// The layout key that maps it first.
        first: String,
        /// The layout key that maps it again.
        second: String,
    },
    /// A value that parses but makes no sense.
    #[error("{origin}: `{key}` = {value}: expected {expected}")]
    Invalid {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// The layout key.
        key: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
}

/// Where the recording comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    /// A delimited text export (DAQ).
    Csv,
    /// An MCAP log (ROS 2 logger).
    Mcap,
}

/// Which body an accelerometer is fitted to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// The vibrating base plate (lower mass, with the exciter).
    Plate,
    /// The frame (upper mass, under the hold-down).
    Frame,
}

/// The name a layout file writes (`part = "plate"`), as serde reads it.
impl std::fmt::Display for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Part::Plate => "plate",
            Part::Frame => "frame",
        })
    }
}

/// The sense of rotation of the unbalance in the layout's angle frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RotationSetting {
    /// Taken from the order in which the sensors see the unbalance (the default).
    Auto,
    /// ψ increases: forward → top → rear → bottom.
    Increasing,
    /// ψ decreases: forward → bottom → rear → top.
    Decreasing,
}

/// Which time an MCAP message's sample gets.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum McapTime {
    /// The ROS `header.stamp` in the message (Imu).
    HeaderStamp,
    /// The record's `log_time`, ns.
    LogTime,
    /// The record's `publish_time`, ns.
    PublishTime,
    /// A JSON field holding seconds, e.g. `t`.
    JsonField(String),
}

/// One scalar signal: where it is in the recording and how to turn it into SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    /// CSV: the column name (from the header row).
    pub column: Option<String>,
    /// MCAP: the topic.
    pub topic: Option<String>,
    /// MCAP: the field in the message, e.g. `linear_acceleration.z`, `data`, `volts[0]`.
    pub field: Option<String>,
    /// MCAP: which time the samples get; `None` is the default for the message type.
    pub time: Option<McapTime>,
    /// Unit of the raw value; `None` takes the CSV units row (required for MCAP).
    pub unit: Option<Unit>,
    /// Multiplies the raw value (after unit conversion) together with `sign`; default 1.
    pub scale: f64,
    /// +1 or −1: −1 when the sensor axis points against the rig axis it stands for; default +1.
    pub sign: f64,
}

impl ChannelSpec {
    /// `column` or `topic:field`, for messages.
    pub fn describe(&self) -> String {
        match (&self.column, &self.topic, &self.field) {
            (Some(c), _, _) => format!("column `{c}`"),
            (None, Some(t), Some(f)) => format!("topic `{t}` field `{f}`"),
            (None, Some(t), None) => format!("topic `{t}`"),
            _ => "an unnamed channel".to_string(),
        }
    }
}

/// One accelerometer.
#[derive(Debug, Clone, PartialEq)]
pub struct Accelerometer {
    /// Its name, e.g. `BP_VL`.
    pub name: String,
    /// Plate or frame.
    pub part: Part,
    /// Position forward of the exciter axis, m.
    pub x_m: f64,
    /// Position left of the centre line, m.
    pub y_m: f64,
    /// The signal of its upward axis (specific force, gravity included: +1 g at rest).
    pub vertical: ChannelSpec,
    /// The signal of its forward axis, if logged.
    pub longitudinal: Option<ChannelSpec>,
    /// The sensor's measuring range, ±g (both axes), if the layout gives it: samples within
    /// [`CLIP_FRACTION`] of it are counted as clipped.
    pub range_g: Option<f64>,
}

/// A sample at or beyond this fraction of a sensor's range counts as clipped (within 0.5 %).
pub const CLIP_FRACTION: f64 = 0.995;

/// One proximity sensor on the exciter housing.
#[derive(Debug, Clone, PartialEq)]
pub struct ProximitySensor {
    /// Its name, e.g. `Ini_1`.
    pub name: String,
    /// Nominal angle ψ where it sits, deg (see the module docs for the frame).
    pub angle_deg: f64,
    /// Its signal (a voltage).
    pub channel: ChannelSpec,
}

/// The proximity sensors and how to read their pulses.
#[derive(Debug, Clone, PartialEq)]
pub struct Proximity {
    /// The sensors, in the order the layout lists them (at least 1).
    pub sensors: Vec<ProximitySensor>,
    /// The sense of rotation, or `Auto`.
    pub rotation: RotationSetting,
    /// Pulse threshold in V; `None` is automatic per sensor.
    pub threshold_v: Option<f64>,
    /// Ring offset in deg; `None` is calibrated from the data.
    pub offset_deg: Option<f64>,
}

/// How a CSV export is laid out.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvOptions {
    /// Field delimiter, an ASCII byte. Default `,`.
    pub delimiter: u8,
    /// True for a decimal comma (`2,5`). Default false.
    pub decimal_comma: bool,
    /// Line of the column names, 1-based. Default 1.
    pub header_row: usize,
    /// Line of the units, 1-based; `None` when there is none. Default none.
    pub units_row: Option<usize>,
    /// Where the time comes from.
    pub time: CsvTime,
}

impl Default for CsvOptions {
    fn default() -> Self {
        Self {
            delimiter: b',',
            decimal_comma: false,
            header_row: 1,
            units_row: None,
            time: CsvTime::SampleIndex { rate_hz: 1.0 },
        }
    }
}

/// The time axis of a CSV export.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvTime {
    /// A column; its unit from the layout, else the units row, else s.
    Column {
        /// Column name.
        name: String,
        /// `s` or `ms`, when the layout gives it.
        unit: Option<Unit>,
    },
    /// No time column: `t = row index / rate_hz`, from 0.
    SampleIndex {
        /// Sample rate, Hz.
        rate_hz: f64,
    },
}

/// A validated sensor layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Where it was read from (file path or given name).
    pub origin: String,
    /// Free text.
    pub description: String,
    /// CSV or MCAP.
    pub source: SourceKind,
    /// CSV options (defaults for MCAP).
    pub csv: CsvOptions,
    /// Machine parameters.
    pub machine: Machine,
    /// Additional mass `m_a` on the frame, kg: used for `F_b` only when there is no load cell.
    /// 0 when the layout does not give `machine.added_mass_kg` (see [`Layout::hold_down_note`]).
    pub added_mass_kg: f64,
    /// True when the layout gives `machine.added_mass_kg` (an explicit 0 included).
    pub added_mass_given: bool,
    /// The bundled scenario `machine.scenario` names, if any.
    pub scenario: Option<String>,
    /// The accelerometers.
    pub accelerometers: Vec<Accelerometer>,
    /// The proximity sensors.
    pub proximity: Proximity,
    /// The load cell between hold-down and frame, if logged.
    pub load_cell: Option<ChannelSpec>,
}

impl Layout {
    /// Reads and checks a layout file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, LayoutError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| LayoutError::Io {
            origin: origin.clone(),
            source: e.into(),
        })?;
        Self::from_toml_str(&text, &origin)
    }

    /// Parses and checks layout TOML; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, LayoutError> {
        let wire: Wire = toml::from_str(text).map_err(|e: toml::de::Error| LayoutError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let c = Checker { origin };
        let source = wire.source;

        let csv = c.csv_options(wire.csv, source)?;
        let scenario = wire.machine.scenario.clone();
        let (machine, added_mass_kg) = c.machine(wire.machine)?;
        let accelerometers = c.accelerometers(wire.accelerometer, source)?;
        let proximity = c.proximity(wire.proximity, source)?;
        let load_cell = wire
            .load_cell
            .map(|w| c.channel("load_cell", w, source, Quantity::Force))
            .transpose()?;

        let layout = Layout {
            origin: origin.to_string(),
            description: wire.description,
            source,
            csv,
            machine,
            added_mass_kg: added_mass_kg.unwrap_or(0.0),
            added_mass_given: added_mass_kg.is_some(),
            scenario,
            accelerometers,
            proximity,
            load_cell,
        };
        layout.check_no_channel_twice()?;
        Ok(layout)
    }

    /// Says which hold-down `F_b` is computed with when the layout leaves it to the default: no
    /// `[load_cell]` and no `machine.added_mass_kg`, so `m_a` = 0 kg. Names the layout, the value,
    /// the scenario's own `m_a` when the layout names a scenario (a model input, not taken) and
    /// the keys to set. `None` with a load cell or a given `added_mass_kg` (an explicit 0 too).
    pub fn hold_down_note(&self) -> Option<String> {
        if self.load_cell.is_some() || self.added_mass_given {
            return None;
        }
        let scenario = self
            .scenario
            .as_deref()
            .and_then(|n| {
                Scenario::bundled(n)
                    .ok()
                    .map(|s| (n, s.params.load.added_mass_kg))
            })
            .map(|(n, m)| {
                format!(
                    " (the scenario `{n}` gives the machine only; its m_a of {m} kg is a model \
                     input and is not taken)"
                )
            })
            .unwrap_or_default();
        Some(format!(
            "{}: no [load_cell] and no machine.added_mass_kg: F_b is computed with a hold-down \
             of m_a = {} kg, the default{scenario}; set machine.added_mass_kg to the hold-down \
             mass (force / g, kg) or map the load cell",
            self.origin, self.added_mass_kg
        ))
    }

    /// Every signal's channel with the layout key that names it, in layout order.
    fn keyed_channels(&self) -> Vec<(String, &ChannelSpec)> {
        let mut out = Vec::new();
        for (i, a) in self.accelerometers.iter().enumerate() {
            out.push((
                format!("accelerometer[{i}] ({}).vertical", a.name),
                &a.vertical,
            ));
            if let Some(l) = &a.longitudinal {
                out.push((format!("accelerometer[{i}] ({}).longitudinal", a.name), l));
            }
        }
        for (i, p) in self.proximity.sensors.iter().enumerate() {
            out.push((format!("proximity.sensors[{i}] ({})", p.name), &p.channel));
        }
        if let Some(lc) = &self.load_cell {
            out.push(("load_cell".to_string(), lc));
        }
        out
    }

    /// A column (CSV: also the time column) or topic field (MCAP) used by two signals is an
    /// error naming both and the column.
    fn check_no_channel_twice(&self) -> Result<(), LayoutError> {
        let mut seen: Vec<(String, String)> = Vec::new();
        if let (SourceKind::Csv, CsvTime::Column { name, .. }) = (self.source, &self.csv.time) {
            seen.push((format!("column `{name}`"), "csv.time_column".to_string()));
        }
        for (key, spec) in self.keyed_channels() {
            let channel = match self.source {
                SourceKind::Csv => format!("column `{}`", spec.column.as_deref().unwrap_or("")),
                SourceKind::Mcap => format!(
                    "topic `{}` field `{}`",
                    spec.topic.as_deref().unwrap_or(""),
                    spec.field.as_deref().unwrap_or("")
                ),
            };
            if let Some((_, first)) = seen.iter().find(|(c, _)| *c == channel) {
                return Err(LayoutError::Duplicate {
                    origin: self.origin.clone(),
                    channel,
                    first: first.clone(),
                    second: key,
                });
            }
            seen.push((channel, key));
        }
        Ok(())
    }

    /// The sensor range of each signal the readers return, in their order (accelerometers'
    /// vertical then longitudinal axis, proximity sensors, load cell), in SI units of the value
    /// as read (after the layout's scale): `None` where the layout gives none.
    pub(crate) fn signal_ranges(&self) -> Vec<Option<f64>> {
        let mut out = Vec::new();
        for a in &self.accelerometers {
            let si = |spec: &ChannelSpec| a.range_g.map(|r| Unit::G.to_si(r) * spec.scale);
            out.push(si(&a.vertical));
            if let Some(l) = &a.longitudinal {
                out.push(si(l));
            }
        }
        out.extend(self.proximity.sensors.iter().map(|_| None));
        if self.load_cell.is_some() {
            out.push(None);
        }
        out
    }

    /// The accelerometers on `part`.
    pub fn accelerometers_on(&self, part: Part) -> impl Iterator<Item = &Accelerometer> {
        self.accelerometers.iter().filter(move |a| a.part == part)
    }
}

/// True when the plate sensors' positions determine a plane (3x3 normal matrix not singular).
fn plane_is_determined(plate: &[&Accelerometer]) -> bool {
    let pts: Vec<(f64, f64)> = plate.iter().map(|a| (a.x_m, a.y_m)).collect();
    crate::forces::PlaneFit::new(&pts).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A part's `Display` is the name a layout file writes, and reads back as that part.
    #[test]
    fn a_part_displays_the_name_a_layout_reads() {
        #[derive(Deserialize)]
        struct P {
            part: Part,
        }
        for part in [Part::Plate, Part::Frame] {
            let p: P = toml::from_str(&format!("part = \"{part}\"")).unwrap();
            assert_eq!(p.part, part);
        }
    }

    /// A full CSV layout (semicolons, decimal comma, a units row; three plate sensors, a frame
    /// sensor, one proximity sensor, a load cell), shared with the readers' integration tests.
    pub(crate) const CSV_LAYOUT: &str = include_str!("../../tests/data/csv_layout.toml");

    #[test]
    fn reads_a_full_csv_layout() {
        let l = Layout::from_toml_str(CSV_LAYOUT, "test.toml").unwrap();
        assert_eq!(l.csv.delimiter, b';');
        assert!(l.csv.decimal_comma);
        assert_eq!(l.csv.units_row, Some(2));
        assert_eq!(l.machine.eccentric_mass_kg, 20.0);
        assert_eq!(l.accelerometers.len(), 4);
        assert_eq!(l.proximity.offset_deg, Some(10.0));
        assert_eq!(l.proximity.threshold_v, None);
        assert_eq!(l.load_cell.as_ref().unwrap().unit, Some(Unit::Kilonewton));
    }

    /// Without a load cell and without `machine.added_mass_kg`, F_b is computed with m_a = 0: a
    /// note says so, with the scenario's own m_a and the key to set.
    #[test]
    fn default_hold_down_without_a_load_cell_is_noted_with_the_key_to_set() {
        let cut = CSV_LAYOUT.find("[load_cell]").unwrap();
        let no_lc = &CSV_LAYOUT[..cut];
        let l = Layout::from_toml_str(no_lc, "lay.toml").unwrap();
        assert_eq!(l.added_mass_kg, 0.0);
        assert!(!l.added_mass_given);
        let note = l.hold_down_note().expect("a note for the default");
        assert!(note.starts_with("lay.toml: "), "{note}");
        assert!(note.contains("m_a = 0 kg, the default"), "{note}");
        assert!(
            note.contains("`frame1`") && note.contains("350 kg"),
            "{note}"
        );
        assert!(note.contains("set machine.added_mass_kg"), "{note}");
        // An explicit value, 0 included, is the layout's own: no note.
        for m in ["0.0", "250.0"] {
            let given = no_lc.replace(
                "scenario = \"frame1\"",
                &format!("scenario = \"frame1\"\nadded_mass_kg = {m}"),
            );
            let l = Layout::from_toml_str(&given, "lay.toml").unwrap();
            assert!(l.added_mass_given);
            assert_eq!(l.added_mass_kg, m.parse::<f64>().unwrap());
            assert_eq!(l.hold_down_note(), None);
        }
        // With a load cell the hold-down is measured.
        let l = Layout::from_toml_str(CSV_LAYOUT, "lay.toml").unwrap();
        assert_eq!(l.hold_down_note(), None);
    }

    fn err(text: &str) -> String {
        Layout::from_toml_str(text, "lay.toml")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn unknown_key_names_the_key_and_the_file() {
        let e = err(&CSV_LAYOUT.replace("x_m = 0.3", "x_mm = 0.3"));
        assert!(e.starts_with("lay.toml:"), "{e}");
        assert!(e.contains("unknown field `x_mm`"), "{e}");
    }

    #[test]
    fn wrong_unit_kind_says_what_was_expected() {
        let e = err(&CSV_LAYOUT.replace("unit = \"kN\"", "unit = \"g\""));
        assert!(
            e.contains("`load_cell.unit` = \"g\": expected a unit of a force"),
            "{e}"
        );
        let e = err(&CSV_LAYOUT.replace("unit = \"kN\"", "unit = \"lbf\""));
        assert!(e.contains("unknown unit `lbf`"), "{e}");
    }

    #[test]
    fn too_few_plate_sensors_and_bad_offset() {
        let e =
            err(&CSV_LAYOUT.replace("part = \"plate\"\nx_m = 0.0", "part = \"frame\"\nx_m = 0.0"));
        assert!(e.contains("at least 3 plate accelerometers"), "{e}");
        let e = err(&CSV_LAYOUT.replace("offset_deg = 10.0", "offset_deg = \"sometimes\""));
        assert!(e.contains("expected \"auto\" or a number"), "{e}");
        let e = err(&CSV_LAYOUT.replace("scenario = \"frame1\"", "scenario = \"frame9\""));
        assert!(e.contains("`machine.scenario` = \"frame9\""), "{e}");
    }

    #[test]
    fn sensor_range_in_g_per_accelerometer() {
        let text = CSV_LAYOUT.replace(
            "vertical = { column = \"A_Z\" }",
            "vertical = { column = \"A_Z\" }\nrange_g = 16.0",
        );
        let l = Layout::from_toml_str(&text, "t.toml").unwrap();
        assert_eq!(l.accelerometers[0].range_g, Some(16.0));
        assert_eq!(l.accelerometers[1].range_g, None);
        let r = l.signal_ranges();
        assert_eq!(
            r.len(),
            4 + 1 + 1,
            "4 vertical axes, 1 proximity sensor, the load cell"
        );
        assert!((r[0].unwrap() - 16.0 * 9.80665).abs() < 1e-9);
        assert!(r[1..].iter().all(Option::is_none));
        let e = err(&text.replace("range_g = 16.0", "range_g = -16.0"));
        assert!(
            e.contains("`accelerometer[0] (A).range_g` = -16: expected the sensor's range in g"),
            "{e}"
        );
    }

    #[test]
    fn one_column_for_two_sensors_is_an_error_naming_both() {
        let e = err(&CSV_LAYOUT.replace("{ column = \"B_Z\" }", "{ column = \"A_Z\" }"));
        assert_eq!(
            e,
            "lay.toml: column `A_Z` is mapped twice: to accelerometer[0] (A).vertical and to \
             accelerometer[1] (B).vertical (a column or topic field carries one sensor's signal)"
        );
        let e = err(&CSV_LAYOUT.replace("column = \"LC\"", "column = \"t\""));
        assert!(
            e.contains("column `t` is mapped twice: to csv.time_column and to load_cell"),
            "{e}"
        );
        let mcap = |b_field: &str| {
            let imu =
                |t: &str, f: &str| format!("{{ topic = \"{t}\", field = \"{f}\", unit = \"g\" }}");
            CSV_LAYOUT
                .replace("source = \"csv\"", "source = \"mcap\"")
                .replace("{ column = \"A_Z\" }", &imu("/a", "linear_acceleration.z"))
                .replace("{ column = \"B_Z\" }", &imu("/a", b_field))
                .replace("{ column = \"C_Z\" }", &imu("/c", "linear_acceleration.z"))
                .replace(
                    "{ column = \"F_Z\", unit = \"g\" }",
                    &imu("/f", "linear_acceleration.z"),
                )
                .replace(
                    "column = \"P1\" }",
                    "topic = \"/p\", field = \"v\", unit = \"V\" }",
                )
                .replace("column = \"LC\"", "topic = \"/lc\"\nfield = \"data\"")
        };
        let e = err(&mcap("linear_acceleration.z"));
        assert!(
            e.contains("topic `/a` field `linear_acceleration.z` is mapped twice: to accelerometer[0] (A).vertical and to accelerometer[1] (B).vertical"),
            "{e}"
        );
        // One topic with several fields is fine.
        Layout::from_toml_str(&mcap("linear_acceleration.y"), "lay.toml").unwrap();
    }

    #[test]
    fn mcap_channels_need_topic_field_and_unit() {
        let t = CSV_LAYOUT
            .replace("source = \"csv\"", "source = \"mcap\"")
            .replace(
                "{ column = \"A_Z\" }",
                "{ topic = \"/a\", field = \"linear_acceleration.z\" }",
            );
        let e = err(&t);
        assert!(e.contains("accelerometer[0] (A).vertical.unit"), "{e}");
    }
}
