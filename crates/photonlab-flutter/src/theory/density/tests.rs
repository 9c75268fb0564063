//! Unit tests of the parent module (kept beside it so that the module stays one concern).

use super::*;
use photonlab_core::quad::integrate;
use photonlab_core::quad::{integrate_with, QuadOptions};
use proptest::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

fn total_w(d: &VelocityDensity) -> f64 {
    // ∫w over ℝ = 2 ∫_0^∞ w, split at the breaks (w jumps there), + the Dirac mass.
    let mut pts = vec![0.0];
    pts.extend(d.w_breaks());
    let mut t = 0.0;
    for p in pts.windows(2) {
        t += integrate_with(
            |x| d.w(x),
            p[0],
            p[1],
            QuadOptions {
                rel_tol: 1e-10,
                ..QuadOptions::default()
            },
        )
        .unwrap()
        .value;
    }
    2.0 * t + d.w_atom_at_zero()
}

fn total_mass(d: &VelocityDensity) -> f64 {
    let s = d.continuous_support();
    let c = if s > 0.0 {
        integrate(|v| d.pdf(v), -s, s).unwrap()
    } else {
        0.0
    };
    c + d.atoms().iter().map(|a| a.1).sum::<f64>()
}

#[test]
fn e1_matches_quadrature() {
    for &x in &[1e-6, 0.01, 0.3, 1.0, 1.5, 4.0, 8.0, 20.0] {
        let q = integrate(|t: f64| (-t).exp() / t, x, x + 60.0).unwrap();
        let e = exp_integral_e1(x);
        assert!(((e - q) / q).abs() < 1e-11, "x = {x}: {e} vs {q}");
    }
}

#[test]
fn closed_form_weights_match_vii_2() {
    // w(ξ) = 2∫_{|ξ|/π}^{v_max} ρ(v)/v dv by quadrature against the closed forms.
    for d in [
        VelocityDensity::gaussian(0.25).unwrap(),
        VelocityDensity::uniform(2.0).unwrap(),
    ] {
        let vmax = d.v_max();
        for &f in &[0.01, 0.2, 0.5, 0.9] {
            let xi = f * PI * vmax;
            let q = 2.0 * integrate(|v| d.pdf(v) / v, xi / PI, vmax).unwrap();
            assert!(
                ((d.w(xi) - q) / q).abs() < 1e-9,
                "{}: {} vs {q}",
                d.label(),
                d.w(xi)
            );
        }
        assert_eq!(d.w(PI * vmax * 1.01), 0.0);
        assert!((total_w(&d) - 2.0 * PI).abs() < 1e-7, "{}", d.label());
        assert!((total_mass(&d) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn atoms_and_dirac_at_zero() {
    let t = VelocityDensity::trimodal(0.99, -15.0).unwrap();
    assert_eq!(t.v_max(), 15.0);
    assert!((t.mass_at_zero() - 0.99).abs() < 1e-15);
    assert!((t.w(1.0) - 0.01 / 15.0).abs() < 1e-15);
    assert_eq!(t.w(15.0 * PI + 1e-9), 0.0);
    assert!((t.w_atom_at_zero() - 2.0 * PI * 0.99).abs() < 1e-14);
    assert!((total_w(&t) - 2.0 * PI).abs() < 1e-9);
    let sp = t.atom_speeds();
    assert_eq!(sp.len(), 1);
    assert!(sp[0].0 == 15.0 && (sp[0].1 - 0.01).abs() < 1e-15);
    let d = VelocityDensity::delta(2.0).unwrap();
    assert!((d.w(1.0) - 0.5).abs() < 1e-15);
    // Narrow boxes tend to the Dirac mass: ∫_{|ξ|<πε} w_ε = 2π m for every ε.
    for eps in [1e-1, 1e-3, 1e-5] {
        let m = VelocityDensity::mixture_uniform(eps, 0.5, vec![(1.0, 0.5)]).unwrap();
        let q = 2.0 * integrate(|x| m.w(x) - 0.5, 0.0, PI * eps).unwrap();
        assert!((q - PI).abs() < 1e-8, "eps {eps}: {q}");
    }
}

#[test]
fn bad_densities_are_refused() {
    assert!(VelocityDensity::gaussian(0.0).is_err());
    assert!(VelocityDensity::gaussian(-1.0).is_err());
    assert!(VelocityDensity::gaussian(f64::NAN).is_err());
    assert!(VelocityDensity::uniform(0.0).is_err());
    assert!(VelocityDensity::trimodal(1.0, 3.0).is_err());
    assert!(VelocityDensity::trimodal(0.5, 0.0).is_err());
    assert!(VelocityDensity::delta(0.0).is_err());
    assert!(VelocityDensity::histogram(&[(1.0, 0.0), (2.0, 0.0)]).is_err());
    assert!(VelocityDensity::histogram(&[(0.0, 1.0)]).is_err());
    assert!(VelocityDensity::histogram(&[(1.0, -1.0)]).is_err());
    assert!(VelocityDensity::parse_histogram("").is_err());
    assert!(VelocityDensity::parse_histogram("1 2 3").is_err());
    assert!(VelocityDensity::parse_histogram("v,w\n1,x").is_err());
    let e = VelocityDensity::read_histogram(Path::new("/no/such/histogram.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot read histogram"), "{e}");
}

#[test]
fn histogram_parsing() {
    let d = VelocityDensity::parse_histogram("v,weight\n# still\n0, 2\n-1.5 1\n1.5;1\n").unwrap();
    assert_eq!(d.atoms().len(), 3);
    assert!((d.mass_at_zero() - 0.5).abs() < 1e-15);
    assert_eq!(d.v_max(), 1.5);
    assert_eq!(d.atom_speeds(), vec![(1.5, 0.5)]);
}

#[test]
fn scaling_is_thm_vii_3_1s() {
    // ρ_s(v) = s ρ(sv) and w_s(ξ) = s w(sξ).
    let d = VelocityDensity::gaussian(0.5).unwrap();
    let s = 2.5;
    let ds = d.scaled(s).unwrap();
    assert!((ds.v_max() - d.v_max() / s).abs() < 1e-15);
    for &v in &[0.01, 0.1, 0.3] {
        assert!((ds.pdf(v) - s * d.pdf(s * v)).abs() < 1e-12);
        assert!((ds.w(v) - s * d.w(s * v)).abs() < 1e-12 * ds.w(v));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn histograms_are_normalised(
        rows in proptest::collection::vec((-5.0f64..5.0, 0.0f64..10.0), 1..30)
    ) {
        prop_assume!(rows.iter().any(|r| r.0 != 0.0 && r.1 > 1e-6));
        let d = VelocityDensity::histogram(&rows).unwrap();
        prop_assert!((total_mass(&d) - 1.0).abs() < 1e-12);
        prop_assert!((total_w(&d) - 2.0 * PI).abs() < 1e-8);
    }

    #[test]
    fn parametric_densities_are_normalised(s in 0.01f64..50.0, p0 in 0.0f64..0.999) {
        for d in [
            VelocityDensity::gaussian(s).unwrap(),
            VelocityDensity::uniform(s).unwrap(),
            VelocityDensity::trimodal(p0, s).unwrap(),
            VelocityDensity::delta(-s).unwrap(),
        ] {
            prop_assert!((total_mass(&d) - 1.0).abs() < 1e-10, "{}", d.label());
            prop_assert!((total_w(&d) - 2.0 * PI).abs() < 1e-6, "{}", d.label());
        }
    }

    #[test]
    fn histogram_parser_never_panics(s in ".{0,200}") {
        let _ = VelocityDensity::parse_histogram(&s);
    }
}
