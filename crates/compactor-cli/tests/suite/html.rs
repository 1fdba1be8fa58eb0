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
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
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

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

#[test]
#[ignore = "needs chromium (the Debian package; .ci/run runs it with --ignored)"]
fn issue_14_map_html_in_a_headless_chromium_shows_every_cell_with_its_figures() {
    let browser = chromium().expect(
        "chromium not found: apt-get install chromium (.ci/run does), or COMPACTOR_CHROMIUM=PATH",
    );
    let dir = tmp_dir("page");
    let out = dir.join("map");
    let o = crate::common::small_map()
        .quiet()
        .out(out.to_str().unwrap())
        .run();
    assert!(matches!(o.status.code(), Some(0) | Some(3)), "{o:?}");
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
