//! Reports: `run --report` and `demo` write every figure as SVG and PNG and a self-contained
//! report.html; `compare --report` and `sweep --report` draw their plots; and report.html
//! renders in headless Chromium with no console errors, every image decoded and a 3-D view
//! that drew something.
//!
//! The browser tests need Debian's `chromium`. Without it they print `SKIPPED: <test>: <reason>`
//! on standard error and pass, so
//! that `cargo test --release` works on a fresh machine, unless `UMBRA_REQUIRE_BROWSER=1` is
//! set, as `.ci/run` does after installing chromium: then a missing browser fails them.
//! `UMBRA_CHROMIUM` names another binary.

use crate::common::{ok, repo_string as repo, skipped, umbra};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Why a browser test was skipped.
const NO_CHROMIUM: &str = "headless Chromium not found (apt-get install -y chromium)";

/// The figures of every run: (a)–(e) at slot instants, then SNR and separation between slots.
const FIGURES: [&str; 7] =
    ["tracks", "altitude", "snr", "disguise_cdf", "separation", "snr_between", "separation_between"];

/// A short run of Case 5 with a report (3 intervals, 500 samples: well under a second).
fn short_report(out: &Path) {
    let o = umbra(&[
        "run",
        &repo("scenarios/paper/case5.toml"),
        "--report",
        "--set",
        "mission.intervals=3",
        "--set",
        "planner.samples=500",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o);
}

/// The full Case 5 run with its report (10 intervals; about half a second in release).
fn case5_report(out: &Path) {
    ok(&umbra(&["run", &repo("scenarios/paper/case5.toml"), "--report", "--out", out.to_str().unwrap()]));
}

fn check_figures(dir: &Path, names: &[&str]) {
    for name in names {
        let svg = std::fs::read_to_string(dir.join(format!("figures/{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{name}.svg");
        assert!(svg.contains("<text"), "{name}.svg has no text");
        let png = std::fs::read(dir.join(format!("figures/{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        assert!(png.len() > 5_000, "{name}.png is nearly empty");
    }
}

/// Every `src=` and `href=` of the page points into the page or beside it, never to a network.
fn check_self_contained(html: &str) {
    for attr in ["src=\"", "href=\"", "src='", "href='"] {
        for (at, _) in html.match_indices(attr) {
            let value = &html[at + attr.len()..(at + attr.len() + 12).min(html.len())];
            assert!(
                !(value.starts_with("http") || value.starts_with("//")),
                "network reference at byte {at}: {}",
                &html[at..(at + 80).min(html.len())]
            );
        }
    }
    assert!(!html.contains("<link"), "external stylesheet");
    assert!(!html.contains("type=\"module\""), "module scripts need a loader");
}

#[test]
fn run_report_writes_every_figure_and_a_self_contained_page() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    short_report(&out);
    check_figures(&out, &FIGURES);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    check_self_contained(&html);
    assert_eq!(html.matches("src=\"data:image/svg+xml;base64,").count(), FIGURES.len());
    for needle in [
        "id=\"umbra-data\"",
        "id=\"view3d\"",
        "OrbitControls",
        "uav3",
        "node3",
        "eavesdropping ratio",
        "d_safe",
        "Between slots",
        "<h2>SNR share by UAV</h2>",
        "id=\"share-note\"",
    ] {
        assert!(html.contains(needle), "report.html lacks {needle}");
    }
    // The run's other outputs are still there and unchanged in form.
    assert!(out.join("trajectory.csv").exists() && out.join("metrics.json").exists());
    // Without --report, no figures.
    let plain = dir.path().join("plain");
    ok(&umbra(&[
        "run",
        &repo("scenarios/paper/case1.toml"),
        "--set",
        "mission.intervals=1",
        "--out",
        plain.to_str().unwrap(),
    ]));
    assert!(!plain.join("report.html").exists() && !plain.join("figures").exists());
}

/// Case 2 with uav2 starting 20 km from the node: over one interval it stays far, its share of
/// F_j is about (0.5 km / 20 km)² < 0.1 %, and the share table marks it and names it below.
#[test]
fn a_uav_far_from_every_node_is_marked_in_the_share_table() {
    let dir = tempfile::tempdir().unwrap();
    let text = crate::common::case(2);
    let far = text.replacen("position_m = [0.0, 300.0, 400.0]", "position_m = [0.0, 20000.0, 400.0]", 1);
    assert_ne!(far, text);
    let scenario = dir.path().join("far.toml");
    std::fs::write(&scenario, far).unwrap();
    let out = dir.path().join("r");
    ok(&umbra(&[
        "run",
        scenario.to_str().unwrap(),
        "--report",
        "--set",
        "mission.intervals=1",
        "--set",
        "planner.samples=500",
        "--out",
        out.to_str().unwrap(),
    ]));
    let m = crate::common::metrics(&out);
    let share = m["per_node"][0]["uav_snr_share"].as_array().unwrap();
    assert!(share[1].as_f64().unwrap() < 0.001 && share[0].as_f64().unwrap() > 0.999, "{share:?}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let table = &html[html.find("<h2>SNR share by UAV</h2>").expect("the share table")..];
    let table = &table[..table.find("</p>").unwrap()];
    assert!(table.contains("<th>uav1 %</th><th>uav2 † %</th>"), "{table}");
    let cells: Vec<String> =
        share.iter().map(|x| format!("<td class=\"num\">{:.1}</td>", 100.0 * x.as_f64().unwrap())).collect();
    assert!(table.contains(&cells.concat()), "{table}");
    assert!(table.contains("below 5 %") && table.trim_end().ends_with(": uav2."), "{table}");
}

#[test]
fn demo_writes_a_report_by_default_and_one_uav_has_no_separation_curve() {
    let dir = tempfile::tempdir().unwrap();
    let demo = dir.path().join("demo");
    ok(&umbra(&[
        "demo",
        "--set",
        "mission.intervals=2",
        "--set",
        "planner.samples=300",
        "--out",
        demo.to_str().unwrap(),
    ]));
    check_figures(&demo, &FIGURES);
    let lone = dir.path().join("lone");
    ok(&umbra(&[
        "run",
        &repo("scenarios/paper/case1.toml"),
        "--report",
        "--set",
        "mission.intervals=2",
        "--out",
        lone.to_str().unwrap(),
    ]));
    check_figures(&lone, &FIGURES);
    let svg = std::fs::read_to_string(lone.join("figures/separation.svg")).unwrap();
    assert!(svg.contains("one UAV"));
}

#[test]
fn compare_and_sweep_reports_draw_their_plots() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("c");
    let common = [
        "--runs",
        "3",
        "--planners",
        "rrt-paper,random",
        "--set",
        "mission.intervals=2",
        "--set",
        "planner.samples=300",
    ];
    let scenario = repo("scenarios/paper/case2.toml");
    let mut args = vec!["compare", &scenario, "--report", "--out", c.to_str().unwrap()];
    args.extend(common);
    let o = umbra(&args);
    ok(&o);
    check_figures(&c, &["compare_metrics", "plan_times", "disguise_cdf", "example_tracks"]);
    // The terminal lists the figures written, by name.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout
            .contains("report.html and figures/{compare_metrics, plan_times, disguise_cdf, example_tracks}.{svg, png}"),
        "{stdout}"
    );
    let html = std::fs::read_to_string(c.join("report.html")).unwrap();
    check_self_contained(&html);
    assert_eq!(html.matches("src=\"data:image/svg+xml;base64,").count(), 4);
    assert!(html.contains("scenario.toml") && html.contains("d_safe = 20 m"), "the compare report shows the scenario");
    assert!(c.join("compare.csv").exists());

    let s = dir.path().join("s");
    let mut args = vec!["sweep", &scenario, "--param", "eavesdropping.threshold_db", "--values", "2,3", "--report"];
    args.extend(["--out", s.to_str().unwrap()]);
    args.extend(common);
    let o = umbra(&args);
    ok(&o);
    check_figures(&s, &["sweep", "sweep_health"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("report.html and figures/{sweep, sweep_health}.{svg, png}"), "{stdout}");
    check_self_contained(&std::fs::read_to_string(s.join("report.html")).unwrap());
}

/// One `<text>` element of a plotters SVG: its anchor point, font size, anchor and content.
#[derive(Debug)]
struct SvgText {
    x: f64,
    y: f64,
    size: f64,
    anchor: String,
    rotated: bool,
    text: String,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(&tag[at..at + tag[at..].find('"')?])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).and_then(|v| v.parse().ok()).unwrap_or_else(|| panic!("no numeric {name} in {tag}"))
}

fn svg_texts(svg: &str) -> Vec<SvgText> {
    svg.split("<text")
        .skip(1)
        .map(|rest| {
            let end = rest.find('>').unwrap();
            let tag = &rest[..end];
            let body = &rest[end + 1..rest.find("</text>").unwrap()];
            SvgText {
                x: num(tag, "x"),
                y: num(tag, "y"),
                size: num(tag, "font-size"),
                anchor: attr(tag, "text-anchor").unwrap_or("start").to_string(),
                rotated: tag.contains("transform="),
                text: body.trim().replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">"),
            }
        })
        .collect()
}

/// The SVG's width and height.
fn svg_size(svg: &str) -> (f64, f64) {
    let tag = &svg[..svg.find('>').unwrap()];
    (num(tag, "width"), num(tag, "height"))
}

/// The plot rectangle (x0, y0, x1, y1): the extent of the light mesh lines, which span it.
fn plot_rect(svg: &str) -> (f64, f64, f64, f64) {
    let mut r = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for rest in svg.split("<line").skip(1) {
        let tag = &rest[..rest.find('>').unwrap()];
        if attr(tag, "opacity") != Some("0.05") {
            continue;
        }
        for (x, y) in [("x1", "y1"), ("x2", "y2")] {
            let (x, y) = (num(tag, x), num(tag, y));
            r = (r.0.min(x), r.1.min(y), r.2.max(x), r.3.max(y));
        }
    }
    assert!(r.0 < r.2 && r.1 < r.3, "no mesh lines in the SVG");
    r
}

/// The width of `text` at `size`, from DejaVu Sans's advance widths rounded up by class.
fn text_width(text: &str, size: f64) -> f64 {
    let em: f64 = text
        .chars()
        .map(|c| match c {
            ' ' | 'i' | 'l' | 'j' | '\'' | '.' | ',' | ':' | ';' | '|' | '!' => 0.32,
            't' | 'f' | 'r' | '(' | ')' | '[' | ']' | '-' => 0.42,
            'm' | 'w' | 'M' | 'W' | '—' => 1.0,
            c if c.is_ascii_uppercase() => 0.78,
            _ => 0.64,
        })
        .sum();
    em * size
}

/// Every text (but the rotated y-axis description) lies within the figure.
fn assert_text_in_frame(name: &str, svg: &str) {
    let (w, h) = svg_size(svg);
    for t in svg_texts(svg).iter().filter(|t| !t.rotated) {
        let width = text_width(&t.text, t.size);
        let left = match t.anchor.as_str() {
            "middle" => t.x - width / 2.0,
            "end" => t.x - width,
            _ => t.x,
        };
        assert!(
            left >= -1.0 && left + width <= w + 1.0 && t.y >= 0.0 && t.y + t.size <= h + 1.0,
            "{name}: text {:?} spills past the {w}×{h} frame",
            t
        );
    }
}

/// The y-axis tick labels (numeric texts right-aligned left of the plot), top first.
fn y_ticks(svg: &str) -> Vec<(f64, String)> {
    let (x0, ..) = plot_rect(svg);
    let mut ticks: Vec<(f64, String)> = svg_texts(svg)
        .into_iter()
        .filter(|t| t.anchor == "end" && t.x < x0 && t.text.parse::<f64>().is_ok())
        .map(|t| (t.y, t.text))
        .collect();
    ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
    ticks
}

/// Distinct stroke colours of the 2-px lines (the data lines; legend symbols are 3 px),
/// black excluded.
fn line_colours(svg: &str) -> std::collections::BTreeSet<String> {
    svg.split("<polyline")
        .skip(1)
        .map(|rest| &rest[..rest.find('>').unwrap()])
        .filter(|tag| attr(tag, "stroke-width") == Some("2"))
        .filter_map(|tag| attr(tag, "stroke").map(str::to_ascii_lowercase))
        .filter(|c| c != "#000000")
        .collect()
}

fn generate(dir: &Path, uavs: usize) -> PathBuf {
    let path = dir.join(format!("n{uavs}.toml"));
    let n = uavs.to_string();
    ok(&umbra(&["generate", "--uavs", &n, "--nodes", "10", "--out", path.to_str().unwrap()]));
    path
}

#[test]
fn fifty_uav_figures_keep_legends_beside_the_plot_and_give_every_uav_its_own_colour() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = generate(dir.path(), 50);
    let out = dir.path().join("r");
    ok(&umbra(&[
        "run",
        scenario.to_str().unwrap(),
        "--report",
        "--set",
        "mission.intervals=2",
        "--set",
        "planner.samples=500",
        "--out",
        out.to_str().unwrap(),
    ]));
    check_figures(&out, &FIGURES);
    let read = |name: &str| std::fs::read_to_string(out.join(format!("figures/{name}.svg"))).unwrap();
    let names: Vec<String> = (1..=50).map(|i| format!("uav{i}")).collect();
    for fig in FIGURES {
        let svg = read(fig);
        assert_text_in_frame(fig, &svg);
        let (_, y0, x1, y1) = plot_rect(&svg);
        let texts = svg_texts(&svg);
        // Legend labels: UAV names (with a suffix in the CDF), node curves and the limits.
        let legend: Vec<&SvgText> = texts
            .iter()
            .filter(|t| {
                t.text.starts_with("F at ")
                    || t.text.starts_with("threshold C")
                    || t.text.starts_with("d_safe")
                    || t.text.starts_with("airspace band")
                    || (fig != "tracks" && t.text.starts_with("uav"))
            })
            .collect();
        for t in &legend {
            assert!(t.x > x1, "{fig}: legend text {:?} lies on the plot (right edge {x1})", t);
        }
        if fig == "tracks" {
            // Each name is in the legend beside the plot (and, for a large team, at its start).
            for n in &names {
                assert!(
                    texts.iter().any(|t| &t.text == n && t.x > x1 && t.y >= y0 && t.y <= y1),
                    "tracks: no legend entry {n}"
                );
            }
        }
        if ["altitude", "disguise_cdf"].contains(&fig) {
            for n in &names {
                assert!(legend.iter().any(|t| t.text == *n || t.text.starts_with(&format!("{n} "))), "{fig}: no {n}");
            }
        }
    }
    // The CDF's y-axis is exactly [0, 1]: "1" at the top of the plot, "0" at the bottom.
    let cdf = read("disguise_cdf");
    let (_, y0, _, y1) = plot_rect(&cdf);
    let ticks = y_ticks(&cdf);
    let (top, bottom) = (ticks.first().unwrap(), ticks.last().unwrap());
    assert_eq!(top.1, "1", "CDF y ticks {ticks:?}");
    assert!((top.0 - y0).abs() <= 3.0, "the CDF's 1 is not at the top of the plot ({y0}): {ticks:?}");
    assert_eq!(bottom.1, "0");
    assert!((bottom.0 - y1).abs() <= 3.0, "the CDF's 0 is not at the bottom ({y1}): {ticks:?}");
    assert!(ticks.iter().all(|(_, v)| v.parse::<f64>().unwrap() <= 1.0), "{ticks:?}");
    // Fifty UAVs, fifty colours, in the tracks and the altitude figure alike.
    for fig in ["tracks", "altitude", "disguise_cdf"] {
        let colours = line_colours(&read(fig));
        assert!(colours.len() >= 50, "{fig}: {} distinct line colours for 50 UAVs: {colours:?}", colours.len());
    }
}

#[test]
fn small_team_figures_keep_one_legend_column_and_exact_cdf_axes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    short_report(&out);
    for fig in FIGURES {
        let svg = std::fs::read_to_string(out.join(format!("figures/{fig}.svg"))).unwrap();
        assert_text_in_frame(fig, &svg);
        let (w, _) = svg_size(&svg);
        // The legend's panel is one column: the figure stays page-wide.
        assert!(w <= 1200.0, "{fig} is {w} px wide for three UAVs");
        let (_, _, x1, _) = plot_rect(&svg);
        for t in svg_texts(&svg).iter().filter(|t| t.text.starts_with("uav") || t.text.starts_with("F at ")) {
            assert!(t.x > x1, "{fig}: legend text {:?} on the plot", t);
        }
    }
    let cdf = std::fs::read_to_string(out.join("figures/disguise_cdf.svg")).unwrap();
    assert_eq!(y_ticks(&cdf).first().map(|t| t.1.as_str()), Some("1"));
    assert_eq!(line_colours(&std::fs::read_to_string(out.join("figures/tracks.svg")).unwrap()).len(), 3);
}

#[test]
fn flight_report_shows_tracking_error_bounds_and_why_every_step_breaks_13() {
    let dir = tempfile::tempdir().unwrap();
    let flight = dir.path().join("flight");
    let common = ["--report", "--set", "mission.intervals=2", "--set", "planner.samples=500"];
    let case5 = repo("scenarios/paper/case5.toml");
    let mut args = vec!["run", &case5, "--execution", "flight", "--wind-mps", "5", "--gust-mps", "1"];
    args.extend(common);
    args.extend(["--out", flight.to_str().unwrap()]);
    ok(&umbra(&args));
    check_figures(&flight, &["tracking_error", "snr_between", "separation_between"]);
    let html = std::fs::read_to_string(flight.join("report.html")).unwrap();
    check_self_contained(&html);
    assert_eq!(html.matches("src=\"data:image/svg+xml;base64,").count(), FIGURES.len() + 1);
    for needle in [
        "id=\"fig-tracking_error\"",
        "id=\"fig-snr_between\"",
        "id=\"fig-separation_between\"",
        "id=\"flight-note\"",
        "flight flies model (1), not (13)",
        "max tracking error",
        "Bounds of model (1)",
        "speed v / V_i",
        "flight: model (1)",
    ] {
        assert!(html.contains(needle), "the flight report lacks {needle}");
    }
    // Every step of the flight breaks (13), and the page says how many and why.
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(flight.join("metrics.json")).unwrap()).unwrap();
    let violations = metrics["dynamics"]["violations"].as_u64().unwrap();
    assert!(violations > 0, "{metrics}");
    assert!(html.contains(&format!("counts {violations} of 90 steps")), "the note does not give {violations} of 90");
    let svg = std::fs::read_to_string(flight.join("figures/tracking_error.svg")).unwrap();
    assert!(svg.contains("Tracking error") && svg.contains("uav3 (max "), "tracking_error.svg");
    assert_eq!(line_colours(&svg).len(), 3, "one line per UAV");

    // An ideal run has the between-slot panels along (13)'s segments, and no tracking error.
    let ideal = dir.path().join("ideal");
    let mut args = vec!["run", &case5];
    args.extend(common);
    args.extend(["--out", ideal.to_str().unwrap()]);
    ok(&umbra(&args));
    check_figures(&ideal, &FIGURES);
    assert!(!ideal.join("figures/tracking_error.svg").exists());
    let html = std::fs::read_to_string(ideal.join("report.html")).unwrap();
    assert!(!html.to_lowercase().contains("tracking error"), "an ideal report claims a tracking error");
    assert!(!html.contains("flight-note") && !html.contains("Bounds of model (1)</h3>"));
    assert!(html.contains("straight segments"), "the ideal report does not say what it samples");
}

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("UMBRA_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Loads `page#selftest` in headless Chromium and returns the page's self-test JSON and
/// Chromium's log.
fn selftest(chromium: &Path, page: &Path, work: &Path) -> (serde_json::Value, String) {
    let profile = work.join("profile");
    let dom = work.join("dom.html");
    let log = work.join("chromium.log");
    let url = format!("file://{}#selftest", page.canonicalize().unwrap().display());
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,1600",
            "--virtual-time-budget=15000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(File::create(&dom).unwrap())
        .stderr(File::create(&log).unwrap())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", chromium.display()));
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 120 s; log:\n{}", std::fs::read_to_string(&log).unwrap_or_default());
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let log_text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(status.success(), "chromium exited with {status}; log:\n{log_text}");
    let dom_text = std::fs::read_to_string(&dom).unwrap();
    let open = "<pre id=\"umbra-selftest\">";
    let at =
        dom_text.rfind(open).unwrap_or_else(|| panic!("the page wrote no self-test result; chromium log:\n{log_text}"));
    let rest = &dom_text[at + open.len()..];
    let json = rest[..rest.find("</pre>").unwrap()]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    (serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}")), log_text)
}

#[test]
fn report_renders_in_headless_chromium() {
    let Some(chromium) = find_chromium() else {
        assert!(
            std::env::var_os("UMBRA_REQUIRE_BROWSER").is_none_or(|v| v != "1"),
            "UMBRA_REQUIRE_BROWSER=1 but headless Chromium was not found (looked for chromium, chromium-browser, \
             google-chrome on PATH and $UMBRA_CHROMIUM): apt-get install -y chromium"
        );
        skipped("report::report_renders_in_headless_chromium", NO_CHROMIUM);
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    case5_report(&out);
    let (r, log) = selftest(&chromium, &out.join("report.html"), dir.path());
    assert_eq!(r["errors"], serde_json::json!([]), "console errors on the page: {r}");
    let uncaught: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE") && l.contains("Uncaught")).collect();
    assert!(uncaught.is_empty(), "uncaught errors in chromium's log: {uncaught:?}");
    assert_eq!(r["images"], FIGURES.len(), "{r}");
    assert_eq!(r["images_loaded"], r["images"], "images that did not load: {}", r["broken_images"]);
    assert_eq!(r["canvas"], true, "no 3-D canvas: {r}");
    assert!(r["frames"].as_u64().unwrap_or(0) >= 2, "the 3-D view did not render: {r}");
    assert_eq!(r["step"], 75, "the time slider did not move the view (150 steps: middle step 75): {r}");
    let pixels = r["pixels"].as_f64().unwrap_or(0.0);
    let drawn = r["non_background"].as_f64().unwrap_or(0.0);
    assert!(pixels > 100_000.0, "canvas too small: {r}");
    assert!(drawn > 0.005 * pixels, "the 3-D canvas shows only its background ({drawn} of {pixels} pixels drawn): {r}");
}

#[test]
fn selftest_catches_a_broken_page() {
    // The check itself must fail on a broken page: a failing image and a script error.
    let Some(chromium) = find_chromium() else {
        skipped("report::selftest_catches_a_broken_page", NO_CHROMIUM);
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    short_report(&out);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let broken = html.replacen("src=\"data:image/svg+xml;base64,", "src=\"data:image/svg+xml;base64,AAAA", 1).replacen(
        "<h2>Figures</h2>",
        "<h2>Figures</h2><script>undefinedFunction();</script>",
        1,
    );
    let page = dir.path().join("broken.html");
    std::fs::write(&page, broken).unwrap();
    let (r, _) = selftest(&chromium, &page, dir.path());
    assert_eq!(r["images_loaded"].as_u64().unwrap() + 1, r["images"].as_u64().unwrap(), "{r}");
    assert!(r["errors"].as_array().unwrap().iter().any(|e| e.as_str().unwrap().contains("undefinedFunction")), "{r}");
}

#[test]
fn the_3d_view_draws_obstacles_and_moving_nodes_where_they_are_at_the_slider() {
    let Some(chromium) = find_chromium() else {
        skipped("report::the_3d_view_draws_obstacles_and_moving_nodes_where_they_are_at_the_slider", NO_CHROMIUM);
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mix");
    ok(&umbra(&["run", &repo("scenarios/extensions/mix.toml"), "--report", "--out", out.to_str().unwrap()]));
    let (r, _) = selftest(&chromium, &out.join("report.html"), dir.path());
    assert_eq!(r["errors"], serde_json::json!([]), "console errors on the page: {r}");
    assert!(r["frames"].as_u64().unwrap_or(0) >= 2 && r["step"] == 75, "{r}");
    // At step 75 (t = 75 s): the stationary zone at offset 0; the crossing cylinder, from
    // (0, −1200) at 0 s to (0, 600) at 150 s, offset by (0, −300): three.js (x, z, −y).
    let w = &r["world"];
    assert_eq!(w["obstacles"][0], serde_json::json!([0, 0, 0]), "{r}");
    assert_eq!(w["obstacles"][1], serde_json::json!([0, 0, 300]), "{r}");
    // The convoy's lead is 35/40 of the way along its second leg, (0, 0) → (424.26, 424.26), at
    // 75 s: (371.23, 371.23), three.js x = 371.23, z = −371.23; the depot stays at (200, 500).
    let lead = w["nodes"][0].as_array().unwrap();
    assert!(
        (lead[0].as_f64().unwrap() - 371.23).abs() < 0.01 && (lead[1].as_f64().unwrap() + 371.23).abs() < 0.01,
        "{r}"
    );
    assert_eq!(w["nodes"][2], serde_json::json!([200, -500]), "{r}");
    // The view frames the nodes wherever they move, 400 m (the largest D_i) beyond them, and not
    // uav1's long flight away, which leaves the frame.
    assert_eq!(r["nodes_on_screen"], r["nodes"], "{r}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let start = html.find("id=\"umbra-data\">").unwrap() + "id=\"umbra-data\">".len();
    let data: serde_json::Value =
        serde_json::from_str(&html[start..start + html[start..].find("</script>").unwrap()]).unwrap();
    let xy = |p: &serde_json::Value| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()];
    let nodes: Vec<[f64; 2]> = data["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|n| n["track"].as_array().cloned().unwrap_or_else(|| vec![n["pos"].clone()]))
        .map(|p| xy(&p))
        .collect();
    let bounds = &data["bounds"];
    let edge = |side: &str, a: usize| bounds[side][a].as_f64().unwrap();
    for a in 0..2 {
        let lo = nodes.iter().map(|p| p[a]).fold(f64::MAX, f64::min) - 400.0;
        let hi = nodes.iter().map(|p| p[a]).fold(f64::MIN, f64::max) + 400.0;
        assert!((edge("min", a) - lo).abs() < 0.02, "axis {a}: {bounds} vs {lo}");
        assert!((edge("max", a) - hi).abs() < 0.02, "axis {a}: {bounds} vs {hi}");
    }
    let outside = data["uavs"].as_array().unwrap().iter().flat_map(|u| u["pos"].as_array().unwrap().iter()).any(|p| {
        let q = xy(p);
        (0..2).any(|a| q[a] < edge("min", a) || q[a] > edge("max", a))
    });
    assert!(outside, "no track leaves the frame: the test no longer shows the framing");
    let first =
        umbra::Scenario::from_toml_str(&std::fs::read_to_string(repo("scenarios/extensions/mix.toml")).unwrap())
            .unwrap()
            .nodes[0]
            .name
            .clone();
    assert_eq!(r["hover"], serde_json::json!(first), "{r}");
}
