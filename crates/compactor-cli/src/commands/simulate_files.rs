//! The files of `compactor simulate`: the vertical model's `timeseries.csv` and `events.csv`,
//! and the set a simulation on either model writes (tables, summary, force plot).

use anyhow::Context as _;
use compactor_core::model::PlateState;
use compactor_core::simulate::EventRecord;
use serde::Serialize;

use crate::plot::{Figure, LinePlot};
use crate::series_csv::SeriesCsvWriter;

/// The header of `timeseries.csv`.
pub(crate) const TIMESERIES_HEADER: [&str; 13] = [
    "t_s",
    "z1_m",
    "z2_m",
    "v1_m_s",
    "v2_m_s",
    "gap_m",
    "z_e_m",
    "z_p_m",
    "F_b_N",
    "F_ex_N",
    "F_r_N",
    "angle_rad",
    "phase",
];

/// The header of `events.csv`.
pub(crate) const EVENTS_HEADER: [&str; 6] = [
    "t_s",
    "kind",
    "from",
    "to",
    "force_before_N",
    "force_after_N",
];

/// `timeseries.csv` as bytes, through the CLI's one time-series writer.
pub(crate) fn timeseries_csv(rows: &[PlateState]) -> anyhow::Result<Vec<u8>> {
    let mut w = SeriesCsvWriter::new(TIMESERIES_HEADER, rows.len() * 200)?;
    for r in rows {
        let values = [
            r.z1_m,
            r.z2_m,
            r.v1_m_s,
            r.v2_m_s,
            r.gap_m,
            r.z_e_m,
            r.z_p_m,
            r.soil_force_n,
            r.exciter_force_n,
            r.buffer_force_n,
            r.exciter_angle_rad,
        ];
        let mut phase = [0u8; 4];
        w.row(r.t_s, values, &[r.phase.code().encode_utf8(&mut phase)])?;
    }
    w.finish()
}

/// `events.csv` as bytes.
pub(crate) fn events_csv(events: &[EventRecord]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(EVENTS_HEADER)?;
    for e in events {
        w.write_record([
            format!("{:?}", e.t_s),
            e.kind.to_string(),
            e.from.code().to_string(),
            e.to.code().to_string(),
            format!("{:?}", e.force_before_n),
            format!("{:?}", e.force_after_n),
        ])?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// The files of a simulation on either model: its time series and events, the summary, and
/// the force plot as PNG and SVG.
pub(super) fn simulation_files(
    timeseries: Vec<u8>,
    events: Vec<u8>,
    summary: &impl Serialize,
    fig: &LinePlot,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut json = serde_json::to_vec_pretty(summary).context("summary.json")?;
    json.push(b'\n');
    let mut files = vec![
        ("timeseries.csv".to_string(), timeseries),
        ("events.csv".to_string(), events),
        ("summary.json".to_string(), json),
    ];
    files.extend(fig.rendered("forces")?);
    Ok(files)
}
