//! The checks that turn the wire format into a [`Layout`](super::Layout), each error naming the
//! file, the key and what was expected.

use super::wire::*;
use super::*;

pub(super) struct Checker<'a> {
    pub(super) origin: &'a str,
}

impl Checker<'_> {
    pub(super) fn invalid(
        &self,
        key: &str,
        value: impl std::fmt::Display,
        expected: &str,
    ) -> LayoutError {
        LayoutError::Invalid {
            origin: self.origin.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    pub(super) fn channel(
        &self,
        key: &str,
        w: WireChannel,
        source: SourceKind,
        quantity: Quantity,
    ) -> Result<ChannelSpec, LayoutError> {
        match source {
            SourceKind::Csv => {
                if w.column.is_none() {
                    return Err(self.invalid(
                        &format!("{key}.column"),
                        "(missing)",
                        "the CSV column name of this signal (source = \"csv\")",
                    ));
                }
            }
            SourceKind::Mcap => {
                if w.topic.is_none() || w.field.is_none() {
                    return Err(self.invalid(
                        &format!("{key}.topic/field"),
                        "(missing)",
                        "an MCAP topic and a field, e.g. topic = \"/imu\", field = \"linear_acceleration.z\" (source = \"mcap\")",
                    ));
                }
                if w.unit.is_none() {
                    return Err(self.invalid(
                        &format!("{key}.unit"),
                        "(missing)",
                        &format!("the unit of this signal ({quantity}; MCAP has no units row)"),
                    ));
                }
            }
        }
        if let Some(u) = w.unit {
            if u.quantity() != quantity {
                return Err(self.invalid(
                    &format!("{key}.unit"),
                    format!("\"{u}\""),
                    &format!("a unit of {quantity}"),
                ));
            }
        }
        if !(w.scale.is_finite() && w.scale > 0.0) {
            return Err(self.invalid(&format!("{key}.scale"), w.scale, "a finite factor > 0"));
        }
        if w.sign != 1.0 && w.sign != -1.0 {
            return Err(self.invalid(&format!("{key}.sign"), w.sign, "+1 or -1"));
        }
        let time = w.time.map(|t| match t.as_str() {
            "header.stamp" => McapTime::HeaderStamp,
            "log_time" => McapTime::LogTime,
            "publish_time" => McapTime::PublishTime,
            _ => McapTime::JsonField(t),
        });
        Ok(ChannelSpec {
            column: w.column,
            topic: w.topic,
            field: w.field,
            time,
            unit: w.unit,
            scale: w.scale,
            sign: w.sign,
        })
    }

    /// The `[csv]` table (required for `source = "csv"`; defaults for MCAP).
    pub(super) fn csv_options(
        &self,
        wire: Option<WireCsv>,
        source: SourceKind,
    ) -> Result<CsvOptions, LayoutError> {
        let c = self;
        let mut csv = CsvOptions::default();
        let Some(w) = wire else {
            if source == SourceKind::Csv {
                return Err(c.invalid(
                    "csv",
                    "(missing)",
                    "a [csv] table with at least time_column or sample_rate_hz",
                ));
            }
            return Ok(csv);
        };
        if let Some(d) = &w.delimiter {
            csv.delimiter = single_byte(c, "csv.delimiter", d)?;
        }
        if let Some(d) = &w.decimal {
            csv.decimal_comma = match d.as_str() {
                "." => false,
                "," => true,
                _ => return Err(c.invalid("csv.decimal", format!("\"{d}\""), "\".\" or \",\"")),
            };
            if csv.decimal_comma && csv.delimiter == b',' {
                return Err(c.invalid(
                    "csv.decimal",
                    "\",\"",
                    "a decimal comma only with another delimiter (set csv.delimiter = \";\")",
                ));
            }
        }
        if let Some(h) = w.header_row {
            if h == 0 {
                return Err(c.invalid("csv.header_row", h, "a 1-based line number >= 1"));
            }
            csv.header_row = h;
        }
        if let Some(u) = w.units_row {
            if u == 0 || u == csv.header_row {
                return Err(c.invalid(
                    "csv.units_row",
                    u,
                    "a 1-based line number other than header_row",
                ));
            }
            csv.units_row = Some(u);
        }
        if let Some(u) = w.time_unit {
            if u.quantity() != Quantity::Time {
                return Err(c.invalid("csv.time_unit", format!("\"{u}\""), "\"s\" or \"ms\""));
            }
        }
        csv.time = match (w.time_column, w.sample_rate_hz) {
            (Some(name), None) => CsvTime::Column {
                name,
                unit: w.time_unit,
            },
            (None, Some(rate_hz)) if rate_hz.is_finite() && rate_hz > 0.0 => {
                CsvTime::SampleIndex { rate_hz }
            }
            (None, Some(r)) => {
                return Err(c.invalid("csv.sample_rate_hz", r, "a sample rate > 0 in Hz"))
            }
            (Some(_), Some(_)) => {
                return Err(c.invalid(
                    "csv.time_column",
                    "(set together with sample_rate_hz)",
                    "either time_column or sample_rate_hz, not both",
                ))
            }
            (None, None) => {
                return Err(c.invalid(
                    "csv.time_column",
                    "(missing)",
                    "a time column name, or sample_rate_hz for a file without one",
                ))
            }
        };
        Ok(csv)
    }

    /// The `[machine]` table: the machine (a bundled scenario's, or all six fields) and the
    /// added mass `m_a`, kg, if given.
    pub(super) fn machine(&self, wm: WireMachine) -> Result<(Machine, Option<f64>), LayoutError> {
        let c = self;
        let mut machine = match &wm.scenario {
            Some(name) => {
                Scenario::bundled(name)
                    .map_err(|e| {
                        c.invalid("machine.scenario", format!("\"{name}\""), &e.to_string())
                    })?
                    .params
                    .machine
            }
            None => {
                let missing: Vec<&str> = [
                    ("frame_mass_kg", wm.frame_mass_kg),
                    ("plate_mass_kg", wm.plate_mass_kg),
                    ("eccentric_mass_kg", wm.eccentric_mass_kg),
                    ("eccentricity_m", wm.eccentricity_m),
                    ("buffer_stiffness_n_per_m", wm.buffer_stiffness_n_per_m),
                    ("buffer_damping_ns_per_m", wm.buffer_damping_ns_per_m),
                ]
                .iter()
                .filter(|(_, v)| v.is_none())
                .map(|(k, _)| *k)
                .collect();
                if !missing.is_empty() {
                    return Err(c.invalid(
                        "machine",
                        format!("(missing {})", missing.join(", ")),
                        "scenario = \"<bundled name>\" or all six machine fields",
                    ));
                }
                Machine::WBB_530
            }
        };
        let set = |key: &str, slot: &mut f64, v: Option<f64>| -> Result<(), LayoutError> {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(c.invalid(&format!("machine.{key}"), v, "a finite value >= 0"));
                }
                *slot = v;
            }
            Ok(())
        };
        set(
            "frame_mass_kg",
            &mut machine.frame_mass_kg,
            wm.frame_mass_kg,
        )?;
        set(
            "plate_mass_kg",
            &mut machine.plate_mass_kg,
            wm.plate_mass_kg,
        )?;
        set(
            "eccentric_mass_kg",
            &mut machine.eccentric_mass_kg,
            wm.eccentric_mass_kg,
        )?;
        set(
            "eccentricity_m",
            &mut machine.eccentricity_m,
            wm.eccentricity_m,
        )?;
        set(
            "buffer_stiffness_n_per_m",
            &mut machine.buffer_stiffness_n_per_m,
            wm.buffer_stiffness_n_per_m,
        )?;
        set(
            "buffer_damping_ns_per_m",
            &mut machine.buffer_damping_ns_per_m,
            wm.buffer_damping_ns_per_m,
        )?;
        if machine.plate_mass_kg <= 0.0 || machine.frame_mass_kg <= 0.0 {
            return Err(c.invalid(
                "machine.plate_mass_kg/frame_mass_kg",
                format!("{}/{}", machine.plate_mass_kg, machine.frame_mass_kg),
                "masses > 0 kg",
            ));
        }
        if machine.eccentricity_m >= 1.0 {
            return Err(c.invalid(
                "machine.eccentricity_m",
                machine.eccentricity_m,
                "an eccentricity below 1 m (is it in mm?)",
            ));
        }
        let added_mass_kg = match wm.added_mass_kg {
            Some(m) => {
                let m = c.finite("machine.added_mass_kg", m, "a mass >= 0 kg")?;
                if m < 0.0 {
                    return Err(c.invalid("machine.added_mass_kg", m, "a mass >= 0 kg"));
                }
                Some(m)
            }
            None => None,
        };
        Ok((machine, added_mass_kg))
    }

    /// The `[[accelerometer]]` entries: at least three on the plate that span a plane, one on
    /// the frame.
    pub(super) fn accelerometers(
        &self,
        wire: Vec<WireAccelerometer>,
        source: SourceKind,
    ) -> Result<Vec<Accelerometer>, LayoutError> {
        let c = self;
        let mut accelerometers = Vec::new();
        for (i, a) in wire.into_iter().enumerate() {
            let key = format!("accelerometer[{i}] ({})", a.name);
            if accelerometers
                .iter()
                .any(|b: &Accelerometer| b.name == a.name)
            {
                return Err(c.invalid(&format!("{key}.name"), &a.name, "a name used only once"));
            }
            let x_m = c.finite(&format!("{key}.x_m"), a.x_m, "a position in m")?;
            let y_m = c.finite(&format!("{key}.y_m"), a.y_m, "a position in m")?;
            if x_m.abs() > 10.0 || y_m.abs() > 10.0 {
                return Err(c.invalid(
                    &format!("{key}.x_m/y_m"),
                    format!("{x_m}/{y_m}"),
                    "positions within 10 m of the exciter axis (are they in mm?)",
                ));
            }
            let vertical = c.channel(
                &format!("{key}.vertical"),
                a.vertical,
                source,
                Quantity::Acceleration,
            )?;
            let longitudinal = a
                .longitudinal
                .map(|w| {
                    c.channel(
                        &format!("{key}.longitudinal"),
                        w,
                        source,
                        Quantity::Acceleration,
                    )
                })
                .transpose()?;
            let range_g = match a.range_g {
                Some(r) if r.is_finite() && r > 0.0 => Some(r),
                Some(r) => {
                    return Err(c.invalid(
                        &format!("{key}.range_g"),
                        r,
                        "the sensor's range in g, > 0 (e.g. 16 or 200)",
                    ))
                }
                None => None,
            };
            accelerometers.push(Accelerometer {
                name: a.name,
                part: a.part,
                x_m,
                y_m,
                vertical,
                longitudinal,
                range_g,
            });
        }
        let plate: Vec<&Accelerometer> = accelerometers
            .iter()
            .filter(|a| a.part == Part::Plate)
            .collect();
        if plate.len() < 3 {
            return Err(c.invalid(
                "accelerometer",
                format!("{} on the plate", plate.len()),
                "at least 3 plate accelerometers (a plane a + b x + c y is fitted through them)",
            ));
        }
        if !plane_is_determined(&plate) {
            return Err(c.invalid(
                "accelerometer.x_m/y_m",
                "(plate sensors on one line)",
                "plate accelerometers that span a plane (not all on one line)",
            ));
        }
        if !accelerometers.iter().any(|a| a.part == Part::Frame) {
            return Err(c.invalid(
                "accelerometer",
                "(no part = \"frame\")",
                "one accelerometer on the frame",
            ));
        }
        Ok(accelerometers)
    }

    /// The `[proximity]` table: the sensors, at distinct angles, and how to read their pulses.
    pub(super) fn proximity(
        &self,
        wp: WireProximity,
        source: SourceKind,
    ) -> Result<Proximity, LayoutError> {
        let c = self;
        let mut sensors = Vec::new();
        for (i, s) in wp.sensors.into_iter().enumerate() {
            let key = format!("proximity.sensors[{i}] ({})", s.name);
            let angle_deg =
                c.finite(&format!("{key}.angle_deg"), s.angle_deg, "an angle in deg")?;
            let channel = c.channel(
                &key,
                WireChannel {
                    column: s.column,
                    topic: s.topic,
                    field: s.field,
                    time: s.time,
                    unit: s.unit,
                    scale: s.scale,
                    sign: s.sign,
                },
                source,
                Quantity::Voltage,
            )?;
            if sensors.iter().any(|o: &ProximitySensor| {
                (o.angle_deg - angle_deg)
                    .rem_euclid(360.0)
                    .min((angle_deg - o.angle_deg).rem_euclid(360.0))
                    < 1.0
            }) {
                return Err(c.invalid(
                    &format!("{key}.angle_deg"),
                    angle_deg,
                    "an angle at least 1 deg away from every other sensor's",
                ));
            }
            sensors.push(ProximitySensor {
                name: s.name,
                angle_deg,
                channel,
            });
        }
        if sensors.is_empty() {
            return Err(c.invalid("proximity.sensors", "[]", "at least one proximity sensor"));
        }
        let threshold_v = match wp.threshold_v {
            AutoOr::Auto => None,
            AutoOr::Value(v) if v.is_finite() => Some(v),
            AutoOr::Value(v) => {
                return Err(c.invalid("proximity.threshold_v", v, "a voltage or \"auto\""))
            }
        };
        let offset_deg = match wp.offset_deg {
            AutoOr::Auto => None,
            AutoOr::Value(v) if v.is_finite() && v.abs() <= 360.0 => Some(v),
            AutoOr::Value(v) => {
                return Err(c.invalid(
                    "proximity.offset_deg",
                    v,
                    "an angle within ±360 deg or \"auto\"",
                ))
            }
        };
        Ok(Proximity {
            sensors,
            rotation: wp.rotation,
            threshold_v,
            offset_deg,
        })
    }

    pub(super) fn finite(&self, key: &str, v: f64, expected: &str) -> Result<f64, LayoutError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(key, v, expected))
        }
    }
}

pub(super) fn single_byte(c: &Checker, key: &str, s: &str) -> Result<u8, LayoutError> {
    let s2 = if s == "\\t" || s == "tab" { "\t" } else { s };
    match s2.as_bytes() {
        [b] if b.is_ascii() && *b != b'"' && *b != b'\n' && *b != b'\r' => Ok(*b),
        _ => Err(c.invalid(
            key,
            format!("\"{s}\""),
            "one ASCII character such as \",\" or \";\" (or \"tab\")",
        )),
    }
}
