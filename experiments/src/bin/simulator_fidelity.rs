//! The simulator against the theory: for every invertible built-in code (and
//! the 52-tap `mip` with the thesis' missing peak tap), both shutters, v ∈ {0.5, 1, 1.5} and
//! the bundled images, the measured total RMSE, photon noise and bias next to
//! `predicted_rmse` (Thm III.1.3 / IV.1.2), for one boundary treatment.
//!
//! ```sh
//! cargo run --release -p photonlab-experiments --bin simulator_fidelity -- lsq
//! cargo run --release -p photonlab-experiments --bin simulator_fidelity -- mirror camera.png
//! ```
//! Arguments: the boundary (`lsq`, `mirror`, or `reference`, the dense f64 least-squares
//! solver), optionally `--interior K` (errors measured K margins inside the restored window
//! instead of one), then optionally image names from `assets/images` (default: camera, moon,
//! brick, astronaut). Columns: image, code, shutter, v, RMSE, noise, bias, theory, RMSE/theory.

use photonlab_core::Image;
use photonlab_flutter::deconvolve::{deconvolve_rows_lsq_reference, Boundary, Filter};
use photonlab_flutter::simulate::{evaluate, simulate, Direction, SimulationConfig};
use photonlab_flutter::snr::check_analog;
use photonlab_flutter::spectrum::invertibility;
use photonlab_flutter::{BuiltinCode, Code, ShutterKind};
use photonlab_io::read_image;

/// The 52-tap `mip`: the thesis' table with a 1 at index 26 (the reference simulator's code 5).
fn mip52() -> Code {
    let mut c = BuiltinCode::Mip.coeffs().expect("mip");
    c.insert(26, 1.0);
    Code::new(c, 1.0).expect("mip52")
}

fn codes() -> Vec<(String, Code)> {
    let mut v: Vec<(String, Code)> = BuiltinCode::ALL
        .into_iter()
        .map(|b| (b.name().to_string(), b.code(1.0).expect("built-in")))
        .collect();
    v.push(("mip52".into(), mip52()));
    v
}

/// The simulation with the dense reference solver in place of the fast one: same
/// acquisition, the restored images recomputed.
fn simulate_reference(
    u: &Image,
    cfg: &SimulationConfig,
) -> photonlab_flutter::Result<photonlab_flutter::simulate::Simulation> {
    let mut sim = simulate(u, cfg)?;
    let m = sim.margin;
    let w = sim.acquired.width();
    let redo = |img: &Image| -> photonlab_flutter::Result<Image> {
        let planes = img
            .planes()
            .iter()
            .map(|p| deconvolve_rows_lsq_reference(p, w, m, &cfg.code, cfg.velocity, cfg.filter))
            .collect::<photonlab_flutter::Result<Vec<_>>>()?;
        Ok(Image::new(w - 2 * m, img.height(), planes)?)
    };
    sim.restored = redo(&sim.acquired)?;
    sim.restored_noiseless = redo(&sim.expected)?;
    Ok(sim)
}

const USAGE: &str =
    "usage: simulator_fidelity [lsq|mirror|reference] [--interior K] [IMAGE.png ...]";

fn main() {
    let args = photonlab_experiments::args(USAGE);
    let which = args.first().map(String::as_str).unwrap_or("lsq");
    let boundary = match which {
        "mirror" => Boundary::Mirror,
        "lsq" | "reference" => Boundary::Lsq,
        other => panic!("unknown boundary {other}"),
    };
    // `--interior K`: measure K margins inside the restored window instead of one.
    let mut rest: Vec<String> = args.iter().skip(1).cloned().collect();
    let mut interior_factor = None;
    if let Some(i) = rest.iter().position(|a| a == "--interior") {
        interior_factor = Some(rest[i + 1].parse::<f64>().expect("--interior K"));
        rest.drain(i..i + 2);
    }
    let images: Vec<String> = if !rest.is_empty() {
        rest
    } else {
        ["camera.png", "moon.png", "brick.png", "astronaut.png"]
            .map(String::from)
            .to_vec()
    };
    let root = photonlab_experiments::io::asset_path("images");
    println!(
        "boundary {which}, interior {} margin(s)",
        interior_factor.unwrap_or(1.0)
    );
    println!(
        "{:>14} {:>12} {:>10} {:>4} {:>8} {:>8} {:>8} {:>8} {:>7}",
        "image", "code", "shutter", "v", "rmse", "noise", "bias", "theory", "ratio"
    );
    let (mut worst, mut n, mut outside) = (0.0f64, 0, 0);
    for name in &images {
        let u = read_image(&root.join(name)).expect("image").image;
        for (code_name, code) in codes() {
            for kind in [ShutterKind::Numerical, ShutterKind::Analog] {
                if kind == ShutterKind::Analog && check_analog(&code).is_err() {
                    continue;
                }
                for v in [0.5, 1.0, 1.5] {
                    if !invertibility(&code, v).expect("inv").invertible {
                        continue;
                    }
                    let cfg = SimulationConfig {
                        code: code.clone(),
                        velocity: v,
                        kind,
                        snr: 100.0,
                        seed: 7,
                        direction: Direction::Rows,
                        boundary,
                        filter: Filter::Inverse,
                        margin: None,
                        interior: interior_factor.map(|k| {
                            (k * photonlab_flutter::deconvolve::min_margin(&code, v) as f64).round()
                                as usize
                        }),
                    };
                    let sim = if which == "reference" {
                        simulate_reference(&u, &cfg)
                    } else {
                        simulate(&u, &cfg)
                    }
                    .expect("simulate");
                    let m = evaluate(&sim, &cfg).expect("evaluate");
                    let ratio = m.rmse / m.predicted_rmse;
                    worst = worst.max((ratio - 1.0).abs());
                    n += 1;
                    if (ratio - 1.0).abs() > 0.05 {
                        outside += 1;
                    }
                    println!(
                        "{:>14} {:>12} {:>10} {:>4} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>7.4}{}",
                        name,
                        code_name,
                        kind.name(),
                        v,
                        m.rmse,
                        m.noise_rmse,
                        m.bias_rmse,
                        m.predicted_rmse,
                        ratio,
                        if (ratio - 1.0).abs() > 0.05 {
                            "  *"
                        } else {
                            ""
                        }
                    );
                }
            }
        }
    }
    println!("{n} cases, {outside} outside 5%, worst |RMSE/theory - 1| = {worst:.4}");
}
