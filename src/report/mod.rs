//! The files the commands write: CSV, JSON and SVG of a closed-loop run and a road
//! ([`trace`]), of a front ([`front`]), of a frequency response ([`bode`]) and of the
//! comparison with the baselines ([`compare`]); the plots themselves in [`plot`].

pub mod axis;
pub mod bode;
pub mod compare;
pub mod front;
pub mod html;
pub mod identify;
pub mod plot;
pub mod record;
pub mod trace;

pub use fmi_master::run::{csv, write, WriteError};

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error(transparent)]
    Road(#[from] suspension_models::road::RoadError),
    #[error("cannot read {path}: {source}")]
    Read { path: std::path::PathBuf, source: std::io::Error },
    #[error("{path}: {why}")]
    Parse { path: std::path::PathBuf, why: String },
}

/// Seconds since 1970 as a UTC date and time, `YYYY-MM-DD HH:MM:SS` (the proleptic
/// Gregorian calendar; H. Hinnant's days-to-civil), for what a person reads in a report.
pub fn utc(unix_seconds: u64) -> String {
    let (days, secs) = (unix_seconds / 86_400, unix_seconds % 86_400);
    // days since 0000-03-01, in 400-year eras of 146,097 days
    let z = days + 719_468;
    let (era, doe) = (z / 146_097, z % 146_097);
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + u64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}", secs / 3_600, secs % 3_600 / 60, secs % 60)
}

#[cfg(test)]
mod tests {
    /// Against Python's datetime.fromtimestamp(t, timezone.utc).
    #[test]
    fn utc_dates_match_an_independent_calendar() {
        assert_eq!(super::utc(0), "1970-01-01 00:00:00");
        assert_eq!(super::utc(951_782_400), "2000-02-29 00:00:00");
        assert_eq!(super::utc(1_797_491_474), "2026-12-17 07:11:14");
        assert_eq!(super::utc(4_102_444_799), "2099-12-31 23:59:59");
    }
}
