//! The bundled paper frames are Table 1 of the source paper, to the digit: machine, exciter
//! frequency and soil. The values here are typed from the table, not read from the files, so an
//! edit of a scenario file that moves any of them fails this test.

use compactor_core::params::LoadMode;
use compactor_core::Scenario;

/// `(frame, f Hz, k_e N/m, c_e N s/m, k_p N/m)` of Table 1.
const TABLE_1: [(&str, f64, f64, f64, f64); 3] = [
    ("frame1", 51.0, 5.7e7, 2.3e5, 3.2e8),
    ("frame2", 54.0, 1.0e8, 3.1e5, 5.8e8),
    ("frame3", 35.0, 4.9e7, 2.1e5, 2.8e8),
];

#[test]
fn bundled_frames_carry_table_1() {
    for (name, f_hz, k_e, c_e, k_p) in TABLE_1 {
        let s = Scenario::bundled(name).unwrap();
        let p = &s.params;
        let m = &p.machine;
        assert_eq!(m.frame_mass_kg, 385.0, "{name}: m_f");
        assert_eq!(m.plate_mass_kg, 295.0, "{name}: m_b");
        assert_eq!(m.eccentric_mass_kg, 20.0, "{name}: m_e");
        assert_eq!(m.eccentricity_m, 0.032, "{name}: e");
        assert_eq!(m.buffer_stiffness_n_per_m, 2e6, "{name}: k_r");
        assert_eq!(m.buffer_damping_ns_per_m, 15000.0, "{name}: c_r");
        assert_eq!(p.exciter.freq_hz, f_hz, "{name}: f");
        assert_eq!(p.exciter.phase_rad, 0.0, "{name}: phi0");
        assert_eq!(p.soil.stiffness_n_per_m, k_e, "{name}: k_e");
        assert_eq!(p.soil.damping_ns_per_m, c_e, "{name}: c_e");
        assert_eq!(p.soil.plastic_stiffness_n_per_m, Some(k_p), "{name}: k_p");
        assert_eq!(p.load.mode, LoadMode::Mass, "{name}: m_a enters as mass");
        assert!(s.cone.is_none(), "{name}: soil given, not derived");
        assert!(s.source.contains("Table 1"), "{name}: {}", s.source);
        // The hold-down is ours (not in the paper): inside the range where all three findings
        // hold (tests/paper.rs).
        let m_a = p.load.added_mass_kg;
        assert!((310.0..=380.0).contains(&m_a), "{name}: m_a {m_a}");
    }
}
