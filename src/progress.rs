//! Progress of long jobs: a one-line bar on stderr, drawn only when the command line has
//! switched it on (stderr a terminal and no `--quiet`), never on stdout.
//!
//! A job calls [`start`] with its total count of work items (slices, frequencies, steps,
//! configurations, runs, wind speeds) and [`Bar::inc`] as items finish, from any thread.
//! Only one bar is shown at a time: a job started inside another (the band solve of one
//! study configuration) gets an inert bar, so the outer job's count is the one drawn.
//! Switched off (the default, and whenever stderr is not a terminal) a bar is inert and
//! [`Bar::inc`] costs one branch; switched on it costs an atomic add, and a redraw at most
//! every [`REDRAW`]. Nothing is drawn during the first [`DELAY`], so short jobs stay silent;
//! the line is cleared when the bar is dropped.

use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Least time between two redraws of the bar.
pub const REDRAW: Duration = Duration::from_millis(100);
/// Time a job runs before its bar is first drawn: jobs shorter than this show nothing.
pub const DELAY: Duration = Duration::from_millis(500);
/// Width of the bar itself, in characters (the whole line is about 70).
const BAR_WIDTH: usize = 30;

/// Whether bars are drawn at all (set once by the command line).
static ENABLED: AtomicBool = AtomicBool::new(false);
/// Whether a drawn bar is live, so that nested jobs do not draw over it.
static ACTIVE: AtomicBool = AtomicBool::new(false);

/// Switches the drawing of bars on stderr on or off for the whole process. The command line
/// passes `stderr is a terminal && !--quiet`; library users leave it off.
pub fn enable(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// Whether bars are drawn (see [`enable`]).
pub fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// A progress bar: `label` (what is counted, e.g. "band solve"), `unit` ("slices"), and
/// the number of items done out of `total`. Inert unless drawing is on and no other bar is
/// live.
pub struct Bar {
    live: Option<Live>,
}

struct Live {
    label: String,
    unit: &'static str,
    total: usize,
    done: AtomicUsize,
    started: Instant,
    /// Milliseconds after `started` of the last redraw (0: none yet).
    drawn_ms: AtomicU64,
    sink: Mutex<Box<dyn Write + Send>>,
    /// Whether this bar holds [`ACTIVE`] (a test bar drawn into a buffer does not).
    global: bool,
    delay: Duration,
    redraw: Duration,
}

/// Starts a bar for a job of `total` items of `unit`, drawn on stderr if drawing is on and
/// no other bar is live; otherwise an inert bar.
pub fn start(label: impl Into<String>, unit: &'static str, total: usize) -> Bar {
    if !enabled()
        || ACTIVE
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .is_err()
    {
        return Bar { live: None };
    }
    Bar {
        live: Some(Live::new(
            label.into(),
            unit,
            total,
            Box::new(std::io::stderr()),
            true,
            DELAY,
            REDRAW,
        )),
    }
}

/// A bar drawn into `sink` whatever [`enable`] says, after `delay` and at most every
/// `redraw`: for tests of the drawing itself.
pub fn start_into(
    sink: Box<dyn Write + Send>,
    label: impl Into<String>,
    unit: &'static str,
    total: usize,
    delay: Duration,
    redraw: Duration,
) -> Bar {
    Bar {
        live: Some(Live::new(
            label.into(),
            unit,
            total,
            sink,
            false,
            delay,
            redraw,
        )),
    }
}

impl Live {
    fn new(
        label: String,
        unit: &'static str,
        total: usize,
        sink: Box<dyn Write + Send>,
        global: bool,
        delay: Duration,
        redraw: Duration,
    ) -> Live {
        Live {
            label,
            unit,
            total,
            done: AtomicUsize::new(0),
            started: Instant::now(),
            drawn_ms: AtomicU64::new(0),
            sink: Mutex::new(sink),
            global,
            delay,
            redraw,
        }
    }
}

impl Bar {
    /// A bar that draws nothing, for callers without a job to show.
    pub fn inert() -> Bar {
        Bar { live: None }
    }

    /// Whether this bar draws anything (false when drawing is off or another bar is live).
    pub fn is_live(&self) -> bool {
        self.live.is_some()
    }

    /// Counts `n` more items done, and redraws if one is due.
    pub fn inc(&self, n: usize) {
        let Some(live) = &self.live else { return };
        let done = live.done.fetch_add(n, Ordering::Relaxed) + n;
        let elapsed = live.started.elapsed();
        if elapsed < live.delay {
            return;
        }
        let now_ms = elapsed.as_millis() as u64;
        let last = live.drawn_ms.load(Ordering::Relaxed);
        if last != 0 && now_ms.saturating_sub(last) < live.redraw.as_millis() as u64 {
            return;
        }
        // one thread draws; the others carry on rather than wait for the terminal
        let Ok(mut sink) = live.sink.try_lock() else {
            return;
        };
        live.drawn_ms.store(now_ms.max(1), Ordering::Relaxed);
        let line = render(&live.label, live.unit, done, live.total, elapsed);
        // a terminal that cannot be written is no reason to fail the job
        let _ = write!(sink, "\r{line}\x1b[K");
        let _ = sink.flush();
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        let Some(live) = &self.live else { return };
        if let Ok(mut sink) = live.sink.lock() {
            if live.drawn_ms.load(Ordering::Relaxed) != 0 {
                let _ = write!(sink, "\r\x1b[K");
                let _ = sink.flush();
            }
        }
        if live.global {
            ACTIVE.store(false, Ordering::Release);
        }
    }
}

/// The text of a bar: `label [#####.....] done/total unit  elapsed`, with `done` capped at
/// `total` and the elapsed time in seconds.
pub fn render(label: &str, unit: &str, done: usize, total: usize, elapsed: Duration) -> String {
    let done = done.min(total);
    let filled = (BAR_WIDTH * done).checked_div(total).unwrap_or(BAR_WIDTH);
    format!(
        "{label} [{}{}] {done}/{total} {unit}  {:.1} s",
        "#".repeat(filled),
        ".".repeat(BAR_WIDTH - filled),
        elapsed.as_secs_f64()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    /// A sink the test can read after the bar is gone.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);
    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_bar_fills_in_proportion_and_caps_at_the_total() {
        let s = render("sweep", "frequencies", 0, 10, Duration::from_millis(1500));
        assert_eq!(
            s,
            format!("sweep [{}] 0/10 frequencies  1.5 s", ".".repeat(BAR_WIDTH))
        );
        let half = render("sweep", "frequencies", 5, 10, Duration::ZERO);
        assert!(half.contains(&format!(
            "[{}{}]",
            "#".repeat(BAR_WIDTH / 2),
            ".".repeat(BAR_WIDTH / 2)
        )));
        let over = render("x", "steps", 12, 10, Duration::ZERO);
        assert!(over.contains(&format!("[{}] 10/10", "#".repeat(BAR_WIDTH))));
        // an empty job is complete, not a division by zero
        assert!(render("x", "runs", 0, 0, Duration::ZERO).contains(&"#".repeat(BAR_WIDTH)));
    }

    #[test]
    fn a_forced_bar_draws_every_count_then_clears_its_line() {
        let sink = Shared::default();
        let bar = start_into(
            Box::new(sink.clone()),
            "band solve",
            "slices",
            3,
            Duration::ZERO,
            Duration::ZERO,
        );
        assert!(bar.is_live());
        for _ in 0..3 {
            // a redraw needs at least a millisecond since the last
            std::thread::sleep(Duration::from_millis(2));
            bar.inc(1);
        }
        drop(bar);
        let text = String::from_utf8(sink.0.lock().unwrap().clone()).unwrap();
        for k in 1..=3 {
            assert!(text.contains(&format!("] {k}/3 slices")), "{text:?}");
        }
        assert!(text.ends_with("\r\x1b[K"), "{text:?}");
        assert!(!text.contains('\n'), "one line, redrawn in place: {text:?}");
    }

    #[test]
    fn redraws_are_rate_limited_and_short_jobs_draw_nothing() {
        let sink = Shared::default();
        let bar = start_into(
            Box::new(sink.clone()),
            "transient",
            "steps",
            100_000,
            Duration::ZERO,
            Duration::from_secs(3600),
        );
        for _ in 0..100_000 {
            bar.inc(1);
        }
        drop(bar);
        let text = String::from_utf8(sink.0.lock().unwrap().clone()).unwrap();
        assert_eq!(text.matches("steps").count(), 1, "{text:?}");
        // a job done before its delay leaves the terminal untouched
        let quiet = Shared::default();
        let bar = start_into(
            Box::new(quiet.clone()),
            "study",
            "configurations",
            5,
            Duration::from_secs(3600),
            Duration::ZERO,
        );
        bar.inc(5);
        drop(bar);
        assert!(quiet.0.lock().unwrap().is_empty());
    }

    #[test]
    fn without_drawing_switched_on_a_bar_is_inert() {
        // the library's default: no command line has called enable(true)
        if !enabled() {
            let bar = start("modes", "slices", 10);
            assert!(!bar.is_live());
            bar.inc(10);
        }
    }
}
