//! Progress on stderr, one way for every command: on a terminal an indicatif bar per phase
//! of the work (redrawn in place); in a log plain lines, at most one every `every` seconds
//! plus the ones a command always prints; nothing with --quiet.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

pub struct Bars {
    quiet: bool,
    terminal: bool,
    bar: Option<indicatif::ProgressBar>,
    /// the phase the bar counts (None before the first)
    phase: Option<&'static str>,
    logged: Instant,
    every: Duration,
    /// the bar shows the count itself: the lines are for the log only
    counted: bool,
}

impl Bars {
    pub fn new(quiet: bool, every_s: u64) -> Bars {
        Bars {
            quiet,
            terminal: !quiet && std::io::stderr().is_terminal(),
            bar: None,
            phase: None,
            logged: Instant::now(),
            every: Duration::from_secs(every_s),
            counted: false,
        }
    }

    /// Starts counting `len` steps of `phase` unless that is the phase already counted; with
    /// `counted` the bar shows "phase pos/len" (without, its lines say where it is).
    pub fn phase(&mut self, phase: &'static str, len: u64, counted: bool) {
        if self.phase == Some(phase) {
            return;
        }
        self.phase = Some(phase);
        self.counted = counted;
        self.logged = Instant::now();
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        if self.terminal {
            let b = indicatif::ProgressBar::new(len);
            let count = if counted { format!(" {phase} {{pos}}/{{len}}") } else { String::new() };
            let template = format!("{{bar:20.cyan/blue}}{count} {{wide_msg}} ETA {{eta}}");
            b.set_style(indicatif::ProgressStyle::with_template(&template).unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
            self.bar = Some(b);
        }
    }

    /// A line that always shows (above the bar on a terminal); in a log the next periodic
    /// line waits its full interval after it.
    pub fn say(&mut self, line: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.println(line),
            None => eprintln!("{line}"),
        }
        self.logged = Instant::now();
    }

    /// Where the phase is: the bar moves; in a log, `line` shows at most every `every`.
    pub fn at(&mut self, pos: u64, line: &str) {
        match &self.bar {
            Some(b) => {
                b.set_position(pos);
                if !self.counted {
                    b.set_message(line.to_string());
                }
            }
            None if !self.quiet && self.logged.elapsed() >= self.every => {
                eprintln!("{line}");
                self.logged = Instant::now();
            }
            None => {}
        }
    }

    /// Ends the phase: its bar is cleared (before the command prints on stdout).
    pub fn done(&mut self) {
        self.phase = None;
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

impl Drop for Bars {
    fn drop(&mut self) {
        self.done();
    }
}
