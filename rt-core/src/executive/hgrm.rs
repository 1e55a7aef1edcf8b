//! HdrHistogram's percentile-distribution text (`.hgrm`), as Java's
//! `outputPercentileDistribution` writes it and HdrHistogram's plotter reads it: a header, one row
//! per percentile step (value, percentile, total count, 1/(1−percentile)), and the `#[Mean …]`,
//! `#[Max …]`, `#[Buckets …]` footer. The hdrhistogram crate has no writer for this format.

use std::io::{self, Write};

use hdrhistogram::Histogram;

/// Percentile steps per half distance to 100 %, as Java's default.
pub const TICKS_PER_HALF_DISTANCE: u32 = 5;

/// Writes `h`'s percentile distribution with values divided by `scale` (1000: ns recorded, µs
/// shown), three decimals.
pub fn write_percentiles(h: &Histogram<u64>, scale: f64, w: &mut impl Write) -> io::Result<()> {
    writeln!(
        w,
        "{:>12} {:>14} {:>10} {:>14}\n",
        "Value", "Percentile", "TotalCount", "1/(1-Percentile)"
    )?;
    let mut total = 0u64;
    if !h.is_empty() {
        for v in h.iter_quantiles(TICKS_PER_HALF_DISTANCE) {
            total += v.count_since_last_iteration();
            let value = v.value_iterated_to() as f64 / scale;
            let q = v.quantile_iterated_to();
            if q < 1.0 {
                writeln!(
                    w,
                    "{value:12.3} {q:2.12} {total:10} {:14.2}",
                    1.0 / (1.0 - q)
                )?;
            } else {
                writeln!(w, "{value:12.3} {q:2.12} {total:10}")?;
            }
        }
    }
    let (mean, stdev, max) = if h.is_empty() {
        (0.0, 0.0, 0.0)
    } else {
        (h.mean() / scale, h.stdev() / scale, h.max() as f64 / scale)
    };
    writeln!(w, "#[Mean    = {mean:12.3}, StdDeviation   = {stdev:12.3}]")?;
    writeln!(
        w,
        "#[Max     = {max:12.3}, Total count    = {:12}]",
        h.len()
    )?;
    writeln!(
        w,
        "#[Buckets = {:12}, SubBuckets     = {:12}]",
        h.buckets(),
        sub_buckets(h.sigfig())
    )
}

/// HdrHistogram's sub-bucket count for `sigfig` significant figures: the power of two that holds
/// 2·10^sigfig values at unit resolution.
fn sub_buckets(sigfig: u8) -> u64 {
    (2 * 10u64.pow(u32::from(sigfig))).next_power_of_two()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distribution_has_java_s_layout() {
        let mut h = Histogram::<u64>::new_with_bounds(1, 10_000_000_000, 3).unwrap();
        for v in 1..=1000u64 {
            h.record(v * 1000).unwrap();
        }
        let mut out = Vec::new();
        write_percentiles(&h, 1000.0, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "       Value     Percentile TotalCount 1/(1-Percentile)"
        );
        assert_eq!(lines[1], "");
        assert_eq!(
            lines[2],
            "       1.000 0.000000000000          1           1.00"
        );
        let rows = &lines[2..lines.len() - 3];
        let last: Vec<&str> = rows.last().unwrap().split_whitespace().collect();
        assert_eq!(last, ["1000.447", "1.000000000000", "1000"]);
        assert!(lines[lines.len() - 3].starts_with("#[Mean    =      500.5"));
        assert_eq!(
            lines[lines.len() - 2],
            "#[Max     =     1000.447, Total count    =         1000]"
        );
        assert_eq!(sub_buckets(3), 2048);
        assert!(lines[lines.len() - 1].ends_with("SubBuckets     =         2048]"));
    }
}
