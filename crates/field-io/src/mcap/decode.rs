//! One message of a wanted topic to its samples: ROS 2 `sensor_msgs/msg/Imu` and
//! `std_msgs/msg/Float64` in CDR, and JSON fields picked by a path such as `volts[0]`; and which
//! decoder a topic needs for a layout's field ([`classify`]).

// The error type carries file, topic, schema and field names by value; error paths are cold.
#![allow(clippy::result_large_err)]

use super::{ns_i64, truncate, Kind, McapReadError, Msg, Topic, MAX_TIME_S};
use crate::cdr::{decode_float64, CdrError, Imu};
use crate::layout::McapTime;

/// A step of a JSON path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn json_path(path: &str) -> Option<Vec<Step<'_>>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            steps.push(Step::Key(key));
        }
        while let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']')?;
            steps.push(Step::Index(r[..end].trim().parse().ok()?));
            rest = &r[end + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    (!steps.is_empty()).then_some(steps)
}

fn json_get<'v>(v: &'v serde_json::Value, steps: &[Step]) -> Option<&'v serde_json::Value> {
    let mut cur = v;
    for s in steps {
        cur = match s {
            Step::Key(k) => cur.get(*k)?,
            Step::Index(i) => cur.get(*i)?,
        };
    }
    Some(cur)
}

/// One message of a wanted topic: every target's sample through `on_sample(index, t_ns, value)`.
pub(super) fn decode_message(
    topic: &mut Topic,
    msg: &Msg,
    file: &str,
    on_sample: &mut impl FnMut(usize, i64, f64),
) -> Result<(), McapReadError> {
    let index = topic.count;
    topic.count += 1;
    let bad = |message: String| McapReadError::BadMessage {
        file: file.to_string(),
        topic: topic.name.clone(),
        index,
        log_time_ns: msg.log_time,
        message,
    };
    match topic.kind {
        Kind::Imu => {
            let imu = Imu::decode(msg.data).map_err(|e: CdrError| bad(e.to_string()))?;
            for t in topic.targets.iter_mut() {
                let v = imu.field(&t.field).unwrap_or(f64::NAN);
                let time = match t.time {
                    McapTime::HeaderStamp => imu.stamp_ns(),
                    McapTime::PublishTime => ns_i64(msg.publish_time),
                    _ => ns_i64(msg.log_time),
                };
                on_sample(t.index, time, v * t.factor);
            }
        }
        Kind::Float64 => {
            let v = decode_float64(msg.data).map_err(|e| bad(e.to_string()))?;
            for t in topic.targets.iter_mut() {
                let time = match t.time {
                    McapTime::PublishTime => ns_i64(msg.publish_time),
                    _ => ns_i64(msg.log_time),
                };
                on_sample(t.index, time, v * t.factor);
            }
        }
        Kind::Json => {
            let value: serde_json::Value =
                serde_json::from_slice(msg.data).map_err(|e| bad(format!("not JSON: {e}")))?;
            for t in topic.targets.iter_mut() {
                let steps = json_path(&t.field).unwrap_or_default();
                let v = match json_get(&value, &steps) {
                    Some(serde_json::Value::Null) => f64::NAN,
                    Some(x) => x.as_f64().ok_or_else(|| {
                        bad(format!("field `{}` is {x}, expected a number", t.field))
                    })?,
                    None => {
                        return Err(bad(format!(
                            "no field `{}` in {}",
                            t.field,
                            truncate(&value.to_string())
                        )))
                    }
                };
                let time = match &t.time {
                    McapTime::JsonField(name) => {
                        let steps = json_path(name).unwrap_or_default();
                        let ts = json_get(&value, &steps)
                            .and_then(|x| x.as_f64())
                            .ok_or_else(|| {
                                bad(format!(
                                    "no time field `{name}` (seconds) in {}",
                                    truncate(&value.to_string())
                                ))
                            })?;
                        if !ts.is_finite() || ts.abs() > MAX_TIME_S {
                            return Err(bad(format!(
                                "time field `{name}` = {ts} is not a Unix time in seconds (expected within ±{MAX_TIME_S:e} s)"
                            )));
                        }
                        let whole = ts.floor();
                        whole as i64 * 1_000_000_000 + ((ts - whole) * 1e9).round() as i64
                    }
                    McapTime::PublishTime => ns_i64(msg.publish_time),
                    _ => ns_i64(msg.log_time),
                };
                on_sample(t.index, time, v * t.factor);
            }
        }
    }
    Ok(())
}

/// Sets the topic's decoder; the default time per kind applies where the layout gave none.
pub(super) fn set_kind(topic: &mut Topic, kind: Kind) {
    topic.kind = kind;
    if kind == Kind::Imu {
        for t in topic.targets.iter_mut().filter(|t| !t.explicit_time) {
            t.time = McapTime::HeaderStamp;
        }
    }
}

/// Which decoder a topic needs for `field`, or why it cannot have that field.
pub(super) fn classify(
    file: &str,
    topic: &str,
    schema: &str,
    encoding: &str,
    field: &str,
) -> Result<Kind, McapReadError> {
    let wrong = |expected: String| McapReadError::WrongSchema {
        file: file.to_string(),
        topic: topic.to_string(),
        schema: schema.to_string(),
        encoding: encoding.to_string(),
        field: field.to_string(),
        expected,
    };
    match encoding {
        "cdr" => match schema {
            "sensor_msgs/msg/Imu" | "sensor_msgs/Imu" => {
                if field.starts_with("linear_acceleration.")
                    || field.starts_with("angular_velocity.")
                    || field.starts_with("orientation.")
                {
                    let probe = Imu {
                        stamp_sec: 0,
                        stamp_nanosec: 0,
                        frame_id: String::new(),
                        orientation: [0.0; 4],
                        angular_velocity: [0.0; 3],
                        linear_acceleration: [0.0; 3],
                        linear_acceleration_covariance: [0.0; 9],
                    };
                    if probe.field(field).is_some() {
                        return Ok(Kind::Imu);
                    }
                }
                Err(wrong(format!("one of the Imu fields {}", Imu::FIELDS)))
            }
            "std_msgs/msg/Float64" | "std_msgs/Float64" => {
                if field == "data" {
                    Ok(Kind::Float64)
                } else {
                    Err(wrong(
                        "field = \"data\" (std_msgs/msg/Float64 has only `data`)".to_string(),
                    ))
                }
            }
            _ => Err(wrong(
                "sensor_msgs/msg/Imu or std_msgs/msg/Float64 (the CDR types this reader decodes)"
                    .to_string(),
            )),
        },
        "json" => {
            if json_path(field).is_some() {
                Ok(Kind::Json)
            } else {
                Err(wrong("a JSON path such as `volts[0]` or `a.b`".to_string()))
            }
        }
        _ => Err(wrong(
            "message encoding `cdr` (ROS 2) or `json`".to_string(),
        )),
    }
}
