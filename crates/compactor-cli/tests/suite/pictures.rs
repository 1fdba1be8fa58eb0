//! The pictures as a site engineer reads them: what each file and picture says about the run
//! it comes from, checked on the files' text (CSV headers and rows, SVG elements).

use std::fs::read_to_string;

use crate::common::{compactor, map_cmd, s, stderr};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("pictures", tag)
}

/// Every file of a bifurcation diagram says each override, the CSVs on every row and the
/// pictures in their titles: a diagram read on its own says what it was computed for.
#[test]
fn every_file_of_a_bifurcation_carries_every_override() {
    let dir = tmp_dir("bif-overrides");
    let o = compactor(&[
        "bifurcation",
        "--scenario",
        "frame1",
        "--freq",
        "45..46:0.5",
        "--samples",
        "2",
        "--transient",
        "20",
        "--set",
        "c_e=5e4",
        "--set",
        "m_a=1000",
        "--quiet",
        "--out",
        s(&dir),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names = crate::common::names(&dir);
    assert_eq!(names.len(), 7, "{names:?}");
    for name in &names {
        let text = read_to_string(dir.join(name));
        if name.ends_with(".png") {
            continue; // the same drawing as the .svg beside it
        }
        let text = text.unwrap();
        if name.ends_with(".csv") {
            let mut r = csv::Reader::from_reader(text.as_bytes());
            let h = r.headers().unwrap().clone();
            let (si, oi) = (
                h.iter()
                    .position(|c| c == "scenario")
                    .expect("a scenario column"),
                h.iter()
                    .position(|c| c == "overrides")
                    .expect("an overrides column"),
            );
            let rows: Vec<_> = r.records().map(|r| r.unwrap()).collect();
            // No special point lies in this stretch: special_points.csv may be a header only.
            assert!(
                !rows.is_empty() || name == "special_points.csv",
                "{name} has no rows"
            );
            for row in rows {
                assert_eq!(&row[si], "frame1", "{name}");
                assert_eq!(&row[oi], "c_e=5e4 m_a=1000", "{name}");
            }
        } else {
            assert!(
                text.contains("c_e=5e4") && text.contains("m_a=1000"),
                "{name} does not name both overrides"
            );
        }
    }
}

/// The `x`, `width` pairs of map.html's cell rectangles, in the page's order.
fn cell_rects(page: &str) -> Vec<(f64, f64)> {
    let attr = |r: &str, name: &str| -> f64 {
        let v = &r[r.find(&format!(" {name}=\"")).unwrap() + name.len() + 3..];
        v[..v.find('"').unwrap()].parse().unwrap()
    };
    page.split("<rect class=\"cell\"")
        .skip(1)
        .map(|r| (attr(r, "x"), attr(r, "width")))
        .collect()
}

/// map.json counts the modes at its top level (no `"none"` key for a map without sweeps), and
/// a one-row map's picture labels its row with its value, not a scale around it.
#[test]
fn a_one_row_map_counts_at_the_top_and_labels_its_row() {
    let dir = tmp_dir("one-row");
    let o = map_cmd()
        .scenario("frame1")
        .freq("30..60:1")
        .load("350")
        .max_periods("300")
        .quiet()
        .out(s(&dir))
        .run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_str(&read_to_string(dir.join("map.json")).unwrap()).unwrap();
    let counts = doc["counts"].as_object().expect("counts an object");
    assert!(counts.get("none").is_none(), "{counts:?}");
    let total: u64 = counts.values().map(|v| v.as_u64().expect("a count")).sum();
    assert_eq!(total, 31, "{counts:?}");
    assert!(
        counts.contains_key("periodic_loss_of_contact"),
        "{counts:?}"
    );
    assert!(doc["counts_by_sweep"].is_null());
    let svg = read_to_string(dir.join("modes.svg")).unwrap();
    assert!(
        svg.contains(">\n350\n<"),
        "the row's value is not on the axis"
    );
    assert!(!svg.contains(">\n340\n<") && !svg.contains(">\n360\n<"));

    // map.html: 31 columns in 760 px, each ending exactly where the next begins (no seam).
    let page = read_to_string(dir.join("map.html")).unwrap();
    let rects = cell_rects(&page);
    assert_eq!(rects.len(), 31);
    for w in rects.windows(2) {
        assert_eq!(w[0].0 + w[0].1, w[1].0, "a seam between columns: {w:?}");
    }
    // The values the map was computed for, and the tolerances one per row, not as JSON.
    let inputs = &page[page.find("<h2>Inputs</h2>").unwrap()..].replace("<wbr>", "");
    assert!(inputs.contains("soil.stiffness_n_per_m") && inputs.contains("machine.frame_mass_kg"));
    let tol = &inputs[inputs.find("id=\"tolerances\"").unwrap()..];
    let tol = &tol[..tol.find("</table>").unwrap()];
    assert!(tol.contains("<th>rtol</th>") && !tol.contains('{'), "{tol}");
}
