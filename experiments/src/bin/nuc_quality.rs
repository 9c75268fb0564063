//! The NUC benchmark (docs/nuc/benchmark.md, docs/nuc/benchmark_tables.md,
//! bench/nuc_benchmark.csv): scenes x NU families x strengths x noise levels x seeds, every
//! method, scored by RMSE^CI against the clean scene; the real infrared frames by TV-line,
//! the stripe index and the order-violation statistic. With `--export` it only writes the
//! corrupted arrays (`WORK/cases/*.npy`) for the peer tools of `bench/nuc_peers.py`; the
//! peers' outputs found under `WORK/peers/METHOD/` are scored with the same RMSE^CI.
//!
//! ```text
//! cargo run --release -p photonlab-experiments --bin nuc_quality -- [--work DIR] [--export]
//!     [--csv FILE] [--md FILE] [--seeds 1,2] [--quick] [--every N]
//! ```

use photonlab_core::metrics::{rmse, rmse_ci};
use photonlab_core::Image;
use photonlab_experiments::io::{asset, read_npy, repo_root, write_npy};
use photonlab_experiments::nuc_bench::{
    order_violations, scenes, simulate, Family, Scene, FAMILIES, NOISES, REAL, STRENGTHS,
};
use photonlab_experiments::Res;
use photonlab_nuc::{
    admire, column_statistics, mire, stripe_index, tv_line, tv_line_correction, AdmireConfig, Axis,
    MireConfig,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

const USAGE: &str = "usage: nuc_quality [--work DIR] [--export] [--csv FILE] [--md FILE] \
                     [--seeds 1,2] [--quick] [--every N]";

fn main() -> Res<()> {
    quality(&photonlab_experiments::args(USAGE))
}

/// A method of the benchmark: name, and how it corrects a frame along an axis.
type Run = Box<dyn Fn(&Image, Axis) -> Res<Image>>;

fn methods() -> Vec<(&'static str, Run)> {
    let ad = |cfg: AdmireConfig| -> Run {
        Box::new(move |o: &Image, axis| Ok(admire(o, &AdmireConfig { axis, ..cfg })?.image))
    };
    let no_dn = AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    };
    vec![
        ("input", Box::new(|o: &Image, _| Ok(o.clone())) as Run),
        (
            "MIRE",
            Box::new(|o: &Image, axis| {
                Ok(mire(
                    o,
                    &MireConfig {
                        axis,
                        ..MireConfig::default()
                    },
                )?
                .image)
            }),
        ),
        ("ADMIRE", ad(AdmireConfig::default())),
        ("ADMIRE adaptive step", ad(no_dn)),
        ("thesis adaptive step", ad(AdmireConfig::thesis(no_dn))),
        ("patch adaptive step", ad(AdmireConfig::patch_rule(no_dn))),
        (
            "TV-line",
            Box::new(|o: &Image, axis| Ok(tv_line_correction(o, axis)?)),
        ),
        (
            "column statistics",
            Box::new(|o: &Image, axis| Ok(column_statistics(o, axis)?)),
        ),
    ]
}

/// One synthetic case of the benchmark.
struct Case {
    id: String,
    scene: usize,
    family: Family,
    strength: f64,
    sigma: f64,
    seed: u64,
}

/// The options of `quality`.
struct QualityArgs {
    work: PathBuf,
    export_only: bool,
    csv: PathBuf,
    md: PathBuf,
    seeds: Vec<u64>,
    quick: bool,
    /// Run every Nth case only.
    every: usize,
}

fn quality_args(args: &[String]) -> Res<QualityArgs> {
    let root = repo_root();
    let mut q = QualityArgs {
        work: root.join("bench/work"),
        export_only: false,
        csv: root.join("bench/nuc_benchmark.csv"),
        md: root.join("docs/nuc/benchmark_tables.md"),
        seeds: vec![1, 2],
        quick: false,
        every: 1,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--work" => q.work = PathBuf::from(val()?),
            "--export" => q.export_only = true,
            "--csv" => q.csv = PathBuf::from(val()?),
            "--md" => q.md = PathBuf::from(val()?),
            "--seeds" => {
                q.seeds = val()?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            "--quick" => q.quick = true,
            // Every Nth case only (a spot check of a stored CSV against the current code).
            "--every" => q.every = val()?.parse::<usize>()?.max(1),
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    Ok(q)
}

/// One scored row of the CSV.
struct Row {
    case: String,
    scene: String,
    kind: String,
    family: String,
    axis: Axis,
    strength: f64,
    sigma: f64,
    seed: u64,
    method: String,
    rmse_ci: Option<f64>,
    tv_ratio: Option<f64>,
    stripe_db: Option<f64>,
    order: Option<f64>,
    ms: Option<f64>,
}

/// The benchmark: every scene x family x strength x noise x seed, every method, RMSE^CI and
/// time; the real frames scored by TV-line and the stripe index; the peers' outputs (written
/// by `bench/nuc_peers.py` under WORK/peers/METHOD/CASE.npy) scored the same way.
fn quality(args: &[String]) -> Res<()> {
    let q = quality_args(args)?;
    let scenes = scenes()?;
    let (strengths, noises): (&[f64], &[f64]) = if q.quick {
        (&[0.5, 2.0], &[0.0, 6.0])
    } else {
        (&STRENGTHS, &NOISES)
    };
    let mut cases = Vec::new();
    for (si, sc) in scenes.iter().enumerate() {
        for f in FAMILIES {
            for &strength in strengths {
                for &sigma in noises {
                    for &seed in &q.seeds {
                        cases.push(Case {
                            id: format!("{}_{}_x{strength}_n{sigma}_s{seed}", sc.name, f.name),
                            scene: si,
                            family: f,
                            strength,
                            sigma,
                            seed,
                        });
                    }
                }
            }
        }
    }
    let cases: Vec<Case> = cases.into_iter().step_by(q.every).collect();
    let cases_dir = q.work.join("cases");
    std::fs::create_dir_all(&cases_dir)?;
    let mut manifest = String::from("case,file,axis\n");
    let mut rows: Vec<Row> = Vec::new();
    let methods = methods();
    let peers_dir = q.work.join("peers");
    let peer_names: Vec<String> = match std::fs::read_dir(&peers_dir) {
        Ok(d) => {
            let mut v: Vec<String> = d
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
        Err(_) => Vec::new(),
    };
    let peer_ms = read_peer_times(&q.work.join("peer_times.csv"))?;
    let started = Instant::now();
    for (k, c) in cases.iter().enumerate() {
        let sc = &scenes[c.scene];
        let o = simulate(&sc.image, c.family, c.strength, c.seed, c.sigma)?;
        let file = format!("{}.npy", c.id);
        write_npy(&cases_dir.join(&file), o.width(), o.height(), o.plane(0))?;
        manifest.push_str(&format!("{},{file},{}\n", c.id, c.family.axis));
        if q.export_only {
            continue;
        }
        let base = |method: &str, rmse: f64, ms: Option<f64>| Row {
            case: c.id.clone(),
            scene: sc.name.into(),
            kind: sc.kind.into(),
            family: c.family.name.into(),
            axis: c.family.axis,
            strength: c.strength,
            sigma: c.sigma,
            seed: c.seed,
            method: method.into(),
            rmse_ci: Some(rmse),
            tv_ratio: None,
            stripe_db: None,
            order: None,
            ms,
        };
        for (name, run) in &methods {
            let t = Instant::now();
            let out = run(&o, c.family.axis)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            rows.push(base(name, rmse_ci(&sc.image, &out, 0)?, Some(ms)));
        }
        for p in &peer_names {
            let out = read_npy(&peers_dir.join(p).join(&file))?;
            let ms = peer_ms.get(&(p.clone(), c.id.clone())).copied();
            rows.push(base(p, rmse_ci(&sc.image, &out, 0)?, ms));
        }
        if k % 100 == 99 {
            eprintln!(
                "{}/{} cases, {:.0} s",
                k + 1,
                cases.len(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    // The real frames.
    let mut real_rows = Vec::new();
    for (name, rel, axis) in REAL {
        let o = asset(rel)?;
        let file = format!("{name}.npy");
        write_npy(&cases_dir.join(&file), o.width(), o.height(), o.plane(0))?;
        manifest.push_str(&format!("{name},{file},{axis}\n"));
        if q.export_only {
            continue;
        }
        let tv0 = tv_line(&o, axis);
        let mut outs: Vec<(String, Image, Option<f64>)> = Vec::new();
        for (m, run) in &methods {
            let t = Instant::now();
            let out = run(&o, axis)?;
            outs.push((m.to_string(), out, Some(t.elapsed().as_secs_f64() * 1e3)));
        }
        for p in &peer_names {
            let out = read_npy(&peers_dir.join(p).join(&file))?;
            let ms = peer_ms.get(&(p.clone(), name.to_string())).copied();
            outs.push((p.clone(), out, ms));
        }
        for (m, out, ms) in outs {
            real_rows.push(Row {
                case: name.into(),
                scene: name.into(),
                kind: "real infrared".into(),
                family: "real".into(),
                axis,
                strength: f64::NAN,
                sigma: f64::NAN,
                seed: 0,
                method: m,
                rmse_ci: None,
                tv_ratio: Some(tv_line(&out, axis) / tv0),
                stripe_db: Some(stripe_index(&out, axis)?),
                order: Some(order_violations(&o, &out, axis)),
                ms,
            });
        }
    }
    std::fs::write(q.work.join("manifest.csv"), manifest)?;
    if q.export_only {
        println!(
            "wrote {} cases + {} real frames under {}",
            cases.len(),
            REAL.len(),
            cases_dir.display()
        );
        return Ok(());
    }
    let clean = clean_table(&scenes)?;
    write_csv(&q.csv, rows.iter().chain(&real_rows))?;
    let md = report(&rows, &real_rows, &clean, &q, cases.len(), &peer_names);
    if let Some(d) = q.md.parent() {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(&q.md, &md)?;
    println!("{md}");
    eprintln!("wrote {} and {}", q.csv.display(), q.md.display());
    Ok(())
}

/// `WORK/peer_times.csv` (method,case,ms) written by the peer script.
fn read_peer_times(path: &Path) -> Res<std::collections::HashMap<(String, String), f64>> {
    let mut m = std::collections::HashMap::new();
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(m);
    };
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if let [method, case, ms] = f[..] {
            m.insert((method.to_string(), case.to_string()), ms.parse()?);
        }
    }
    Ok(m)
}

fn write_csv<'a>(path: &Path, rows: impl Iterator<Item = &'a Row>) -> Res<()> {
    let opt = |v: Option<f64>, p: usize| v.map_or(String::new(), |x| format!("{x:.p$}"));
    let mut s = String::from(
        "case,scene,kind,family,axis,strength,sigma,seed,method,rmse_ci,tv_ratio,stripe_db,order_violations,ms\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.case,
            r.scene,
            r.kind,
            r.family,
            r.axis,
            if r.strength.is_nan() {
                String::new()
            } else {
                r.strength.to_string()
            },
            if r.sigma.is_nan() {
                String::new()
            } else {
                r.sigma.to_string()
            },
            r.seed,
            r.method,
            opt(r.rmse_ci, 4),
            opt(r.tv_ratio, 4),
            opt(r.stripe_db, 2),
            opt(r.order, 4),
            opt(r.ms, 2)
        ));
    }
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// One row of the clean-scene table: scene, axis, RMSE of [MIRE, adaptive step, ADMIRE],
/// ADMIRE's estimated σ.
type CleanRow = (String, Axis, [f64; 3], f64);

/// Per scene and axis: RMSE (grey levels, not CI) of MIRE, the ADMIRE adaptive step and full
/// ADMIRE on the clean scene.
fn clean_table(scenes: &[Scene]) -> Res<Vec<CleanRow>> {
    let mut out = Vec::new();
    for sc in scenes {
        for axis in [Axis::Columns, Axis::Rows] {
            let m = mire(
                &sc.image,
                &MireConfig {
                    axis,
                    ..MireConfig::default()
                },
            )?;
            let a = admire(
                &sc.image,
                &AdmireConfig {
                    axis,
                    denoise: false,
                    ..AdmireConfig::default()
                },
            )?;
            let d = admire(
                &sc.image,
                &AdmireConfig {
                    axis,
                    ..AdmireConfig::default()
                },
            )?;
            out.push((
                sc.name.to_string(),
                axis,
                [
                    rmse(&sc.image, &m.image, 0)?,
                    rmse(&sc.image, &a.image, 0)?,
                    rmse(&sc.image, &d.image, 0)?,
                ],
                d.sigma.unwrap_or(0.0),
            ));
        }
    }
    Ok(out)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// The markdown report of the benchmark.
fn report(
    rows: &[Row],
    real: &[Row],
    clean: &[CleanRow],
    q: &QualityArgs,
    ncases: usize,
    peers: &[String],
) -> String {
    use std::collections::HashMap;
    use std::fmt::Write;
    let mut md = String::new();
    let by: HashMap<(&str, &str), &Row> = rows
        .iter()
        .map(|r| ((r.case.as_str(), r.method.as_str()), r))
        .collect();
    let mut order: Vec<String> = methods().iter().map(|m| m.0.to_string()).collect();
    order.extend(peers.iter().cloned());
    let ratio = |r: &Row| -> Option<f64> {
        let m = by.get(&(r.case.as_str(), "MIRE"))?;
        Some(r.rmse_ci? / m.rmse_ci?)
    };
    let _ = writeln!(
        md,
        "# NUC benchmark: every table\n\n\
         Generated by `cargo run --release -p photonlab-experiments --bin nuc_quality` \
         (with the peers: `bench/nuc_benchmark.sh`). {ncases} synthetic cases: {} scenes \
         (256x256 crops; text 448x172) x {} NU families x strengths {:?} x noise σ {:?} x seeds {:?}, \
         8-bit frames (`simulate_nu_family`, clipped and rounded), scored by RMSE^CI against the \
         clean scene (lower is better). Times are wall-clock per call on a shared 2-core machine \
         under load: indicative only. Raw rows: `bench/nuc_benchmark.csv`.\n",
        scenes().map(|s| s.len()).unwrap_or(0),
        FAMILIES.len(),
        if q.quick { vec![0.5, 2.0] } else { STRENGTHS.to_vec() },
        if q.quick { vec![0.0, 6.0] } else { NOISES.to_vec() },
        q.seeds
    );
    let table = |md: &mut String, sel: &dyn Fn(&Row) -> bool, title: &str| {
        let _ = writeln!(
            md,
            "### {title}\n\n| method | mean RMSE^CI | σ ≤ 1 | σ ≥ 4 | mean / MIRE | worst / MIRE (case) | worst RMSE^CI (case) | mean ms |\n|---|---|---|---|---|---|---|---|"
        );
        for m in &order {
            let rs: Vec<&Row> = rows.iter().filter(|r| &r.method == m && sel(r)).collect();
            if rs.is_empty() {
                continue;
            }
            let v = |f: &dyn Fn(&Row) -> bool| {
                mean(rs.iter().filter(|r| f(r)).filter_map(|r| r.rmse_ci))
            };
            let worst_ratio = rs
                .iter()
                .filter_map(|r| ratio(r).map(|x| (x, r)))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let worst_abs = rs
                .iter()
                .filter_map(|r| r.rmse_ci.map(|x| (x, r)))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let _ = writeln!(
                md,
                "| {m} | {:.3} | {:.3} | {:.3} | {:.4} | {} | {} | {} |",
                v(&|_| true),
                v(&|r| r.sigma <= 1.0),
                v(&|r| r.sigma >= 4.0),
                mean(rs.iter().filter_map(|r| ratio(r))),
                worst_ratio.map_or("—".into(), |(x, r)| format!("{x:.3} ({})", r.case)),
                worst_abs.map_or("—".into(), |(x, r)| format!("{x:.2} ({})", r.case)),
                {
                    let ms = mean(rs.iter().filter_map(|r| r.ms));
                    if ms.is_nan() {
                        "—".to_string()
                    } else {
                        format!("{ms:.1}")
                    }
                },
            );
        }
        md.push('\n');
    };
    md.push_str("## All families\n\n");
    table(&mut md, &|_| true, "every case");
    md.push_str("## Per family\n\n");
    for f in FAMILIES {
        table(
            &mut md,
            &|r: &Row| r.family == f.name,
            &format!("{} ({})", f.name, f.axis),
        );
    }
    md.push_str("## Per scene class\n\n");
    for kind in ["smooth", "textured", "man-made"] {
        table(&mut md, &|r: &Row| r.kind == kind, kind);
    }
    // Acceptance.
    md.push_str("## Acceptance\n\n| target | measured | |\n|---|---|---|\n");
    let fam_mean = |m: &str, f: &str, sel: &dyn Fn(f64) -> bool| {
        mean(
            rows.iter()
                .filter(|r| r.method == m && r.family == f && sel(r.sigma))
                .filter_map(|r| r.rmse_ci),
        )
    };
    for f in FAMILIES {
        let (a, m) = (
            fam_mean("ADMIRE", f.name, &|s| s >= 4.0),
            fam_mean("MIRE", f.name, &|s| s >= 4.0),
        );
        let _ = writeln!(
            md,
            "| {}: ADMIRE ≤ MIRE, mean at σ ≥ 4 | {a:.3} vs {m:.3} ({:+.1}%) | {} |",
            f.name,
            100.0 * (a / m - 1.0),
            if a <= m { "met" } else { "**missed**" }
        );
        let (a, m) = (
            fam_mean("ADMIRE", f.name, &|s| s <= 1.0),
            fam_mean("MIRE", f.name, &|s| s <= 1.0),
        );
        let _ = writeln!(
            md,
            "| {}: ADMIRE within 2% of MIRE, mean at σ ≤ 1 | {a:.3} vs {m:.3} ({:+.1}%) | {} |",
            f.name,
            100.0 * (a / m - 1.0),
            if a <= 1.02 * m { "met" } else { "**missed**" }
        );
    }
    let overall = |m: &str| {
        mean(
            rows.iter()
                .filter(|r| r.method == m)
                .filter_map(|r| r.rmse_ci),
        )
    };
    let step: Vec<f64> = rows
        .iter()
        .filter(|r| r.method == "ADMIRE adaptive step")
        .filter_map(ratio)
        .collect();
    let (sm, sw) = (
        mean(step.iter().copied()),
        step.iter().copied().fold(0.0, f64::max),
    );
    let _ = writeln!(
        md,
        "| adaptive step ≤ MIRE on average, every case ≤ +2% | mean ratio {sm:.4}, worst {sw:.4}, {} of {} cases above +2% | {} |",
        step.iter().filter(|&&x| x > 1.02).count(),
        step.len(),
        if sm <= 1.0 && sw <= 1.02 { "met" } else { "**missed**" }
    );
    for p in peers {
        let (mi, pe) = (overall("MIRE"), overall(p));
        let _ = writeln!(
            md,
            "| MIRE ahead of {p} on average | {mi:.3} vs {pe:.3} | {} |",
            if mi < pe { "met" } else { "**missed**" }
        );
    }
    let worst_clean = clean
        .iter()
        .flat_map(|c| [c.2[0], c.2[1]])
        .fold(0.0, f64::max);
    let _ = writeln!(
        md,
        "| clean scenes unchanged by MIRE and the adaptive step (RMSE < 0.5) | worst {worst_clean:.3} | {} |\n",
        if worst_clean < 0.5 { "met" } else { "**missed**" }
    );
    // Clean.
    md.push_str("## Clean scenes (RMSE in grey levels, not CI)\n\n| scene | axis | MIRE | ADMIRE adaptive step | ADMIRE (denoised) | estimated σ |\n|---|---|---|---|---|---|\n");
    for (name, axis, r, sigma) in clean {
        let _ = writeln!(
            md,
            "| {name} | {axis} | {:.3} | {:.3} | {:.3} | {sigma:.2} |",
            r[0], r[1], r[2]
        );
    }
    // Real.
    md.push_str("\n## Real infrared frames (no ground truth)\n\nTV-line after / before (lower: fewer stripes, or lost detail), the spectral stripe ratio (dB, ≈ 0 without stripes, see `photonlab_nuc::metrics`), the order-violation statistic (grey levels, 0 for any per-line monotone correction, seams otherwise), time.\n\n| frame | method | TV-line ratio | stripe index (dB) | order violations | ms |\n|---|---|---|---|---|---|\n");
    for r in real {
        let _ = writeln!(
            md,
            "| {} ({}) | {} | {:.4} | {:.2} | {:.4} | {} |",
            r.scene,
            r.axis,
            r.method,
            r.tv_ratio.unwrap_or(f64::NAN),
            r.stripe_db.unwrap_or(f64::NAN),
            r.order.unwrap_or(f64::NAN),
            r.ms.map_or("—".into(), |x| format!("{x:.1}"))
        );
    }
    md
}
