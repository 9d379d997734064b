#!/usr/bin/python3
"""The README's identification figure: the chain excite -> simulate -> frf
on the R-50 under the reference gains, one response (p/dlat) against the
model's exact response, its coherence beside it.

Run from the repository root after a build (needs python3-matplotlib:
scripts/install-deps.sh --fixtures):
    docs/figures/make_identification_figure.py [build/aerotune]
Writes docs/figures/identification-p-dlat.png. The commands it runs are the
README's, so the figure is what a user gets."""
import csv
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

AEROTUNE = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build/aerotune")
SPEC = "specs/r50-inner-loop.yaml"
GAINS = "tests/fixtures/tune/r50.gains.yaml"
OUT = "docs/figures/identification-p-dlat.png"


def run(*args):
    subprocess.run([AEROTUNE, *args], check=True, stdout=subprocess.DEVNULL)


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


with tempfile.TemporaryDirectory() as tmp:
    signals = os.path.join(tmp, "sid.csv")
    run("excite", "schedule", "--signal", "sweep", "--from-hz", "0.3", "--to-hz", "8",
        "--duration", "50", "--amplitude", "0.04", "--gap-s", "5",
        "--name", "dlat_sid,dlon_sid,dped_sid,dcol_sid", "-o", signals)
    record = os.path.join(tmp, "flight.csv")
    run("simulate", SPEC, "--gains", GAINS, "--excitation", signals,
        "--points-per-sample", "1", "-o", record)
    frf = os.path.join(tmp, "frf")
    run("frf", record, "--inputs", "dlat,dlon,dped,dcol", "--outputs", "p,q,r,hdot",
        "--instruments", "dlat_sid,dlon_sid,dped_sid,dcol_sid", "--from-hz", "0.4",
        "--to-hz", "7", "--points", "50", "-o", frf)
    est = read(os.path.join(frf, "dlat-to-p.csv"))
    model_csv = os.path.join(tmp, "model.csv")
    run("model", "freqresp", "models/r50-hover.yaml", "--from", "dlat", "--to", "p",
        "--hz", "0.4:7:200", "-o", model_csv)
    exact = read(model_csv)

fig, (mag, phase, coh) = plt.subplots(3, 1, sharex=True, figsize=(7, 7),
                                      gridspec_kw={"height_ratios": [3, 2, 1.3]})
mag.semilogx(exact["hz"], exact["mag_db"], "k-", lw=1.2, label="model (exact)")
mag.semilogx(est["hz"], est["mag_db"], "o", ms=3.5, color="tab:blue", label="aerotune frf (JIO)")
mag.set_ylabel("|p/dlat| [dB]")
mag.legend(loc="lower left")
phase.semilogx(exact["hz"], exact["phase_deg"], "k-", lw=1.2)
# The records hold each actuator for a sample (the controller's zero-order
# hold), which adds half a sample of delay: phase - 180 f Ts degrees.
TS = 0.01
phase.semilogx(exact["hz"], [ph - 180.0 * f * TS for f, ph in zip(exact["hz"], exact["phase_deg"])],
               "k--", lw=0.9, label="model with the hold's half-sample delay")
phase.legend(loc="lower left")
phase.semilogx(est["hz"], est["phase_deg"], "o", ms=3.5, color="tab:blue")
phase.set_ylabel("phase [deg]")
coh.semilogx(est["hz"], est["coherence"], "o-", ms=3, color="tab:green")
coh.axhline(0.6, color="grey", ls="--", lw=0.8)
coh.set_ylim(0, 1.05)
coh.set_ylabel("coherence")
coh.set_xlabel("frequency [Hz]")
for ax in (mag, phase, coh):
    ax.grid(True, which="both", alpha=0.3)
fig.suptitle("R-50 hover, p/dlat from simulated sweeps under the reference gains")
fig.tight_layout()
fig.savefig(OUT, dpi=110)
print("wrote", OUT)
