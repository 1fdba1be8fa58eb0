//! A small ROS 2 CDR (XCDR1 plain CDR) decoder for the two message types the field logger writes:
//! `sensor_msgs/msg/Imu` and `std_msgs/msg/Float64`.
//!
//! Layout of a serialized message: a 4-byte encapsulation header (`00 00` big endian or `00 01`
//! little endian, then two option bytes), then the fields in declaration order. Every primitive is
//! aligned to its own size (1, 2, 4 or 8 bytes), counted from the first byte **after** the header.
//! A string is a `u32` length including the terminating NUL, then the bytes.

use thiserror::Error;

/// A message that cannot be decoded.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum CdrError {
    /// Shorter than the 4-byte encapsulation header.
    #[error("{len} bytes, shorter than the 4-byte CDR encapsulation header")]
    NoHeader {
        /// Length of the message, bytes.
        len: usize,
    },
    /// An encapsulation this decoder does not read.
    #[error("encapsulation {id:#06x} is not plain CDR (expected 0x0000 big endian or 0x0001 little endian)")]
    Encapsulation {
        /// The encapsulation identifier found.
        id: u16,
    },
    /// The message ends inside a field.
    #[error("message ends at byte {len} inside `{field}` (needs {needed} bytes from byte {at})")]
    Truncated {
        /// The message field being read.
        field: &'static str,
        /// Where the field starts, bytes from the start.
        at: usize,
        /// Bytes the field needs.
        needed: usize,
        /// Length of the message, bytes.
        len: usize,
    },
    /// A string that is not NUL-terminated UTF-8.
    #[error("`{field}` is not a NUL-terminated UTF-8 string")]
    BadString {
        /// The message field being read.
        field: &'static str,
    },
}

/// Reads CDR primitives with alignment from a message body.
pub struct CdrReader<'a> {
    data: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> CdrReader<'a> {
    /// Checks the encapsulation header and positions after it.
    pub fn new(message: &'a [u8]) -> Result<Self, CdrError> {
        if message.len() < 4 {
            return Err(CdrError::NoHeader { len: message.len() });
        }
        let id = u16::from_be_bytes([message[0], message[1]]);
        let little = match id {
            0x0000 => false,
            0x0001 => true,
            _ => return Err(CdrError::Encapsulation { id }),
        };
        Ok(Self {
            data: &message[4..],
            pos: 0,
            little,
        })
    }

    fn take<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], CdrError> {
        let at = self.pos.div_ceil(N) * N;
        let end = at + N;
        let bytes = self.data.get(at..end).ok_or(CdrError::Truncated {
            field,
            at: at + 4,
            needed: N,
            len: self.data.len() + 4,
        })?;
        self.pos = end;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    /// A `uint32`.
    pub fn u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        let b = self.take::<4>(field)?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    /// An `int32`.
    pub fn i32(&mut self, field: &'static str) -> Result<i32, CdrError> {
        Ok(self.u32(field)? as i32)
    }

    /// A `float64`.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        let b = self.take::<8>(field)?;
        Ok(if self.little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    }

    /// `N` consecutive `float64`s (a fixed-size array).
    pub fn f64s<const N: usize>(&mut self, field: &'static str) -> Result<[f64; N], CdrError> {
        let mut out = [0.0; N];
        for v in out.iter_mut() {
            *v = self.f64(field)?;
        }
        Ok(out)
    }

    /// A `string`.
    pub fn string(&mut self, field: &'static str) -> Result<&'a str, CdrError> {
        let len = self.u32(field)? as usize;
        let at = self.pos;
        let bytes = self
            .data
            .get(at..at.saturating_add(len))
            .ok_or(CdrError::Truncated {
                field,
                at: at + 4,
                needed: len,
                len: self.data.len() + 4,
            })?;
        self.pos = at + len;
        match bytes.split_last() {
            Some((0, text)) => std::str::from_utf8(text).map_err(|_| CdrError::BadString { field }),
            None => Ok(""),
            Some(_) => Err(CdrError::BadString { field }),
        }
    }
}

/// The fields of `sensor_msgs/msg/Imu` this crate uses (covariances are skipped over).
#[derive(Debug, Clone, PartialEq)]
pub struct Imu {
    /// `header.stamp.sec`, s.
    pub stamp_sec: i32,
    /// `header.stamp.nanosec`, ns.
    pub stamp_nanosec: u32,
    /// `header.frame_id`.
    pub frame_id: String,
    /// `orientation` x, y, z, w.
    pub orientation: [f64; 4],
    /// `angular_velocity` x, y, z, rad/s.
    pub angular_velocity: [f64; 3],
    /// `linear_acceleration` x, y, z, m/s².
    pub linear_acceleration: [f64; 3],
    /// `linear_acceleration_covariance`, row-major 3x3, (m/s²)².
    pub linear_acceleration_covariance: [f64; 9],
}

impl Imu {
    /// Decodes a CDR-serialized `sensor_msgs/msg/Imu`.
    pub fn decode(message: &[u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(message)?;
        let stamp_sec = r.i32("header.stamp.sec")?;
        let stamp_nanosec = r.u32("header.stamp.nanosec")?;
        let frame_id = r.string("header.frame_id")?.to_string();
        let orientation = r.f64s::<4>("orientation")?;
        let _ = r.f64s::<9>("orientation_covariance")?;
        let angular_velocity = r.f64s::<3>("angular_velocity")?;
        let _ = r.f64s::<9>("angular_velocity_covariance")?;
        let linear_acceleration = r.f64s::<3>("linear_acceleration")?;
        let linear_acceleration_covariance = r.f64s::<9>("linear_acceleration_covariance")?;
        Ok(Self {
            stamp_sec,
            stamp_nanosec,
            frame_id,
            orientation,
            angular_velocity,
            linear_acceleration,
            linear_acceleration_covariance,
        })
    }

    /// `header.stamp` in ns.
    pub fn stamp_ns(&self) -> i64 {
        self.stamp_sec as i64 * 1_000_000_000 + self.stamp_nanosec as i64
    }

    /// A field by its ROS path, e.g. `linear_acceleration.z`; `None` for an unknown path.
    pub fn field(&self, path: &str) -> Option<f64> {
        let (group, axis) = path.split_once('.')?;
        let i = match axis {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            "w" => 3,
            _ => return None,
        };
        match group {
            "linear_acceleration" if i < 3 => Some(self.linear_acceleration[i]),
            "angular_velocity" if i < 3 => Some(self.angular_velocity[i]),
            "orientation" => Some(self.orientation[i]),
            _ => None,
        }
    }

    /// The field paths [`Self::field`] knows, for error messages.
    pub const FIELDS: &'static str =
        "linear_acceleration.{x,y,z}, angular_velocity.{x,y,z}, orientation.{x,y,z,w}";
}

/// Decodes a CDR-serialized `std_msgs/msg/Float64`: its `data`.
pub fn decode_float64(message: &[u8]) -> Result<f64, CdrError> {
    CdrReader::new(message)?.f64("data")
}

/// Appends CDR primitives aligned relative to the first byte after the 4-byte header (little
/// endian), as a ROS 2 publisher writes them. Used by [`crate::synth`] to write MCAP logs.
struct LeWriter {
    buf: Vec<u8>,
}

impl LeWriter {
    fn new(capacity: usize) -> Self {
        let mut buf = Vec::with_capacity(capacity);
        buf.extend_from_slice(&[0, 1, 0, 0]);
        Self { buf }
    }
    fn align(&mut self, n: usize) {
        let pad = (n - (self.buf.len() - 4) % n) % n;
        self.buf.extend(std::iter::repeat_n(0u8, pad));
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        for &x in v {
            self.f64(x);
        }
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }
}

impl Imu {
    /// Encodes as a little-endian CDR `sensor_msgs/msg/Imu`. The two covariances this struct does
    /// not hold are written as "not available" (`[-1, 0, …]`), as a module without orientation
    /// and gyro reports them.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = LeWriter::new(328 + self.frame_id.len());
        w.u32(self.stamp_sec as u32);
        w.u32(self.stamp_nanosec);
        w.string(&self.frame_id);
        let unknown = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        w.f64s(&self.orientation);
        w.f64s(&unknown);
        w.f64s(&self.angular_velocity);
        w.f64s(&unknown);
        w.f64s(&self.linear_acceleration);
        w.f64s(&self.linear_acceleration_covariance);
        w.buf
    }
}

/// Encodes a little-endian CDR `std_msgs/msg/Float64`.
pub fn encode_float64(data: f64) -> Vec<u8> {
    let mut w = LeWriter::new(12);
    w.f64(data);
    w.buf
}

/// Test-side encoder: plain CDR little or big endian, with the same alignment rules.
#[cfg(test)]
pub(crate) mod encode {
    /// Writes primitives aligned relative to after the 4-byte header.
    pub struct CdrWriter {
        pub buf: Vec<u8>,
        little: bool,
    }

    impl CdrWriter {
        pub fn new(little: bool) -> Self {
            Self {
                buf: vec![0, if little { 1 } else { 0 }, 0, 0],
                little,
            }
        }
        fn align(&mut self, n: usize) {
            while !(self.buf.len() - 4).is_multiple_of(n) {
                self.buf.push(0);
            }
        }
        pub fn u32(&mut self, v: u32) {
            self.align(4);
            let b = if self.little {
                v.to_le_bytes()
            } else {
                v.to_be_bytes()
            };
            self.buf.extend_from_slice(&b);
        }
        pub fn f64(&mut self, v: f64) {
            self.align(8);
            let b = if self.little {
                v.to_le_bytes()
            } else {
                v.to_be_bytes()
            };
            self.buf.extend_from_slice(&b);
        }
        pub fn string(&mut self, s: &str) {
            self.u32(s.len() as u32 + 1);
            self.buf.extend_from_slice(s.as_bytes());
            self.buf.push(0);
        }
    }

    pub fn imu(little: bool, stamp_ns: i64, frame_id: &str, accel: [f64; 3]) -> Vec<u8> {
        let mut w = CdrWriter::new(little);
        w.u32((stamp_ns / 1_000_000_000) as i32 as u32);
        w.u32((stamp_ns % 1_000_000_000) as u32);
        w.string(frame_id);
        for v in [0.0, 0.0, 0.0, 1.0] {
            w.f64(v);
        }
        for i in 0..9 {
            w.f64(if i == 0 { -1.0 } else { 0.0 });
        }
        for _ in 0..3 {
            w.f64(0.0);
        }
        for i in 0..9 {
            w.f64(if i == 0 { -1.0 } else { 0.0 });
        }
        for v in accel {
            w.f64(v);
        }
        for i in 0..9 {
            w.f64(if i % 4 == 0 { 2.16 } else { 0.0 });
        }
        w.buf
    }

    pub fn float64(little: bool, v: f64) -> Vec<u8> {
        let mut w = CdrWriter::new(little);
        w.f64(v);
        w.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn imu_round_trips_in_both_byte_orders_with_odd_frame_id_lengths() {
        for little in [true, false] {
            for id in ["", "a", "plate_front_left_imu", "abcdefg"] {
                let bytes = encode::imu(little, 1_783_502_067_500_312_500, id, [1.5, -2.0, 9.81]);
                let m = Imu::decode(&bytes).unwrap();
                assert_eq!(m.frame_id, id);
                assert_eq!(m.stamp_ns(), 1_783_502_067_500_312_500);
                assert_eq!(m.linear_acceleration, [1.5, -2.0, 9.81]);
                assert_eq!(m.field("linear_acceleration.z"), Some(9.81));
                assert_eq!(m.linear_acceleration_covariance[4], 2.16);
            }
        }
    }

    #[test]
    fn the_sample_logger_bytes_decode() {
        // First bytes of a message in lane2_pass2.mcap (an independent encoder), completed here:
        // stamp sec 0x6a4e14f3, nanosec 0x1dcd6500 (500 ms), frame_id of 22 bytes incl. NUL.
        let mut bytes = vec![
            0x00, 0x01, 0x00, 0x00, 0xf3, 0x14, 0x4e, 0x6a, 0x00, 0x65, 0xcd, 0x1d, 0x16, 0, 0, 0,
        ];
        bytes.extend_from_slice(b"plate_front_right_imu\0");
        let mut r = CdrReader::new(&bytes).unwrap();
        assert_eq!(r.i32("sec").unwrap(), 1_783_502_067);
        assert_eq!(r.u32("nanosec").unwrap(), 500_000_000);
        assert_eq!(r.string("frame_id").unwrap(), "plate_front_right_imu");
        // The next f64 is aligned to 8 after the header: 4 + 4 + 4 + 22 = 34 -> 40.
        let e = r.f64("orientation").unwrap_err();
        assert_eq!(
            e.to_string(),
            "message ends at byte 38 inside `orientation` (needs 8 bytes from byte 44)"
        );
    }

    #[test]
    fn the_public_encoder_matches_the_test_encoder_byte_for_byte() {
        for id in ["", "a", "plate_front_left_imu", "abcdefg"] {
            let reference = encode::imu(true, 1_783_502_067_500_312_500, id, [1.5, -2.0, 9.81]);
            let mut m = Imu::decode(&reference).unwrap();
            assert_eq!(m.encode(), reference, "frame_id {id:?}");
            m.linear_acceleration[2] = -4.0;
            assert_eq!(Imu::decode(&m.encode()).unwrap(), m);
        }
        assert_eq!(encode_float64(-3.25), encode::float64(true, -3.25));
    }

    #[test]
    fn errors_say_what_is_wrong() {
        assert!(Imu::decode(&[0, 1])
            .unwrap_err()
            .to_string()
            .contains("shorter than the 4-byte"));
        let e = decode_float64(&[0, 3, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8]).unwrap_err();
        assert!(e.to_string().contains("encapsulation 0x0003"), "{e}");
        let bytes = encode::imu(true, 5, "x", [0.0; 3]);
        let e = Imu::decode(&bytes[..bytes.len() - 3]).unwrap_err();
        assert!(
            e.to_string()
                .contains("inside `linear_acceleration_covariance`"),
            "{e}"
        );
        assert_eq!(
            decode_float64(&encode::float64(false, -3.25)).unwrap(),
            -3.25
        );
    }
}
