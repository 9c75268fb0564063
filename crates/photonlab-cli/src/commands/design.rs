//! `photonlab design`: the optimal flutter-shutter code for a velocity density (thesis ch. VII,
//! VIII §3), numerical or hardware-feasible (analog, binary), with its efficiency against the
//! best snapshot on average.

use crate::common::{closed, open_closed, SPEED};
use crate::error::{CliError, CliResult};
use crate::figures::{write_plot, Panel, Series};
use crate::output::{Kind, OutFile, Outputs};
use crate::print::{print_json, print_table};
use clap::{Args, ValueEnum};
use photonlab_flutter::design::{efficiency_curve, fit_to_ideal, ideal_modulus, EfficiencyPoint};
use photonlab_flutter::spectrum::abs_alpha_hat;
use photonlab_flutter::{design, Constraint, Design, DesignConfig, VelocityDensity};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// `photonlab design`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab design --density gaussian --sigma 0.25 --length 52 --exposure-factor 5
  photonlab design --density uniform --vmax 1 --exposure-factor 10 --constraint analog --json
  photonlab design --density trimodal --p0 0.99 --speed 15 --exposure-factor 9 --length 200
  photonlab design --density gaussian --sigma 0.25 --constraint binary --seed 3 --out code.txt
  photonlab design --density file:velocities.csv --efficiency eff.csv --plot design.png

The code's time step is dt = c dt*/L (c = --exposure-factor, dt* the best snapshot on
average), and Cor VII.1.2 needs v_max dt <= 1, i.e. c (v_max dt*) <= L. R(v) (VIII.1) compares
the code with the best snapshot on average at each velocity; the average gain is its mean
under the density (VIII.2) and the risk its standard deviation (VIII.3). A histogram file has
two columns `velocity weight` (CSV or white space, `#` comments, one header line allowed);
each row is a point mass. The code file (--out) is readable by --code everywhere (pass --dt).")]
pub struct DesignArgs {
    /// The velocity density: gaussian (--sigma), uniform (--vmax), trimodal (--p0, --speed),
    /// delta (--speed) or file:PATH (a histogram).
    #[arg(long, value_name = "gaussian|uniform|trimodal|delta|file:PATH")]
    pub density: String,
    /// Standard deviation of the Gaussian density (truncated at 4 sigma), in [1e-6, 1e6]
    /// pixels per time unit.
    #[arg(long, value_parser = SPEED)]
    pub sigma: Option<f64>,
    /// Largest velocity of the uniform density, in [1e-6, 1e6].
    #[arg(long, value_parser = SPEED)]
    pub vmax: Option<f64>,
    /// Still mass of the trimodal density, in [0, 0.999].
    #[arg(long, value_parser = closed(0.0, 0.999))]
    pub p0: Option<f64>,
    /// Speed of the trimodal or delta density, in [1e-6, 1e6].
    #[arg(long, value_parser = SPEED)]
    pub speed: Option<f64>,
    /// Code length L (number of slots): 1 to 4096 (numerical), 1 to 512 (analog, binary:
    /// their iterative searches cost about L² per step).
    #[arg(long, default_value_t = 52, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub length: u32,
    /// Exposure factor c in (0, 1e6]: the code spans c times the best snapshot on average
    /// (Cor VII.1.2 also needs c v_max dt* <= L).
    #[arg(long, default_value_t = 5.0, value_parser = open_closed(0.0, 1e6))]
    pub exposure_factor: f64,
    /// Which codes the shutter can realise.
    #[arg(long, value_enum, default_value_t = ConstraintArg::Numerical)]
    pub constraint: ConstraintArg,
    /// Seed of the randomised searches (analog and binary); results depend only on it.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the code (one coefficient per line, `#` header) to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write R(v) as CSV (columns v,efficiency,density,mass).
    #[arg(long, value_name = "FILE")]
    pub efficiency: Option<PathBuf>,
    /// Plot the code, |alpha_hat| against w^(1/4), and R(v) over rho(v) (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Number of velocities of the efficiency table and plot, 2 to 100000.
    #[arg(long, default_value_t = 201, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub points: u32,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--constraint`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ConstraintArg {
    /// Real gains (numerical flutter shutter, thesis ch. VII).
    Numerical,
    /// Gains in [0, 1] (analog flutter shutter, noise ||alpha||_1).
    Analog,
    /// Gains in {0, 1} (binary shutter).
    Binary,
}

impl From<ConstraintArg> for Constraint {
    fn from(c: ConstraintArg) -> Constraint {
        match c {
            ConstraintArg::Numerical => Constraint::Numerical,
            ConstraintArg::Analog => Constraint::Analog,
            ConstraintArg::Binary => Constraint::Binary,
        }
    }
}

/// Builds the density from `--density` and its parameters (each density takes exactly its own).
pub fn build_density(a: &DesignArgs) -> CliResult<VelocityDensity> {
    let given: Vec<(&str, Option<f64>)> = vec![
        ("--sigma", a.sigma),
        ("--vmax", a.vmax),
        ("--p0", a.p0),
        ("--speed", a.speed),
    ];
    let name = a.density.trim();
    let (wanted, density): (&[&str], _) = if let Some(path) = name.strip_prefix("file:") {
        if path.is_empty() {
            return Err(CliError::usage("--density file:PATH needs a path"));
        }
        (&[][..], VelocityDensity::read_histogram(Path::new(path)))
    } else {
        match name.to_ascii_lowercase().as_str() {
            "gaussian" => (
                &["--sigma"][..],
                VelocityDensity::gaussian(need(a.sigma, name, "--sigma S")?),
            ),
            "uniform" => (
                &["--vmax"][..],
                VelocityDensity::uniform(need(a.vmax, name, "--vmax V")?),
            ),
            "trimodal" => (
                &["--p0", "--speed"][..],
                VelocityDensity::trimodal(
                    need(a.p0, name, "--p0 P")?,
                    need(a.speed, name, "--speed S")?,
                ),
            ),
            "delta" => (
                &["--speed"][..],
                VelocityDensity::delta(need(a.speed, name, "--speed S")?),
            ),
            other => {
                return Err(CliError::usage(format!(
                "unknown --density `{other}`: use gaussian, uniform, trimodal, delta or file:PATH"
            )))
            }
        }
    };
    for (flag, v) in given {
        if v.is_some() && !wanted.contains(&flag) {
            return Err(CliError::usage(format!(
                "{flag} is not a parameter of --density {name}"
            )));
        }
    }
    Ok(density?)
}

fn need(v: Option<f64>, density: &str, flag: &str) -> CliResult<f64> {
    v.ok_or_else(|| CliError::usage(format!("--density {density} needs {flag}")))
}

#[derive(Serialize)]
struct DesignJson<'a> {
    density: &'a str,
    constraint: &'static str,
    length: usize,
    exposure_factor: f64,
    best_snapshot_dt: f64,
    best_blur_on_average: f64,
    dt: f64,
    code: &'a [f64],
    average_gain: f64,
    risk: f64,
}

/// The largest code of the iterative (analog, binary) designs.
const MAX_ITERATIVE_LENGTH: u32 = 512;

/// Runs `photonlab design`.
pub fn run(a: DesignArgs) -> CliResult {
    if a.constraint != ConstraintArg::Numerical && a.length > MAX_ITERATIVE_LENGTH {
        return Err(CliError::usage(format!(
            "invalid --length {}: --constraint {} searches iteratively at a cost of about L² \
             per step; use --length <= {MAX_ITERATIVE_LENGTH} (or --constraint numerical)",
            a.length,
            Constraint::from(a.constraint).name()
        )));
    }
    let mut outputs = Outputs::new();
    if let Some(path) = a.density.trim().strip_prefix("file:") {
        outputs.input("--density", Path::new(path));
    }
    let plan = |o: &mut Outputs, flag, p: &Option<PathBuf>, kind| -> CliResult<Option<OutFile>> {
        p.as_ref().map(|p| o.file(flag, p, kind)).transpose()
    };
    let code_out = plan(&mut outputs, "--out", &a.out, Kind::Text)?;
    let eff_out = plan(&mut outputs, "--efficiency", &a.efficiency, Kind::Text)?;
    let plot_out = plan(&mut outputs, "--plot", &a.plot, Kind::Plot)?;
    let density = build_density(&a)?;
    let config = DesignConfig {
        length: a.length as usize,
        exposure_factor: a.exposure_factor,
        constraint: a.constraint.into(),
        seed: a.seed,
    };
    let bar = crate::progress::spinner_unless(
        a.json || a.constraint == ConstraintArg::Numerical,
        "designing",
    );
    let d = design(&density, &config);
    bar.finish_and_clear();
    let d = d?;
    let kind = d.constraint.shutter_kind();
    if let Some(f) = code_out {
        outputs.write(f, code_text(&a, &density, &d).as_bytes())?;
    }
    let curve = if a.efficiency.is_some() || a.plot.is_some() {
        Some(efficiency_curve(
            &d.code,
            kind,
            &density,
            &d.snapshot,
            a.points as usize,
        )?)
    } else {
        None
    };
    if let (Some(f), Some(c)) = (eff_out, &curve) {
        let mut text = String::from("v,efficiency,density,mass\n");
        for r in c {
            text.push_str(&format!(
                "{:.12e},{:.12e},{:.12e},{:.12e}\n",
                r.v, r.efficiency, r.density, r.mass
            ));
        }
        outputs.write(f, text.as_bytes())?;
    }
    if let (Some(f), Some(p), Some(c)) = (plot_out, &a.plot, &curve) {
        plot(&outputs, f, p, &density, &d, c)?;
    }
    outputs.commit()?;
    if a.json {
        return print_json(&DesignJson {
            density: a.density.trim(),
            constraint: d.constraint.name(),
            length: d.length,
            exposure_factor: d.exposure_factor,
            best_snapshot_dt: d.snapshot.best_exposure,
            best_blur_on_average: d.snapshot.best_blur_on_average,
            dt: d.dt,
            code: d.code.coeffs(),
            average_gain: d.performance.average_gain,
            risk: d.performance.risk,
        });
    }
    print_text(&a, &density, &d);
    Ok(())
}

fn code_text(a: &DesignArgs, density: &VelocityDensity, d: &Design) -> String {
    let mut text = format!(
        "# photonlab design: density {} ({}), constraint {}, L = {}, exposure factor {}\n\
         # dt = {} (pass --dt {} with --code), best snapshot on average dt* = {}\n\
         # average gain {:.6}, risk {:.6}\n",
        a.density.trim(),
        density.label(),
        d.constraint.name(),
        d.length,
        d.exposure_factor,
        d.dt,
        d.dt,
        d.snapshot.best_exposure,
        d.performance.average_gain,
        d.performance.risk
    );
    for c in d.code.coeffs() {
        text.push_str(&format!("{c}\n"));
    }
    text
}

fn pct_lower(ours: f64, theirs: f64) -> String {
    if !theirs.is_finite() {
        "it is not invertible on the whole support".to_string()
    } else {
        format!(
            "the design's is {:.2}% lower",
            100.0 * (1.0 - ours / theirs)
        )
    }
}

fn print_text(a: &DesignArgs, density: &VelocityDensity, d: &Design) {
    let p = &d.performance;
    println!(
        "design: density {} (v_max = {}), constraint {}",
        density.label(),
        d.snapshot.v_max,
        d.constraint.name()
    );
    println!(
        "best snapshot on average: dt* = {:.6}, best blur on average v_max dt* = {:.6} pixels",
        d.snapshot.best_exposure, d.snapshot.best_blur_on_average
    );
    println!(
        "code: L = {}, exposure factor c = {}, dt = c dt*/L = {:.6}, slot blur v_max dt = {:.4}",
        d.length,
        d.exposure_factor,
        d.dt,
        d.snapshot.v_max * d.dt
    );
    println!(
        "average gain (VIII.2) = {:.4}, risk (VIII.3) = {:.4}",
        p.average_gain, p.risk
    );
    println!(
        "expected noise (VII.1) = {:.6e}, best snapshot on average {:.6e}: noise gain {:.4}",
        p.expected_noise, d.snapshot.expected_noise, p.expected_noise_gain
    );
    if let Some(r) = &d.projection {
        println!(
            "{}: average gain {:.4}, expected noise {:.6e} ({})",
            r.name,
            r.performance.average_gain,
            r.performance.expected_noise,
            pct_lower(p.expected_noise, r.performance.expected_noise)
        );
    }
    for r in &d.baselines {
        println!(
            "{}: average gain {:.4}, expected noise {:.6e} ({})",
            r.name,
            r.performance.average_gain,
            r.performance.expected_noise,
            pct_lower(p.expected_noise, r.performance.expected_noise)
        );
    }
    if a.constraint == ConstraintArg::Binary {
        let open = d.code.coeffs().iter().filter(|&&x| x > 0.5).count();
        println!("open slots: {open} of {}", d.length);
    }
    println!("coefficients:");
    let rows: Vec<Vec<String>> = d
        .code
        .coeffs()
        .chunks(8)
        .enumerate()
        .map(|(i, ch)| {
            let mut r = vec![format!("{}:", i * 8)];
            r.extend(ch.iter().map(|c| format!("{c:.5}")));
            r
        })
        .collect();
    let header: Vec<&str> = vec![""; rows.first().map_or(1, Vec::len)];
    print_table(&header, &rows);
    for (flag, p) in [
        ("code", &a.out),
        ("efficiency", &a.efficiency),
        ("plot", &a.plot),
    ] {
        if let Some(p) = p {
            println!("{flag} written to {}", p.display());
        }
    }
}

fn plot(
    outputs: &Outputs,
    file: OutFile,
    path: &Path,
    density: &VelocityDensity,
    d: &Design,
    curve: &[EfficiencyPoint],
) -> CliResult {
    let code_panel = Panel::new(
        format!(
            "{} code, L = {}, dt = {:.4}",
            d.constraint.name(),
            d.length,
            d.dt
        ),
        "slot k",
        "alpha_k",
    )
    .with(Series::stems(
        "",
        d.code
            .coeffs()
            .iter()
            .enumerate()
            .map(|(k, &c)| (k as f64, c))
            .collect(),
    ));
    let top = PI * d.snapshot.v_max;
    let lambda = fit_to_ideal(&d.code, density, 400);
    let n = 500;
    let ft: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let xi = 1.25 * top * i as f64 / n as f64;
            (xi, lambda * abs_alpha_hat(&d.code, xi))
        })
        .collect();
    let ideal: Vec<(f64, f64)> = (1..=n)
        .map(|i| {
            let xi = top * i as f64 / n as f64;
            (xi, ideal_modulus(density, xi))
        })
        .filter(|p| p.1.is_finite())
        .collect();
    let ft_panel = Panel::new(
        "transform: |alpha_hat(xi)| (fitted scale) against the ideal w(xi)^(1/4)",
        "xi",
        "modulus",
    )
    .with(Series::line("|alpha_hat|", ft))
    .with(Series::line("w^(1/4)", ideal));
    let rmax = curve.iter().fold(0.0_f64, |m, r| m.max(r.efficiency));
    let dmax = curve
        .iter()
        .fold(0.0_f64, |m, r| m.max(r.density).max(r.mass));
    let scale = if dmax > 0.0 { rmax / dmax } else { 1.0 };
    let mut eff_panel = Panel::new(
        format!(
            "efficiency R(v): average gain {:.4}, risk {:.4}",
            d.performance.average_gain, d.performance.risk
        ),
        "v (pixels per time unit)",
        "R(v)",
    );
    let grid: Vec<&EfficiencyPoint> = curve.iter().filter(|r| r.mass == 0.0).collect();
    let atoms: Vec<&EfficiencyPoint> = curve.iter().filter(|r| r.mass > 0.0).collect();
    if !grid.is_empty() {
        eff_panel = eff_panel
            .with(Series::line(
                "R(v)",
                grid.iter().map(|r| (r.v, r.efficiency)).collect(),
            ))
            .with(Series::line(
                "rho(v) (scaled)",
                grid.iter().map(|r| (r.v, r.density * scale)).collect(),
            ));
    }
    if !atoms.is_empty() {
        eff_panel = eff_panel
            .with(Series::stems(
                "R at the point masses",
                atoms.iter().map(|r| (r.v, r.efficiency)).collect(),
            ))
            .with(Series::stems(
                "masses (scaled)",
                atoms.iter().map(|r| (r.v, r.mass * scale)).collect(),
            ));
    }
    write_plot(
        outputs,
        file,
        path,
        &[code_panel, ft_panel, eff_panel],
        (900, 360),
    )
}
