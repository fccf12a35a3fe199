//! The design report of a small bundled run: every section, figures that
//! parse as SVG, a regime table that matches summary.json, no external URL.
use std::path::Path;
use std::process::Command;

fn gearchaos(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(args)
        .output()
        .expect("runs");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

const FAST: [&str; 4] = [
    "--set",
    "solver.record_periods=40",
    "--set",
    "solver.transient_periods_max=150",
];

/// The sections of the small run's report.
const SECTIONS: [&str; 7] = [
    "findings",
    "gear-pair",
    "regimes",
    "maps",
    "design",
    "motions",
    "reproduce",
];

fn small_run(dir: &Path) {
    let d = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let speed = d("speed");
    let mut a = vec![
        "sweep",
        "studies/seed.toml",
        "--param",
        "omega",
        "--from",
        "0.55",
        "--to",
        "0.85",
    ];
    a.extend([
        "--points",
        "6",
        "--direction",
        "both",
        "--quiet",
        "--out",
        &speed,
    ]);
    a.extend(FAST);
    gearchaos(&a);
    let map = d("map");
    let mut a = vec![
        "map",
        "studies/seed.toml",
        "--x",
        "omega:0.5:1.0:3",
        "--y",
        "backlash:0.05:0.15:2",
    ];
    a.extend(["--quiet", "--out", &map]);
    a.extend(FAST);
    gearchaos(&a);
    let design = d("design");
    let mut a = vec![
        "optimise",
        "studies/design-seed.toml",
        "--budget",
        "6",
        "--quiet",
        "--out",
        &design,
    ];
    a.extend([
        "--set",
        "optimise.speeds=3",
        "--set",
        "optimise.window_points=3",
        "--set",
        "optimise.speed_scan_points=5",
    ]);
    a.extend(FAST);
    gearchaos(&a);
    gearchaos(&["report", dir.to_str().unwrap()]);
}

fn svg_blocks(html: &str) -> Vec<&str> {
    let mut out = vec![];
    let mut rest = html;
    while let Some(i) = rest.find("<svg") {
        let j = rest[i..].find("</svg>").expect("closed svg") + i + 6;
        out.push(&rest[i..j]);
        rest = &rest[j..];
    }
    out
}

/// Decodes standard base64 (written here, apart from the report's encoder).
fn unbase64(t: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {}", c as char),
    };
    let t = t.trim_end_matches('=').as_bytes();
    let mut out = vec![];
    let (mut acc, mut bits) = (0u32, 0);
    for &c in t {
        acc = (acc << 6) | u32::from(val(c));
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}

/// `(width, height, bytes)` of every `<img>` whose source is an inline PNG.
fn inline_pngs(html: &str) -> Vec<(u32, u32, Vec<u8>)> {
    html.split("<img ")
        .skip(1)
        .filter_map(|tag| {
            let tag = &tag[..tag.find('>')?];
            let data = attr(tag, "src").strip_prefix("data:image/png;base64,")?;
            Some((
                attr(tag, "width").parse().ok()?,
                attr(tag, "height").parse().ok()?,
                unbase64(data),
            ))
        })
        .collect()
}

fn attr<'a>(row: &'a str, name: &str) -> &'a str {
    let k = format!("{name}=\"");
    let i = row
        .find(&k)
        .unwrap_or_else(|| panic!("{name} missing in {row}"))
        + k.len();
    let j = row[i..].find('"').unwrap() + i;
    &row[i..j]
}

#[test]
fn report_of_a_small_bundled_run() {
    let dir = tempfile::tempdir().unwrap();
    small_run(dir.path());
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    for id in SECTIONS {
        assert!(
            html.contains(&format!("<section id=\"{id}\">")),
            "section {id} missing"
        );
    }
    assert!(
        html.contains("Avoid") || html.contains("Runs smoothly"),
        "no plain-language finding"
    );
    assert!(html.contains("Best design found"));
    assert!(!html.contains("Recommended design"));
    assert!(html.contains("assumed"), "assumed values not flagged");
    assert!(
        html.contains(env!("CARGO_PKG_VERSION")),
        "tool version missing"
    );

    // Offline: no URL of any kind, no external resource.
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "external URL in report.html"
    );
    assert!(!html.contains("<link"), "external resource in report.html");
    // The only sources are the figures' own PNG bytes, inline; each decodes
    // to a PNG of the size its tag states.
    let images = inline_pngs(&html);
    assert_eq!(
        images.len(),
        html.matches(" src=").count(),
        "a source that is not an inline PNG"
    );
    for (w, h, png) in &images {
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let be = |i: usize| u32::from_be_bytes([png[i], png[i + 1], png[i + 2], png[i + 3]]);
        assert_eq!((be(16), be(20)), (*w, *h));
    }

    // Every inline figure parses as SVG (XML with an <svg> root and text).
    let svgs = svg_blocks(&html);
    assert!(
        svgs.len() + images.len() >= 8,
        "{} figures",
        svgs.len() + images.len()
    );
    for s in &svgs {
        let doc =
            roxmltree::Document::parse(s).unwrap_or_else(|e| panic!("figure does not parse: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        assert!(
            doc.descendants().any(|n| n.has_tag_name("text")),
            "figure without text"
        );
    }

    // The regime table is the summary's regime intervals, row for row.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("speed/summary.json")).unwrap(),
    )
    .unwrap();
    let intervals = summary["regime_intervals"].as_array().unwrap();
    let rows: Vec<&str> = html.split("<tr class=\"regime\"").skip(1).collect();
    assert_eq!(rows.len(), intervals.len());
    for (row, iv) in rows.iter().zip(intervals) {
        assert_eq!(attr(row, "data-class"), iv["class"].as_str().unwrap());
        assert_eq!(
            attr(row, "data-direction"),
            iv["direction"].as_str().unwrap()
        );
        let from: f64 = attr(row, "data-from").parse().unwrap();
        let to: f64 = attr(row, "data-to").parse().unwrap();
        assert!((from - iv["from"].as_f64().unwrap()).abs() < 1e-12);
        assert!((to - iv["to"].as_f64().unwrap()).abs() < 1e-12);
    }

    // Markdown: same sections, figures as files beside it.
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for t in [
        "## Findings",
        "## The gear pair",
        "## Motion regimes",
        "## Stability maps",
        "## Design windows",
        "## Representative motions",
    ] {
        assert!(md.contains(t), "{t} missing from report.md");
    }
    let mut figs = 0;
    for part in md.split("](").skip(1) {
        let path = &part[..part.find(')').unwrap()];
        assert!(
            dir.path().join(path).is_file(),
            "report.md references missing {path}"
        );
        figs += 1;
    }
    assert!(figs >= 8, "{figs} figures in report.md");
}

#[test]
fn report_of_an_empty_folder_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["report"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("no results found"), "{e}");
}

/// `gearchaos report DIR`: exit status, stderr.
fn report_status(dir: &Path) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["report", dir.to_str().unwrap()])
        .output()
        .expect("runs");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A small sweep's result folder.
fn sweep_folder(dir: &Path) -> std::path::PathBuf {
    let out = dir.join("speed");
    let mut a = vec![
        "sweep",
        "studies/seed.toml",
        "--param",
        "omega",
        "--from",
        "0.5",
        "--to",
        "0.9",
        "--points",
        "3",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(FAST);
    gearchaos(&a);
    out
}

#[test]
fn a_truncated_points_file_is_an_input_error_and_no_report_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = sweep_folder(dir.path());
    let p = out.join("points.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    // Cut in the middle of the last row (after its direction column).
    let last = text[..text.len() - 1].rfind('\n').unwrap() + 1;
    let cut = last + text[last..].find(",up,").unwrap() + 5;
    std::fs::write(&p, &text[..cut]).unwrap();
    let (code, err) = report_status(&out);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("points.csv") && err.contains("line 4"),
        "{err}"
    );
    assert!(!out.join("report.html").exists() && !out.join("report.md").exists());
}

#[test]
fn a_missing_points_file_is_an_input_error_and_no_report_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = sweep_folder(dir.path());
    std::fs::remove_file(out.join("points.csv")).unwrap();
    let (code, err) = report_status(&out);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("points.csv") && err.contains("missing"),
        "{err}"
    );
    assert!(!out.join("report.html").exists());
}

#[test]
fn a_summary_of_another_schema_version_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = sweep_folder(dir.path());
    let p = out.join("summary.json");
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("\"schema_version\": 1"));
    std::fs::write(
        &p,
        text.replace("\"schema_version\": 1", "\"schema_version\": 99"),
    )
    .unwrap();
    let (code, err) = report_status(&out);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("summary.json") && err.contains("schema 99"),
        "{err}"
    );
    assert!(!out.join("report.html").exists());
    // And one without any version (an older tool's file).
    std::fs::write(&p, text.replace("\"schema_version\": 1,", "")).unwrap();
    let (code, err) = report_status(&out);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("schema_version"), "{err}");
}

/// A suite of the seed pair stated and derived from its drawing: the report
/// compares their inputs, rates the dynamic factor against ISO K_v, and is
/// titled after its final folder (not the staging folder).
#[test]
fn geometry_suite_report_compares_the_pairs_and_rates_kv() {
    let dir = tempfile::tempdir().unwrap();
    let studies = std::fs::canonicalize("studies").unwrap();
    let sweep = dir.path().join("geo-speed.toml");
    std::fs::write(
        &sweep,
        format!(
            "extends = \"{}\"\nname = \"geo-speed\"\n[analysis]\nkind = \"sweep\"\n[sweep]\nparam = \"rpm\"\nfrom = 500\nto = 5000\npoints = 10\ndirection = \"up\"\n",
            studies.join("seed-geometry.toml").display()
        ),
    )
    .unwrap();
    let suite = dir.path().join("geo.toml");
    std::fs::write(
        &suite,
        format!(
            "name = \"geo\"\n[analysis]\nkind = \"suite\"\n[suite]\nstudies = [\"{}\", \"{}\", \"geo-speed.toml\"]\n",
            studies.join("seed.toml").display(),
            studies.join("seed-geometry.toml").display()
        ),
    )
    .unwrap();
    let out = dir.path().join("geo");
    let mut a = vec![
        "run",
        suite.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(FAST);
    gearchaos(&a);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Dynamic design report — geo<"), "title");
    assert!(
        !html.contains("partial"),
        "staging folder name in the report"
    );
    // One drawing table for the two studies of the derived pair.
    let drawn: Vec<&str> = html.split("From the gear drawing of ").skip(1).collect();
    assert_eq!(drawn.len(), 1);
    let names = &drawn[0][..drawn[0].find(" (").unwrap()];
    assert!(
        names.contains("seed-geometry") && names.contains("geo-speed"),
        "{names}"
    );
    // The stiffness ratio of the comparison is the drawing's over the
    // seed's stated 5.968e9 N/m.
    let summary = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(p)).unwrap()).unwrap()
    };
    let geo = summary("seed-geometry/summary.json");
    let k_iso = geo["parameters"]["gear"]["iso_mesh_stiffness_n_m"]
        .as_f64()
        .unwrap();
    let row = html
        .split("<tr")
        .find(|r| r.contains("mean mesh stiffness k_m, N/m"))
        .expect("comparison row");
    assert!(
        row.contains(&format!("<td>{:.3}</td>", k_iso / 5.968e9)),
        "{row}"
    );
    // points.csv carries ISO K_v: linear in speed below N_S n_E1
    // (K_v = N K + 1), and the finding quotes the largest excess over it.
    let kv = &geo["parameters"]["gear"]["kv"];
    let n_sub = kv["n_s"].as_f64().unwrap() * kv["resonance_speed_rpm"].as_f64().unwrap();
    let pts = std::fs::read_to_string(out.join("geo-speed/points.csv")).unwrap();
    let mut lines = pts.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (rpm, df, kvc) = (col("rpm"), col("dynamic_factor"), col("kv_iso"));
    let rows: Vec<(f64, f64, f64)> = lines
        .map(|l| {
            let c: Vec<f64> = l
                .split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect();
            (c[rpm], c[df], c[kvc])
        })
        .collect();
    assert_eq!(rows.len(), 10);
    let slopes: Vec<f64> = rows
        .iter()
        .filter(|r| r.0 <= n_sub)
        .map(|r| (r.2 - 1.0) / r.0)
        .collect();
    assert!(slopes.len() >= 3);
    for s in &slopes {
        // points.csv keeps 10 significant digits.
        assert!((s / slopes[0] - 1.0).abs() < 1e-6, "{slopes:?}");
    }
    let worst = rows
        .iter()
        .map(|r| r.1 - r.2)
        .fold(f64::NEG_INFINITY, f64::max);
    if worst > 0.0 {
        assert!(html.contains(&format!(
            "exceeds ISO 6336-1 K_v (method B) by up to {worst:.2}"
        )));
    } else {
        assert!(html.contains("stays below ISO 6336-1 K_v"));
    }
    let svg = std::fs::read_to_string(out.join("geo-speed/dynamic_factor.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(doc
        .descendants()
        .any(|n| n.text().is_some_and(|t| t.contains("ISO 6336-1 K_v"))));
    // The drawing is rated (issue 38): its table states the safety factors
    // of summary.json, and the verdict judges "safe" by the rating with
    // each point's dynamic factor; 4,000 rpm (near the resonance) fails it.
    let rating = &geo["parameters"]["rating"];
    let s_h0 = rating["s_h"][0].as_f64().unwrap();
    assert!(
        html.contains(&format!("ISO 6336 rating of {names} at")),
        "{names}"
    );
    assert!(html.contains(&format!("{s_h0:.3} / ")), "S_H {s_h0:.3}");
    let verdict = &html[html.find("Verdict.").expect("a verdict")..];
    let verdict = &verdict[..verdict.find("</p>").unwrap()];
    assert!(
        verdict.contains("S_H ≥ 1 and S_F ≥ 1 by ISO 6336 with the nonlinear dynamic load"),
        "{verdict}"
    );
    let (s_h, s_f) = (col("s_h"), col("s_f"));
    let at_4000 = pts
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect::<Vec<f64>>()
        })
        .find(|c| (c[rpm] - 4000.0).abs() < 1e-6)
        .expect("a point at 4000 rpm");
    assert!(at_4000[s_h].min(at_4000[s_f]) < 1.0, "{at_4000:?}");
    assert!(verdict.contains("failing the rating at"), "{verdict}");
    assert!(out.join("geo-speed/rating.svg").is_file());
    assert!(html.contains("Safety factors against pitting (S_H) and root breakage (S_F)"));
}

/// Whether the browser tests can run: Chromium and poppler found. Under CI
/// (`GEARCHAOS_BROWSER=1`, set by `.ci/run` after installing them) they
/// must; elsewhere a missing browser skips them with the reason.
fn browser_available(test: &str) -> bool {
    let found = |name: &str| {
        std::env::var_os("PATH")
            .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(name).is_file()))
    };
    let ok = (found("chromium") || std::env::var_os("GEARCHAOS_CHROMIUM").is_some())
        && found("pdftotext")
        && found("pdfinfo");
    if !ok {
        assert!(
            std::env::var_os("GEARCHAOS_BROWSER").is_none(),
            "{test}: GEARCHAOS_BROWSER is set but chromium or pdftotext/pdfinfo is missing"
        );
        eprintln!(
            "{test}: skipped: chromium and poppler-utils (pdftotext, pdfinfo) are not installed"
        );
    }
    ok
}

fn tool(name: &str, args: &[&str]) -> String {
    let o = Command::new(name).args(args).output().expect("runs");
    assert!(
        o.status.success(),
        "{name} {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The titles of a PDF's outline items, as Chromium writes them in
/// uncompressed outline objects: `/Title (ASCII)` or `/Title <FEFF...>`
/// (UTF-16BE in hex).
fn outline_titles(pdf: &[u8]) -> Vec<String> {
    let text = String::from_utf8_lossy(pdf);
    text.split("/Title ")
        .skip(1)
        .filter_map(|rest| {
            if let Some(hex) = rest.strip_prefix("<FEFF") {
                let hex = &hex[..hex.find('>')?];
                let units: Vec<u16> = (0..hex.len() / 4)
                    .map(|k| u16::from_str_radix(&hex[4 * k..4 * k + 4], 16).ok())
                    .collect::<Option<_>>()?;
                String::from_utf16(&units).ok()
            } else {
                let lit = rest.strip_prefix('(')?;
                Some(lit[..lit.find(')')?].to_string())
            }
        })
        .collect()
}

#[test]
fn the_report_prints_to_a_pdf_that_leads_with_the_verdict() {
    if !browser_available("pdf") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    small_run(dir.path());
    let d = dir.path().to_str().unwrap();
    gearchaos(&["report", d, "--pdf"]);
    let pdf = dir.path().join("report.pdf");
    let bytes = std::fs::read(&pdf).unwrap();
    assert_eq!(&bytes[..5], b"%PDF-");
    let info = tool("pdfinfo", &[pdf.to_str().unwrap()]);
    let pages: usize = info
        .lines()
        .find_map(|l| l.strip_prefix("Pages:"))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(0);
    // A page per section at least: findings, gear pair, regimes, maps,
    // design, motions, reproduce.
    assert!(pages >= 7, "{pages} pages");
    let text = tool("pdftotext", &["-layout", pdf.to_str().unwrap(), "-"]);
    let verdict = text.find("Verdict.").expect("the verdict in the PDF");
    let findings = text.find("Findings").expect("the findings in the PDF");
    assert!(findings < verdict, "the verdict opens the findings section");
    assert!(
        text.contains("Over speed") && text.contains("page 1 of"),
        "{}",
        &text[..2000.min(text.len())]
    );
    // Bookmarks: the document outline names every section of the HTML,
    // and the print has a table of contents line linking to them.
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    let sections: Vec<&str> = html
        .split("<section id=\"")
        .skip(1)
        .filter_map(|s| s.split_once("<h2>")?.1.split_once("</h2>").map(|t| t.0))
        .collect();
    let titles = outline_titles(&bytes);
    assert!(sections.len() >= 7, "{sections:?}");
    for s in &sections {
        assert!(
            titles.iter().any(|t| t == s),
            "bookmark {s:?} missing: {titles:?}"
        );
    }
    assert!(
        text.contains("Contents:"),
        "a table of contents in the print"
    );
    // The same again replaces the PDF it wrote; a PDF it did not write is
    // refused and left as it is.
    gearchaos(&["report", d, "--pdf"]);
    std::fs::write(&pdf, b"%PDF- a designer's own file").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["report", d, "--pdf"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("report.pdf"));
    assert_eq!(std::fs::read(&pdf).unwrap(), b"%PDF- a designer's own file");
}

#[test]
fn a_pdf_without_a_browser_is_a_clear_error_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(dir.path().join("a-folder")).unwrap();
    for (browser, why) in [
        ("no-such-browser", "no such file"),
        ("a-folder", "a folder, not the browser's program file"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
            .args(["run", "studies/seed.toml", "--pdf", "--quiet", "--out"])
            .arg(&out)
            .env("GEARCHAOS_CHROMIUM", dir.path().join(browser))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(
            err.contains("report.pdf needs headless Chromium")
                && err.contains("GEARCHAOS_CHROMIUM=")
                && err.contains(browser)
                && err.contains(why)
                && err.contains("nothing was run or written")
                && !err.contains("were written"),
            "{err}"
        );
        assert!(!out.exists(), "the run went ahead without the browser");
    }
}

/// A stand-in browser that never exits: it starts a helper (as Chromium
/// starts its renderers), writes the helper's pid to `$FAKE_PIDS` and
/// waits.
fn hanging_browser(dir: &Path) -> std::path::PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let p = dir.join("hanging-browser");
    std::fs::write(
        &p,
        "#!/bin/sh\nsleep 300 &\necho $! > \"$FAKE_PIDS\"\nwait\n",
    )
    .unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    p
}

/// Whether process `pid` has ended (gone, or a zombie nobody reaped yet),
/// waiting up to 5 s.
fn ended(pid: &str) -> bool {
    for _ in 0..100 {
        match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
            Err(_) => return true,
            Ok(s)
                if s.rsplit(')')
                    .next()
                    .is_some_and(|r| r.trim_start().starts_with('Z')) =>
            {
                return true
            }
            Ok(_) => std::thread::sleep(std::time::Duration::from_millis(50)),
        }
    }
    false
}

/// A result folder of a quick simulate in `dir/r`, and a scratch TMPDIR.
fn quick_result(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let r = dir.join("r");
    gearchaos(&[
        "simulate",
        "studies/spur-sdof.toml",
        "--out",
        r.to_str().unwrap(),
    ]);
    let tmp = dir.join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    (r, tmp)
}

/// What a print left: the result folder's partial PDFs and the browser
/// profiles under the scratch TMPDIR.
fn print_leftovers(r: &Path, tmp: &Path) -> Vec<String> {
    let names = |d: &Path| -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    };
    let mut out: Vec<String> = names(r)
        .into_iter()
        .filter(|n| n.contains(".tmp") || n == "report.pdf")
        .collect();
    out.extend(names(tmp));
    out
}

#[test]
fn a_browser_that_never_exits_is_stopped_with_its_helpers_at_the_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let (r, tmp) = quick_result(dir.path());
    let pids = dir.path().join("pids");
    let t0 = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["report", r.to_str().unwrap(), "--pdf"])
        .env("GEARCHAOS_CHROMIUM", hanging_browser(dir.path()))
        .env("GEARCHAOS_PDF_TIMEOUT_S", "1")
        .env("FAKE_PIDS", &pids)
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("did not finish within 1 s") && err.contains("GEARCHAOS_PDF_TIMEOUT_S"),
        "{err}"
    );
    assert!(t0.elapsed().as_secs_f64() < 30.0);
    let helper = std::fs::read_to_string(&pids).unwrap();
    assert!(
        ended(helper.trim()),
        "the browser's helper {helper} lives on"
    );
    assert_eq!(print_leftovers(&r, &tmp), Vec::<String>::new());
    // An unusable timeout is refused before any work.
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["report", r.to_str().unwrap(), "--pdf"])
        .env("GEARCHAOS_CHROMIUM", hanging_browser(dir.path()))
        .env("GEARCHAOS_PDF_TIMEOUT_S", "0")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("GEARCHAOS_PDF_TIMEOUT_S") && err.contains("1 <= value <= 3600"),
        "{err}"
    );
}

#[test]
fn an_interrupted_print_leaves_no_browser_and_no_scratch_files() {
    let dir = tempfile::tempdir().unwrap();
    let (r, tmp) = quick_result(dir.path());
    let pids = dir.path().join("pids");
    let mut child = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(["report", r.to_str().unwrap(), "--pdf"])
        .env("GEARCHAOS_CHROMIUM", hanging_browser(dir.path()))
        .env("FAKE_PIDS", &pids)
        .env("TMPDIR", &tmp)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !std::fs::read_to_string(&pids).is_ok_and(|s| s.ends_with('\n')) {
        assert!(t0.elapsed().as_secs() < 30, "the browser never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let helper = std::fs::read_to_string(&pids).unwrap();
    assert!(
        ended(helper.trim()),
        "the browser's helper {helper} lives on"
    );
    assert_eq!(print_leftovers(&r, &tmp), Vec::<String>::new());
    // The folder is not blocked: the next report there runs.
    gearchaos(&["report", r.to_str().unwrap()]);
}

/// Distinct colours of a PNG (the screenshot is not blank when there are
/// many).
fn colours(png_path: &Path) -> usize {
    let mut d = png::Decoder::new(std::fs::File::open(png_path).unwrap());
    d.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut r = d.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let step = info.color_type.samples();
    let mut seen = std::collections::HashSet::new();
    for px in buf[..info.buffer_size()].chunks_exact(step) {
        seen.insert(px[..3.min(step)].to_vec());
    }
    seen.len()
}

#[test]
fn chromium_renders_every_section_figure_and_the_verdict_chart() {
    if !browser_available("browser") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    small_run(dir.path());
    let html = dir.path().join("report.html");
    let profile = tempfile::tempdir().unwrap();
    let chromium = std::env::var("GEARCHAOS_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let base = [
        "--headless".to_string(),
        "--no-sandbox".into(),
        "--disable-gpu".into(),
        "--disable-dev-shm-usage".into(),
        format!("--user-data-dir={}", profile.path().display()),
    ];
    let o = Command::new(&chromium)
        .args(&base)
        .arg("--dump-dom")
        .arg(&html)
        .output()
        .unwrap();
    assert!(o.status.success());
    let dom = String::from_utf8_lossy(&o.stdout);
    let source = std::fs::read_to_string(&html).unwrap();
    for id in SECTIONS {
        assert!(
            dom.contains(&format!("<section id=\"{id}\">")),
            "section {id} not in the DOM"
        );
    }
    assert!(dom.contains("id=\"verdict\""), "no verdict in the DOM");
    assert_eq!(
        dom.matches("<figure>").count(),
        source.matches("<figure>").count(),
        "figures lost in the browser"
    );
    assert!(
        source.contains("Operating-speed verdict"),
        "no verdict chart"
    );
    // Each section rendered alone (a copy of the page with the other
    // sections hidden: a screenshot at an anchor of the long page catches
    // the layout before the figures settle, a blank viewport) is not blank.
    for id in ["findings", "regimes", "maps", "motions"] {
        let shot = dir.path().join(format!("{id}.png"));
        let view = dir.path().join(format!("view-{id}.html"));
        std::fs::write(
            &view,
            source.replacen(
                "</head>",
                &format!("<style>section:not(#{id}),nav{{display:none}}</style></head>"),
                1,
            ),
        )
        .unwrap();
        let url = format!("file://{}", view.display());
        let o = Command::new(&chromium)
            .args(&base)
            .arg("--window-size=1200,900")
            .arg(format!("--screenshot={}", shot.display()))
            .arg(&url)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let n = colours(&shot);
        assert!(n > 50, "section {id}: screenshot has {n} colours (blank?)");
    }
}
