//! `cargo xtask report-check <report_dir>`: opens the report's `report.html`
//! in headless Chromium as a reader would, fails on a console error, a
//! resource that does not load or an image that does not decode, and saves
//! a screenshot (PNG).
//!
//! How: Chromium loads a probe copy of the page (`.report-check.html`
//! beside it, removed afterwards) that has one script added in `<head>`. The
//! script records every load error and, once the page has loaded, every
//! `<img>` that is not complete or has no width, and writes its findings as
//! JSON into an element that `--dump-dom` prints. Chromium's own console
//! lines (`--enable-logging=stderr`) are read too. The screenshot is of the
//! page itself. The report page has no script of its own; the probe's is
//! the only one.
//!
//! Chromium runs with a fresh, empty profile folder and without background
//! networking (without those flags it waits for refused connections), and is
//! killed if it has not finished after `--timeout` seconds.

use std::ffi::OsString;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context as _, bail};

/// Options of `cargo xtask report-check`.
#[derive(clap::Args)]
pub struct ReportCheckArgs {
    /// The report folder (holds report.html), e.g. results/quick/report.
    report_dir: PathBuf,
    /// Where to save the screenshot [default: <report_dir>/report.png].
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// The Chromium executable [default: `chromium` on the PATH].
    #[arg(long, value_name = "PATH", default_value = "chromium")]
    chromium: PathBuf,
    /// Window size of the screenshot, `width,height` in pixels.
    #[arg(long, default_value = "1400,2000")]
    window_size: String,
    /// Seconds after which a Chromium that has not finished is killed.
    #[arg(long, default_value_t = 90.0)]
    timeout: f64,
}

/// The id of the element the probe script writes its findings into.
const PROBE_ID: &str = "dynoflux-report-check";

/// The probe script: load errors as they happen, broken images after load.
const PROBE_SCRIPT: &str = r#"<script>
(function () {
  var problems = [];
  window.addEventListener('error', function (event) {
    var target = event.target;
    if (target && target !== window) {
      problems.push('cannot load ' + (target.currentSrc || target.src || target.href || target.data || target.tagName));
    } else {
      problems.push('script error: ' + event.message);
    }
  }, true);
  window.addEventListener('load', function () {
    var images = document.images;
    for (var i = 0; i < images.length; i++) {
      if (!images[i].complete || images[i].naturalWidth === 0) {
        problems.push('image does not show: ' + (images[i].alt || images[i].src.slice(0, 60)));
      }
    }
    var out = document.createElement('pre');
    out.id = 'dynoflux-report-check';
    out.textContent = JSON.stringify({
      images: images.length,
      svgs: document.getElementsByTagName('svg').length,
      problems: problems
    });
    document.body.appendChild(out);
  });
})();
</script>
"#;

/// What the probe found in the page.
#[derive(Debug, PartialEq, Eq)]
pub struct Findings {
    /// `<img>` elements in the page.
    pub images: usize,
    /// `<svg>` elements (the inline charts).
    pub svgs: usize,
    /// Everything that went wrong, one line each.
    pub problems: Vec<String>,
}

/// Checks the page and takes the screenshot.
pub fn run(args: &ReportCheckArgs) -> anyhow::Result<()> {
    let page = args.report_dir.join("report.html");
    let html = std::fs::read_to_string(&page).with_context(|| format!("cannot read {}", page.display()))?;
    let page = std::path::absolute(&page).with_context(|| format!("cannot resolve {}", page.display()))?;
    let probe = page.with_file_name(".report-check.html");
    write_atomic(&probe, probe_page(&html)?.as_bytes())?;
    let dump = chromium(args, &[OsString::from("--dump-dom")], &probe);
    let _ = std::fs::remove_file(&probe);
    let (stdout, stderr) = dump?;
    let mut findings = parse_findings(&stdout).with_context(|| {
        format!("the probe wrote no findings (did the page load?); Chromium said:\n{}", tail(&stderr, 40))
    })?;
    findings.problems.extend(console_problems(&stderr));

    let screenshot = args.screenshot.clone().unwrap_or_else(|| args.report_dir.join("report.png"));
    let screenshot = std::path::absolute(&screenshot).context("cannot resolve the screenshot path")?;
    if let Some(folder) = screenshot.parent() {
        std::fs::create_dir_all(folder).with_context(|| format!("cannot create {}", folder.display()))?;
    }
    let shot = hidden_sibling(&screenshot, "tmp.png");
    let _ = std::fs::remove_file(&shot);
    let mut flag = OsString::from("--screenshot=");
    flag.push(&shot);
    let window = format!("--window-size={}", args.window_size);
    let (_, shot_stderr) = chromium(args, &[flag, window.into(), "--hide-scrollbars".into()], &page)?;
    let bytes = std::fs::read(&shot).unwrap_or_default();
    if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        let _ = std::fs::remove_file(&shot);
        bail!("Chromium wrote no PNG screenshot; it said:\n{}", tail(&shot_stderr, 40));
    }
    std::fs::rename(&shot, &screenshot).with_context(|| format!("cannot write {}", screenshot.display()))?;

    println!(
        "{}: {} images, {} inline SVG charts, {} problems; screenshot {} ({} KiB)",
        page.display(),
        findings.images,
        findings.svgs,
        findings.problems.len(),
        screenshot.display(),
        bytes.len() / 1024
    );
    if !findings.problems.is_empty() {
        bail!("report.html in Chromium:\n  {}", findings.problems.join("\n  "));
    }
    Ok(())
}

/// The page with the probe script at the start of `<head>`.
pub fn probe_page(html: &str) -> anyhow::Result<String> {
    let Some(at) = html.find("<head>") else { bail!("report.html has no <head>") };
    let at = at + "<head>".len();
    Ok(format!("{}\n{PROBE_SCRIPT}{}", &html[..at], &html[at..]))
}

/// The probe's findings from the DOM that `--dump-dom` printed.
pub fn parse_findings(dom: &str) -> anyhow::Result<Findings> {
    let open = format!("<pre id=\"{PROBE_ID}\">");
    let start = dom.find(&open).context("no probe element in the DOM")? + open.len();
    let end = dom[start..].find("</pre>").context("the probe element is not closed")? + start;
    let text = dom[start..end].replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&amp;", "&");
    let value: serde_json::Value = serde_json::from_str(&text).context("the probe's findings are not JSON")?;
    let count = |key: &str| value[key].as_u64().map(|n| n as usize).context("a count is missing");
    let problems = value["problems"].as_array().context("no problem list")?;
    Ok(Findings {
        images: count("images")?,
        svgs: count("svgs")?,
        problems: problems.iter().map(|p| p.as_str().unwrap_or_default().to_owned()).collect(),
    })
}

/// Console messages in Chromium's log (`--enable-logging=stderr`) that are
/// errors: uncaught exceptions, failed loads, and messages at error level.
pub fn console_problems(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter(|line| line.contains("CONSOLE"))
        .filter(|line| {
            let lower = line.to_ascii_lowercase();
            ["error", "uncaught", "failed to load", "not allowed to load"].iter().any(|w| lower.contains(w))
        })
        .map(|line| format!("console: {}", line.trim()))
        .collect()
}

/// Runs Chromium headless on `page` with `extra` flags, in a new empty
/// profile; returns its stdout and stderr. Fails if it cannot start, exits
/// non-zero or runs past the timeout.
fn chromium(args: &ReportCheckArgs, extra: &[OsString], page: &Path) -> anyhow::Result<(String, String)> {
    let profile = std::env::temp_dir().join(format!("dynoflux-report-check-{}-{}", std::process::id(), unique()));
    let _ = std::fs::remove_dir_all(&profile);
    std::fs::create_dir_all(&profile).with_context(|| format!("cannot create {}", profile.display()))?;
    let mut user_data = OsString::from("--user-data-dir=");
    user_data.push(&profile);
    let mut url = OsString::from("file://");
    url.push(page);
    let mut child = Command::new(&args.chromium)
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
            "--virtual-time-budget=10000",
        ])
        .arg(user_data)
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| {
            format!(
                "cannot start {} (install it: apt-get install -y chromium, or pass --chromium PATH)",
                args.chromium.display()
            )
        })?;
    let read = |pipe: Option<Box<dyn std::io::Read + Send>>| {
        std::thread::spawn(move || {
            let mut text = String::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_string(&mut text);
            }
            text
        })
    };
    let stdout = read(child.stdout.take().map(|p| Box::new(p) as Box<dyn std::io::Read + Send>));
    let stderr = read(child.stderr.take().map(|p| Box::new(p) as Box<dyn std::io::Read + Send>));
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().context("cannot wait for Chromium")? {
            break Some(status);
        }
        if started.elapsed() > Duration::from_secs_f64(args.timeout) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let (stdout, stderr) = (stdout.join().unwrap_or_default(), stderr.join().unwrap_or_default());
    let _ = std::fs::remove_dir_all(&profile);
    match status {
        None => bail!("Chromium did not finish within {} s; it said:\n{}", args.timeout, tail(&stderr, 40)),
        Some(s) if !s.success() => bail!("Chromium failed ({s}); it said:\n{}", tail(&stderr, 40)),
        Some(_) => Ok((stdout, stderr)),
    }
}

/// A number distinct for each call in this process.
fn unique() -> usize {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// `.<name>.<suffix>` beside `path`.
fn hidden_sibling(path: &Path, suffix: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{suffix}"))
}

/// Writes through a temporary file beside `path` and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = hidden_sibling(path, &format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}

/// The last `n` lines of `text`.
fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_probe_goes_first_in_the_head() {
        let page = probe_page("<!DOCTYPE html>\n<html><head><title>t</title></head><body></body></html>").unwrap();
        let script = page.find("<script>").unwrap();
        assert!(page.find("<head>").unwrap() < script && script < page.find("<title>").unwrap(), "{page}");
        assert!(probe_page("<html></html>").is_err());
    }

    #[test]
    fn findings_are_read_from_the_dumped_dom() {
        let dom = format!(
            "<html><body><p>x</p><pre id=\"{PROBE_ID}\">{{\"images\":3,\"svgs\":4,\"problems\":[\"cannot load a &amp; b.png\"]}}</pre></body></html>"
        );
        let findings = parse_findings(&dom).unwrap();
        assert_eq!(findings, Findings { images: 3, svgs: 4, problems: vec!["cannot load a & b.png".to_owned()] });
        assert!(parse_findings("<html><body></body></html>").is_err());
    }

    #[test]
    fn console_errors_are_told_from_other_log_lines() {
        let log = "[1:2:INFO:CONSOLE(0)] \"Failed to load resource: net::ERR_FILE_NOT_FOUND\", source: file:///x.png (0)\n\
                   [1:2:INFO:CONSOLE(3)] \"hello\", source: file:///r.html (3)\n\
                   [1:2:ERROR:gpu_init.cc(1)] Passthrough is not supported\n\
                   [1:2:INFO:CONSOLE(7)] \"Uncaught TypeError: x is null\", source: file:///r.html (7)\n";
        let problems = console_problems(log);
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].contains("ERR_FILE_NOT_FOUND") && problems[1].contains("Uncaught"));
    }
}
