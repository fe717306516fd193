//! Delivering results: a file written whole or not at all, and standard output whose
//! errors are reported.
//!
//! [`write_whole`] writes a regular file through a temporary file beside it and a rename,
//! so a reader (or a run that was killed) never leaves a partial file at the destination.
//! The temporary file is named `.NAME.spanfe-tmp-HOST-PID`:
//!
//! - it is removed when the write fails, when the code unwinds through it, and when the
//!   process receives SIGTERM, SIGINT or SIGHUP (the handlers [`install`] sets up remove it
//!   and then die of the signal as they would have);
//! - after SIGKILL or a power cut nothing can run, so every write first removes the stale
//!   temporary files of the same destination left by processes of this host that no longer
//!   exist (the host in the name keeps a shared file system's other nodes' live writes safe).
//!
//! A destination that is a symbolic link is followed: the file it points to is written and
//! the link stays. A destination that exists and is not a regular file (a FIFO, a terminal,
//! `/dev/null`) is written through directly: there is nothing to replace atomically.

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Longest path the signal handler can remove (bytes, with its terminating NUL).
const SLOT_BYTES: usize = 4096;

/// Symbolic links followed before giving up (as the kernel's own limit).
const MAX_LINKS: usize = 40;

/// Serialises the writes of one process, so the one slot below names the only temporary
/// file that can exist at a time.
static WRITING: Mutex<()> = Mutex::new(());

#[cfg(unix)]
mod sys {
    //! The few C library calls the cleanup needs (the C library is linked by std already).
    use std::cell::UnsafeCell;
    use std::os::raw::{c_char, c_int};
    use std::sync::atomic::{AtomicBool, Ordering};

    extern "C" {
        fn signal(signum: c_int, handler: usize) -> usize;
        fn raise(sig: c_int) -> c_int;
        fn unlink(path: *const c_char) -> c_int;
        fn kill(pid: c_int, sig: c_int) -> c_int;
    }

    const SIG_DFL: usize = 0;
    const SIG_IGN: usize = 1;
    const SIGHUP: c_int = 1;
    const SIGINT: c_int = 2;
    const SIGTERM: c_int = 15;
    const SIGXFSZ: c_int = 25;
    const EPERM: i32 = 1;

    /// The temporary file being written, NUL-terminated. Written only while `ARMED` is
    /// false (under the writer's mutex), read by the handler only while it is true.
    struct Slot(UnsafeCell<[u8; super::SLOT_BYTES]>);
    // SAFETY: access is ordered by ARMED as described above.
    unsafe impl Sync for Slot {}
    static SLOT: Slot = Slot(UnsafeCell::new([0; super::SLOT_BYTES]));
    static ARMED: AtomicBool = AtomicBool::new(false);

    extern "C" fn on_signal(sig: c_int) {
        if ARMED.load(Ordering::SeqCst) {
            // SAFETY: the slot holds a NUL-terminated path while armed; unlink, signal
            // and raise are async-signal-safe.
            unsafe {
                unlink(SLOT.0.get() as *const c_char);
            }
        }
        unsafe {
            signal(sig, SIG_DFL);
            raise(sig);
        }
    }

    pub fn install() {
        let handler = on_signal as extern "C" fn(c_int) as usize;
        // SAFETY: plain C calls with valid arguments.
        unsafe {
            for sig in [SIGHUP, SIGINT, SIGTERM] {
                signal(sig, handler);
            }
            // past a file-size limit, a write must fail with EFBIG (and be reported), not
            // kill the process with a half-written output
            signal(SIGXFSZ, SIG_IGN);
        }
    }

    /// Names `path` as the file to remove on a signal; false if it is too long to hold.
    pub fn arm(path: &[u8]) -> bool {
        if path.len() >= super::SLOT_BYTES || path.contains(&0) {
            return false;
        }
        ARMED.store(false, Ordering::SeqCst);
        // SAFETY: not armed, and writers are serialised by the caller's mutex.
        let slot = unsafe { &mut *SLOT.0.get() };
        slot[..path.len()].copy_from_slice(path);
        slot[path.len()] = 0;
        ARMED.store(true, Ordering::SeqCst);
        true
    }

    pub fn disarm() {
        ARMED.store(false, Ordering::SeqCst);
    }

    /// Whether process `pid` exists on this host.
    pub fn alive(pid: u32) -> bool {
        let Ok(pid) = c_int::try_from(pid) else {
            return true;
        };
        // SAFETY: signal 0 only checks that the process exists.
        let r = unsafe { kill(pid, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(EPERM)
    }
}

#[cfg(not(unix))]
mod sys {
    pub fn install() {}
    pub fn arm(_: &[u8]) -> bool {
        true
    }
    pub fn disarm() {}
    pub fn alive(_: u32) -> bool {
        true // without a way to know, never remove another process's file
    }
}

/// Sets up the signal handlers that remove a temporary output file on SIGTERM, SIGINT and
/// SIGHUP, and makes a write past a file-size limit an error instead of a kill. Called once
/// by the command line before any work.
pub fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(sys::install);
}

/// This host's name as it appears in temporary file names (letters, digits, `.`, `_`).
fn host() -> String {
    let raw = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_default();
    let h: String = raw
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if h.is_empty() {
        "host".into()
    } else {
        h
    }
}

/// The prefix of every temporary file of destination `name`.
fn tmp_prefix(name: &str) -> String {
    format!(".{name}.spanfe-tmp-")
}

/// The temporary file this process uses for destination `path` (in the same directory, so
/// the rename stays on one file system).
pub fn temporary_path(path: &Path) -> PathBuf {
    let (dir, name) = split(path);
    dir.join(format!(
        "{}{}-{}",
        tmp_prefix(&name),
        host(),
        std::process::id()
    ))
}

fn split(path: &Path) -> (PathBuf, String) {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (dir, name)
}

/// Removes the temporary files of destination `path` left by processes of this host that
/// no longer exist; returns how many were removed.
pub fn remove_stale(path: &Path) -> usize {
    let (dir, name) = split(path);
    let prefix = format!("{}{}-", tmp_prefix(&name), host());
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = file.strip_prefix(&prefix) else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid != std::process::id() && !sys::alive(pid) && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Follows symbolic links from `path` to the file they name (which need not exist yet).
fn resolve(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other(format!(
        "more than {MAX_LINKS} symbolic links to follow"
    )))
}

/// Removes the temporary file if the write does not reach its rename (an error or an
/// unwinding panic), and disarms the signal handler either way.
struct Pending<'a> {
    tmp: &'a Path,
    done: bool,
}

impl Drop for Pending<'_> {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(self.tmp);
        }
        sys::disarm();
    }
}

/// Writes `contents` to `path` whole or not at all (see the module docs): through a
/// temporary file and a rename for a regular or new file (keeping an existing file's
/// permissions), directly into a FIFO or device, to the target of a symbolic link.
pub fn write_whole(path: &Path, contents: &[u8]) -> io::Result<()> {
    write_whole_with(path, |w| w.write_all(contents))
}

/// [`write_whole`] with the contents produced by `write` into a buffered writer, so a large
/// document goes to the temporary file as it is formatted instead of being held in memory
/// first; if `write` fails, nothing reaches `path`.
pub fn write_whole_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let _one = WRITING.lock().unwrap_or_else(|e| e.into_inner());
    let target = resolve(path)?;
    let existing = std::fs::metadata(&target).ok();
    if let Some(m) = &existing {
        if m.is_dir() {
            return Err(io::Error::other("is a directory"));
        }
        if !m.is_file() {
            let f = std::fs::OpenOptions::new().write(true).open(&target)?;
            let mut w = io::BufWriter::new(f);
            write(&mut w)?;
            return w.flush();
        }
    }
    remove_stale(&target);
    let tmp = temporary_path(&target);
    if !sys::arm(tmp.as_os_str().as_encoded_bytes()) {
        return Err(io::Error::other("the output path is too long"));
    }
    let mut pending = Pending {
        tmp: &tmp,
        done: false,
    };
    // a file of ours left by an earlier process with the same id (ids are reused)
    let _ = std::fs::remove_file(&tmp);
    let f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)?;
    if let Some(m) = &existing {
        f.set_permissions(m.permissions())?;
    }
    let mut w = io::BufWriter::new(f);
    write(&mut w)?;
    let f = w.into_inner().map_err(|e| e.into_error())?;
    f.sync_all()?;
    drop(f);
    fault_pause();
    std::fs::rename(&tmp, &target)?;
    pending.done = true;
    Ok(())
}

/// Fault injection for the tests of interrupted writes: with `SPANFE_FAULT_PAUSE_MS` set,
/// waits that long between writing the temporary file and renaming it, so a test can kill
/// the process at exactly that point.
fn fault_pause() {
    if let Some(ms) = std::env::var("SPANFE_FAULT_PAUSE_MS")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
    {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

/// Writes `contents` to standard output and flushes it. A closed pipe (`| head`) is not an
/// error; any other failure (a full disk, a file-size limit) is.
pub fn write_stdout(contents: &[u8]) -> io::Result<()> {
    write_stdout_with(|w| w.write_all(contents))
}

/// [`write_stdout`] with the contents produced by `write` into a buffered standard output.
pub fn write_stdout_with(write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let mut out = io::BufWriter::new(io::stdout().lock());
    match write(&mut out).and_then(|_| out.flush()) {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}
