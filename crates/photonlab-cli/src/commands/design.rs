//! `photonlab design`: the optimal flutter-shutter code for a velocity density (thesis ch. VII,
//! VIII §3), numerical or hardware-feasible (analog, binary), with its efficiency against the
//! best snapshot on average.

use crate::common::{choice, closed, code_input, DURATION, SPEED};
use crate::error::{CliError, CliResult};
use crate::figures::{write_plot, Panel, Series};
use crate::print::{print_json, print_table};
use clap::Args;
use photonlab_app::output::{Kind, OutFile, Outputs};
use photonlab_flutter::density::{DensityParameters, DensitySpec};
use photonlab_flutter::design::{
    efficiency_curve, transform_against_ideal, EfficiencyPoint, Performance,
};
use photonlab_flutter::{
    compare_still_mixture, design, evaluate_code_on_density, resolve_code, Code, CodeTiming,
    Constraint, Design, DesignConfig, ShutterKind, VelocityDensity,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// `photonlab design`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab design --density gaussian --sigma 0.25 --length 52 --exposure-factor 5
  photonlab design --density uniform --vmax 1 --exposure-factor 10 --constraint analog --json
  photonlab design --density trimodal --p0 0.99 --speed 15 --exposure-factor 9 --length 200
  photonlab design --density gaussian --sigma 0.25 --constraint binary --seed 3 --out code.txt
  photonlab design --density file:velocities.csv --efficiency eff.csv --plot design.png
  photonlab design --density gaussian --sigma 0.25 --evaluate agrawal --exposure-factor 5 --plot eval.png
  photonlab design --density uniform --vmax 1 --evaluate random --dt 0.05 --json
  photonlab design --density still-mixture --epsilon 0.01 --speed 15 --exposure-factor 9

The code's time step is dt = c dt*/L (c = --exposure-factor, dt* the best snapshot on
average), and Cor VII.1.2 needs v_max dt <= 1, i.e. c (v_max dt*) <= L. R(v) (VIII.1) compares
the code with the best snapshot on average at each velocity; the average gain is its mean
under the density (VIII.2) and the risk its standard deviation (VIII.3). A histogram file has
two columns `velocity weight` (CSV or white space, `#` comments, one header line allowed);
each row is a point mass. The code file (--out) is readable by --code everywhere (pass --dt).
`estimate-velocity --per-line FILE` writes such a file from a coded image.

--evaluate CODE evaluates a given code (built-in, file or list) against the density instead of
designing one: its time step is c dt*/L (--exposure-factor) unless --dt is given; analog with
--constraint analog. The risk is printed as the standard deviation (VIII.3) and as the
variance, which is what the thesis' tables print.

--density still-mixture (rho = (1-eps) delta_0 + eps delta_speed, a still background and a
moving fraction) designs the numerical code and compares it with a burst of L frames of the
code's dt (Thm II.7.1): registered on both parts, and registered on the background only (the
moving part blurred over the L frames), as ch. VII frames it.")]
pub struct DesignArgs {
    /// The velocity density: gaussian (--sigma), uniform (--vmax), trimodal (--p0, --speed),
    /// delta (--speed), still-mixture (--epsilon, --speed) or file:PATH (a histogram).
    #[arg(
        long,
        value_name = "gaussian|uniform|trimodal|delta|still-mixture|file:PATH"
    )]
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
    /// Speed of the trimodal, delta or still-mixture density, in [1e-6, 1e6].
    #[arg(long, value_parser = SPEED)]
    pub speed: Option<f64>,
    /// Moving fraction of the still-mixture density, in [1e-6, 1].
    #[arg(long, value_parser = closed(1e-6, 1.0))]
    pub epsilon: Option<f64>,
    /// Evaluate this code (built-in name, file or inline list) against the density instead of
    /// designing one.
    #[arg(
        long,
        value_name = "NAME|FILE|LIST",
        allow_hyphen_values = true,
        conflicts_with = "out"
    )]
    pub evaluate: Option<String>,
    /// With --evaluate: the code's slot length dt in (0, 1e6] (default: c dt*/L).
    #[arg(long, value_parser = DURATION, requires = "evaluate")]
    pub dt: Option<f64>,
    /// Code length L (number of slots): 1 to 4096 (numerical), 1 to 512 (analog, binary:
    /// their iterative searches cost about L² per step).
    #[arg(long, default_value_t = DesignConfig::default().length as u32,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub length: u32,
    /// Exposure factor c in [1e-6, 1e6]: the code spans c times the best snapshot on average
    /// (Cor VII.1.2 also needs c v_max dt* <= L).
    #[arg(long, default_value_t = DesignConfig::default().exposure_factor,
          value_parser = closed(1e-6, 1e6))]
    pub exposure_factor: f64,
    /// Which codes the shutter can realise.
    #[arg(long, default_value_t = DesignConfig::default().constraint,
          value_parser = choice::<Constraint>(Constraint::ALL.iter().map(|c| c.name())))]
    pub constraint: Constraint,
    /// Seed of the randomised searches (analog and binary); results depend only on it.
    #[arg(long, default_value_t = DesignConfig::default().seed)]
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
    #[arg(long, default_value_t = DesignConfig::CURVE_POINTS as u32,
          value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub points: u32,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Builds the density from `--density` and its parameters: the library parses the name
/// ([`DensitySpec`]) and says which parameters it takes; the CLI names them as flags.
pub fn build_density(a: &DesignArgs) -> CliResult<VelocityDensity> {
    let name = a.density.trim();
    let spec: DensitySpec = name.parse().map_err(|_| {
        if name.starts_with("file:") {
            CliError::usage("--density file:PATH needs a path")
        } else {
            CliError::usage(format!(
                "unknown --density `{name}`: use {}",
                DensitySpec::FORMS
            ))
        }
    })?;
    let flag = |p: &str| match p {
        "sigma" => "--sigma S",
        "vmax" => "--vmax V",
        "p0" => "--p0 P",
        "speed" => "--speed S",
        _ => "--epsilon E",
    };
    let given = DensityParameters {
        sigma: a.sigma,
        vmax: a.vmax,
        p0: a.p0,
        speed: a.speed,
        epsilon: a.epsilon,
    };
    let named = [
        ("sigma", a.sigma),
        ("vmax", a.vmax),
        ("p0", a.p0),
        ("speed", a.speed),
        ("epsilon", a.epsilon),
    ];
    for p in spec.parameters() {
        if named.iter().any(|(n, v)| n == p && v.is_none()) {
            return Err(CliError::usage(format!(
                "--density {name} needs {}",
                flag(p)
            )));
        }
    }
    for (n, v) in named {
        if v.is_some() && !spec.parameters().contains(&n) {
            return Err(CliError::usage(format!(
                "--{n} is not a parameter of --density {name}"
            )));
        }
    }
    Ok(spec.density(&given)?)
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
    variance: f64,
    expected_noise: f64,
    /// How the numerical code was obtained (`closed-form`, `optimised`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    numerical_method: Option<&'static str>,
}

/// The largest code of the iterative (analog, binary) designs.
const MAX_ITERATIVE_LENGTH: u32 = 512;

/// Runs `photonlab design`.
pub fn run(a: DesignArgs) -> CliResult {
    if a.constraint != Constraint::Numerical && a.length > MAX_ITERATIVE_LENGTH {
        return Err(CliError::usage(format!(
            "invalid --length {}: --constraint {} searches iteratively at a cost of about L² \
             per step; use --length <= {MAX_ITERATIVE_LENGTH} (or --constraint numerical)",
            a.length,
            a.constraint.name()
        )));
    }
    let mut outputs = Outputs::new();
    if let Some(path) = a.density.trim().strip_prefix("file:") {
        outputs.input("density", Path::new(path));
    }
    let plan = |o: &mut Outputs, flag, p: &Option<PathBuf>, kind| -> CliResult<Option<OutFile>> {
        Ok(p.as_ref().map(|p| o.file(flag, p, kind)).transpose()?)
    };
    if let Some(spec) = &a.evaluate {
        code_input(&mut outputs, spec);
    }
    let code_out = plan(&mut outputs, "out", &a.out, Kind::Text)?;
    let eff_out = plan(&mut outputs, "efficiency", &a.efficiency, Kind::Text)?;
    let plot_out = plan(&mut outputs, "plot", &a.plot, Kind::Plot)?;
    let density = build_density(&a)?;
    if let Some(spec) = &a.evaluate {
        return run_evaluate(&a, spec, &density, outputs, eff_out, plot_out);
    }
    let still_mixture = a.density.trim().eq_ignore_ascii_case("still-mixture");
    if still_mixture && a.constraint == Constraint::Numerical {
        if a.efficiency.is_some() || a.plot.is_some() || a.out.is_some() {
            return Err(CliError::usage(
                "--density still-mixture compares the numerical design with a burst: --out, \
                 --efficiency and --plot are for the other densities (or pass --constraint \
                 analog|binary)",
            ));
        }
        return run_still_mixture(&a);
    }
    let config = DesignConfig {
        length: a.length as usize,
        exposure_factor: a.exposure_factor,
        constraint: a.constraint,
        seed: a.seed,
    };
    let bar = crate::progress::spinner_unless(
        a.json || a.constraint == Constraint::Numerical,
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
        outputs.write(f, efficiency_csv(c).as_bytes())?;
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
            variance: d.performance.variance(),
            expected_noise: d.performance.expected_noise,
            numerical_method: d.numerical_method.map(|m| m.name()),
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
        "average gain (VIII.2) = {:.4}, risk (VIII.3) = {:.4} (variance {:.5}, the thesis' \
         printed risk column)",
        p.average_gain,
        p.risk,
        p.variance()
    );
    if let Some(m) = d.numerical_method {
        println!(
            "numerical method: {} ({})",
            m.name(),
            match m {
                photonlab_flutter::NumericalMethod::ClosedForm =>
                    "|alpha_hat| = w^(1/4), Cor VII.1.2",
                photonlab_flutter::NumericalMethod::Optimised =>
                    "real gains minimising the expected noise, started from w^(1/4)",
            }
        );
    }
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
    if let Some(r) = d
        .closed_form
        .as_ref()
        .filter(|_| d.numerical_method == Some(photonlab_flutter::NumericalMethod::Optimised))
    {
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
    if a.constraint == Constraint::Binary {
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
    let label = format!(
        "{} code, L = {}, dt = {:.4}",
        d.constraint.name(),
        d.length,
        d.dt
    );
    plot_code(
        outputs,
        file,
        path,
        density,
        (&label, &d.code, d.snapshot.v_max),
        &d.performance,
        curve,
    )
}

/// The design plot for any code: the code, its transform against w^{1/4}, R(v) over ρ.
fn plot_code(
    outputs: &Outputs,
    file: OutFile,
    path: &Path,
    density: &VelocityDensity,
    (label, code, v_max): (&str, &Code, f64),
    performance: &Performance,
    curve: &[EfficiencyPoint],
) -> CliResult {
    let code_panel = Panel::new(label, "slot k", "alpha_k").with(Series::stems(
        "",
        code.coeffs()
            .iter()
            .enumerate()
            .map(|(k, &c)| (k as f64, c))
            .collect(),
    ));
    let t = transform_against_ideal(code, density, v_max, 500);
    let ft_panel = Panel::new(
        "transform: |alpha_hat(xi)| (fitted scale) against the ideal w(xi)^(1/4)",
        "xi",
        "modulus",
    )
    .with(Series::line("|alpha_hat|", t.fitted))
    .with(Series::line("w^(1/4)", t.ideal));
    let rmax = curve.iter().fold(0.0_f64, |m, r| m.max(r.efficiency));
    let dmax = curve
        .iter()
        .fold(0.0_f64, |m, r| m.max(r.density).max(r.mass));
    let scale = if dmax > 0.0 { rmax / dmax } else { 1.0 };
    let mut eff_panel = Panel::new(
        format!(
            "efficiency R(v): average gain {:.4}, risk {:.4}",
            performance.average_gain, performance.risk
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

/// The `--evaluate --json` output.
#[derive(Serialize)]
struct EvaluateJson<'a> {
    density: &'a str,
    code: &'a str,
    kind: ShutterKind,
    length: usize,
    dt: f64,
    exposure_factor: f64,
    best_snapshot_dt: f64,
    best_blur_on_average: f64,
    average_gain: f64,
    risk: f64,
    variance: f64,
    expected_noise: f64,
    expected_noise_gain: f64,
    curve: &'a [EfficiencyPoint],
}

/// `--evaluate CODE`: one library call ([`evaluate_code_on_density`]).
fn run_evaluate(
    a: &DesignArgs,
    spec: &str,
    density: &VelocityDensity,
    outputs: Outputs,
    eff_out: Option<OutFile>,
    plot_out: Option<OutFile>,
) -> CliResult {
    let kind =
        match a.constraint {
            Constraint::Numerical => ShutterKind::Numerical,
            Constraint::Analog => ShutterKind::Analog,
            Constraint::Binary => return Err(CliError::usage(
                "--constraint binary with --evaluate: a given code is evaluated as numerical or \
                 analog (--constraint numerical|analog)",
            )),
        };
    // The code comes from --evaluate here, not --code: say so.
    let named = resolve_code(spec, a.dt.unwrap_or(1.0)).map_err(|e| match e {
        photonlab_flutter::FlutterError::InvalidCode { reason }
        | photonlab_flutter::FlutterError::Parameter {
            name: "code",
            reason,
        } => CliError::usage(format!("invalid --evaluate: {reason}")),
        other => other.into(),
    })?;
    let timing = if a.dt.is_some() {
        CodeTiming::AsGiven
    } else {
        CodeTiming::ExposureFactor(a.exposure_factor)
    };
    let e = evaluate_code_on_density(&named.code, kind, density, timing, a.points as usize)?;
    if let Some(f) = eff_out {
        outputs.write(f, efficiency_csv(&e.curve).as_bytes())?;
    }
    if let (Some(f), Some(p)) = (plot_out, &a.plot) {
        let label = format!(
            "{} ({}), L = {}, dt = {:.4}",
            named.name,
            kind.name(),
            e.code.len(),
            e.code.dt()
        );
        plot_code(
            &outputs,
            f,
            p,
            density,
            (&label, &e.code, e.snapshot.v_max),
            &e.performance,
            &e.curve,
        )?;
    }
    outputs.commit()?;
    let p = &e.performance;
    if a.json {
        return print_json(&EvaluateJson {
            density: a.density.trim(),
            code: &named.name,
            kind,
            length: e.code.len(),
            dt: e.code.dt(),
            exposure_factor: e.exposure_factor,
            best_snapshot_dt: e.snapshot.best_exposure,
            best_blur_on_average: e.snapshot.best_blur_on_average,
            average_gain: p.average_gain,
            risk: p.risk,
            variance: e.variance,
            expected_noise: p.expected_noise,
            expected_noise_gain: p.expected_noise_gain,
            curve: &e.curve,
        });
    }
    println!(
        "code {} ({}) against density {} (v_max = {})",
        named.name,
        kind.name(),
        density.label(),
        e.snapshot.v_max
    );
    println!(
        "best snapshot on average: dt* = {:.6}, best blur on average v_max dt* = {:.6} pixels",
        e.snapshot.best_exposure, e.snapshot.best_blur_on_average
    );
    println!(
        "code: L = {}, dt = {:.6}, exposure factor L dt / dt* = {:.4}",
        e.code.len(),
        e.code.dt(),
        e.exposure_factor
    );
    println!(
        "average gain (VIII.2) = {:.4}, risk (VIII.3) = {:.4} (variance {:.5})",
        p.average_gain, p.risk, e.variance
    );
    println!(
        "expected noise (VII.1) = {:.6e}, best snapshot on average {:.6e}: noise gain {:.4}",
        p.expected_noise, e.snapshot.expected_noise, p.expected_noise_gain
    );
    let rows: Vec<Vec<String>> = sample_curve(&e.curve)
        .iter()
        .map(|r| {
            vec![
                format!("{:.4}", r.v),
                format!("{:.4}", r.efficiency),
                if r.mass > 0.0 {
                    format!("mass {:.4}", r.mass)
                } else {
                    format!("{:.4}", r.density)
                },
            ]
        })
        .collect();
    println!("R(v) (VIII.1), sampled (--efficiency for every point):");
    print_table(&["v", "R(v)", "rho(v)"], &rows);
    for (flag, p) in [("efficiency", &a.efficiency), ("plot", &a.plot)] {
        if let Some(p) = p {
            println!("{flag} written to {}", p.display());
        }
    }
    Ok(())
}

/// At most 9 grid rows of the curve, and every point mass.
fn sample_curve(curve: &[EfficiencyPoint]) -> Vec<EfficiencyPoint> {
    let grid: Vec<&EfficiencyPoint> = curve.iter().filter(|r| r.mass == 0.0).collect();
    let step = grid.len().div_ceil(9).max(1);
    let mut out: Vec<EfficiencyPoint> = grid.iter().step_by(step).map(|r| **r).collect();
    out.extend(curve.iter().filter(|r| r.mass > 0.0).copied());
    out.sort_by(|x, y| x.v.total_cmp(&y.v));
    out
}

fn efficiency_csv(curve: &[EfficiencyPoint]) -> String {
    let mut text = String::from("v,efficiency,density,mass\n");
    for r in curve {
        text.push_str(&format!(
            "{:.12e},{:.12e},{:.12e},{:.12e}\n",
            r.v, r.efficiency, r.density, r.mass
        ));
    }
    text
}

/// The `--density still-mixture --json` output.
#[derive(Serialize)]
struct StillMixtureJson {
    epsilon: f64,
    speed: f64,
    length: usize,
    exposure_factor: f64,
    dt: f64,
    best_snapshot_dt: f64,
    best_blur_on_average: f64,
    numerical_method: Option<&'static str>,
    flutter_average_gain: f64,
    flutter_risk: f64,
    flutter_expected_noise: f64,
    flutter_still: f64,
    flutter_moving: f64,
    burst_still: f64,
    burst_moving_registered: f64,
    burst_moving_blurred: f64,
    burst_average_gain_registered: f64,
    burst_average_gain_blurred: f64,
    burst_expected_noise_registered: f64,
    burst_expected_noise_blurred: f64,
    snapshot_expected_noise: f64,
}

/// `--density still-mixture`: one library call ([`compare_still_mixture`]).
fn run_still_mixture(a: &DesignArgs) -> CliResult {
    let (Some(eps), Some(speed)) = (a.epsilon, a.speed) else {
        return Err(CliError::usage(
            "--density still-mixture needs --epsilon E and --speed S",
        ));
    };
    let c = compare_still_mixture(eps, speed, a.length as usize, a.exposure_factor, a.seed)?;
    let f = c.flutter_performance();
    let j = StillMixtureJson {
        epsilon: c.epsilon,
        speed: c.speed,
        length: c.flutter.length,
        exposure_factor: c.flutter.exposure_factor,
        dt: c.flutter.dt,
        best_snapshot_dt: c.snapshot.best_exposure,
        best_blur_on_average: c.snapshot.best_blur_on_average,
        numerical_method: c.flutter.numerical_method.map(|m| m.name()),
        flutter_average_gain: c.flutter_average_gain,
        flutter_risk: f.risk,
        flutter_expected_noise: f.expected_noise,
        flutter_still: c.flutter_still,
        flutter_moving: c.flutter_moving,
        burst_still: c.burst_still,
        burst_moving_registered: c.burst_moving_registered,
        burst_moving_blurred: c.burst_moving_blurred,
        burst_average_gain_registered: c.burst_average_gain_registered,
        burst_average_gain_blurred: c.burst_average_gain_blurred,
        burst_expected_noise_registered: c.burst_expected_noise_registered,
        burst_expected_noise_blurred: c.burst_expected_noise_blurred,
        snapshot_expected_noise: c.snapshot.expected_noise,
    };
    if a.json {
        return print_json(&j);
    }
    println!(
        "still background and a moving fraction: rho = {} delta_0 + {} delta_{} (ch. VII)",
        1.0 - j.epsilon,
        j.epsilon,
        j.speed
    );
    println!(
        "best snapshot on average: dt* = {:.6} (blur {:.4} px at v = {}), expected noise {:.6e}",
        j.best_snapshot_dt, j.best_blur_on_average, j.speed, j.snapshot_expected_noise
    );
    println!(
        "L = {} slots/frames of dt = {:.6} (exposure factor {}), numerical method {}",
        j.length,
        j.dt,
        j.exposure_factor,
        j.numerical_method.unwrap_or("-")
    );
    let inf = |x: f64| {
        if x.is_finite() {
            format!("{x:.4e}")
        } else {
            "inf".into()
        }
    };
    let rows = vec![
        vec![
            "flutter shutter (designed)".to_string(),
            format!("{:.4}", j.flutter_average_gain),
            format!("{:.4}", j.flutter_still),
            format!("{:.4}", j.flutter_moving),
            inf(j.flutter_expected_noise),
        ],
        vec![
            "burst, both parts registered".to_string(),
            format!("{:.4}", j.burst_average_gain_registered),
            format!("{:.4}", j.burst_still),
            format!("{:.4}", j.burst_moving_registered),
            inf(j.burst_expected_noise_registered),
        ],
        vec![
            "burst, moving part blurred over L frames".to_string(),
            format!("{:.4}", j.burst_average_gain_blurred),
            format!("{:.4}", j.burst_still),
            format!("{:.4}", j.burst_moving_blurred),
            inf(j.burst_expected_noise_blurred),
        ],
    ];
    print_table(
        &[
            "strategy",
            "average gain",
            "R(0)",
            "R(speed)",
            "expected noise",
        ],
        &rows,
    );
    println!();
    println!(
        "R = gain over the best snapshot on average (VIII.1); a burst registered on the \
         background loses the moving part (R = 0 once L |v| dt >= 2: infinite expected noise)"
    );
    Ok(())
}
