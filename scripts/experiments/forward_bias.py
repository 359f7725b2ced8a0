#!/usr/bin/env python3
"""How far registration rows under- or over-measure forward motion (docs/registration.md, "18 Dec
2026: the stereo rows under-measure forward motion"). Needs python3-numpy and python3-scipy.

  forward_bias.py rows CSV DATASET...
      For each DATASET (with groundtruth.tum), the rows of DATASET/CSV from step k to k + 1 with
      over 5 cm of travel: their x error in the earlier step's rover frame, as a fraction of the
      true travel. Prints the mean and its standard error over all datasets.
  forward_bias.py synthetic TRUTH MODE PX SCALE [register options...]
      TRUTH: a dataset of true-depth maps (tests/bench/bench_truth_maps). Each consecutive pair is
      registered with the fixed map given synthetic disparity noise of PX pixels (1 sigma),
      correlated over SCALE pixels of the left image (0: independent points), the moving map clean:
      MODE ray (the noise along the viewing rays, as stereo's), vertical or horizontal (only that
      component of it); a trailing "homo" (rayhomo, ...) makes the depth noise the same at every
      range. NOISY_MOVING=1 gives the moving map its own noise too. The hazcam rig's left camera
      and build/bin/register with the hazcam config.
"""
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
from scipy.spatial.transform import Rotation

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REGISTER = os.path.join(os.environ.get("BIN", os.path.join(ROOT, "build", "bin")), "register")
CONFIG = os.path.join(ROOT, "data", "configs", "register-hazcam.yaml")
# data/rigs/hazcam.yaml, left camera: centre and rotation (camera -> rover), f [px], baseline [m].
CAM_CENTRE = np.array([0.22, 0.05, 0.2])
CAM_R = np.array([[0, -0.573576436351046, 0.8191520442889918], [-1, 0, 0],
                  [0, -0.8191520442889918, -0.573576436351046]])
F_PX, BASELINE_M, SIGMA_D_PX = 260.0, 0.1, 0.4


def read_tum(path):
    poses = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        v = [float(x) for x in line.split()]
        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(v[4:8]).as_matrix()
        T[:3, 3] = v[1:4]
        poses.append(T)
    return poses


def read_pcd(path):
    data = open(path, "rb").read()
    start = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = data[:start].decode().splitlines()
    fields = next(l for l in header if l.startswith("FIELDS")).split()[1:]
    n = int(next(l for l in header if l.startswith("POINTS")).split()[1])
    return np.frombuffer(data[start:start + 4 * len(fields) * n], dtype=np.float32).reshape(n, len(fields)), fields


def write_pcd(path, xyz_sigma):
    n = len(xyz_sigma)
    header = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z sigma\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
              f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n")
    open(path, "wb").write(header.encode() + xyz_sigma.astype(np.float32).tobytes())


def summary(errors):
    e = 100.0 * np.array(errors)
    return f"forward error {e.mean():+.3f} % +- {e.std() / np.sqrt(len(e)):.3f} (std {e.std():.3f} %, {len(e)} rows)"


def rows(csv, datasets):
    errors = []
    for d in datasets:
        truth = read_tum(os.path.join(d, "groundtruth.tum"))
        lines = [l.strip().split(",") for l in open(os.path.join(d, csv)) if not l.startswith("#")]
        for r in lines[1:]:
            a, b = int(r[0]), int(r[1])
            if b != a + 1:
                continue
            T = np.linalg.inv(truth[a]) @ truth[b]
            travel = np.linalg.norm(T[:3, 3])
            if travel > 0.05:
                errors.append((float(r[2]) - T[0, 3]) / travel)
    print(summary(errors))


def noisy(points, mode, px, scale_px, rng):
    homo = mode.endswith("homo")
    mode = mode[:-4] if homo else mode
    p = points[:, :3].astype(float)
    d = p - CAM_CENTRE
    r = np.linalg.norm(d, axis=1)
    u = d / r[:, None]
    cam = (CAM_R.T @ d.T).T
    z = cam[:, 2]
    pix = np.stack([cam[:, 0] / z, cam[:, 1] / z], 1) * F_PX
    if scale_px <= 0:
        n = rng.standard_normal(len(p))
    else:  # a smooth random field over the image: 64 random plane waves of wavelength ~ SCALE
        k = 64
        w = rng.standard_normal((k, 2)) / scale_px
        phase = rng.uniform(0, 2 * np.pi, k)
        n = np.sqrt(2.0 / k) * np.cos(pix @ w.T + phase).sum(1)
    fb = F_PX * BASELINE_M
    dz = (1.44 if homo else z * z) * px * n / fb  # depth error of a disparity error [m]
    dr = dz * r / z
    if mode == "ray":
        q = p + u * dr[:, None]
    elif mode == "vertical":
        q = p.copy()
        q[:, 2] += dr * np.abs(u[:, 2])
    elif mode == "horizontal":
        q = p + np.c_[u[:, 0], u[:, 1], 0 * u[:, 2]] * dr[:, None]
    else:
        sys.exit(f"forward_bias: unknown mode {mode}")
    zq = np.linalg.norm(q - CAM_CENTRE, axis=1) * z / r
    return np.c_[q, zq * zq * SIGMA_D_PX / fb]


def synthetic(truth_dir, mode, px, scale_px, extra):
    truth = read_tum(os.path.join(truth_dir, "groundtruth.tum"))
    rng = np.random.default_rng(1)
    errors = []
    with tempfile.TemporaryDirectory() as tmp:
        for a in range(len(truth) - 1):
            T = np.linalg.inv(truth[a]) @ truth[a + 1]
            travel = np.linalg.norm(T[:3, 3])
            if travel <= 0.05:
                continue
            fixed, _ = read_pcd(os.path.join(truth_dir, "maps", f"{a:06d}.pcd"))
            moving, fields = read_pcd(os.path.join(truth_dir, "maps", f"{a + 1:06d}.pcd"))
            write_pcd(os.path.join(tmp, "f.pcd"), noisy(fixed, mode, px, scale_px, rng))
            if os.environ.get("NOISY_MOVING"):  # both maps noisy, independently (as stereo's are)
                write_pcd(os.path.join(tmp, "m.pcd"), noisy(moving, mode, px, scale_px, rng))
            else:
                write_pcd(os.path.join(tmp, "m.pcd"), moving[:, [fields.index(c) for c in ("x", "y", "z", "sigma")]])
            e = Rotation.from_matrix(T[:3, :3]).as_euler("ZYX")
            init = f"{T[0, 3] + 0.01},{T[1, 3]},{T[2, 3]},{e[2]},{e[1]},{e[0] + 0.01}"
            out = os.path.join(tmp, "T.yaml")
            subprocess.run([REGISTER, "-q", "--config", CONFIG, "--fixed", os.path.join(tmp, "f.pcd"), "--moving",
                            os.path.join(tmp, "m.pcd"), f"--init-xyzrpy={init}", "-o", out] + extra, check=False)
            m = re.search(r"T_fixed_moving:\s*\[([^\]]*)\]", open(out).read())
            est = np.array([float(x) for x in m.group(1).split(",")]).reshape(4, 4)
            errors.append((est[0, 3] - T[0, 3]) / travel)
    print(f"{mode} {px} px over {scale_px} px {' '.join(extra)}: {summary(errors)}")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "rows":
        rows(sys.argv[2], sys.argv[3:])
    elif len(sys.argv) >= 6 and sys.argv[1] == "synthetic":
        synthetic(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), sys.argv[6:])
    else:
        sys.exit(__doc__)
