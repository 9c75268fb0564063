//! Command-line reading shared by the harnesses: `--help`, positional values with defaults,
//! `WxH` sizes.

use crate::Res;
use std::str::FromStr;

/// The arguments after the program name. With `--help` or `-h` among them, prints `usage`
/// and exits with status 0.
pub fn args(usage: &str) -> Vec<String> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.iter().any(|s| s == "--help" || s == "-h") {
        println!("{}", usage.trim_end());
        std::process::exit(0);
    }
    a
}

/// `s` parsed, or `default` when absent.
pub fn parse_or<T: FromStr>(s: Option<&str>, default: T) -> Res<T>
where
    T::Err: std::error::Error + 'static,
{
    Ok(s.map_or(Ok(default), str::parse)?)
}

/// A `WxH` size, or `default` when absent (or not of that form).
pub fn parse_size(s: Option<&str>, default: (usize, usize)) -> Res<(usize, usize)> {
    match s.and_then(|s| s.split_once('x')) {
        Some((w, h)) => Ok((w.parse()?, h.parse()?)),
        None => Ok(default),
    }
}
