#!/usr/bin/python3
"""Normative gait curves from Winter's sample trial (Winter 2009, Appendix A, Table A.1).

Reads the raw 2-D marker coordinates of data/norms/WinterTableA1.txt (one normal walking trial,
right side, 70 Hz, cm; provenance in data/norms/SOURCE.md) and writes data/norms/winter_walk.json
in the imhap-norms format (docs/render.md, "Normative bands"):

1. every marker coordinate is low-pass filtered at 6 Hz with a zero-lag Butterworth filter, as
   Winter does: a 2nd-order Butterworth run forward and then backward (4th order, no phase lag),
   its single-pass cutoff raised by Winter's correction 1/0.802 so that the double pass has its
   -3 dB point at 6 Hz; the ends are padded by point reflection (2 x0 - x) over 20 samples;
2. the events (BIOMECH.md §3a): heel strike where the heel marker's forward speed falls below
   `STOP_SPEED`, toe off where the toe marker's forward speed rises above it, both interpolated
   linearly between frames;
3. the sagittal angles from the filtered positions, each as Winter defines them:
   knee flexion = thigh line (hip -> knee) against shank line (knee -> ankle);
   ankle dorsiflexion = foot line (heel -> MT5) against the perpendicular to the shank (0 when
   the shank is vertical and the foot line horizontal);
   thigh = thigh line against the vertical, knee forward positive;
4. the angles are resampled at 0, 1, ..., 100 % of the cycle from the first heel strike to the
   second (linear interpolation in time).

One trial has no standard deviation, so the band's half-width ("sd" in the file) is a stated
tolerance: the RMS limits of issue 14 (knee 6 deg, ankle 5 deg, thigh 5 deg). The file says so
in its "band" field.

Pure Python 3 (no numpy needed). Run from the repository root:
    /usr/bin/python3 scripts/winter_norms.py            # writes data/norms/winter_walk.json
    /usr/bin/python3 scripts/winter_norms.py --check    # exit 1 if the file is not what it makes
"""

import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TABLE = os.path.join(ROOT, "data", "norms", "WinterTableA1.txt")
OUTPUT = os.path.join(ROOT, "data", "norms", "winter_walk.json")

FS = 70.0          # Hz, Table A.1
CUTOFF = 6.0       # Hz, Winter's choice for gait markers
PAD = 20           # samples reflected at each end before filtering
STOP_SPEED = 0.5   # m/s: forward speed below which the heel has landed, above which the toe has left
TOLERANCE = {"knee_flexion": 6.0, "ankle_dorsiflexion": 5.0, "thigh_flexion": 5.0}  # deg
MARKERS = ["rib_cage", "hip", "knee", "fibula", "ankle", "heel", "mt5", "toe"]


def read_table(path):
    """Returns (times, {marker: [(x, y)] in metres})."""
    times, coords = [], {m: [] for m in MARKERS}
    with open(path, encoding="ascii") as f:
        for line in f:
            fields = line.split()
            if not fields or not fields[0][0].isdigit():
                continue  # the two header lines
            if len(fields) != 2 + 2 * len(MARKERS):
                raise ValueError(f"{path}: frame {fields[0]}: expected {2 + 2 * len(MARKERS)} columns")
            times.append(float(fields[1]))
            for i, m in enumerate(MARKERS):
                coords[m].append((float(fields[2 + 2 * i]) / 100.0, float(fields[3 + 2 * i]) / 100.0))
    return times, coords


def butter2(fc, fs):
    """2nd-order Butterworth low-pass (bilinear transform with prewarping): b, a."""
    w = math.tan(math.pi * fc / fs)
    k1 = math.sqrt(2.0) * w
    k2 = w * w
    a0 = 1.0 + k1 + k2
    b = [k2 / a0, 2.0 * k2 / a0, k2 / a0]
    a = [1.0, 2.0 * (k2 - 1.0) / a0, (1.0 - k1 + k2) / a0]
    return b, a


def run(b, a, x):
    """One pass of the recursive filter, started at rest on x[0] (so a constant stays constant)."""
    y = [x[0], x[0]]
    for n in range(2, len(x)):
        y.append(b[0] * x[n] + b[1] * x[n - 1] + b[2] * x[n - 2] - a[1] * y[n - 1] - a[2] * y[n - 2])
    return y


def zero_lag(x, fc=CUTOFF, fs=FS, pad=PAD):
    """Winter's zero-lag low-pass: forward and backward 2nd-order passes, cutoff corrected."""
    b, a = butter2(fc / 0.802, fs)
    head = [2.0 * x[0] - x[i] for i in range(pad, 0, -1)]
    tail = [2.0 * x[-1] - x[-1 - i] for i in range(1, pad + 1)]
    padded = head + list(x) + tail
    forward = run(b, a, padded)
    backward = run(b, a, forward[::-1])[::-1]
    return backward[pad:pad + len(x)]


def speed(xs, dt):
    """Central differences, one-sided at the ends."""
    n = len(xs)
    v = [0.0] * n
    for i in range(n):
        lo, hi = max(0, i - 1), min(n - 1, i + 1)
        v[i] = (xs[hi] - xs[lo]) / ((hi - lo) * dt)
    return v


def crossings(v, level, falling):
    """Fractional frame indices where v crosses `level` (downward if falling, else upward)."""
    out = []
    for i in range(len(v) - 1):
        a, b = v[i] - level, v[i + 1] - level
        if (falling and a > 0 >= b) or (not falling and a <= 0 < b):
            out.append(i + a / (a - b))
    return out


def segment_angle(p, q):
    """Angle (deg) of the line p -> q from straight down, forward (+x) positive."""
    return math.degrees(math.atan2(q[0] - p[0], -(q[1] - p[1])))


def angles(c, i):
    hip, knee, ankle, heel, mt5 = (c[m][i] for m in ("hip", "knee", "ankle", "heel", "mt5"))
    thigh = segment_angle(hip, knee)
    shank = segment_angle(knee, ankle)
    foot = math.degrees(math.atan2(mt5[1] - heel[1], mt5[0] - heel[0]))  # toes up positive
    return {"knee_flexion": thigh - shank, "ankle_dorsiflexion": foot - shank, "thigh_flexion": thigh}


def sample(series, t):
    """Linear interpolation of a per-frame series at fractional frame t."""
    i = min(int(math.floor(t)), len(series) - 2)
    f = t - i
    return series[i] * (1.0 - f) + series[i + 1] * f


def build():
    times, raw = read_table(TABLE)
    dt = 1.0 / FS
    filtered = {m: list(zip(zero_lag([p[0] for p in raw[m]]), zero_lag([p[1] for p in raw[m]]))) for m in MARKERS}
    heel_v = speed([p[0] for p in filtered["heel"]], dt)
    toe_v = speed([p[0] for p in filtered["toe"]], dt)
    strikes = crossings(heel_v, STOP_SPEED, falling=True)
    offs = crossings(toe_v, STOP_SPEED, falling=False)
    if len(strikes) < 2:
        raise ValueError(f"found {len(strikes)} heel strikes, need 2")
    hs0, hs1 = strikes[0], strikes[1]
    to = [t for t in offs if hs0 < t < hs1]
    if len(to) != 1:
        raise ValueError(f"expected one toe off between the heel strikes, found {len(to)}")
    per_frame = [angles(filtered, i) for i in range(len(times))]
    names = ["knee_flexion", "ankle_dorsiflexion", "thigh_flexion"]
    labels = {"knee_flexion": "knee flexion", "ankle_dorsiflexion": "ankle dorsiflexion",
              "thigh_flexion": "thigh to vertical"}
    curves = []
    for name in names:
        series = [a[name] for a in per_frame]
        mean = [round(sample(series, hs0 + (hs1 - hs0) * p / 100.0), 2) for p in range(101)]
        curves.append({"quantity": name, "label": labels[name], "side": "right", "unit": "deg",
                       "mean": mean, "sd": [TOLERANCE[name]] * 101})
    stride_time = (hs1 - hs0) * dt
    stride_length = sample([p[0] for p in filtered["heel"]], hs1) - sample([p[0] for p in filtered["heel"]], hs0)
    return {
        "format": "imhap-norms",
        "version": 1,
        "name": "Winter 2009 sample walking trial",
        "citation": "Winter DA (2009) Biomechanics and Motor Control of Human Movement, 4th ed., Appendix A, Table A.1",
        "band": "one trial (no SD): the band is the trial ± a tolerance, knee 6°, ankle 5°, thigh 5° "
                "(the RMS limits of issue 14)",
        "method": "markers low-pass 6 Hz zero-lag Butterworth (2nd order, forward and backward, cutoff / 0.802); "
                  f"heel strike and toe off where the heel and toe markers' forward speed crosses {STOP_SPEED} m/s; "
                  "knee = thigh (hip-knee) vs shank (knee-ankle); ankle = foot (heel-MT5) vs shank normal; "
                  "thigh = hip-knee vs vertical; resampled at 0..100 % from heel strike to heel strike "
                  "(scripts/winter_norms.py)",
        "cycle": "gait",
        "cycle_note": "0 % and 100 % are consecutive right heel strikes",
        "percent": list(range(101)),
        "events": {"heel_strike_frames": [round(hs0 + 1, 2), round(hs1 + 1, 2)],
                   "toe_off_frame": round(to[0] + 1, 2),
                   "toe_off_percent": round(100.0 * (to[0] - hs0) / (hs1 - hs0), 1),
                   "stride_time_s": round(stride_time, 3),
                   "stride_length_m": round(stride_length, 3)},
        "curves": curves,
    }


def dump(value, indent=0):
    """JSON with two-space indents, arrays of numbers on one line."""
    pad = "  " * (indent + 1)
    if isinstance(value, dict):
        items = [f"{pad}{json.dumps(k)}: {dump(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        return "[" + ", ".join(json.dumps(v) for v in value) + "]"
    if isinstance(value, list):
        return "[\n" + ",\n".join(pad + dump(v, indent + 1) for v in value) + "\n" + "  " * indent + "]"
    return json.dumps(value, ensure_ascii=False)


def main():
    text = dump(build()) + "\n"
    if "--check" in sys.argv[1:]:
        with open(OUTPUT, encoding="utf-8") as f:
            if f.read() != text:
                print(f"{OUTPUT} is not what {sys.argv[0]} makes; run it without --check", file=sys.stderr)
                return 1
        return 0
    tmp = OUTPUT + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, OUTPUT)
    print(f"wrote {OUTPUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
