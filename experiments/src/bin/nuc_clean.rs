//! How much MIRE and ADMIRE change clean images (the safety check): s*, RMSE of MIRE, of the
//! adaptive step and of ADMIRE, and the TV-line at three scales, on the four bundled images.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_clean -- [SIZE]` (default 512)

use photonlab_experiments::nuc_bench::{load, IMAGES};
use photonlab_experiments::Res;
use photonlab_nuc::{admire, mire, AdmireConfig, MireConfig};

const USAGE: &str = "usage: nuc_clean [SIZE]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    clean_images(photonlab_experiments::parse_or(
        a.first().map(String::as_str),
        512,
    )?)
}

fn clean_images(size: usize) -> Res<()> {
    println!("| image | MIRE s* | MIRE RMSE | adaptive MIRE RMSE | ADMIRE RMSE (σ est.) | TV(s=0) | TV(s=0.5) | TV(s=8) |");
    for name in IMAGES {
        let clean = load(name, size)?;
        let m = mire(&clean, &MireConfig::default())?;
        let a = admire(
            &clean,
            &AdmireConfig {
                denoise: false,
                ..AdmireConfig::default()
            },
        )?;
        let d = admire(&clean, &AdmireConfig::default())?;
        println!(
            "| {name} | {} | {:.3} | {:.3} | {:.3} ({:.2}) | {:.0} | {:.0} | {:.0} |",
            m.s_star,
            photonlab_core::metrics::rmse(&clean, &m.image, 0)?,
            photonlab_core::metrics::rmse(&clean, &a.image, 0)?,
            photonlab_core::metrics::rmse(&clean, &d.image, 0)?,
            d.sigma.unwrap_or(0.0),
            m.tv_by_s[0].1,
            m.tv_by_s[1].1,
            m.tv_by_s[16].1
        );
    }
    Ok(())
}
