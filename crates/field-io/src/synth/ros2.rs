//! The ROS 2 message schemas the MCAP writer declares.

/// `sensor_msgs/msg/Imu` in the `ros2msg` schema encoding, with its dependencies.
pub(super) const IMU_MSG: &str = "std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
";

pub(super) const FLOAT64_MSG: &str = "float64 data\n";

pub(super) const PROXIMITY_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "compactor_msgs/ProximitySample",
  "description": "One sample of the four inductive proximity sensors on the exciter housing.",
  "type": "object",
  "properties": {
    "t": {
      "type": "number",
      "description": "sample time in seconds (Unix time, same clock as the IMU header stamps)"
    },
    "volts": {
      "type": "array",
      "items": { "type": "number" },
      "minItems": 4,
      "maxItems": 4,
      "description": "analog outputs of Ini_1..Ini_4 in volts (0-24 V)"
    }
  },
  "required": ["t", "volts"]
}
"#;
