//! The flutter-shutter numbers printed in the documentation, asked of the library: every cell
//! of the `snr --all` table, the best snapshot, the design gains and best blurs, and the
//! Agrawal code's reverse-engineered density. The documents are parsed (nothing is copied into
//! the test), so a changed figure or a changed program fails here. Each number is compared at
//! the precision it is printed with (half a unit of its last digit).
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_flutter::design::{best_snapshot_on_average, design, Constraint, DesignConfig};
use photonlab_flutter::{
    best_snapshot, reverse_engineer, snr_report, BuiltinCode, ShutterKind, VelocityDensity,
};
use std::path::Path;

/// The documents that print these numbers: the theory (the `snr --all` table, the best
/// snapshot), the CLI's tour and demo summary, and code design.
const DOCUMENTS: [&str; 3] = [
    "docs/flutter/theory.md",
    "docs/cli.md",
    "docs/flutter/design.md",
];

fn documented() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    DOCUMENTS
        .iter()
        .map(|d| std::fs::read_to_string(root.join(d)).unwrap_or_else(|e| panic!("{d}: {e}")))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The documents' prose with every run of white space (line breaks included) made one space,
/// so that a sentence reads the same however the paragraph is wrapped.
fn prose() -> String {
    documented()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// The text after the first occurrence of `anchor`.
fn after<'a>(text: &'a str, anchor: &str) -> &'a str {
    let i = text
        .find(anchor)
        .unwrap_or_else(|| panic!("the docs no longer contain {anchor:?}"));
    &text[i + anchor.len()..]
}

/// A printed number: its value and half a unit of its last printed digit.
#[derive(Clone, Copy, Debug)]
struct Printed {
    value: f64,
    half_ulp: f64,
}

fn printed(token: &str) -> Printed {
    // The docs' minus sign may be U+2212.
    let t = token.trim().replace('\u{2212}', "-");
    let value: f64 = t
        .parse()
        .unwrap_or_else(|_| panic!("{token:?} is not a number"));
    let half_ulp = if let Some((mantissa, exp)) = t.split_once(['e', 'E']) {
        let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len());
        0.5 * 10f64.powi(exp.parse::<i32>().unwrap() - decimals as i32)
    } else {
        let decimals = t.split_once('.').map_or(0, |(_, d)| d.len());
        0.5 * 10f64.powi(-(decimals as i32))
    };
    Printed { value, half_ulp }
}

#[track_caller]
fn check(what: &str, got: f64, p: Printed) {
    assert!(
        (got - p.value).abs() <= p.half_ulp * (1.0 + 1e-9),
        "docs: {what} = {} (±{:e}), the library gives {got}",
        p.value,
        p.half_ulp
    );
}

#[test]
fn the_snr_table_of_the_builtin_codes() {
    let text = documented();
    let block = after(&text, "`photonlab snr --all --velocity 1 --dt 1` prints");
    let block = after(block, "```\n");
    let block = &block[..block.find("```").unwrap()];
    let mut lines = block.lines();
    let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    assert_eq!(header[..3], ["code", "L", "invertible"], "{header:?}");
    let mut seen = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cells.len(), 8, "{line}");
        let name = cells[0];
        let code = BuiltinCode::from_name(name)
            .unwrap_or_else(|| panic!("{name}: not a built-in code"))
            .code(1.0)
            .unwrap();
        let r = snr_report(&code, 1.0, ShutterKind::Numerical).unwrap();
        assert_eq!(cells[1].parse::<usize>().unwrap(), code.len(), "{name}: L");
        assert_eq!(cells[2], if r.invertible { "yes" } else { "no" }, "{name}");
        if r.invertible {
            check(&format!("{name} min |FT|"), r.min_abs_ft, printed(cells[3]));
        } else {
            // A numerical zero: both tiny, its digits are rounding noise.
            assert!(
                printed(cells[3]).value < 1e-12 && r.min_abs_ft < 1e-12,
                "{name}"
            );
        }
        check(&format!("{name} ‖α‖₁"), r.l1_norm, printed(cells[4]));
        check(&format!("{name} ‖α‖₂²"), r.l2_norm_sq, printed(cells[5]));
        match (r.noise_integral, r.gain_vs_best_snapshot) {
            (Some(n), Some(g)) => {
                check(&format!("{name} noise N"), n, printed(cells[6]));
                check(&format!("{name} gain"), g, printed(cells[7]));
            }
            _ => assert_eq!((cells[6], cells[7]), ("-", "-"), "{name}"),
        }
        seen.push(name.to_string());
    }
    let all: Vec<String> = BuiltinCode::ALL
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(seen, all, "the table lists every built-in code, in order");
}

#[test]
fn the_best_snapshot_line() {
    let text = documented();
    let row = after(&text, "| best snapshot | `photonlab snapshot` |");
    let row = &row[..row.find('\n').unwrap()];
    let b = best_snapshot(1.0).unwrap();
    let value = |key: &str| printed(after(row, key).split([',', '`']).next().unwrap());
    check("best_blur", b.best_blur, value("best_blur "));
    check("snr_constant", b.snr_constant, value("snr_constant "));
    check(
        "ideal_flutter_gain",
        b.ideal_flutter_gain,
        value("ideal_flutter_gain "),
    );
    // The theory section's rounded figures.
    let text = prose();
    let theory = after(&text, "The best snapshot has blur |v|Δt* ≈ ");
    check("b*", b.best_blur, printed(&theory[..4]));
}

#[test]
fn the_design_gains_and_best_blurs() {
    let text = prose();
    let para = after(
        &text,
        "Measured average gains (L = 52, Gaussian σ = 0.25, exposure factors",
    );
    let (factors, rest) = para.split_once(')').unwrap();
    let factors: Vec<f64> = factors
        .trim()
        .split('/')
        .map(|f| f.trim().parse().unwrap())
        .collect();
    assert_eq!(factors, [1.0, 2.0, 5.0, 10.0]);
    let series = |key: &str| -> Vec<Printed> {
        // "0.989/1.166/1.241/1.255, binary …" or "1.000/…/1.146. The best …".
        let s = after(rest, key);
        let end = s
            .find(", ")
            .unwrap_or(s.len())
            .min(s.find(". ").unwrap_or(s.len()));
        s[..end].split('/').map(printed).collect()
    };
    let density = VelocityDensity::gaussian(0.25).unwrap();
    for (key, constraint) in [
        ("numerical ", Constraint::Numerical),
        ("binary ", Constraint::Binary),
    ] {
        let values = series(key);
        assert_eq!(values.len(), factors.len(), "{key}: {values:?}");
        for (&c, p) in factors.iter().zip(values) {
            let d = design(
                &density,
                &DesignConfig {
                    length: 52,
                    exposure_factor: c,
                    constraint,
                    // The CLI's default seed.
                    seed: 0,
                },
            )
            .unwrap();
            check(
                &format!("{key}c = {c} average gain"),
                d.performance.average_gain,
                p,
            );
        }
    }
    let blur = after(&text, "The best blur on average is ");
    let (uniform, rest) = blur.split_once(" px (uniform) and ").unwrap();
    let gaussian = rest.split_once(" px (Gaussian σ = 0.25)").unwrap().0;
    let u = best_snapshot_on_average(&VelocityDensity::uniform(1.0).unwrap()).unwrap();
    let g = best_snapshot_on_average(&density).unwrap();
    check(
        "uniform best blur",
        u.best_blur_on_average,
        printed(uniform),
    );
    check(
        "Gaussian best blur",
        g.best_blur_on_average,
        printed(gaussian),
    );
}

#[test]
fn the_reverse_engineered_density_of_the_agrawal_code() {
    let text = documented();
    let row = after(&text, "| which density is a code optimal for |");
    let row = &row[..row.find('\n').unwrap()];
    let r = reverse_engineer(&BuiltinCode::Agrawal.code(1.0).unwrap(), None).unwrap();
    let support = after(row, "support [");
    let (lo, rest) = support.split_once(',').unwrap();
    let hi = rest.split_once(']').unwrap().0;
    check("support low", r.support[0], printed(lo));
    check("support high", r.support[1], printed(hi));
    let value = |key: &str| printed(after(row, key).split([',', '`']).next().unwrap());
    check("mass_near_zero", r.mass_near_zero, value("mass_near_zero "));
    check(
        "increasing_fraction",
        r.increasing_fraction,
        value("increasing_fraction "),
    );
    // The demo's summary line says the same.
    let text = prose();
    let demo = after(
        &text,
        "Agrawal is optimal for a density with 99% of its mass on [",
    );
    let (lo, rest) = demo.split_once(',').unwrap();
    check("demo support low", r.support[0], printed(lo));
    check(
        "demo support high",
        r.support[1],
        printed(rest.split_once(']').unwrap().0),
    );
}
