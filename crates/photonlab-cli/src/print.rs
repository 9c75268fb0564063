//! Printing for people (aligned tables) and for programs (JSON with stable snake_case field names).

use crate::error::CliResult;
use serde::Serialize;

/// Prints `value` as pretty JSON on standard output.
pub fn print_json<T: Serialize + ?Sized>(value: &T) -> CliResult {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Formats an optional number, `-` when absent.
pub fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.decimals$}"))
}

/// A number as a user would write it: `{}` from 1e-4 to below 1e5, `{:e}` outside (`{}`
/// prints 1e-300 as "0.000…0001", 300 digits, and 1e6 as "1000000").
pub fn as_written(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e5).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Prints a table: a header row and rows of cells, columns padded to their widest cell.
pub fn print_table(header: &[&str], rows: &[Vec<String>]) {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (i, c) in r.iter().enumerate() {
            if i < widths.len() {
                widths[i] = widths[i].max(c.chars().count());
            }
        }
    }
    let line = |cells: Vec<&str>| {
        let s: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{c:>w$}", w = widths[i]))
            .collect();
        println!("{}", s.join("  "));
    };
    line(header.to_vec());
    for r in rows {
        line(r.iter().map(String::as_str).collect());
    }
}

/// The CSV text of `(xi, abs_ft)` rows.
pub fn spectrum_csv(spectrum: &[(f64, f64)]) -> String {
    let mut text = String::with_capacity(32 * spectrum.len() + 16);
    text.push_str("xi,abs_ft\n");
    for (xi, m) in spectrum {
        text.push_str(&format!("{xi:.12e},{m:.12e}\n"));
    }
    text
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_print_as_written() {
        assert_eq!(super::as_written(1.0), "1");
        assert_eq!(super::as_written(0.25), "0.25");
        assert_eq!(super::as_written(-3.5), "-3.5");
        assert_eq!(super::as_written(0.0), "0");
        assert_eq!(super::as_written(1e-300), "1e-300");
        assert_eq!(super::as_written(-2.5e-7), "-2.5e-7");
        assert_eq!(super::as_written(1e20), "1e20");
        assert_eq!(super::as_written(1e-6), "1e-6");
        assert_eq!(super::as_written(1e6), "1e6");
        assert_eq!(super::as_written(0.01), "0.01");
    }
}
