//! Wall-time measurement for the studies: median of repeats in one process,
//! min and max as the noise of the machine.

use std::time::Instant;

/// Wall time of repeated runs of the same solve (s).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Median over the repeats.
    pub median: f64,
    /// Fastest repeat.
    pub min: f64,
    /// Slowest repeat.
    pub max: f64,
    /// Number of repeats.
    pub repeats: usize,
}

impl Timing {
    /// Summary of measured durations (s); `None` when empty.
    pub fn of(mut t: Vec<f64>) -> Option<Self> {
        if t.is_empty() {
            return None;
        }
        t.sort_by(f64::total_cmp);
        let m = t.len();
        let median = if m % 2 == 1 { t[m / 2] } else { 0.5 * (t[m / 2 - 1] + t[m / 2]) };
        Some(Self { median, min: t[0], max: t[m - 1], repeats: m })
    }
}

/// Runs `f` `repeats` times (at least once) and returns the timing and the
/// last result. The solves are deterministic, so every repeat returns the
/// same value; the repeats only measure the time.
pub fn time_repeats<T, E>(repeats: usize, mut f: impl FnMut() -> Result<T, E>) -> Result<(Timing, T), E> {
    let mut times = Vec::with_capacity(repeats.max(1));
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        let v = f()?;
        times.push(t0.elapsed().as_secs_f64());
        last = Some(v);
    }
    let timing = Timing::of(times).expect("at least one repeat");
    Ok((timing, last.expect("at least one repeat")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_min_max() {
        let t = Timing::of(vec![3.0, 1.0, 2.0, 10.0]).unwrap();
        assert_eq!((t.median, t.min, t.max, t.repeats), (2.5, 1.0, 10.0, 4));
        assert_eq!(Timing::of(vec![5.0, 1.0, 2.0]).unwrap().median, 2.0);
        assert!(Timing::of(vec![]).is_none());
    }
}
