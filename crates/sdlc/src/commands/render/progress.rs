//! The progress bar of a render on a terminal: rows done and the time left.

pub(super) fn progress_bar(height: u32) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(u64::from(height));
    let style = indicatif::ProgressStyle::with_template(
        // `wide_bar` takes the width left over, so the line never wraps on a narrow terminal.
        "rendering [{wide_bar}] {pos}/{len} rows, {left} left",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .with_key(
        "left",
        |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let left = eta_seconds(
                state.elapsed().as_secs_f64(),
                state.pos(),
                state.len().unwrap_or(0),
            );
            let _ = w.write_str(&match left {
                Some(s) => format_seconds(s),
                None => "?".to_string(),
            });
        },
    )
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

/// The time left after `done` of `total` rows took `elapsed` seconds: the rows still to do at
/// the average cost of the rows done so far (the whole run's rate, not the last few rows',
/// which on a scene with an empty sky are far cheaper than the rest); `None` before the first.
fn eta_seconds(elapsed: f64, done: u64, total: u64) -> Option<f64> {
    (done > 0).then(|| elapsed * total.saturating_sub(done) as f64 / done as f64)
}

/// `42s`, `3m 05s`, `2h 01m`.
fn format_seconds(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, s / 60 % 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_uses_the_average_of_the_work_done() {
        assert_eq!(eta_seconds(1.0, 0, 480), None);
        // 120 of 480 rows in 1 s: 360 rows left at 120 rows a second.
        assert_eq!(eta_seconds(1.0, 120, 480), Some(3.0));
        assert_eq!(eta_seconds(3.0, 480, 480), Some(0.0));
        assert_eq!(format_seconds(2.6), "3s");
        assert_eq!(format_seconds(185.0), "3m 05s");
        assert_eq!(format_seconds(7260.0), "2h 01m");
    }
}
