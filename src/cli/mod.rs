//! The subcommands of the `sphflume` binary, one module each: [`args`] says what each accepts, the module named
//! after it runs it and returns the exit code. They are thin: the work is done by the library (`sphflume::run`,
//! `record`, `bus`, `studies`), and only its printing and exit codes are here.

/// `println!` that ignores a closed stdout (e.g. `sphflume check … | head -1`) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

pub mod args;
pub mod bench;
pub mod check;
pub mod error;
pub mod plot;
pub mod replay;
pub mod run;
pub mod schema;
pub mod serve;
pub mod stability;
pub mod sweep;
pub mod worker;

/// A progress line on stderr for a study of many runs (`sweep`, `stability`): the time so far and what finished
/// last, unless `quiet` or stderr is not a terminal. Print through [`Progress::line`], so that the progress line
/// stays below what is printed.
pub struct Progress(indicatif::ProgressBar);

impl Progress {
    pub fn new(quiet: bool, what: &str) -> Progress {
        if quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            return Progress(indicatif::ProgressBar::hidden());
        }
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {prefix} [{elapsed}] last: {wide_msg}",
            )
            .expect("a valid template"),
        );
        b.set_prefix(what.to_string());
        b.enable_steady_tick(std::time::Duration::from_millis(250));
        Progress(b)
    }
    /// Print `line` on stdout, above the progress line, which then shows it as the last.
    pub fn line(&self, line: &str) {
        self.0.suspend(|| outln!("{line}"));
        self.0.set_message(line.trim().to_string());
    }
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// The rayon pool of `--threads`, or the exit code of a bad value (its reason printed).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, std::process::ExitCode> {
    sphflume::run::thread_pool(threads).map_err(|e| error::fail(e, 2))
}

/// `serve` and `worker` once started: wait for SIGINT or SIGTERM, then `stop` (exit code 3 if that fails).
#[cfg(feature = "bus")]
pub fn until_signal<E: std::fmt::Display>(
    stop: impl FnOnce() -> Result<(), E>,
) -> std::process::ExitCode {
    if let Err(e) = sphflume::bus::wait_for_signal() {
        eprintln!("error: {e}");
    }
    match stop() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => error::fail(e, 3),
    }
}
