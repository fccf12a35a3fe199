//! `report.pdf`: the report printed by headless Chromium, the PDF that goes
//! into a design review. The page's print CSS (A4, a page per section,
//! figures kept whole, page numbers) lives with the rest of the CSS in
//! `render.rs`; this module finds the browser, prints the page into a
//! temporary file beside it, checks that the result is a PDF, moves it into
//! place and records it so that a later report replaces only a PDF it
//! wrote itself.

use super::ReportError;
use crate::results::manifest;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The environment variable that names the Chromium (or Chrome) binary.
pub const CHROMIUM_VAR: &str = "GEARCHAOS_CHROMIUM";

/// Browser names looked for on `PATH`, in order.
pub const CHROMIUM_NAMES: [&str; 5] = [
    "chromium",
    "chromium-browser",
    "google-chrome",
    "google-chrome-stable",
    "chrome",
];

/// The listing that records the `report.pdf` the report wrote.
pub const PDF_LISTING: &str = ".gearchaos-pdf.json";

/// The environment variable that sets the longest a print may take, in
/// seconds (default [`PRINT_TIMEOUT_DEFAULT_S`], accepted 1 to 3600).
pub const TIMEOUT_VAR: &str = "GEARCHAOS_PDF_TIMEOUT_S";

/// Longest a print may take before the browser is stopped, s.
pub const PRINT_TIMEOUT_DEFAULT_S: u64 = 60;

/// The print timeout: [`TIMEOUT_VAR`] when set, else the default.
fn print_timeout() -> Result<Duration, ReportError> {
    match std::env::var(TIMEOUT_VAR) {
        Err(_) => Ok(Duration::from_secs(PRINT_TIMEOUT_DEFAULT_S)),
        Ok(v) => match v.trim().parse::<u64>() {
            Ok(s) if (1..=3600).contains(&s) => Ok(Duration::from_secs(s)),
            _ => Err(ReportError::Setting(format!(
                "environment variable {TIMEOUT_VAR}={v:?}: the longest wait for the browser's print, s; nothing was run or written; accepted a whole number of seconds 1 <= value <= 3600 (default {PRINT_TIMEOUT_DEFAULT_S})"
            ))),
        },
    }
}

/// The print under way: the browser's process group and its scratch
/// files, for [`stop_printing`].
struct Printing {
    pid: u32,
    profile: PathBuf,
    tmp: PathBuf,
}

static PRINTING: std::sync::Mutex<Option<Printing>> = std::sync::Mutex::new(None);

/// Ends the print under way, if any (for an interrupt handler): kills the
/// browser's whole process group (its renderer and GPU helpers too, so none
/// later writes into the result folder) and removes the partial PDF and
/// the profile folder.
pub fn stop_printing() {
    let p = PRINTING.lock().unwrap_or_else(|e| e.into_inner()).take();
    if let Some(p) = p {
        kill_group(p.pid);
        let _ = std::fs::remove_file(&p.tmp);
        let _ = std::fs::remove_dir_all(&p.profile);
    }
}

/// SIGKILL to the process group `pid` leads (the browser was started as
/// its group's leader).
fn kill_group(pid: u32) {
    if let Ok(pid) = i32::try_from(pid) {
        if pid > 0 {
            // SAFETY: kill(2) with a negative pid signals that process
            // group; it touches no memory of ours.
            unsafe {
                libc::kill(-pid, libc::SIGKILL);
            }
        }
    }
}

/// The Chromium binary to print with: `$GEARCHAOS_CHROMIUM` when set (it
/// must be an executable file), else the first of [`CHROMIUM_NAMES`] on
/// `PATH`.
pub fn find_chromium() -> Result<PathBuf, ReportError> {
    // Checked here, before any work, as well as at the print.
    print_timeout()?;
    if let Some(p) = std::env::var_os(CHROMIUM_VAR) {
        let p = PathBuf::from(p);
        let why = match std::fs::metadata(&p) {
            Err(_) => "no such file",
            Ok(m) if m.is_dir() => "a folder, not the browser's program file",
            Ok(m) if !executable(&m) => "not executable",
            Ok(_) => return Ok(p),
        };
        return Err(ReportError::NoBrowser(format!(
            "{CHROMIUM_VAR}={}: {why}",
            p.display()
        )));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        for name in CHROMIUM_NAMES {
            let p = dir.join(name);
            if p.is_file() {
                return Ok(p);
            }
        }
    }
    Err(ReportError::NoBrowser(format!(
        "none of {} on PATH and {CHROMIUM_VAR} not set",
        CHROMIUM_NAMES.join(", ")
    )))
}

/// Whether a file's mode lets someone run it.
fn executable(m: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::PermissionsExt;
    m.permissions().mode() & 0o111 != 0
}

/// Whether `dir/report.pdf` is absent or the one the report wrote (as its
/// listing records it).
pub fn pdf_is_ours(dir: &Path) -> bool {
    let pdf = dir.join("report.pdf");
    if std::fs::symlink_metadata(&pdf).is_err() {
        return true;
    }
    manifest::listed_as_is(dir, PDF_LISTING, "report.pdf")
}

/// Prints `dir/report.html` to `dir/report.pdf` with `chromium`.
pub fn write_pdf(dir: &Path, chromium: &Path) -> Result<PathBuf, ReportError> {
    let io = |path: &Path, message: String| ReportError::Io {
        path: path.display().to_string(),
        message,
    };
    let pdf = dir.join("report.pdf");
    if !pdf_is_ours(dir) {
        return Err(ReportError::NotOurs(pdf.display().to_string()));
    }
    let html = dir
        .join("report.html")
        .canonicalize()
        .map_err(|e| io(&dir.join("report.html"), e.to_string()))?;
    let timeout = print_timeout()?;
    let tmp = dir.join(format!(".report.pdf.{}.tmp", std::process::id()));
    let profile = tempdir_for_browser().map_err(|e| io(&std::env::temp_dir(), e))?;
    let printed = print(chromium, &html, &tmp, &profile, timeout);
    // The profile folder is the browser's scratch space, created above.
    let _ = std::fs::remove_dir_all(&profile);
    let checked = printed.and_then(|()| {
        let head = crate::files::read_head(&tmp, 5).map_err(|e| e.message("a PDF file"))?;
        if head == b"%PDF-" {
            Ok(())
        } else {
            Err("the browser wrote a file that is not a PDF".to_string())
        }
    });
    if let Err(message) = checked {
        if tmp.is_file() {
            let _ = std::fs::remove_file(&tmp);
        }
        return Err(io(
            &pdf,
            format!("{message} (printing with {})", chromium.display()),
        ));
    }
    std::fs::rename(&tmp, &pdf).map_err(|e| io(&pdf, e.to_string()))?;
    let entry = manifest::entry_of_file(dir, "report.pdf").map_err(|e| io(&pdf, e.to_string()))?;
    manifest::write_listing(dir, PDF_LISTING, "report", vec![entry]).map_err(|e| {
        ReportError::Io {
            path: e.path,
            message: e.message,
        }
    })?;
    Ok(pdf)
}

/// A fresh, empty folder for the browser's profile.
fn tempdir_for_browser() -> Result<PathBuf, String> {
    let base = std::env::temp_dir();
    for k in 0..100u32 {
        let p = base.join(format!("gearchaos-chromium-{}-{k}", std::process::id()));
        match std::fs::create_dir(&p) {
            Ok(()) => return Ok(p),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e.to_string()),
        }
    }
    Err("no free name for the browser's profile folder".into())
}

/// Runs the headless print, stopping the browser after `timeout`.
fn print(
    chromium: &Path,
    html: &Path,
    out: &Path,
    profile: &Path,
    timeout: Duration,
) -> Result<(), String> {
    use std::os::unix::process::CommandExt;
    // The browser's messages go to a file in its profile folder (a pipe
    // nobody reads while it runs could fill and stall it).
    let log = profile.join("stderr.txt");
    let log_file = std::fs::File::create(&log).map_err(|e| e.to_string())?;
    let mut child = Command::new(chromium)
        .arg("--headless")
        .arg("--no-sandbox")
        .arg("--disable-gpu")
        // Containers often give /dev/shm a few MB; the browser's shared
        // memory then goes to /tmp instead of crashing.
        .arg("--disable-dev-shm-usage")
        .arg("--no-first-run")
        .arg("--no-pdf-header-footer")
        // PDF bookmarks from the headings (sections and their parts).
        .arg("--generate-pdf-document-outline")
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--print-to-pdf={}", out.display()))
        // An absolute path: the browser opens it as a local file (no URL to
        // encode, and it cannot be read as a flag).
        .arg(html)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::from(log_file))
        // Its own process group: the browser's helpers are ended with it,
        // and a Ctrl-C at the terminal reaches gearchaos, which ends them.
        .process_group(0)
        .spawn()
        .map_err(|e| format!("could not start the browser: {e}"))?;
    *PRINTING.lock().unwrap_or_else(|e| e.into_inner()) = Some(Printing {
        pid: child.id(),
        profile: profile.to_path_buf(),
        tmp: out.to_path_buf(),
    });
    let result = wait_print(&mut child, out, &log, timeout);
    // Whatever the outcome, no helper of the browser outlives the print.
    kill_group(child.id());
    *PRINTING.lock().unwrap_or_else(|e| e.into_inner()) = None;
    result
}

/// Waits for the browser of [`print`].
fn wait_print(
    child: &mut std::process::Child,
    out: &Path,
    log: &Path,
    timeout: Duration,
) -> Result<(), String> {
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) if status.success() && out.is_file() => return Ok(()),
            Ok(Some(status)) => {
                let err = std::fs::read_to_string(log).unwrap_or_default();
                let last = err.lines().rev().find(|l| !l.trim().is_empty());
                return Err(format!(
                    "the browser exited with {status} without a PDF{}",
                    last.map(|l| format!(": {}", l.trim())).unwrap_or_default()
                ));
            }
            Ok(None) if start.elapsed() > timeout => {
                kill_group(child.id());
                let _ = child.wait();
                return Err(format!(
                    "the browser did not finish within {} s (set {TIMEOUT_VAR} to wait longer)",
                    timeout.as_secs()
                ));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => return Err(e.to_string()),
        }
    }
}
