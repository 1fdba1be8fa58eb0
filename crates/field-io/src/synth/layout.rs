//! The layout TOML that goes with a synthetic recording, CSV or MCAP.

use std::fmt::Write as _;

use super::*;

pub(super) fn toml_str(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// The first line of the layout synth writes for the recording named `file`.
fn own_marker(file: &str) -> String {
    format!(
        "# Layout of {file}, written by field-io's synth with the recording (a simulated WBB 530)."
    )
}

/// True when `text` (a layout file, or its first line) begins with the line synth writes into
/// the layout of the recording named `file` (its file name): a layout synth wrote for that
/// recording, not one written by hand or for another recording of the same stem.
///
/// ```
/// use field_io::synth::is_own_layout;
/// let text = "# Layout of f1.csv, written by field-io's synth with the recording (a simulated WBB 530).\n";
/// assert!(is_own_layout(text, "f1.csv"));
/// assert!(!is_own_layout(text, "f1.mcap"));
/// assert!(!is_own_layout("# my layout\nsource = \"csv\"\n", "f1.csv"));
/// ```
pub fn is_own_layout(text: &str, file: &str) -> bool {
    text.lines().next() == Some(own_marker(file).as_str())
}

pub(super) fn layout_head(rec: &SynthRecording, file: &str, source: &str) -> String {
    let m = &rec.params.machine;
    let mut t = String::new();
    let _ = writeln!(t, "{}", own_marker(file));
    let _ = writeln!(t, "description = {}", toml_str(&rec.description));
    let _ = writeln!(t, "source = \"{source}\"");
    t + &format!(
        "\n[machine]                          # the simulated machine\n\
             frame_mass_kg = {:?}\n\
             plate_mass_kg = {:?}\n\
             eccentric_mass_kg = {:?}\n\
             eccentricity_m = {:?}\n\
             buffer_stiffness_n_per_m = {:?}\n\
             buffer_damping_ns_per_m = {:?}\n\
             added_mass_kg = {:?}                # m_a: used only without a [load_cell]\n",
        m.frame_mass_kg,
        m.plate_mass_kg,
        m.eccentric_mass_kg,
        m.eccentricity_m,
        m.buffer_stiffness_n_per_m,
        m.buffer_damping_ns_per_m,
        rec.params.load.added_mass_kg,
    )
}

pub(super) fn layout_proximity(
    rec: &SynthRecording,
    sensor: impl Fn(&ProximityChannel, usize) -> String,
) -> String {
    let mut t = String::new();
    let offset = if rec.model.offset_in_layout {
        format!("{:?}", rec.model.proximity.ring_offset_deg)
    } else {
        "\"auto\"".to_string()
    };
    let _ = write!(
        t,
        "\n# Ini_1 forward (0 deg), Ini_2 top, Ini_3 rear, Ini_4 bottom; the unbalance passes them in\n\
         # that order. The ring offset is {}.\n\
         [proximity]\nrotation = \"increasing\"\nthreshold_v = \"auto\"\noffset_deg = {offset}\nsensors = [\n",
        if rec.model.offset_in_layout {
            "the simulated one"
        } else {
            "calibrated from the flight phases, as on site"
        }
    );
    for (k, p) in rec.proximity.iter().enumerate() {
        let _ = writeln!(
            t,
            "  {{ name = {}, angle_deg = {:?}, {}, unit = \"V\" }},",
            toml_str(&p.name),
            p.angle_deg,
            sensor(p, k)
        );
    }
    t.push_str("]\n");
    t
}

/// The layout TOML of [`write_csv_to`]'s export; `file` names the recording in a comment.
pub fn csv_layout_toml(rec: &SynthRecording, file: &str) -> String {
    let mut t = layout_head(rec, file, "csv");
    t.push_str("\n[csv]\ndelimiter = \";\"\ndecimal = \",\"\nheader_row = 1\nunits_row = 2\n");
    let _ = writeln!(t, "time_column = \"{CSV_TIME}\"\ntime_unit = \"s\"");
    for a in &rec.accelerometers {
        let n = &a.placement.name;
        let _ = write!(
            t,
            "\n[[accelerometer]]\nname = {}\npart = \"{}\"\nx_m = {:?}\ny_m = {:?}\n\
             vertical = {{ column = {}, unit = \"g\" }}\n\
             longitudinal = {{ column = {}, unit = \"g\" }}\n",
            toml_str(n),
            a.part,
            a.placement.x_m,
            a.placement.y_m,
            toml_str(&format!("{n}_Z")),
            toml_str(&format!("{n}_X")),
        );
    }
    t.push_str(&layout_proximity(rec, |p, _| {
        format!("column = {}", toml_str(&p.name))
    }));
    if rec.load_cell.is_some() {
        let _ = write!(
            t,
            "\n# Load cell between hold-down and frame, compression positive.\n[load_cell]\ncolumn = \"{CSV_LOAD_CELL}\"\nunit = \"kN\"\n"
        );
    }
    t
}

/// The layout TOML of [`write_mcap_to`]'s log; `file` names the recording in a comment.
pub fn mcap_layout_toml(rec: &SynthRecording, file: &str) -> String {
    let mut t = layout_head(rec, file, "mcap");
    for a in &rec.accelerometers {
        let topic = toml_str(&a.placement.topic);
        let _ = write!(
            t,
            "\n[[accelerometer]]\nname = {}\npart = \"{}\"\nx_m = {:?}\ny_m = {:?}\n\
             vertical = {{ topic = {topic}, field = \"linear_acceleration.z\", unit = \"m/s^2\" }}\n\
             longitudinal = {{ topic = {topic}, field = \"linear_acceleration.x\", unit = \"m/s^2\" }}\n",
            toml_str(&a.placement.name),
            a.part,
            a.placement.x_m,
            a.placement.y_m,
        );
    }
    t.push_str(&layout_proximity(rec, |_, k| {
        format!("topic = \"{MCAP_PROXIMITY}\", field = \"volts[{k}]\", time = \"t\"")
    }));
    if rec.load_cell.is_some() {
        let _ = write!(
            t,
            "\n# Load cell (std_msgs/msg/Float64, newtons, stamped by log_time).\n[load_cell]\ntopic = \"{MCAP_LOAD_CELL}\"\nfield = \"data\"\nunit = \"N\"\n"
        );
    }
    t
}
