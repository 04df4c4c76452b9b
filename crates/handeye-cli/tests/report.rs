//! The report (`handeye report`, `run --report`, `demo --report`) and the JSON Schema of
//! results.json: the schema validates the demo's results.json, the HTML is self-contained, and it
//! renders in headless Chromium without console errors.

mod common;
use common::handeye;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde_json::Value;

/// One demo for the whole file: its folder (with results/results.json) and its report.
fn demo() -> &'static (tempfile::TempDir, PathBuf) {
    static DEMO: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    DEMO.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tmp");
        let report = dir.path().join("report.html");
        handeye()
            .args(["demo", "--out"])
            .arg(dir.path().join("cell"))
            .arg("--report")
            .arg(&report)
            .assert()
            .success();
        (dir, report)
    })
}

fn demo_results() -> Value {
    let text = std::fs::read_to_string(demo().0.path().join("cell/results/results.json")).expect("results.json");
    serde_json::from_str(&text).expect("JSON")
}

fn schema() -> jsonschema::Validator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schema/results.schema.json");
    let schema: Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("the schema")).expect("JSON");
    jsonschema::draft202012::new(&schema).expect("a valid JSON Schema")
}

#[test]
fn the_demo_results_validate_against_the_schema() {
    let v = schema();
    let doc = demo_results();
    let errors: Vec<String> = v
        .iter_errors(&doc)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(
        errors.is_empty(),
        "results.json does not match the schema:\n{}",
        errors.join("\n")
    );
    // The uncertainty work adds fields: the schema allows them.
    let mut more = doc.clone();
    more["static"]["flange_from_camera"]["sigma_budget"] = serde_json::json!({"tracker": 0.1});
    more["configurations"][0]["flange_from_camera"]["predicted"] = serde_json::json!([1, 2, 3]);
    assert!(v.is_valid(&more));
}

#[test]
fn the_schema_rejects_documents_without_core_fields() {
    let v = schema();
    let doc = demo_results();
    let mut no_result = doc.clone();
    no_result["static"]
        .as_object_mut()
        .expect("object")
        .remove("flange_from_camera");
    assert!(!v.is_valid(&no_result));
    let mut bad_matrix = doc.clone();
    bad_matrix["configurations"][0]["flange_from_camera"]["matrix"] = serde_json::json!([[1, 0, 0]]);
    assert!(!v.is_valid(&bad_matrix));
    let mut bad_status = doc;
    bad_status["axxb"]["status"] = Value::from("maybe");
    assert!(!v.is_valid(&bad_status));
}

/// Every `src`/`href` value in `html`.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=", "href=", "xlink:href="] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            let Some(q) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') else {
                continue;
            };
            let end = rest[1..].find(q).map_or(rest.len(), |e| e + 1);
            out.push(rest[1..end].to_string());
        }
    }
    out
}

#[test]
fn the_report_is_self_contained_and_shows_every_section() {
    let html = std::fs::read_to_string(&demo().1).expect("report.html");
    assert!(html.starts_with("<!DOCTYPE html>"));
    let refs = references(&html);
    assert!(
        refs.iter().any(|r| r.starts_with("data:image/png;base64,")),
        "no thumbnails"
    );
    for r in &refs {
        assert!(r.starts_with('#') || r.starts_with("data:"), "external reference {r:?}");
    }
    let lower = html.to_lowercase();
    for banned in [
        "<script",
        "<link",
        "@import",
        "url(http",
        "src=\"http",
        "href=\"http",
        "<iframe",
    ] {
        assert!(!lower.contains(banned), "the report contains {banned}");
    }
    for id in [
        "result",
        "budget",
        "warnings",
        "comparison",
        "configurations",
        "frames",
        "camera",
        "images",
        "measurements",
    ] {
        assert!(html.contains(&format!("<section id=\"{id}\">")), "section {id} missing");
    }
    // The demo has 16 intrinsics images and 3 configurations: a thumbnail and a residual plot
    // each, the three probe fits of the block and three of the flange.
    assert_eq!(html.matches("data:image/png;base64,").count(), 19);
    for text in [
        "view16.png",
        "c3.png",
        "primary face",
        "flange cylinder",
        "paper (Table II)",
        "camera c2",
        "outside these views",
        // The error budget: both charts and the sources the demo's budget names.
        "Rotation, by source",
        "Translation, by source",
        "board placement on the block",
        "camera intrinsics",
    ] {
        assert!(html.contains(text), "{text} missing");
    }
    // Outside the base64 of the thumbnails (which may spell anything), no NaN.
    let text: String = html
        .split("base64,")
        .enumerate()
        .map(|(i, part)| {
            if i == 0 {
                part
            } else {
                part.split_once('"').map_or("", |(_, rest)| rest)
            }
        })
        .collect();
    assert!(!text.contains("NaN"), "a NaN reached the page");
    assert!(!html.contains("could not be drawn"), "a chart failed");
}

#[test]
fn report_command_reproduces_the_demo_report_and_finds_the_images() {
    let (dir, report) = demo();
    let again = dir.path().join("again.html");
    handeye()
        .arg("report")
        .arg(dir.path().join("cell/results/results.json"))
        .arg("-o")
        .arg(&again)
        .assert()
        .success();
    assert_eq!(
        std::fs::read(report).expect("demo report"),
        std::fs::read(&again).expect("report")
    );
}

#[test]
fn bad_input_names_the_file_and_exits_with_2() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("r.html");
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, "{\"static\": ").expect("write");
    let a = handeye()
        .arg("report")
        .arg(&broken)
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("broken.json") && err.contains("not JSON"), "{err}");
    let other = dir.path().join("other.json");
    std::fs::write(&other, "{\"static\": {}, \"configurations\": []}").expect("write");
    let a = handeye().arg("report").arg(&other).arg("-o").arg(&out).assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("other.json") && err.contains("static.flange_from_camera"),
        "{err}"
    );
    let a = handeye()
        .arg("report")
        .arg(dir.path().join("missing.json"))
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("missing.json"));
    assert!(!out.exists(), "no partial output");
}

#[test]
fn a_corner_file_project_reports_without_thumbnails_and_says_why() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = dir.path().join("cell");
    handeye()
        .args(["simulate", "--corners", "0.01", "--out"])
        .arg(&cell)
        .assert()
        .success();
    let report = dir.path().join("report.html");
    handeye()
        .arg("run")
        .arg(cell.join("project.toml"))
        .arg("--report")
        .arg(&report)
        .assert()
        .success();
    let html = std::fs::read_to_string(&report).expect("report");
    assert!(!html.contains("data:image/png"));
    assert!(html.contains("took their corners from the project's corner file"));
    // The residuals are there all the same.
    assert!(html.contains("Corner residuals per view") && !html.contains("has no per-corner residuals"));
}

// ---- headless Chromium ----

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            std::env::var_os("PATH")?
                .to_str()?
                .split(':')
                .map(|d| Path::new(d).join(name))
                .find(|p| p.is_file())
        })
}

/// Render `page` to a PNG screenshot; the console messages Chromium logged.
fn render(browser: &Path, page: &Path, png: &Path, profile: &Path) -> Vec<String> {
    let mut child = std::process::Command::new(browser)
        .args([
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--no-first-run",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1300,9000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let mut stderr = child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut s);
        s
    });
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("chromium did not finish in 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let log = reader.join().expect("stderr reader");
    log.lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(String::from)
        .collect()
}

#[test]
fn the_report_renders_in_headless_chromium_without_console_errors() {
    let Some(browser) = chromium() else {
        if std::env::var("CI").as_deref() == Ok("true") {
            panic!("chromium is missing under CI=true: .ci/run installs it (apt-get install chromium)");
        }
        eprintln!("notice: chromium not found, the headless-browser test of the report is skipped");
        return;
    };
    let dir = tempfile::tempdir().expect("tmp");
    // A control page: the console catch must see an SVG error and console.error.
    let control = dir.path().join("control.html");
    std::fs::write(
        &control,
        "<!DOCTYPE html><html><body><svg width=\"10\" height=\"10\"><path d=\"M 0 0 L NaN 5\"/></svg>\
         <script>console.error(\"control-error\")</script></body></html>",
    )
    .expect("write");
    let messages = render(
        &browser,
        &control,
        &dir.path().join("control.png"),
        &dir.path().join("p1"),
    );
    assert!(
        messages.iter().any(|m| m.contains("control-error")) && messages.iter().any(|m| m.contains("attribute d")),
        "the console catch does not work: {messages:?}"
    );

    let shot = dir.path().join("report.png");
    let messages = render(&browser, &demo().1, &shot, &dir.path().join("p2"));
    assert!(messages.is_empty(), "console messages:\n{}", messages.join("\n"));
    let img = image::open(&shot).expect("the screenshot").to_rgb8();
    assert_eq!(img.dimensions(), (1300, 9000));
    let n = img.pixels().count() as f64;
    let not_white = img.pixels().filter(|p| p.0.iter().any(|&c| c < 240)).count() as f64;
    let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
    // The charts' blue (31, 119, 180): bars, residuals and axes are drawn.
    let blue = img
        .pixels()
        .filter(|p| {
            (p.0[0] as i32 - 31).abs() < 30 && (p.0[1] as i32 - 119).abs() < 30 && (p.0[2] as i32 - 180).abs() < 30
        })
        .count();
    assert!(
        not_white / n > 0.05,
        "the screenshot is nearly blank ({:.3} not white)",
        not_white / n
    );
    assert!(dark > 10_000, "no text: {dark} dark pixels");
    assert!(blue > 2_000, "no charts: {blue} blue pixels");
}
