//! Progress of long work, for a person at a terminal and for a log file alike: an animated bar
//! on a terminal, and plain lines (`sharp: [3/12 | 41.2 s] D65: fitting sharp m = 6`) when
//! stderr is redirected, so a CI or build-farm log shows every stage as it starts.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A progress display on stderr. Every long command uses this one type.
pub struct Progress {
    bar: Option<ProgressBar>,
    total: Option<u64>,
    done: u64,
    started: Instant,
}

impl Progress {
    /// A display for `total` steps (`None`: a spinner with no count), starting with `message`.
    pub fn new(total: Option<u64>, message: impl Into<String>) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let (bar, template) = match total {
                Some(n) => (
                    ProgressBar::new(n),
                    "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
                ),
                None => (ProgressBar::new_spinner(), "{spinner} {msg} [{elapsed}]"),
            };
            if let Ok(style) = ProgressStyle::with_template(template) {
                bar.set_style(style);
            }
            bar.enable_steady_tick(Duration::from_millis(100));
            bar
        });
        let p = Progress {
            bar,
            total,
            done: 0,
            started: Instant::now(),
        };
        p.message(message);
        p
    }

    /// Starts a stage: shown on the bar, or printed as one line.
    pub fn message(&self, message: impl Into<String>) {
        let message = message.into();
        match &self.bar {
            Some(bar) => bar.set_message(message),
            None => {
                let elapsed = self.started.elapsed().as_secs_f64();
                match self.total {
                    Some(n) => eprintln!("sharp: [{}/{n} | {elapsed:.1} s] {message}", self.done),
                    None => eprintln!("sharp: [{elapsed:.1} s] {message}"),
                }
            }
        }
    }

    /// Counts `steps` finished steps.
    pub fn inc(&mut self, steps: u64) {
        self.done += steps;
        if let Some(bar) = &self.bar {
            bar.inc(steps);
        }
    }

    /// Ends the display (the bar is cleared; a log gets a last line with the time taken).
    pub fn finish(self) {
        match &self.bar {
            Some(bar) => bar.finish_and_clear(),
            None => eprintln!(
                "sharp: done in {:.1} s",
                self.started.elapsed().as_secs_f64()
            ),
        }
    }
}
