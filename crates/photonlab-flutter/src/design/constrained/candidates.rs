//! A constrained design and the choice among the optimisers' candidates: each one
//! re-evaluated with the adaptive quadrature of the evaluation (VII.1), the best by that
//! accurate expected noise kept, so that no code looks good only because the search grid
//! missed a near-zero of `α̂`.

use super::model::ExpectedNoiseModel;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::{evaluate, Reference, SnapshotOnAverage};
use crate::theory::snr::ShutterKind;

/// A constrained design: the code, the projection it started from, baselines.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedDesign {
    /// The best code found (by the accurate expected noise).
    pub code: Code,
    /// The numerical optimum's projection onto the constraint.
    pub projection: Reference,
    /// Binary: the Agrawal code and the best random code; analog: empty.
    pub baselines: Vec<Reference>,
}

/// `code` with its accurate performance on the density.
pub(super) fn accurate(
    name: &str,
    code: Code,
    kind: ShutterKind,
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
) -> Result<Reference> {
    let performance = evaluate(&code, kind, density, snapshot)?;
    Ok(Reference {
        name: name.to_string(),
        code,
        performance,
    })
}

/// The best candidate by the accurate expected noise; ties by the search model's `J`. A tie
/// is not rare: a density with tails (Gaussian) reaches velocities where short codes become
/// singular, and the accurate expected noise is then ∞ for every candidate, while `J`, whose
/// nodes carry the negligible tail weight, still ranks them (without the tie-break the first
/// candidate, the projection, was returned whatever the search found).
pub(super) fn best_accurate(
    candidates: Vec<Reference>,
    model: &ExpectedNoiseModel,
    kind: ShutterKind,
) -> Result<Reference> {
    candidates
        .into_iter()
        .map(|r| {
            let j = model.value(r.code.coeffs(), kind);
            (r, j)
        })
        .reduce(|a, b| {
            let order =
                b.0.performance
                    .expected_noise
                    .total_cmp(&a.0.performance.expected_noise)
                    .then(b.1.total_cmp(&a.1));
            if order.is_lt() {
                b
            } else {
                a
            }
        })
        .map(|(r, _)| r)
        .ok_or_else(|| FlutterError::invalid_code("no candidate code"))
}
