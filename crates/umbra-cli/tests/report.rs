//! Reports: `run --report` and `demo` write every figure as SVG and PNG and a self-contained
//! report.html; `compare --report` and `sweep --report` draw their plots; and report.html
//! renders in headless Chromium with no console errors, every image decoded and a 3-D view
//! that drew something.
//!
//! The browser tests need Debian's `chromium`. Without it they print a warning and pass, so
//! that `cargo test --release` works on a fresh machine, unless `UMBRA_REQUIRE_BROWSER=1` is
//! set, as `.ci/run` does after installing chromium: then a missing browser fails them.
//! `UMBRA_CHROMIUM` names another binary.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const FIGURES: [&str; 5] = ["tracks", "altitude", "snr", "disguise_cdf", "separation"];

fn umbra(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_umbra")).args(args).output().expect("umbra runs")
}

fn repo(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel).to_string_lossy().into_owned()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "umbra failed: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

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

/// The full Case 5 run of the issue's acceptance check (10 intervals; about half a second in release).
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
    for needle in
        ["id=\"umbra-data\"", "id=\"view3d\"", "OrbitControls", "uav3", "node3", "eavesdropping ratio", "d_safe"]
    {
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
    ok(&umbra(&args));
    check_figures(&c, &["compare_metrics", "plan_times", "disguise_cdf", "example_tracks"]);
    let html = std::fs::read_to_string(c.join("report.html")).unwrap();
    check_self_contained(&html);
    assert_eq!(html.matches("src=\"data:image/svg+xml;base64,").count(), 4);
    assert!(html.contains("scenario.toml") && html.contains("d_safe = 20 m"), "the compare report shows the scenario");
    assert!(c.join("compare.csv").exists());

    let s = dir.path().join("s");
    let mut args = vec!["sweep", &scenario, "--param", "eavesdropping.threshold_db", "--values", "2,3", "--report"];
    args.extend(["--out", s.to_str().unwrap()]);
    args.extend(common);
    ok(&umbra(&args));
    check_figures(&s, &["sweep", "sweep_health"]);
    check_self_contained(&std::fs::read_to_string(s.join("report.html")).unwrap());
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
        eprintln!("WARNING: headless Chromium not found; skipping the browser test (apt-get install -y chromium)");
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
        return; // covered by the message of report_renders_in_headless_chromium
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
