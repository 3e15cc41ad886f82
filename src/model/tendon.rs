//! The tendon's force-strain curve after Zajac (MODEL.md section 6, thesis 3.18 to 3.20).

use crate::model::scalar::{c, Scalar};

/// Strain where the toe region (quadratic) meets the linear region.
pub const TOE_STRAIN: f64 = 0.0127;
const TOE_COEFF: f64 = 1480.3;
const LINEAR_SLOPE: f64 = 37.5;
const LINEAR_OFFSET: f64 = 0.2375;

/// Normalized tendon force ft = FT/F0 at strain eps = (lT - lts)/lts:
/// 0 for eps <= 0, 1480.3·eps² below eps = 0.0127, 37.5·eps - 0.2375 above.
///
/// The branches miss each other at the joint by 7.587e-6, that is
/// 1480.3·0.0127² minus (37.5·0.0127 - 0.2375). MODEL.md 6 quotes 8.4e-6;
/// the value above is what its coefficients give. The coefficients are
/// Zajac's and are kept as written.
pub fn force_strain<S: Scalar>(eps: S) -> S {
    let e = eps.re();
    if e <= 0.0 {
        c(0.0)
    } else if e < TOE_STRAIN {
        eps * eps * TOE_COEFF
    } else {
        eps * LINEAR_SLOPE - LINEAR_OFFSET
    }
}

/// The strain at which the tendon carries the normalized force `ft`: the
/// inverse of [`force_strain`], used for initialization from a given tendon
/// force (MODEL.md 10). Forces in the 8.4e-6 gap between the branches map to
/// the toe branch's end.
pub fn strain_at_force(ft: f64) -> f64 {
    let toe_end = TOE_COEFF * TOE_STRAIN * TOE_STRAIN;
    if ft <= 0.0 {
        0.0
    } else if ft < toe_end {
        (ft / TOE_COEFF).sqrt()
    } else {
        ((ft + LINEAR_OFFSET) / LINEAR_SLOPE).max(TOE_STRAIN)
    }
}
