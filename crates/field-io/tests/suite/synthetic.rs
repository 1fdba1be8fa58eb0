//! A synthetic recording with known `F_ex`, `F_b` and exciter angle, through the CSV reader and the
//! whole processing chain, with realistic sensor noise, offsets and quantisation.

use field_io::csv::CsvReader;
use field_io::{ForceOptions, Layout, PulseEventKind, Reader, Recording};

const LAYOUT: &str = r#"
source = "csv"
[csv]
delimiter = ";"
decimal = ","
units_row = 2
time_column = "t"
[machine]
scenario = "frame1"
[[accelerometer]]
name = "VL"
part = "plate"
x_m = 0.300
y_m = 0.230
vertical = { column = "VL" }
[[accelerometer]]
name = "VR"
part = "plate"
x_m = 0.300
y_m = -0.215
vertical = { column = "VR" }
[[accelerometer]]
name = "HL"
part = "plate"
x_m = -0.270
y_m = 0.230
vertical = { column = "HL" }
[[accelerometer]]
name = "HR"
part = "plate"
x_m = -0.270
y_m = -0.215
vertical = { column = "HR" }
[[accelerometer]]
name = "R"
part = "frame"
x_m = -0.05
vertical = { column = "R" }
[proximity]
sensors = [
  { name = "I1", angle_deg = 0.0, column = "I1" },
  { name = "I2", angle_deg = 90.0, column = "I2" },
  { name = "I3", angle_deg = 180.0, column = "I3" },
  { name = "I4", angle_deg = 270.0, column = "I4" },
]
[load_cell]
column = "LC"
"#;

/// xorshift64* with Box–Muller: reproducible noise without a dependency.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

struct Truth {
    t: Vec<f64>,
    freq: Vec<f64>,
    psi_deg: Vec<f64>,
    f_ex: Vec<f64>,
    f_b: Vec<f64>,
}

const G: f64 = 9.81;
const G0: f64 = 9.80665;
const OFFSET_DEG: f64 = 17.0;

fn synth() -> (String, Truth) {
    let fs = 3200.0;
    let n = (3.0 * fs) as usize;
    let (m_lower, m_f, me_e) = (315.0, 385.0, 0.64);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let pos = [
        (0.300, 0.230),
        (0.300, -0.215),
        (-0.270, 0.230),
        (-0.270, -0.215),
    ];
    let accel_offset_g = [0.021, -0.028, 0.012, -0.009, 0.025];
    let lc_mean = 2500.0;
    // Double jump: one contact pulse per two periods, 30 % of them; its mean carries the weight.
    let contact = 0.3;
    let peak = ((m_lower + m_f) * G + lc_mean) / (contact * 2.0 / std::f64::consts::PI);
    let mut csv = String::from("t;VL;VR;HL;HR;R;I1;I2;I3;I4;LC\r\ns;g;g;g;g;g;V;V;V;V;N\r\n");
    let mut truth = Truth {
        t: vec![],
        freq: vec![],
        psi_deg: vec![],
        f_ex: vec![],
        f_b: vec![],
    };
    let mut phase = 0.4; // shaft angle at t = 0, rad
    for i in 0..n {
        let t = i as f64 / fs;
        let f = 51.0 + 0.3 * (std::f64::consts::TAU * 0.3 * t).sin();
        if i > 0 {
            phase += std::f64::consts::TAU * f / fs;
        }
        let w = std::f64::consts::TAU * f;
        let f_ex = me_e * w * w * phase.sin();
        let u = (phase / (2.0 * std::f64::consts::TAU)).fract();
        let f_b = if u < contact {
            peak * (std::f64::consts::PI * u / contact).sin()
        } else {
            0.0
        };
        let f2 = G + 3.0 * (phase + 1.0).sin();
        let f_lc = lc_mean + 800.0 * (phase + 0.5).sin() + 12.0 * rng.normal();
        let f1 = (f_b + f_ex - m_f * f2 - f_lc) / m_lower;
        let pitch = 20.0 * (phase + 0.3).sin();
        let roll = 3.0 * (phase - 0.7).sin();
        csv.push_str(&format!("{t:.7}"));
        let sensor = |v: f64, k: usize, rng: &mut Rng| {
            let g = v / G0 + accel_offset_g[k] + 0.15 * rng.normal();
            let q = (g / 0.049).round() * 0.049;
            format!(";{q:.3}")
        };
        for (k, (x, y)) in pos.iter().enumerate() {
            let s = sensor(f1 + pitch * x + roll * y, k, &mut rng);
            csv.push_str(&s);
        }
        let s = sensor(f2, 4, &mut rng);
        csv.push_str(&s);
        let psi = phase.to_degrees();
        for k in 0..4 {
            let d = (psi - (90.0 * k as f64 + OFFSET_DEG) + 180.0).rem_euclid(360.0) - 180.0;
            let mut v = 0.5 + 21.5 * (-(d / 10.0).powi(2)).exp() + 0.03 * rng.normal();
            // One missing pulse of I3 around t = 1.5 s.
            if k == 2 && (1.49..1.51).contains(&t) {
                v = 0.5;
            }
            // One doubled pulse of I2 around t = 2.2 s, 45 deg after the real one.
            if k == 1 && (2.19..2.21).contains(&t) {
                let d2 = (d - 45.0 + 180.0).rem_euclid(360.0) - 180.0;
                v += 21.5 * (-(d2 / 10.0).powi(2)).exp();
            }
            csv.push_str(&format!(";{v:.3}"));
        }
        csv.push_str(&format!(";{f_lc:.1}\r\n"));
        truth.t.push(t);
        truth.freq.push(f);
        truth.psi_deg.push(psi);
        truth.f_ex.push(f_ex);
        truth.f_b.push(f_b);
    }
    (csv.replace('.', ","), truth)
}

#[test]
fn synthetic_recording_is_reconstructed_within_the_issue_tolerances() {
    let (csv, truth) = synth();
    let layout = Layout::from_toml_str(LAYOUT, "synth.toml").unwrap();
    let raw = CsvReader::new(csv.as_bytes(), "synth.csv")
        .read(&layout)
        .unwrap();
    let rec = Recording::assemble(raw, &layout, "synth.csv").unwrap();
    let forces = rec.forces(&ForceOptions::default()).unwrap();
    let rep = &forces.exciter;
    let cal = rep.calibration.as_ref().expect("calibrated");
    assert!((cal.offset_deg - OFFSET_DEG).abs() < 1.0, "offset {cal:?}");
    assert!((cal.amplitude_ratio - 1.0).abs() < 0.02, "{cal:?}");
    assert!(
        rep.events.iter().any(
            |e| matches!(&e.kind, PulseEventKind::Missing { sensor, count: 1 } if sensor == "I3")
        ),
        "missing pulse not reported: {:?}",
        rep.events
    );
    assert!(
        rep.events.iter().any(
            |e| matches!(&e.kind, PulseEventKind::Doubled { sensor } if sensor == "I2")
                && (2.18..2.22).contains(&e.t_s)
        ),
        "doubled pulse not reported: {:?}",
        rep.events
    );

    let s = &forces.series;
    let (freq, angle, f_ex, f_b) = (
        s.values("freq").unwrap(),
        s.values("angle").unwrap(),
        s.values("F_ex").unwrap(),
        s.values("F_b").unwrap(),
    );
    let inner: Vec<usize> = (0..s.len())
        .filter(|&i| truth.t[i] > 0.05 && truth.t[i] < 2.95)
        .collect();
    let peak = truth.f_b.iter().cloned().fold(0.0, f64::max);
    let rms = |a: &[f64], b: &[f64]| {
        (inner.iter().map(|&i| (a[i] - b[i]).powi(2)).sum::<f64>() / inner.len() as f64).sqrt()
    };
    let fb_err = rms(f_b, &truth.f_b);
    let fex_err = rms(f_ex, &truth.f_ex);
    let max_f_err = inner
        .iter()
        .map(|&i| (freq[i] - truth.freq[i]).abs())
        .fold(0.0, f64::max);
    let max_angle_err = inner
        .iter()
        .map(|&i| {
            ((angle[i].to_degrees() - truth.psi_deg[i] + 180.0).rem_euclid(360.0) - 180.0).abs()
        })
        .fold(0.0, f64::max);
    println!(
        "synthetic: offset {:.2} deg, F_b RMS error {:.0} N = {:.2} % of peak {:.0} N, F_ex RMS error {:.0} N, max |df| {:.4} Hz, max angle error {:.2} deg",
        cal.offset_deg,
        fb_err,
        100.0 * fb_err / peak,
        peak,
        fex_err,
        max_f_err,
        max_angle_err
    );
    assert!(
        fb_err < 0.03 * peak,
        "F_b RMS error {fb_err} N vs peak {peak} N"
    );
    assert!(fex_err < 0.03 * 65_700.0, "F_ex RMS error {fex_err} N");
    assert!(max_f_err < 0.05, "frequency error {max_f_err} Hz");
    assert!(max_angle_err < 2.0, "angle error {max_angle_err} deg");
}

#[test]
fn offset_is_refused_in_continuous_contact() {
    // Same machine, but the soil force never reaches zero: no flight, no calibration.
    let (csv, _) = synth();
    let layout = Layout::from_toml_str(LAYOUT, "synth.toml").unwrap();
    let raw = CsvReader::new(csv.as_bytes(), "synth.csv")
        .read(&layout)
        .unwrap();
    let mut rec = Recording::assemble(raw, &layout, "synth.csv").unwrap();
    // Add 80 kN of sinusoidal contact force in phase with nothing the exciter does: the plate
    // sensors see it, so F_b = old + 80 kN (1.2 + sin) never vanishes.
    let t = rec.series.time_s().to_vec();
    let mut series = compactor_core::TimeSeries::new(t.clone()).unwrap();
    for c in rec.series.channels() {
        let mut v = c.values.clone();
        if ["VL.up", "VR.up", "HL.up", "HR.up"].contains(&c.name.as_str()) {
            for (x, &ti) in v.iter_mut().zip(&t) {
                *x += 80_000.0 * (1.2 + (std::f64::consts::TAU * 7.0 * ti).sin()) / 315.0;
            }
        }
        series
            .add_channel(c.name.clone(), c.unit.clone(), v)
            .unwrap();
    }
    rec.series = series;
    let e = rec
        .forces(&ForceOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cannot calibrate the proximity ring offset"),
        "{e}"
    );
    assert!(e.contains("set proximity.offset_deg in the layout"), "{e}");
    // With the offset given, it works.
    let opts = ForceOptions {
        offset_deg: Some(OFFSET_DEG),
        ..ForceOptions::default()
    };
    assert!(rec.forces(&opts).is_ok());
}
