//! Musculotendon path: length and moment arm as functions of the ankle angle
//! (MODEL.md section 3).

use crate::model::scalar::{c, Scalar};

/// A quartic musculotendon length lMT(theta) = c0 + c1·theta + ... + c4·theta⁴,
/// valid on `[min_angle, max_angle]` and continued linearly with the edge's
/// value and slope outside it, so length and moment arm stay continuous.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PathPolynomial {
    /// Coefficients c0..c4 (m, m/rad, ...).
    pub coefficients: [f64; 5],
}

/// The angle range on which the path polynomials were fitted.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AngleRange {
    pub min: f64,
    pub max: f64,
}

impl AngleRange {
    /// Whether `theta` lies inside the range (edges included).
    pub fn contains(&self, theta: f64) -> bool {
        theta >= self.min && theta <= self.max
    }

    /// The nearer edge for an angle outside the range, or `None` inside it.
    fn edge(&self, theta: f64) -> Option<f64> {
        if theta < self.min {
            Some(self.min)
        } else if theta > self.max {
            Some(self.max)
        } else {
            None
        }
    }
}

impl PathPolynomial {
    /// The polynomial and its derivative at `theta` (no extrapolation).
    fn poly<S: Scalar>(&self, theta: S) -> (S, S) {
        let k = &self.coefficients;
        // Horner for the value and the derivative.
        let value = (((theta * k[4] + k[3]) * theta + k[2]) * theta + k[1]) * theta + k[0];
        let slope = ((theta * (4.0 * k[4]) + 3.0 * k[3]) * theta + 2.0 * k[2]) * theta + k[1];
        (value, slope)
    }

    /// lMT(theta) and dlMT/dtheta, continued linearly outside `range`.
    pub fn length_and_slope<S: Scalar>(&self, theta: S, range: &AngleRange) -> (S, S) {
        match range.edge(theta.re()) {
            None => self.poly(theta),
            Some(edge) => {
                let (l_e, s_e) = self.poly::<f64>(edge);
                ((theta - edge) * s_e + l_e, c(s_e))
            }
        }
    }

    /// Musculotendon length lMT(theta) in m.
    pub fn length<S: Scalar>(&self, theta: S, range: &AngleRange) -> S {
        self.length_and_slope(theta, range).0
    }

    /// Moment arm r(theta) = -dlMT/dtheta in m (MODEL.md 3).
    pub fn moment_arm<S: Scalar>(&self, theta: S, range: &AngleRange) -> S {
        -self.length_and_slope(theta, range).1
    }
}
