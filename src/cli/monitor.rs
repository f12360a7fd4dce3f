//! Progress bars and `--stats` for `hantun loops`: an [`Observer`] of the library's phases.
//!
//! Bars (indicatif) go to stderr, one per phase with its rate and ETA, only when stderr is a
//! terminal and `--quiet` is not given, so that logs of pipeline runs stay clean. Statistics
//! come from `/proc/self/status`, sampled by a background thread every 10 ms: the peak
//! resident set (`VmHWM` for the run, sampled `VmRSS` per phase) and the peak anonymous
//! memory (`RssAnon`), which is what `--memory-budget` bounds (mapped spill files are page
//! cache, not anonymous memory).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use hantun::progress::{Observer, Phase};
use hantun::schema::PhaseStats;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};

/// A `/proc/self/status` field in bytes (0 when unavailable).
pub fn status_bytes(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with(key)).and_then(|l| {
                l[key.len()..]
                    .trim()
                    .trim_end_matches("kB")
                    .trim()
                    .parse::<u64>()
                    .ok()
            })
        })
        .map_or(0, |kib| kib * 1024)
}

struct Current {
    phase: Phase,
    start: Instant,
    peak_rss: u64,
    peak_anon: u64,
}

#[derive(Default)]
struct Record {
    current: Option<Current>,
    done: Vec<PhaseStats>,
    peak_anon: u64,
}

impl Record {
    fn sample(&mut self) {
        let (rss, anon) = (status_bytes("VmRSS:"), status_bytes("RssAnon:"));
        self.peak_anon = self.peak_anon.max(anon);
        if let Some(c) = &mut self.current {
            c.peak_rss = c.peak_rss.max(rss);
            c.peak_anon = c.peak_anon.max(anon);
        }
    }

    fn close(&mut self) {
        self.sample();
        if let Some(c) = self.current.take() {
            let p = PhaseStats {
                phase: c.phase.name(),
                seconds: c.start.elapsed().as_secs_f64(),
                peak_resident: c.peak_rss,
                peak_anonymous: c.peak_anon,
            };
            // As each phase ends, so that a long run shows where it is.
            print_phase(&p);
            self.done.push(p);
        }
    }
}

/// Prints one phase's figures on stderr.
pub fn print_phase(p: &PhaseStats) {
    let mib = |b: u64| b as f64 / (1 << 20) as f64;
    eprintln!(
        "hantun: stats: {:<9} {:>9.3} s  peak resident {:>7.0} MiB  anonymous {:>7.0} MiB",
        p.phase,
        p.seconds,
        mib(p.peak_resident),
        mib(p.peak_anonymous)
    );
}

/// The observer of one `hantun loops` run.
pub struct Monitor {
    bars: bool,
    bar: Mutex<Option<ProgressBar>>,
    record: Option<Arc<Mutex<Record>>>,
    stop: Arc<AtomicBool>,
    sampler: Option<std::thread::JoinHandle<()>>,
}

impl Monitor {
    /// Bars when `bars` (the caller checks the terminal and `--quiet`); statistics when
    /// `stats`.
    pub fn new(bars: bool, stats: bool) -> Monitor {
        let stop = Arc::new(AtomicBool::new(false));
        let record = stats.then(|| Arc::new(Mutex::new(Record::default())));
        let sampler = record.as_ref().map(|r| {
            let (r, stop) = (Arc::clone(r), Arc::clone(&stop));
            std::thread::spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    if let Ok(mut r) = r.lock() {
                        r.sample();
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
            })
        });
        Monitor {
            bars,
            bar: Mutex::new(None),
            record,
            stop,
            sampler,
        }
    }

    /// Ends the last phase and returns every phase's figures and the peak anonymous memory.
    pub fn finish(mut self) -> (Vec<PhaseStats>, u64) {
        self.end_bar();
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.sampler.take() {
            let _ = h.join();
        }
        match self.record.take() {
            Some(r) => {
                let mut r = r.lock().unwrap_or_else(|e| e.into_inner());
                r.close();
                (std::mem::take(&mut r.done), r.peak_anon)
            }
            None => (Vec::new(), 0),
        }
    }

    fn end_bar(&self) {
        if let Some(b) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            b.finish();
        }
    }
}

impl Observer for Monitor {
    fn begin(&self, phase: Phase, work: u64) {
        super::alloc::trim_freed_memory();
        if let Some(r) = &self.record {
            let mut r = r.lock().unwrap_or_else(|e| e.into_inner());
            r.close();
            r.current = Some(Current {
                phase,
                start: Instant::now(),
                peak_rss: 0,
                peak_anon: 0,
            });
        }
        if self.bars {
            self.end_bar();
            let bar = ProgressBar::with_draw_target(Some(work), ProgressDrawTarget::stderr());
            let unit = phase.unit();
            let template = if work == 0 && phase != Phase::Tighten {
                "{prefix:>9} {spinner} {elapsed}".to_string()
            } else {
                format!(
                    "{{prefix:>9}} [{{bar:30}}] {{human_pos}}/{{human_len}} {unit} ({{rate}}, ETA {{eta}})"
                )
            };
            if let Ok(style) = ProgressStyle::with_template(&template) {
                let style = style.progress_chars("=> ").with_key(
                    "rate",
                    |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                        let r = s.per_sec();
                        let _ = if r >= 1e6 {
                            write!(w, "{:.1}M/s", r / 1e6)
                        } else if r >= 1e3 {
                            write!(w, "{:.1}K/s", r / 1e3)
                        } else {
                            write!(w, "{r:.1}/s")
                        };
                    },
                );
                bar.set_style(style);
            }
            bar.set_prefix(phase.name());
            *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar);
        }
    }

    fn advance(&self, units: u64) {
        if let Some(b) = &*self.bar.lock().unwrap_or_else(|e| e.into_inner()) {
            b.inc(units);
        }
    }

    fn add_work(&self, units: u64) {
        if let Some(b) = &*self.bar.lock().unwrap_or_else(|e| e.into_inner()) {
            b.inc_length(units);
        }
    }
}
