//! field-io's ROS 2 CDR decoder against bytes written by an independent encoder: the Python
//! `mcap-ros2-support` package (`tests/data/independent/make_ros2_fixture.py` made the file).

use field_io::cdr::{decode_float64, Imu};

#[test]
fn decodes_imu_and_float64_written_by_mcap_ros2_support() {
    let bytes = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/independent/ros2_imu_float64.mcap"
    ))
    .expect("fixture");
    let mut imus = Vec::new();
    let mut loads = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("mcap") {
        let m = m.expect("message");
        match m.channel.topic.as_str() {
            "/compactor/plate/front_left/imu" => imus.push(Imu::decode(&m.data).expect("Imu")),
            "/compactor/load_cell" => loads.push(decode_float64(&m.data).expect("Float64")),
            t => panic!("unexpected topic {t}"),
        }
    }
    assert_eq!((imus.len(), loads.len()), (8, 8));
    for (k, imu) in imus.iter().enumerate() {
        let k_f = k as f64;
        assert_eq!(imu.stamp_sec, 1_783_502_067);
        assert_eq!(imu.stamp_nanosec, 500_000_000 + 312_500 * k as u32);
        assert_eq!(imu.frame_id, "plate_front_left_imu");
        assert_eq!(imu.orientation, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(
            imu.linear_acceleration,
            [0.5 * k_f, -0.25, 9.75 + 0.125 * k_f]
        );
        assert_eq!(
            imu.linear_acceleration_covariance,
            [2.25, 0.0, 0.0, 0.0, 2.25, 0.0, 0.0, 0.0, 2.25]
        );
        assert_eq!(loads[k], 2500.0 + 0.5 * k_f);
    }
}
