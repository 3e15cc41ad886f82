//! Every curve of MODEL.md against values worked out by hand from the
//! equations (not from the code), and their derivatives against finite
//! differences.

use ankle::model::activation::{activation_rate, steady_state_activation};
use ankle::model::fiber::{
    active_force_length, force_velocity, force_velocity_inverse, gunther_force,
    passive_force_length, GuntherParams,
};
use ankle::model::geometry::{AngleRange, PathPolynomial};
use ankle::model::params::{gait2392_ankle_muscles, thesis_foot_inertia, MuscleConstants};
use ankle::model::pennation::{cos_pennation, min_fiber_length, thickness};
use ankle::model::tendon::{force_strain, strain_at_force, TOE_STRAIN};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn active_force_length_parabola() {
    // fl(l) = max(0, 1 - ((l-1)/0.6)^2)
    assert_eq!(active_force_length(1.0, 0.6), 1.0);
    assert!(close(active_force_length(1.6, 0.6), 0.0, 1e-15));
    assert!(close(active_force_length(0.4, 0.6), 0.0, 1e-15));
    assert!(close(active_force_length(1.3, 0.6), 0.75, 1e-15));
    assert!(close(active_force_length(0.7, 0.6), 0.75, 1e-15));
    assert_eq!(active_force_length(2.0, 0.6), 0.0);
    assert_eq!(active_force_length(0.1, 0.6), 0.0);
}

#[test]
fn passive_force_length_buchanan() {
    // exp(10(l-1))/exp(5): exp(-5) at l = 1, 1 at l = 1.5, e^-10 at 0.5.
    assert!(close(
        passive_force_length(1.0),
        0.006_737_946_999_085_467,
        1e-15
    ));
    assert!(close(passive_force_length(1.5), 1.0, 1e-14));
    assert!(close(
        passive_force_length(0.5),
        4.539_992_976_248_485e-5,
        1e-17
    ));
}

#[test]
fn thelen_force_velocity_and_exact_inverse() {
    let v0 = 10.0 * 0.05;
    // fv(0) = 1.8 - 1.8/(1 + exp(0.04/0.18)) = 0.99959...
    let fv0 = force_velocity(0.0, v0);
    assert!(close(fv0, 0.99959, 5e-6), "fv(0) = {fv0}");
    // Limits: 0 for fast shortening, 1.8 for fast lengthening.
    assert!(force_velocity(-5.0 * v0, v0) < 1e-10);
    assert!(close(force_velocity(5.0 * v0, v0), 1.8, 1e-10));
    // fv is increasing and fv_inverse inverts it over the range.
    let mut prev = f64::NEG_INFINITY;
    for k in -100..=100 {
        let v = v0 * k as f64 / 100.0;
        let f = force_velocity(v, v0);
        assert!(f > prev);
        prev = f;
        let back = force_velocity_inverse(f, v0);
        assert!(close(back, v, 1e-12), "fv_inv(fv({v})) = {back}");
    }
    // fv_inverse(fv(0)) = 0 exactly up to rounding: a fiber at rest.
    assert!(force_velocity_inverse(fv0, v0).abs() < 1e-15);
}

#[test]
fn tendon_force_strain_zajac() {
    assert_eq!(force_strain(0.0), 0.0);
    assert_eq!(force_strain(-0.01), 0.0);
    // ft(0.033) = 37.5*0.033 - 0.2375 = 1.00
    assert!(close(force_strain(0.033), 1.0, 1e-14));
    // Toe: 1480.3 eps^2.
    assert!(close(force_strain(0.01), 0.14803, 1e-14));
    // The branches miss each other at 0.0127 by 1480.3*0.0127^2 -
    // (37.5*0.0127 - 0.2375) = 7.587e-6 (MODEL.md 6 quotes 8.4e-6; the
    // coefficients it prescribes give this value).
    let below = force_strain(TOE_STRAIN * (1.0 - 1e-12));
    let above = force_strain(TOE_STRAIN);
    assert!(
        close(below - above, 7.587e-6, 0.001e-6),
        "gap {}",
        below - above
    );
    // The inverse.
    for eps in [0.0, 0.001, 0.005, 0.0126, 0.013, 0.02, 0.033, 0.05] {
        let back = strain_at_force(force_strain(eps));
        assert!(close(back, eps, 1e-12), "eps {eps} -> {back}");
    }
}

#[test]
fn activation_zajac() {
    // a_ss(0.01) = 0.01/(0.25 + 0.75*0.01) = 0.0388
    let a = steady_state_activation(0.01, 0.25);
    assert!(close(a, 0.0388, 5e-5), "{a}");
    assert!(close(a, 0.01 / 0.2575, 1e-16));
    assert!(activation_rate(0.01, a, 0.01, 0.25).abs() < 1e-13);
    assert_eq!(steady_state_activation(1.0, 0.25), 1.0);
    // Full excitation from a = 0: da/dt = u/Tact = 100 /s.
    assert!(close(activation_rate(1.0, 0.0, 0.01, 0.25), 100.0, 1e-12));
    // Deactivation is beta times slower: u = 0 at a = 1 gives -beta/Tact.
    assert!(close(activation_rate(0.0, 1.0, 0.01, 0.25), -25.0, 1e-12));
}

fn gunther_params() -> GuntherParams {
    MuscleConstants::default().gunther()
}

#[test]
fn gunther_force_velocity_isometric_and_slopes() {
    let p = gunther_params();
    let (f0, l0) = (3549.0, 0.05);
    for (q, fl) in [(1.0, 1.0), (0.5, 0.8), (0.2, 0.6), (0.05, 0.9)] {
        for above in [false, true] {
            // Both branches give q*F0*fl at v = 0.
            let iso = gunther_force(q, 0.0, fl, above, f0, l0, &p);
            assert!(close(iso, q * f0 * fl, 1e-9 * f0), "q {q} fl {fl}: {iso}");
            // The eccentric slope at 0 is S times the concentric one.
            let dv = 1e-7;
            let conc = (iso - gunther_force(q, -dv, fl, above, f0, l0, &p)) / dv;
            let ecc = (gunther_force(q, dv, fl, above, f0, l0, &p) - iso) / dv;
            assert!(close(ecc / conc, p.s, 1e-3), "ratio {}", ecc / conc);
        }
    }
    // Concentric at Hill's maximum shortening velocity: zero force (clamped at >= 0 beyond).
    // With q > 0.3 and fl = 1, A = Arel: F = 0 at v = -Brel*L0/Arel = -vmax*L0.
    let vmax = -p.brel * l0 / p.arel;
    assert!(gunther_force(1.0, vmax, 1.0, false, f0, l0, &p).abs() < 1e-9);
    assert_eq!(gunther_force(1.0, 2.0 * vmax, 1.0, false, f0, l0, &p), 0.0);
    // Eccentric asymptote: q*F0*fl*Fecc.
    let big = gunther_force(1.0, 1e6, 1.0, true, f0, l0, &p);
    assert!(close(big, f0 * p.fecc, 1e-3 * f0));
    // The 0/0 limits are 0.
    assert_eq!(gunther_force(0.0, 0.0, 1.0, true, f0, l0, &p), 0.0);
}

#[test]
fn pennation_constant_thickness() {
    let (l0, a0) = (0.05, 25f64.to_radians());
    let h = thickness(l0, a0);
    assert!(close(h, 0.05 * 0.42261826174069944, 1e-16));
    // At optimal length the angle is alpha0.
    assert!(close(cos_pennation(l0, h), a0.cos(), 1e-15));
    // At LMmin the angle is 89 degrees.
    let lmin = min_fiber_length(h);
    // The written-out constants are sin and cos of 89 degrees.
    use ankle::model::pennation::{COS_MAX_PENNATION, MAX_PENNATION, SIN_MAX_PENNATION};
    assert_eq!(SIN_MAX_PENNATION, MAX_PENNATION.sin());
    assert_eq!(COS_MAX_PENNATION, MAX_PENNATION.cos());
    assert!(close(
        cos_pennation(lmin, h),
        89f64.to_radians().cos(),
        1e-12
    ));
}

#[test]
fn geometry_reference_values_and_continuation() {
    let range = AngleRange {
        min: -45f64.to_radians(),
        max: 35f64.to_radians(),
    };
    // OpenSim's values at theta = 0 (ankle-geometry.md): lMT and r in mm.
    let refs = [
        (0.2913980, -45.345),
        (0.4507072, -46.282),
        (0.4470617, -47.202),
        (0.3037851, 41.996),
    ];
    for (m, (lmt, r_mm)) in gait2392_ankle_muscles().iter().zip(refs) {
        assert!(close(m.path.length(0.0, &range), lmt, 0.03e-3), "{}", m.key);
        assert!(
            close(m.path.moment_arm(0.0, &range) * 1e3, r_mm, 0.6),
            "{}",
            m.key
        );
        // r = -dlMT/dtheta, inside and outside the range.
        for theta in [-1.2, -0.78, -0.3, 0.0, 0.4, 0.61, 0.9] {
            let d = 1e-6;
            let fd =
                -(m.path.length(theta + d, &range) - m.path.length(theta - d, &range)) / (2.0 * d);
            let edge = (theta - range.min).abs() < 2.0 * d || (theta - range.max).abs() < 2.0 * d;
            if !edge {
                assert!(
                    close(m.path.moment_arm(theta, &range), fd, 1e-8),
                    "{} at {theta}",
                    m.key
                );
            }
        }
        // Continuous at the edges, constant moment arm beyond them.
        for e in [range.min, range.max] {
            let (a, b) = (
                m.path.length(e - 1e-12, &range),
                m.path.length(e + 1e-12, &range),
            );
            assert!(close(a, b, 1e-12));
            let (ra, rb) = (
                m.path.moment_arm(e - 1e-12, &range),
                m.path.moment_arm(e + 1e-12, &range),
            );
            assert!(close(ra, rb, 1e-10));
        }
        let p = PathPolynomial {
            coefficients: m.path.coefficients,
        };
        assert_eq!(p.moment_arm(-1.0, &range), p.moment_arm(-2.0, &range));
    }
}

#[test]
fn foot_inertia_of_the_thesis() {
    assert!(close(thesis_foot_inertia(), 0.0147663, 1e-7));
}
