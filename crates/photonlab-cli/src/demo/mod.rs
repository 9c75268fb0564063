//! `photonlab demo`: everything photonlab does, run on the bundled data, as one offline visual
//! report (`report.html` with PNG figures next to it) and its numbers (`summary.json`).
//!
//! One file per report section; each returns its part of the summary and its HTML. The
//! libraries are called directly (as every other subcommand does), never the binary.

mod codes;
mod design;
mod html;
mod infrared;
mod simulator;
mod velocity;

use crate::error::{CliError, CliResult};
use crate::figures::{render_plot, Panel};
use crate::print::print_json;
use html::Figure;
use indicatif::{ProgressBar, ProgressDrawTarget};
use photonlab_app::output::Outputs;
use photonlab_core::{Image, SampleFormat};
use photonlab_io::{encode_image, read_image, Loaded};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `photonlab demo`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Runs every part of photonlab on the bundled data (assets/) and writes:
  DIR/report.html   the visual report, readable offline (its figures are PNG files beside it)
  DIR/summary.json  its numbers: codes, simulations, designs, velocity_estimate, infrared

Sections: 1 codes and SNR, 2 simulator, 3 code design, 4 velocity estimation, 5 infrared NUC.
An existing DIR is replaced whole, so it must be empty or a previous photonlab output.

Examples:
  cargo run --release -- demo                  # from the repository; then open demo-out/report.html
  photonlab demo --quick --out quick-demo      # a 256x256 velocity crop, fewer designs: ~2 s
  photonlab demo --json > summary.json         # the numbers only, no progress bar
  photonlab demo --quick --assets assets --out demo-b   # --assets: when run outside the repository"
)]
pub struct DemoArgs {
    /// Output directory (written atomically: it appears complete or not at all).
    #[arg(long, value_name = "DIR", default_value = "demo-out")]
    pub out: std::path::PathBuf,
    /// A 256x256 crop for the velocity estimation and fewer design cases; every section is
    /// still there.
    #[arg(long)]
    pub quick: bool,
    /// Print summary.json's content on standard output (and hide the progress bar).
    #[arg(long)]
    pub json: bool,
    /// The bundled data directory [default: the nearest assets/ with a LICENSES.md above the
    /// current directory, else the source tree's].
    #[arg(long, value_name = "DIR")]
    pub assets: Option<std::path::PathBuf>,
}

/// The bundled files the demo reads, relative to `assets/`.
const CAMERA: &str = "images/camera.png";
const FLIR: &str = "infrared/flir_t420.fff";
const MEGAWAVE: &str = "infrared/megawave_infrared.img";
const REQUIRED: [&str; 3] = [CAMERA, FLIR, MEGAWAVE];

/// The side of the centred crop of `--quick` (the velocity estimation).
const QUICK_SIDE: usize = 256;

/// The bundled data, decoded and checked before any work or any output.
pub(crate) struct Assets {
    dir: PathBuf,
    camera: Image,
    flir: Loaded,
    megawave: Loaded,
}

/// How to get the bundled data back, appended to every assets error.
const REMEDY: &str = "the demo runs on the repository's bundled data: run it from a clone of \
photonlab (restore a damaged file with `git checkout -- assets/`) or pass --assets DIR";

/// Finds `assets/`: `--assets`, else the nearest `assets/LICENSES.md` above the current
/// directory (a clone moved anywhere still works), else the source tree this binary was built
/// from (so `cargo run` works from any subdirectory of the workspace).
fn locate_assets(given: Option<&Path>) -> CliResult<PathBuf> {
    if let Some(dir) = given {
        if !dir.is_dir() {
            return Err(CliError::usage(format!(
                "--assets {}: not a directory; {REMEDY}",
                dir.display()
            )));
        }
        return Ok(dir.to_path_buf());
    }
    let cwd = std::env::current_dir().ok();
    if let Some(cwd) = &cwd {
        for dir in cwd.ancestors() {
            let candidate = dir.join("assets");
            if candidate.join("LICENSES.md").is_file() {
                return Ok(candidate);
            }
        }
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    if built.is_dir() {
        // Shown to the user: `/…/assets`, not `/…/crates/photonlab-cli/../../assets`.
        return Ok(built.canonicalize().unwrap_or(built));
    }
    Err(CliError::usage(format!(
        "cannot find the bundled data directory assets/ (looked above {} and at {}); {REMEDY}",
        cwd.as_deref().unwrap_or(Path::new(".")).display(),
        built.display()
    )))
}

fn load_assets(given: Option<&Path>) -> CliResult<Assets> {
    let dir = locate_assets(given)?;
    // Name the first missing file before decoding anything: the likeliest fault is a partial copy.
    for rel in REQUIRED {
        let p = dir.join(rel);
        if !p.is_file() {
            return Err(CliError::usage(format!(
                "bundled file {} is missing; {REMEDY}",
                p.display()
            )));
        }
    }
    let read = |rel: &str| -> CliResult<Loaded> {
        let p = dir.join(rel);
        let loaded = read_image(&p).map_err(|e| {
            CliError::usage(format!(
                "bundled file {} is unreadable ({e}); {REMEDY}",
                p.display()
            ))
        })?;
        loaded.image.check_finite().map_err(|e| {
            CliError::usage(format!(
                "bundled file {} is damaged ({e}); {REMEDY}",
                p.display()
            ))
        })?;
        Ok(loaded)
    };
    let camera = read(CAMERA)?.image.to_grey();
    let flir = read(FLIR)?;
    let megawave = read(MEGAWAVE)?;
    Ok(Assets {
        dir,
        camera,
        flir,
        megawave,
    })
}

/// The (staged) output directory and the progress bar, shared by the sections.
pub(crate) struct Ctx {
    dir: PathBuf,
    bar: ProgressBar,
}

impl Ctx {
    /// Announces the step about to run.
    fn step(&self, what: impl Into<String>) {
        self.bar.set_message(what.into());
    }

    /// Marks a step as done.
    fn done(&self) {
        self.bar.inc(1);
    }

    /// Writes `bytes` as the file `name` of the staged directory.
    fn write(&self, name: &str, bytes: &[u8]) -> CliResult {
        let p = self.dir.join(name);
        std::fs::write(&p, bytes)
            .map_err(|e| CliError::Failed(format!("cannot write {}: {e}", p.display())))
    }

    /// Writes a plot `name` (PNG) and returns its figure.
    fn plot(
        &self,
        name: &str,
        panels: &[Panel],
        size: (u32, u32),
        alt: impl Into<String>,
        caption: impl Into<String>,
    ) -> CliResult<Figure> {
        self.write(name, &render_plot(Path::new(name), panels, size)?)?;
        // write_plot's own clamping of the panel size, so the HTML states the real size.
        let (w, ph) = (size.0.max(200), size.1.max(150));
        Ok(Figure {
            src: name.to_string(),
            width: w,
            height: ph * panels.len() as u32,
            alt: alt.into(),
            caption: caption.into(),
        })
    }

    /// Writes an 8-bit PNG of `img` (values already in 0..255, clamped) and returns its figure.
    fn image(
        &self,
        name: &str,
        img: &Image,
        alt: impl Into<String>,
        caption: impl Into<String>,
    ) -> CliResult<Figure> {
        self.write(name, &encode_image(Path::new(name), img, SampleFormat::U8)?)?;
        Ok(Figure {
            src: name.to_string(),
            width: img.width() as u32,
            height: img.height() as u32,
            alt: alt.into(),
            caption: caption.into(),
        })
    }
}

/// `summary.json` (field names fixed by the issue).
#[derive(Serialize)]
struct Summary {
    photonlab_version: &'static str,
    quick: bool,
    codes: Vec<codes::CodeRow>,
    best_snapshot: codes::SnapshotRow,
    simulations: Vec<simulator::SimRow>,
    designs: Vec<design::DesignRow>,
    reverse: design::ReverseRow,
    velocity_estimate: velocity::VelocityRow,
    infrared: Vec<infrared::IrRow>,
}

/// Runs `photonlab demo`.
pub fn run(a: DemoArgs) -> CliResult {
    let start = Instant::now();
    let assets = load_assets(a.assets.as_deref())?;
    // Refuses an existing directory that is not a photonlab output before any work.
    let mut outputs = Outputs::new();
    outputs.input("assets", &assets.dir);
    let out = outputs.dir("out", &a.out)?;
    let cases = design::cases(a.quick);
    let steps = codes::STEPS + simulator::STEPS + cases.len() as u64 + 1 + 1 + infrared::STEPS + 1;
    let bar = crate::progress::bar(steps, "demo");
    if a.json {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let ctx = Ctx {
        dir: outputs.dir_path(out).to_path_buf(),
        bar,
    };
    let camera = if a.quick {
        let (w, h) = (assets.camera.width(), assets.camera.height());
        let side = QUICK_SIDE.min(w).min(h);
        assets
            .camera
            .crop((w - side) / 2, (h - side) / 2, side, side)?
    } else {
        assets.camera.clone()
    };

    let (code_rows, snapshot_row, codes_html) = codes::run(&ctx)?;
    let (sim_rows, sim_html) = simulator::run(&ctx, &assets.camera)?;
    let (design_rows, reverse_row, design_html) = design::run(&ctx, &cases)?;
    let (velocity_row, velocity_html) = velocity::run(&ctx, &camera)?;
    let (ir_rows, ir_html) = infrared::run(&ctx, &assets.flir, &assets.megawave)?;

    ctx.step("report");
    let summary = Summary {
        photonlab_version: env!("CARGO_PKG_VERSION"),
        quick: a.quick,
        codes: code_rows,
        best_snapshot: snapshot_row,
        simulations: sim_rows,
        designs: design_rows,
        reverse: reverse_row,
        velocity_estimate: velocity_row,
        infrared: ir_rows,
    };
    let json = serde_json::to_string_pretty(&summary)?;
    ctx.write("summary.json", json.as_bytes())?;
    let page = html::page(
        &[codes_html, sim_html, design_html, velocity_html, ir_html],
        a.quick,
        start.elapsed().as_secs_f64(),
    );
    ctx.write("report.html", page.as_bytes())?;
    ctx.done();
    ctx.bar.finish_and_clear();
    outputs.commit()?;
    let dir = a.out.clone();
    if a.json {
        return print_json(&summary);
    }
    print_text(&summary, &dir, &assets.dir, start.elapsed().as_secs_f64());
    Ok(())
}

fn print_text(s: &Summary, dir: &Path, assets: &Path, secs: f64) {
    println!(
        "photonlab demo{} on the bundled data in {} ({secs:.1} s)",
        if s.quick { " --quick" } else { "" },
        assets.display()
    );
    let gains: Vec<(f64, &str)> = s
        .codes
        .iter()
        .filter_map(|c| c.gain_numerical.map(|g| (g, c.code)))
        .collect();
    let best = gains.iter().map(|g| g.0).fold(f64::NEG_INFINITY, f64::max);
    // Every code that prints as the best (snapshot and sinc tie at 0.9950).
    let leaders: Vec<&str> = gains
        .iter()
        .filter(|g| best - g.0 < 5e-5)
        .map(|g| g.1)
        .collect();
    println!(
        "  1. codes: {} built-in codes at v = 1, dt = 1; best numerical gain {:.4} ({}); best snapshot blur {:.4} px",
        s.codes.len(),
        best,
        leaders.join(", "),
        s.best_snapshot.best_blur
    );
    for r in &s.simulations {
        // The theory predicts the photon noise alone: print it beside the measured noise, and
        // the deterministic (boundary) error separately.
        println!(
            "  2. simulate {:>10}: RMSE {:.3}: photon noise {:.3} (theory {:.3}), bias {:.3}; RMSE^CI {:.3}",
            r.code, r.rmse, r.noise_rmse, r.predicted_rmse, r.bias_rmse, r.rmse_ci
        );
    }
    println!(
        "  3. design: {} optimal codes; Agrawal is optimal for a density with 99% of its mass on [{:.4}, {:.4}]",
        s.designs.len(),
        s.reverse.support[0],
        s.reverse.support[1]
    );
    let v = &s.velocity_estimate;
    println!(
        "  4. velocity: estimated {:.4} for a true {} ({})",
        v.estimated_velocity, v.true_velocity, v.code
    );
    for r in &s.infrared {
        println!(
            "  5. {:>22} {:>7}: TV-line {:.0} -> {:.0}{}",
            r.image,
            r.method,
            r.tv_before,
            r.tv_after,
            r.s_star.map_or_else(String::new, |s| format!(", s* = {s}"))
        );
    }
    println!(
        "wrote {}/report.html (open it in a browser) and {}/summary.json",
        dir.display(),
        dir.display()
    );
}
