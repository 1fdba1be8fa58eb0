//! The map page: `map.html` opened in a real headless Chromium (the Debian package `chromium`;
//! `.ci/run` installs it). The page's script must run without an error, wire up every cell of
//! `map.csv` with its coordinates and figures, and select the cell named in the URL
//! (`#cell=0:I`) as a hover or tap does.
//!
//! Ignored by a plain `cargo test` (it needs Chromium); `.ci/run` runs it with `--ignored`, where a
//! missing Chromium is a failure. `COMPACTOR_CHROMIUM=PATH` picks another binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("html", tag)
}

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("COMPACTOR_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for name in ["chromium", "chromium-browser"] {
        for dir in std::env::split_paths(&path).chain([PathBuf::from("/usr/bin")]) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Chromium on `url`: the DOM after the page's scripts ran, and the browser's stderr (console
/// messages included).
fn dump_dom(browser: &Path, profile: &Path, url: &str) -> (String, String) {
    dump_dom_at(browser, profile, url, (1280, 900))
}

/// [`dump_dom`] in a window of `size` (width, height) CSS pixels.
fn dump_dom_at(
    browser: &Path,
    profile: &Path,
    url: &str,
    (width, height): (u32, u32),
) -> (String, String) {
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            // The width test reads a frame holding the page (both files).
            "--allow-file-access-from-files",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={width},{height}"))
        .args(["--dump-dom", url])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("chromium starts");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("chromium did not finish within 120 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let o: Output = child.wait_with_output().unwrap();
    assert!(o.status.success(), "chromium: {:?}", o.status);
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// The tooltip text of cell `i` (direction 0) in the dumped DOM.
fn title_of(dom: &str, i: usize) -> Option<String> {
    let at = dom.find(&format!("data-d=\"0\" data-i=\"{i}\""))?;
    let rest = &dom[at..];
    let end_rect = rest.find("</rect>")?;
    let rect = &rest[..end_rect];
    let t0 = rect.find("<title>")? + "<title>".len();
    let t1 = rect.find("</title>")?;
    Some(unescape(&rect[t0..t1]))
}

/// The number after `label` on its line of `text`.
fn number_after(text: &str, label: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with(label))?;
    line[label.len()..]
        .split_whitespace()
        .next()?
        .trim_end_matches([':', ','])
        .parse()
        .ok()
}

/// The value of `<body>`'s attribute `name` in the dumped DOM.
fn body_attr(dom: &str, name: &str) -> Option<String> {
    let body = &dom[dom.find("<body")?..];
    let body = &body[..body.find('>')?];
    let at = body.find(&format!(" {name}=\""))? + name.len() + 3;
    Some(body[at..at + body[at..].find('"')?].to_string())
}

/// The headless Chromium to drive, and the small map's page written into a fresh folder named
/// after `what`: the browser, the folder (removed when dropped) and its `map/`.
fn chromium_and_small_map(what: &str) -> (PathBuf, crate::common::Scratch, PathBuf) {
    let browser = chromium().expect(
        "chromium not found: apt-get install chromium (.ci/run does), or COMPACTOR_CHROMIUM=PATH",
    );
    let dir = tmp_dir(what);
    let out = dir.join("map");
    let o = crate::common::small_map()
        .quiet()
        .out(out.to_str().unwrap())
        .run();
    assert!(matches!(o.status.code(), Some(0) | Some(3)), "{o:?}");
    (browser, dir, out)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

#[test]
#[ignore = "needs chromium (the Debian package; .ci/run runs it with --ignored)"]
fn map_html_in_a_headless_chromium_shows_every_cell_with_its_figures() {
    let (browser, dir, out) = chromium_and_small_map("page");
    let page = std::fs::read_to_string(out.join("map.html")).unwrap();
    // Self-contained: nothing to fetch (the one URL is the SVG namespace, never loaded).
    let urls = page.matches("http").count();
    let namespaces = page.matches("http://www.w3.org/2000/svg").count();
    assert_eq!(
        urls, namespaces,
        "the page names a URL besides the SVG namespace"
    );
    for attr in [" src=", " href=", "@import", "url("] {
        assert!(!page.contains(attr), "the page loads something: `{attr}`");
    }
    assert!(
        !page.contains("<title>mode"),
        "the tooltips come from the script, not the file"
    );

    let url = format!("file://{}#cell=0:5", out.join("map.html").display());
    let (dom, log) = dump_dom(&browser, &dir.join("profile"), &url);
    assert!(
        !log.contains("Uncaught"),
        "script error in the console:\n{log}"
    );
    // The page's window.onerror puts any script error on <body> as this attribute.
    if let Some(at) = dom.find("data-script-error=\"") {
        panic!("script error: {}", &dom[at..(at + 200).min(dom.len())]);
    }

    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| {
            let mut r = csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader(l.as_bytes());
            let rec = r.records().next().unwrap().unwrap();
            rec.iter().map(str::to_string).collect()
        })
        .collect();
    assert_eq!(rows.len(), 8);
    assert!(
        dom.contains(&format!("<body data-ready=\"{}\"", rows.len())),
        "the script did not wire up {} cells",
        rows.len()
    );
    for (i, r) in rows.iter().enumerate() {
        let t = title_of(&dom, i).unwrap_or_else(|| panic!("cell {i} has no tooltip"));
        let f: f64 = r[col("freq_hz")].parse().unwrap();
        let m: f64 = r[col("m_a_kg")].parse().unwrap();
        assert!(
            t.starts_with(&format!("frequency {f} Hz, static load {m} kg")),
            "cell {i}: {t}"
        );
        let mode = compactor_core::modes::Mode::ALL
            .iter()
            .find(|m| m.name() == r[col("mode")])
            .unwrap()
            .label();
        assert!(
            t.contains(&format!("mode: {mode}")),
            "cell {i}: {mode}: {t}"
        );
        if !r[col("period")].is_empty() {
            assert!(
                t.contains(&format!(", period {}", r[col("period")])),
                "cell {i}: {t}"
            );
        }
        let peak_kn: f64 = r[col("peak_force_n")].parse::<f64>().unwrap() / 1e3;
        let shown = number_after(&t, "largest soil force: ").unwrap();
        assert!(
            close(shown, peak_kn, 1e-3),
            "cell {i}: {shown} vs {peak_kn}"
        );
        let cf: f64 = r[col("contact_fraction")].parse().unwrap();
        let shown = number_after(&t, "plate on the soil: ").unwrap() / 100.0;
        assert!(close(shown, cf, 5e-3), "cell {i}: {shown} vs {cf}");
        match r[col("multiplier_modulus")].parse::<f64>() {
            Ok(mu) => {
                let shown = number_after(&t, "largest Floquet multiplier |mu| ").unwrap();
                assert!(close(shown, mu, 1e-3), "cell {i}: {shown} vs {mu}");
                let meaning = if mu < 1.0 {
                    "stable below 1"
                } else {
                    "unstable"
                };
                assert!(t.contains(meaning), "cell {i}: {t}");
            }
            Err(_) => assert!(t.contains("Floquet multiplier: not known"), "{t}"),
        }
    }
    // The URL's cell is selected, as a hover or tap selects one.
    let info = &dom[dom.find("id=\"info\"").unwrap()..];
    let info = &info[..info.find("</div>").unwrap()];
    assert!(info.contains("data-cell=\"0:5\""), "{info}");
    let expect = format!(
        "frequency {} Hz, static load {} kg",
        rows[5][col("freq_hz")],
        rows[5][col("m_a_kg")]
    );
    assert!(info.contains(&expect), "{info}");
}

/// At a phone's width (390 px) and a desktop's (1280 px) nothing of the page lies beyond the
/// window's right edge: the reader scrolls neither the page nor a table sideways to reach the
/// map, the info panel or a value. The page is laid out in a frame of that width (a headless
/// window is at least 500 px wide), whose parent lists what sticks out.
#[test]
#[ignore = "needs chromium (the Debian package; .ci/run runs it with --ignored)"]
fn map_html_in_a_headless_chromium_fits_a_phone_and_a_desktop_without_sideways_scrolling() {
    let (browser, dir, out) = chromium_and_small_map("widths");
    for width in [390, 1280] {
        let frame = out.join(format!("frame-{width}.html"));
        std::fs::write(
            &frame,
            format!(
                "<!DOCTYPE html><html><body><iframe id=\"f\" src=\"map.html#cell=0:5\" \
                 style=\"width:{width}px;height:2000px;border:0\"></iframe><script>\
                 document.getElementById('f').addEventListener('load', function () {{\
                 var d = this.contentDocument, out = [];\
                 d.querySelectorAll('*').forEach(function (e) {{\
                 var r = e.getBoundingClientRect();\
                 if (r.right > {width} + 0.5) {{ out.push(e.tagName + ' ' + \
                 (e.id || e.getAttribute('class') || '') + ' to ' + Math.round(r.right)); }} }});\
                 document.body.setAttribute('data-page', String(d.documentElement.scrollWidth));\
                 document.body.setAttribute('data-beyond', out.slice(0, 10).join('; '));\
                 }});</script></body></html>"
            ),
        )
        .unwrap();
        let (dom, _) = dump_dom_at(
            &browser,
            &dir.join("profile"),
            &format!("file://{}", frame.display()),
            (width + 100, 900),
        );
        let page: u32 = body_attr(&dom, "data-page")
            .unwrap_or_else(|| panic!("{width} px: the frame did not load: {dom}"))
            .parse()
            .unwrap();
        assert!(page <= width, "at {width} px the page is {page} px wide");
        let beyond = body_attr(&dom, "data-beyond").unwrap();
        assert!(
            beyond.is_empty(),
            "at {width} px these stick out to the right: {beyond}"
        );
    }
}

/// `map --boundaries`: the page draws each refined boundary of `boundaries.csv` as a line
/// across its row, between the centres of its two cells in proportion to where it lies, and
/// keys the kinds of boundary it drew.
#[test]
fn map_html_draws_each_refined_boundary_between_its_two_cells() {
    let dir = tmp_dir("boundaries");
    let out = dir.join("map");
    let o = crate::common::map_cmd()
        .scenario("frame1")
        .freq("46..48:1")
        .load("350")
        .flag("--boundaries")
        .quiet()
        .out(out.to_str().unwrap())
        .run();
    assert!(matches!(o.status.code(), Some(0) | Some(3)), "{o:?}");
    let page = std::fs::read_to_string(out.join("map.html")).unwrap();
    let csv = std::fs::read_to_string(out.join("boundaries.csv")).unwrap();
    let mut r = csv::Reader::from_reader(csv.as_bytes());
    let head = r.headers().unwrap().clone();
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert!(
        !rows.is_empty(),
        "frame 1 doubles its period near 47 Hz: {csv}"
    );
    let lines: Vec<&str> = page.split("<g class=\"bd\"").skip(1).collect();
    assert_eq!(
        lines.len(),
        rows.len(),
        "one line per row of boundaries.csv"
    );
    // The cells' rects: x and width of each, in order of the axis (one row).
    let rects: Vec<(f64, f64)> = page
        .split("<rect class=\"cell\"")
        .skip(1)
        .map(|r| {
            let num = |k: &str| -> f64 {
                let at = r.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
                r[at..at + r[at..].find('"').unwrap()].parse().unwrap()
            };
            (num("x"), num("width"))
        })
        .collect();
    assert_eq!(rects.len(), 3);
    let centre = |i: usize| rects[i].0 + rects[i].1 / 2.0;
    for (row, line) in rows.iter().zip(&lines) {
        let below: f64 = row[col("freq_hz_below")].parse().unwrap();
        let above: f64 = row[col("freq_hz_above")].parse().unwrap();
        let at: f64 = row[col("boundary_freq_hz")].parse().unwrap();
        let i = (below - 46.0).round() as usize;
        let x1 = line.find(" x1=\"").unwrap() + 5;
        let x: f64 = line[x1..x1 + line[x1..].find('"').unwrap()]
            .parse()
            .unwrap();
        let expect = centre(i) + (centre(i + 1) - centre(i)) * (at - below) / (above - below);
        assert!(
            (x - expect).abs() <= 0.1,
            "the boundary at {at} Hz is drawn at x = {x}, not {expect}"
        );
    }
    let key = &page[page
        .find("id=\"boundary-key\"")
        .expect("a key to the lines")..];
    let key = &key[..key.find("</p>").unwrap()];
    for row in &rows {
        let kind = &row[col("kind")];
        let words = match kind {
            "period_doubling" => "period doubling",
            "fold" => "fold",
            "neimark_sacker" => "Neimark-Sacker",
            "grazing" => "grazing",
            _ => "other change",
        };
        assert!(key.contains(words), "the key names no {kind}: {key}");
    }
}
