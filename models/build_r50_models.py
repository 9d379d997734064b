#!/usr/bin/env python3
"""Builds the Yamaha R-50 hover model files from the published derivative table.

Source of every number: docs/reference/r50-hover-model.md (Mettler, Tischler
and Kanade, AHS 55th Forum, 1999; Mettler, Kluwer, 2003), as read from the public
repository dronefreak/system-identification-helicopter, file
src/algorithms/ga/mettler.mat. g = 32.2 ft/s^2 (that repository's 9.8 is wrong
for derivatives in ft/s^2).

Writes, next to this script:
  r50-hover.yaml             the parametric model: every derivative a named
                             parameter, the rotor's Lb, Ma, tau_f uncertain
                             (+-20 %); 13 states + psi, outputs phi theta psi hdot p q r
  r50-hover-soft-rotor.yaml  the sample Lb, Ma x 0.8, tau_f x 1.2 (a vertex of the box)
  r50-hover-stiff-rotor.yaml the sample Lb, Ma x 1.2, tau_f x 0.8
  r50-hover.structure.yaml   the fit structure for `aerotune fit`: the same
                             equations, outputs u v added, the derivatives free
                             at start values 10-25 % away from the published
                             ones, a delay per input, the pairs to match
  r50-hover-on-axis.structure.yaml  the same for a sweep test of the attitude
                             loops: the on-axis pairs only, the derivatives
                             such a test does not excite held at their start

Standard library only, so it runs anywhere:  python3 models/build_r50_models.py
Numbers are written with repr(), which round-trips every double exactly. The
independent check on this script is tests/spec: the C++ loader reads the files
and compares their eigenvalues with the published open-loop poles.
"""

import os
import sys

G = 32.2  # ft/s^2

# Stability and control derivatives, units ft, s, rad (r50-hover-model.md, "Values").
NOMINAL = {
    "Xu": -0.05046, "Xa": -32.2,
    "Yv": -0.1539, "Yb": 32.2,
    "Lu": -0.1437, "Lv": 0.1432, "Lb": 166.1, "Lw": 0.0,
    "Mu": -0.05611, "Mv": -0.0585, "Ma": 82.57, "Mw": 0.0,
    "tau_f": 0.04631, "tau_s": 0.3415,
    "Ab": -0.1892, "Ac": 0.6439,
    "Ba": 0.3681, "Bd": 0.7103,
    "Za": -9.748, "Zb": -131.2, "Zw": -0.6141, "Zr": 0.9303,
    "Nv": 0.30313, "Np": -3.525, "Nw": 0.8568, "Nr": -4.129, "Nrfb": -33.07,
    "Kr": 2.163, "Krfb": -8.258,
    # Control derivatives.
    "Yped": 0.0, "Mcol": 0.0,
    "Alat": 0.03127, "Alon": -0.1004,
    "Blat": 0.1398, "Blon": 0.0138,
    "Zcol": -45.84,
    "Nped": 33.07, "Ncol": -3.329,
    "Clon": -0.2587, "Dlat": 0.2731,
}

SOURCE = (
    "B. Mettler, M. B. Tischler, T. Kanade, 'System Identification of Small-Size "
    "Unmanned Helicopter Dynamics', AHS 55th Forum, 1999; B. Mettler, 'Identification "
    "Modeling and Characteristics of Miniature Rotorcraft', Kluwer, 2003. Values read "
    "from the public repository dronefreak/system-identification-helicopter, file "
    "src/algorithms/ga/mettler.mat (variable population, order as in "
    "src/algorithms/iwo/IWO/State_Space_SA_40.m), with g = 32.2 ft/s^2."
)

# The rotor's identification uncertainty: these derivatives lie within
# [UNCERTAIN_SCALES] x their value (+-20 %, a range in the file).
UNCERTAIN = ("Lb", "Ma", "tau_f")
UNCERTAIN_SCALES = (0.8, 1.2)
PARAMETER_UNITS = {"Lb": "1/s^2", "Ma": "1/s^2", "tau_f": "s", "tau_s": "s"}
PARAMETER_DESCRIPTIONS = {
    "Lb": "roll moment per lateral flapping",
    "Ma": "pitch moment per longitudinal flapping",
    "tau_f": "main-rotor flapping time constant",
    "tau_s": "stabilizer-bar flapping time constant",
}

# (name, unit, description). Order fixes the state vector.
STATES = [
    ("u", "ft/s", "forward body velocity"),
    ("v", "ft/s", "lateral body velocity (right)"),
    ("p", "rad/s", "roll rate"),
    ("q", "rad/s", "pitch rate"),
    ("phi", "rad", "roll angle"),
    ("theta", "rad", "pitch angle"),
    ("a", "rad", "longitudinal tip-path-plane flapping"),
    ("b", "rad", "lateral tip-path-plane flapping"),
    ("w", "ft/s", "vertical body velocity (down)"),
    ("r", "rad/s", "yaw rate"),
    ("rfb", "", "state of the built-in yaw-rate gyro (yaw damper, always on); "
                "unit not given by the source"),
    ("c", "rad", "longitudinal stabilizer-bar flapping"),
    ("d", "rad", "lateral stabilizer-bar flapping"),
    ("psi", "rad", "heading (psi' = r), added for the heading loop"),
]
INPUTS = [
    ("dlat", "1", "lateral cyclic, normalised stick deflection; usable range [-1, 1] "
                  "(a choice: the source gives no limits)"),
    ("dlon", "1", "longitudinal cyclic, normalised stick deflection; usable range [-1, 1] "
                  "(a choice: the source gives no limits)"),
    ("dped", "1", "pedal (tail-rotor collective), normalised stick deflection; usable range "
                  "[-1, 1] (a choice: the source gives no limits)"),
    ("dcol", "1", "main-rotor collective, normalised stick deflection; usable range [-1, 1] "
                  "(a choice: the source gives no limits)"),
]
OUTPUTS = [
    ("phi", "rad", "roll angle"),
    ("theta", "rad", "pitch angle"),
    ("psi", "rad", "heading"),
    ("hdot", "ft/s", "climb rate, hdot = -w (z is down)"),
    ("p", "rad/s", "roll rate"),
    ("q", "rad/s", "pitch rate"),
    ("r", "rad/s", "yaw rate"),
]


# The fit structure (r50-hover.structure.yaml). Held: the derivatives the
# source gives as 0, and Kr: the yaw gyro's state has no scale of its own,
# so only the product Nrfb Kr is determined (fix one of the two).
FIXED_IN_FIT = ("Lw", "Mw", "Yped", "Mcol", "Kr")
# Pure delay per input (s): flight-test latency and the sample-and-hold.
DELAYS = (("dlat", "tau_lat"), ("dlon", "tau_lon"), ("dped", "tau_ped"), ("dcol", "tau_col"))
DELAY_START = 0.02
DELAY_UPPER = 0.1
PADE_ORDER = 2
# (input, output, from_hz, to_hz): on-axis and the main couplings; the
# velocities at low frequency only, where they are the translational
# dynamics and not the lightly damped zeros near the rotor-body modes.
PAIRS = (
    ("dlat", "p", 0.1, 5.0), ("dlon", "q", 0.1, 5.0), ("dped", "r", 0.1, 5.0), ("dcol", "hdot", 0.1, 5.0),
    ("dlat", "phi", 0.1, 5.0), ("dlon", "theta", 0.1, 5.0),
    ("dlat", "v", 0.03, 1.0), ("dlon", "u", 0.03, 1.0),
    ("dlat", "q", 0.1, 5.0), ("dlon", "p", 0.1, 5.0), ("dcol", "r", 0.1, 5.0), ("dlat", "r", 0.1, 5.0),
)


# What a sweep per axis (0.3-8 Hz, attitudes and rates measured, no body
# velocities) does not determine: the translational derivatives and the
# couplings. The on-axis structure holds them at their start values.
UNEXCITED = ("Xu", "Xa", "Yv", "Yb", "Lu", "Lv", "Mu", "Mv", "Za", "Zb", "Zr", "Nv", "Np", "Nw",
             "Ab", "Ba", "Alat", "Blon", "Ncol")
ON_AXIS = (("dlat", "p"), ("dlon", "q"), ("dped", "r"), ("dcol", "hdot"), ("dlat", "phi"), ("dlon", "theta"))


def start_value(i, value):
    """The i-th free derivative's start: +-(10 .. 25) % off the published value,
    alternating in sign, to 4 significant digits (a user's rough guess)."""
    scale = 1.0 + (1.0 if i % 2 == 0 else -1.0) * (0.10 + 0.15 * (i % 5) / 4.0)
    return float("%.4g" % (value * scale))


def build_matrices(outputs=None):
    """A, B, C, D (lists of rows) per the reference equations. An entry is a
    number or the text of an expression of the derivatives (a parameter
    name, or `X/tau_f`), as the model file writes it."""
    s = {name: i for i, (name, _, _) in enumerate(STATES)}
    u = {name: i for i, (name, _, _) in enumerate(INPUTS)}
    n, m = len(STATES), len(INPUTS)
    a = [[0.0] * n for _ in range(n)]
    b = [[0.0] * m for _ in range(n)]

    def add(row, col, value):
        assert a[s[row]][s[col]] == 0.0, (row, col)  # each entry is written once
        a[s[row]][s[col]] = value

    def addb(row, col, value):
        assert b[s[row]][u[col]] == 0.0, (row, col)
        b[s[row]][u[col]] = value

    # u' = Xu u - g theta + Xa a
    add("u", "u", "Xu"); add("u", "theta", -G); add("u", "a", "Xa")
    # v' = Yv v + g phi + Yb b
    add("v", "v", "Yv"); add("v", "phi", G); add("v", "b", "Yb")
    # p' = Lu u + Lv v + Lb b + Lw w (+ Yped dped, zero; the source's layout puts it here)
    add("p", "u", "Lu"); add("p", "v", "Lv"); add("p", "b", "Lb"); add("p", "w", "Lw")
    addb("p", "dped", "Yped")
    # q' = Mu u + Mv v + Ma a + Mw w (+ Mcol dcol, zero)
    add("q", "u", "Mu"); add("q", "v", "Mv"); add("q", "a", "Ma"); add("q", "w", "Mw")
    addb("q", "dcol", "Mcol")
    # phi' = p, theta' = q
    add("phi", "p", 1.0)
    add("theta", "q", 1.0)
    # a' = -q - a/tau_f + (Ab b + Ac c + Alat dlat + Alon dlon)/tau_f
    add("a", "q", -1.0); add("a", "a", "-1/tau_f")
    add("a", "b", "Ab/tau_f"); add("a", "c", "Ac/tau_f")
    addb("a", "dlat", "Alat/tau_f"); addb("a", "dlon", "Alon/tau_f")
    # b' = -p + (Ba a - b + Bd d + Blat dlat + Blon dlon)/tau_f
    add("b", "p", -1.0); add("b", "a", "Ba/tau_f"); add("b", "b", "-1/tau_f")
    add("b", "d", "Bd/tau_f")
    addb("b", "dlat", "Blat/tau_f"); addb("b", "dlon", "Blon/tau_f")
    # w' = Za a + Zb b + Zw w + Zr r + Zcol dcol
    add("w", "a", "Za"); add("w", "b", "Zb"); add("w", "w", "Zw"); add("w", "r", "Zr")
    addb("w", "dcol", "Zcol")
    # r' = Nv v + Np p + Nw w + Nr r + Nrfb rfb + Nped dped + Ncol dcol
    add("r", "v", "Nv"); add("r", "p", "Np"); add("r", "w", "Nw"); add("r", "r", "Nr")
    add("r", "rfb", "Nrfb")
    addb("r", "dped", "Nped"); addb("r", "dcol", "Ncol")
    # rfb' = Kr r + Krfb rfb
    add("rfb", "r", "Kr"); add("rfb", "rfb", "Krfb")
    # c' = -q - c/tau_s + Clon dlon/tau_s
    add("c", "q", -1.0); add("c", "c", "-1/tau_s"); addb("c", "dlon", "Clon/tau_s")
    # d' = -p - d/tau_s + Dlat dlat/tau_s
    add("d", "p", -1.0); add("d", "d", "-1/tau_s"); addb("d", "dlat", "Dlat/tau_s")
    # psi' = r
    add("psi", "r", 1.0)

    outputs = OUTPUTS if outputs is None else outputs
    p = len(outputs)
    c = [[0.0] * n for _ in range(p)]
    for i, (name, _, _) in enumerate(outputs):
        if name == "hdot":
            c[i][s["w"]] = -1.0  # hover, z down
        else:
            c[i][s[name]] = 1.0
    d = [[0.0] * m for _ in range(p)]
    return a, b, c, d


def quote(text):
    """YAML double-quoted scalar (JSON string syntax is valid YAML)."""
    out = ['"']
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20:
            out.append("\\u%04x" % ord(ch))
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def number(x):
    # repr() is the shortest text that reads back to the same double; avoid "-0.0".
    return repr(0.0 if x == 0 else float(x))


def cell(x):
    return x if isinstance(x, str) else number(x)


def channels_yaml(key, channels):
    lines = ["%s:" % key]
    for name, unit, description in channels:
        fields = ["name: %s" % name]
        if unit:
            fields.append("unit: %s" % quote(unit))
        fields.append("description: %s" % quote(description))
        lines.append("  - {%s}" % ", ".join(fields))
    return lines


def matrix_yaml(key, rows, row_labels, col_labels, what):
    lines = ["%s:  # %s; columns: %s" % (key, what, " ".join(col_labels))]
    for label, row in zip(row_labels, rows):
        lines.append("  - [%s]  # %s" % (", ".join(cell(x) for x in row), label))
    return lines


def box(name):
    """The uncertainty range of an uncertain derivative: value x UNCERTAIN_SCALES."""
    v = NOMINAL[name]
    lo, hi = v * UNCERTAIN_SCALES[0], v * UNCERTAIN_SCALES[1]
    return (min(lo, hi), max(lo, hi))


def described_fields(name):
    """A derivative's unit, description and physical bound, as the model and the structure write them."""
    fields = []
    if name in PARAMETER_UNITS:
        fields.append("unit: %s" % quote(PARAMETER_UNITS[name]))
    if name in PARAMETER_DESCRIPTIONS:
        fields.append("description: %s" % quote(PARAMETER_DESCRIPTIONS[name]))
    if name.startswith("tau"):
        fields.append("lower: 0.001")  # a time constant stays positive
    return fields


def parameters_yaml():
    lines = ["parameters:  # stability and control derivatives (ft, s, rad)"]
    for name, value in NOMINAL.items():
        fields = ["value: %s" % number(value)] + described_fields(name)
        if name in UNCERTAIN:
            lo, hi = box(name)
            fields.append("range: [%s, %s]" % (number(lo), number(hi)))
        if len(fields) == 1:
            lines.append("  %s: %s" % (name, number(value)))  # a bare number is its value
        else:
            lines.append("  %s: {%s}" % (name, ", ".join(fields)))
    return lines


def header_yaml(name, description, extra, header):
    lines = ["# " + line if line else "#" for line in header]
    lines += [
        "# Generated by models/build_r50_models.py; edit the script, not this file.",
        "format: aerotune-model/1",
        "name: %s" % name,
        "metadata:",
        "  vehicle: %s" % quote("Yamaha R-50"),
        "  condition: hover",
        "  source: %s" % quote(SOURCE),
        "  description: %s" % quote(description),
        "  extra:",
    ]
    for key in sorted(extra):
        lines.append("    %s: %s" % (key, quote(extra[key])))
    return lines


def signals_yaml(outputs):
    """The continuous-time model's sample time and its state, input and output channels."""
    lines = ["sample_time: 0  # continuous"]
    lines += channels_yaml("states", STATES)
    lines += channels_yaml("inputs", INPUTS)
    lines += channels_yaml("outputs", outputs)
    return lines


def matrices_yaml(outputs):
    """A, B, C, D of the equations with these outputs, rows and columns named."""
    a, b, c, d = build_matrices(outputs)
    state_names = [x[0] for x in STATES]
    input_names = [x[0] for x in INPUTS]
    output_names = [x[0] for x in outputs]
    lines = matrix_yaml("A", a, [x + "'" for x in state_names], state_names, "rows: x'")
    lines += matrix_yaml("B", b, [x + "'" for x in state_names], input_names, "rows: x'")
    lines += matrix_yaml("C", c, output_names, state_names, "rows: outputs")
    lines += matrix_yaml("D", d, output_names, input_names, "rows: outputs")
    return lines


def model_yaml(name, description, extra, header):
    lines = header_yaml(name, description, extra, header)
    lines += signals_yaml(OUTPUTS)
    lines += parameters_yaml()
    lines += matrices_yaml(OUTPUTS)
    return "\n".join(lines) + "\n"


def structure_yaml(name, description, extra, header, pairs=PAIRS, held=()):
    outputs = OUTPUTS + [("u", "ft/s", "forward body velocity"), ("v", "ft/s", "lateral body velocity (right)")]
    lines = header_yaml(name, description, extra, header)
    lines += signals_yaml(outputs)
    lines.append("parameters:  # start values; published values in r50-hover.yaml")
    i = 0
    for pname, value in NOMINAL.items():
        fields = []
        if pname in FIXED_IN_FIT:
            fields.append("value: %s" % number(value))
            fields.append("free: false")
        else:
            fields.append("value: %s" % number(start_value(i, value)))
            if pname in held:
                fields.append("free: false")
            i += 1
        fields += described_fields(pname)
        lines.append("  %s: {%s}" % (pname, ", ".join(fields)))
    for input_name, pname in DELAYS:
        lines.append("  %s: {value: %s, unit: \"s\", description: %s, lower: 0.0, upper: %s}"
                     % (pname, number(DELAY_START), quote("pure delay of " + input_name), number(DELAY_UPPER)))
    lines += matrices_yaml(outputs)
    lines.append("delays:  # e^{-s tau} in the fit; a Pade approximant in the fitted model file")
    for input_name, pname in DELAYS:
        lines.append("  %s: {parameter: %s, pade_order: %d}" % (input_name, pname, PADE_ORDER))
    lines.append("pairs:  # the responses matched, each over its band (Hz)")
    for input_name, output_name, lo, hi in pairs:
        lines.append("  - {input: %s, output: %s, from_hz: %s, to_hz: %s}"
                     % (input_name, output_name, number(lo), number(hi)))
    return "\n".join(lines) + "\n"


def sample_yaml(name, description, extra, header, base_file, values):
    lines = header_yaml(name, description, extra, header)
    lines += [
        "sample_of:",
        "  file: %s" % base_file,
        "  values: {%s}" % ", ".join("%s: %s" % (k, number(v)) for k, v in values.items()),
    ]
    return "\n".join(lines) + "\n"


def main():
    out_dir = os.path.dirname(os.path.abspath(__file__))
    g_extra = {
        "g_ft_s2": repr(G),
        "units": "ft, s, rad; inputs are normalised stick deflections",
        "reference": "docs/reference/r50-hover-model.md",
    }
    files = {}

    files["r50-hover.yaml"] = model_yaml(
        "r50-hover",
        "Flight-identified linear hover model with rotor (a, b) and stabilizer-bar (c, d) "
        "flapping and the yaw-damper gyro state (rfb), plus heading psi (psi' = r) and the "
        "output hdot = -w. Continuous time. Every derivative is a named parameter; the "
        "rotor's Lb, Ma and tau_f carry their identification uncertainty (+-20 %).",
        dict(g_extra, variant="nominal"),
        ["Yamaha R-50 in hover: the parametric identified model (14 states), g = %s ft/s^2."
         % repr(G),
         "Uncertain: %s, each within [%s, %s] x its value."
         % (", ".join(UNCERTAIN), repr(UNCERTAIN_SCALES[0]), repr(UNCERTAIN_SCALES[1]))],
    )

    for file_name, label, lm, tau in (
        ("r50-hover-soft-rotor.yaml", "soft-rotor", 0.8, 1.2),
        ("r50-hover-stiff-rotor.yaml", "stiff-rotor", 1.2, 0.8),
    ):
        scales = {"Lb": lm, "Ma": lm, "tau_f": tau}
        values = {key: NOMINAL[key] * factor for key, factor in scales.items()}
        for key, v in values.items():  # a vertex of the uncertainty box, to the bit
            assert v in box(key), (key, v, box(key))
        how = ("Sample of r50-hover at a vertex of the rotor's identification uncertainty "
               "(%s rotor): Lb and Ma scaled by %s, tau_f by %s; every other derivative "
               "nominal. Derived by models/build_r50_models.py. Still the hover "
               "condition, not another flight condition."
               % (label.split("-")[0], repr(lm), repr(tau)))
        extra = dict(g_extra, variant=label, variant_of="r50-hover",
                     Lb_scale=repr(lm), Ma_scale=repr(lm), tau_f_scale=repr(tau))
        files[file_name] = sample_yaml(
            "r50-hover-" + label, how, extra,
            ["Yamaha R-50 in hover, %s sample: Lb, Ma x %s, tau_f x %s."
             % (label, repr(lm), repr(tau))],
            "r50-hover.yaml", values,
        )

    files["r50-hover.structure.yaml"] = structure_yaml(
        "r50-hover-fitted",
        "Fit structure of the R-50 hover model for aerotune fit: rigid body, rotor and "
        "stabilizer-bar flapping, yaw damper, as r50-hover.yaml, with the body velocities u, v "
        "as outputs and a pure delay per input. The free derivatives start 10-25 % away from "
        "the published values; Lw, Mw, Yped, Mcol (0 in the source) and Kr (only Nrfb Kr is "
        "identifiable) are held.",
        dict(g_extra, variant="fit structure"),
        ["Yamaha R-50 in hover: the structure `aerotune fit` adjusts (docs/model-format.md, "
         "Fit structures).",
         "Free derivatives at start values away from the published ones (r50-hover.yaml)."],
    )

    files["r50-hover-on-axis.structure.yaml"] = structure_yaml(
        "r50-hover-fitted",
        "Fit structure of the R-50 hover model for a sweep test of the attitude and heave loops "
        "(one axis at a time, attitudes and rates measured): the on-axis pairs only; the "
        "translational derivatives and the couplings, which such a test does not excite, held "
        "at their start values; otherwise as r50-hover.structure.yaml.",
        dict(g_extra, variant="fit structure, on-axis"),
        ["Yamaha R-50 in hover: the structure `aerotune fit` adjusts to a sweep test of the "
         "attitude loops (on-axis pairs).",
         "Held at their start values: %s." % ", ".join(UNEXCITED)],
        pairs=[p for p in PAIRS if (p[0], p[1]) in ON_AXIS],
        held=UNEXCITED,
    )

    for file_name, text in files.items():
        path = os.path.join(out_dir, file_name)
        tmp = path + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)  # atomic: never leave a half-written model
        print("wrote", os.path.relpath(path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
