#!/usr/bin/python3
"""What the linear gyro model leaves between two rests of a real hand-held recording.

For each pair of consecutive rests of a BROAD trial (the `movement` column), the gyro is
corrected with the trial's own scale and offset (the scale of the batch fit to the optical orientation that
the data's README gives; the offset from the two rests' means, linearly in between)
and integrated on SO(3) from the middle of one rest to the middle of the next. The result is
compared with the optical orientation change and with the one accelerometer and magnetometer
give (TRIAD of the rests' means). Printed per stretch: its length, the angle turned, the
residual rotation against either reference, the two references against each other, how much
the end attitude moves per unit of each axis' scale (|∂φ/∂s_i|), and the attitude noise the
robust filter assigns to the stretch's model error (`rate_model_error` times the angle).

This is the measurement behind docs/robust_filter.md §7.1. Needs numpy (Debian's python3-numpy).

Usage: broad_stretch_residuals.py [DATA_DIR]   (default ../shared/data/broad beside the checkout)
"""
import csv
import os
import sys

import numpy as np

# the scale of the optical batch fit per trial (see the data's README); the offset is taken
# from the rests themselves
TRIAL_SCALES = {
    "05_undisturbed_slow_rotation_with_breaks_B.csv": [1.0106, 0.9990, 1.0014],
    "09_undisturbed_fast_rotation_with_breaks_B.csv": [0.9961, 0.9970, 1.0018],
}
RATE_MODEL_ERROR = 2e-4  # the filter's default, attitude error per radian turned


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def exp_so3(v):
    a = np.linalg.norm(v)
    k = skew(v)
    if a < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + np.sin(a) / a * k + (1 - np.cos(a)) / a**2 * k @ k


def log_so3(r):
    a = np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2
    return v if a < 1e-9 else v * a / np.sin(a)


def nav_from_body_of_quaternion(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def nav_from_body_of_triad(accel, mag):
    up = accel / np.linalg.norm(accel)
    west = np.cross(up, mag)
    west /= np.linalg.norm(west)
    return np.stack([np.cross(west, up), west, up], 0)


def integrate(time_s, rate_radps):
    r = np.eye(3)
    for k in range(len(time_s) - 1):
        r = r @ exp_so3(rate_radps[k] * (time_s[k + 1] - time_s[k]))
    return r


def load(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]

    def columns(*names):
        idx = [header.index(n) for n in names]
        return np.array([[float(r[i]) if r[i] != "" else np.nan for i in idx] for r in rows])

    return (columns("time_s")[:, 0], columns("gyr_x_radps", "gyr_y_radps", "gyr_z_radps"),
            columns("acc_x_mps2", "acc_y_mps2", "acc_z_mps2"), columns("mag_x_uT", "mag_y_uT", "mag_z_uT"),
            columns("opt_qw", "opt_qx", "opt_qy", "opt_qz"), columns("movement")[:, 0])


def rests_of(movement):
    rests, start = [], 0
    for k in range(1, len(movement) + 1):
        if k == len(movement) or movement[k] != movement[start]:
            if movement[start] == 0:
                rests.append((start, k))
            start = k
    return rests


def report(path, scale):
    time_s, gyro, accel, mag, quat, movement = load(path)
    scale = np.array(scale)
    print(os.path.basename(path))
    rests = rests_of(movement)
    stretches = []
    for i in range(len(rests) - 1):
        # the middle half of each rest; the stretch runs from the middle of one to the next's
        windows = [(a + (b - a) // 4, b - (b - a) // 4) for a, b in (rests[i], rests[i + 1])]
        start, end = ((a + b) // 2 for a, b in windows)
        if np.isnan(quat[start, 0]) or np.isnan(quat[end, 0]):
            print("  stretch %d: optical orientation occluded at a rest" % i)
            continue
        rest_means = [gyro[a:b].mean(0) for a, b in windows]
        t = time_s[start:end + 1]
        share = ((t - t[0]) / (t[-1] - t[0]))[:, None]
        offset = rest_means[0] * (1 - share) + rest_means[1] * share
        optical = nav_from_body_of_quaternion(quat[start]).T @ nav_from_body_of_quaternion(quat[end])
        triad = (nav_from_body_of_triad(accel[slice(*windows[0])].mean(0), mag[slice(*windows[0])].mean(0)).T
                 @ nav_from_body_of_triad(accel[slice(*windows[1])].mean(0), mag[slice(*windows[1])].mean(0)))

        def gyro_rotation(s, t=t, corrected=gyro[start:end + 1] - offset):
            return integrate(t, corrected / s)

        stretches.append((optical, gyro_rotation))

        turned = gyro_rotation(scale)
        residual = log_so3(optical.T @ turned)
        sensitivity = []
        for axis in range(3):
            s = scale.copy()
            s[axis] *= 1 + 1e-4
            sensitivity.append(np.linalg.norm(log_so3(optical.T @ gyro_rotation(s)) - residual) / 1e-4)
        rate = (gyro[start:end] - offset[:-1]) / scale
        angle_rad = float(np.sum(np.linalg.norm(rate, axis=1) * np.diff(t)))
        print("  stretch %d: %.1f s, turned %.0f rad | residual vs optical %.1e rad, vs accel+mag %.1e rad; "
              "optical vs accel+mag %.1e rad | |dphi/ds| %s rad | model error assigned %.1e rad"
              % (i, t[-1] - t[0], angle_rad, np.linalg.norm(residual), np.linalg.norm(log_so3(triad.T @ turned)),
                 np.linalg.norm(log_so3(triad.T @ optical)), np.array2string(np.array(sensitivity), precision=2),
                 RATE_MODEL_ERROR * angle_rad))
    fit_scale(stretches, scale)


def fit_scale(stretches, scale):
    """The scale that fits every stretch at once (Gauss-Newton on the residuals against the
    optical orientation), with its σ from the residuals' own scatter."""
    def residuals(s):
        return np.concatenate([log_so3(optical.T @ rotation(s)) for optical, rotation in stretches])

    s = np.array(scale, dtype=float)
    for _ in range(4):
        r = residuals(s)
        jacobian = np.zeros((len(r), 3))
        for axis in range(3):
            moved = s.copy()
            moved[axis] += 1e-4
            jacobian[:, axis] = (residuals(moved) - r) / 1e-4
        s = s - np.linalg.lstsq(jacobian, r, rcond=None)[0]
    r = residuals(s)
    residual_var = float(r @ r) / (len(r) - 3)
    sigma = np.sqrt(np.diag(np.linalg.inv(jacobian.T @ jacobian)) * residual_var)
    print("  scale fit over the stretches: %s, σ %s from residuals of %.1e rad RMS per component (the data's fit: %s)"
          % (np.array2string(s, precision=4), np.array2string(sigma, formatter={"float": lambda v: "%.1e" % v}), np.sqrt(residual_var),
             np.array2string(np.array(scale), precision=4)))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "shared", "data", "broad")
    for name, scale in TRIAL_SCALES.items():
        path = os.path.join(data, name)
        if not os.path.exists(path):
            sys.exit("broad_stretch_residuals: %s not found" % path)
        report(path, scale)


if __name__ == "__main__":
    main()
