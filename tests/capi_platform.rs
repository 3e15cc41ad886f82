//! The thesis's case 2 through the C ABI, for comparing the FMU's binaries
//! across platforms (issue 11): `scripts/platform-check` runs this test (and
//! tests/capi.rs) natively, under wine and under qemu-user, each against the
//! library that `$ANKLE_SO` names, and compares the angles they write.

mod common;
use common::*;

const CASE2: [f64; 4] = [0.02, 0.02, 0.02, 1.0];

/// The ankle angle at 0.2 s of case 2 (1 ms communication steps, tolerance
/// 1e-6). With `$ANKLE_ANGLE_OUT` set, writes it there as
/// `<decimal> <IEEE-754 bits in hex>`, so that the platforms' angles can be
/// compared bit for bit.
#[test]
fn case2_angle_at_0_2_s() {
    let f = case2_instance("case2-platform", CASE2);
    let rows = run_case2(&f, 0.0, 0.2, CASE2);
    assert_eq!(rows.len(), 200);
    let angle = f.get_real("ankle.angle");
    // The README's figure for case 2 (dorsiflexion, about 16 deg).
    assert!((0.27..0.30).contains(&angle), "angle at 0.2 s: {angle}");
    println!("case 2: ankle.angle(0.2 s) = {angle:.17e} rad");
    if let Ok(out) = std::env::var("ANKLE_ANGLE_OUT") {
        std::fs::write(&out, format!("{angle:.17e} {:016x}\n", angle.to_bits()))
            .unwrap_or_else(|e| panic!("{out}: {e}"));
    }
}
