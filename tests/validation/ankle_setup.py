"""The ankle's parameters and the two reference cases, as the FMU has them.

One place for the numbers both sides of the validation use: the muscle table
of MODEL.md 2 (gait2392), the lMT(theta) quartics and fitted range of
ankle-geometry.md (the FMU's defaults in src/model/params.rs), the foot inertia, and
the Thelen2003Muscle property values gait2392 sets (issue 4; the defaults of
src/model/thelen2003.rs `ThelenParams`).
"""

import math

# key: (F0 [N], L0 [m], lts [m], alpha0 [deg], (c0..c4) of lMT(theta) [m, theta in rad])
MUSCLES = {
    "soleus": (3549.0, 0.050, 0.250, 25.0,
               (0.29139751683288073, 0.04534370660494229, -0.007806019569823896,
                -0.006326981409095924, 0.0011784543079407415)),
    "gasmed": (1558.0, 0.060, 0.390, 17.0,
               (0.45070591539529126, 0.04627246028914325, -0.005326062546341797,
                -0.007046945843611918, 0.000816186695984113)),
    "gaslat": (683.0, 0.064, 0.380, 8.0,
               (0.4470604432159143, 0.04719230250697834, -0.005840594027578147,
                -0.007137809703434099, 0.0008717051326403749)),
    "tibant": (905.0, 0.098, 0.223, 5.0,
               (0.30378197711173516, -0.04204461661933878, -0.004636330078195738,
                0.004629960931529099, 0.0016558434614523233)),
}
KEYS = list(MUSCLES)

# Fitted range of the quartics; lMT continues linearly outside (MODEL.md 3).
ANGLE_MIN = -0.7853981633974483  # -45 deg
ANGLE_MAX = 0.6108652381980153   # +35 deg

# MODEL.md 2: I = 0.001 + 0.0041 + 1.25*0.052^2 + 0.0001 + 0.2166*0.169^2.
FOOT_INERTIA = 0.001 + 0.0041 + 1.25 * 0.052 * 0.052 + 0.0001 + 0.2166 * 0.169 * 0.169

# Thelen2003Muscle properties for the four muscles, as gait2392 sets them.
THELEN = {
    "FmaxTendonStrain": 0.033,
    "FmaxMuscleStrain": 0.6,
    "KshapeActive": 0.5,
    "KshapePassive": 4.0,
    "Af": 0.3,
    "Flen": 1.8,
    "fv_linear_extrap_threshold": 0.95,
    "activation_time_constant": 0.01,
    "deactivation_time_constant": 0.04,
    "minimum_activation": 0.01,
    "max_contraction_velocity": 10.0,
    "maximum_pennation_angle": math.acos(0.1),
}

T_END = 0.2
DT_OUT = 0.001  # output grid, s

# MODEL.md 11. Each case: the muscles in the network and, per muscle, the
# excitation as (value before t_switch, t_switch, value from t_switch on).
CASES = {
    1: {"soleus": (0.01, 0.05, 1.0)},
    2: {"soleus": (0.02, None, 0.02), "gasmed": (0.02, None, 0.02),
        "gaslat": (0.02, None, 0.02), "tibant": (1.0, None, 1.0)},
}


def excitation(case, key, t):
    """u(t) of muscle `key` in `case`: the left value up to and including the
    switch time (an input set at a communication point holds from there on,
    so the interval ending at the switch still has the old value)."""
    before, t_switch, after = CASES[case][key]
    if t_switch is None or t <= t_switch:
        return before
    return after


def path_polynomial(c, theta):
    """lMT and dlMT/dtheta of the quartic (Horner, as src/model/geometry.rs)."""
    value = (((c[4] * theta + c[3]) * theta + c[2]) * theta + c[1]) * theta + c[0]
    slope = ((4.0 * c[4] * theta + 3.0 * c[3]) * theta + 2.0 * c[2]) * theta + c[1]
    return value, slope


def path_length(c, theta):
    """lMT(theta) with the linear continuation outside the fitted range."""
    for edge, outside in ((ANGLE_MIN, theta < ANGLE_MIN), (ANGLE_MAX, theta > ANGLE_MAX)):
        if outside:
            v, s = path_polynomial(c, edge)
            return v + s * (theta - edge), s
    return path_polynomial(c, theta)
