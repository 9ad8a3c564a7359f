#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora, corpus/<target>/, from mrloc's test data (tests/data,
datasets/sample). Files are cut to their first lines so that seeds stay small; multi-file inputs
are archives of "@@ NAME" sections (fuzz_util.h). Run from anywhere: python3 make_corpus.py."""
import pathlib, re

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DATA = ROOT / "tests" / "data"
SAMPLE = ROOT / "datasets" / "sample" / "run"


def head(path, lines=12):
    return "".join(path.read_text().splitlines(keepends=True)[:lines])


def archive(files):
    return "".join(f"@@ {name}\n{text}" for name, text in files)


def measurement_set(d, lines=12):
    names = ["initial.csv", "inter_time.csv", "inter_robot.csv", "landmarks.csv", "inter_landmark.csv",
             "truth.csv", "meta.yaml"]
    return archive([(n, head(d / n, lines)) for n in names if (d / n).exists()])


def estimates_with_cov():
    cov = [0.0] * 21
    for i, d in enumerate([0, 6, 11, 15, 18, 20]):  # diagonal cells of the upper triangle
        cov[d] = 1e-4 * (i + 1)
    cells = ",".join(repr(c) for c in cov)
    header = head(DATA / "golden/process/estimates/dr.csv", 1).strip()
    names = ",".join(f"cov_{a}_{b}" for i, a in enumerate("x y z rx ry rz".split())
                     for b in "x y z rx ry rz".split()[i:])
    return f"{header},{names}\n0,1,0,0,0,1,0,0,0,{cells}\n1,1,0.1,0,0,1,0,0,0,{cells}\n"


ROS_CAMERA = """image_width: 640
image_height: 480
camera_name: onboard
camera_matrix:
  rows: 3
  cols: 3
  data: [600, 0, 319.5, 0, 600, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.05, 0.001, 0.002, 0]
"""

MRCLAM = ["Barcodes.dat", "Landmark_Groundtruth.dat", "Robot1_Odometry.dat", "Robot1_Measurement.dat",
          "Robot1_Groundtruth.dat", "Robot2_Odometry.dat", "Robot2_Measurement.dat", "Robot2_Groundtruth.dat"]


def mrclam(d, lines):
    return archive([(n, head(d / n, lines)) for n in MRCLAM if (d / n).exists()])


def run_yaml():
    run = SAMPLE / "run.yaml"
    text = run.read_text().replace("robots/1/odometry.csv", "odometry.csv").replace("robots/2/odometry.csv",
                                                                                       "odometry2.csv")
    # Keep only files the archive carries: no images, no cameras, truth from a file.
    keep = []
    for line in text.splitlines(keepends=True):
        if any(k in line for k in ("camera:", "images:", "pose:", "source:", "targets:")):
            continue
        keep.append(line)
    text = "".join(keep).replace("ground_truth:\n", "ground_truth:\n  source: file\n  file: truth.csv\n")
    odo = head(SAMPLE / "robots/1/odometry.csv", 10)
    truth = "t,robot,x,y,heading\n0,1,0,0,0\n0.2,1,0.1,0,0.01\n0,2,0,1.5,0\n0.2,2,0.1,1.5,0\n"
    return archive([("run.yaml", text), ("odometry.csv", odo), ("odometry2.csv", odo), ("truth.csv", truth)])


def velocity_run():
    text = """run:
  dt: 0.2
  steps: 3
ground_truth:
  source: file
  file: truth.csv
robots:
  - id: 1
    odometry: odometry.csv
    odometry_type: velocity
    k_wheel: 1e-4
    k_yaw: 1e-4
    gyro: gyro.csv
    visual_odometry: vo.csv
"""
    odo = "t,v,omega\n0,0.1,0\n0.2,0.1,0.05\n0.4,0.1,0\n0.6,0,0\n"
    gyro = "t,omega_z\n0,0\n0.2,0.05\n0.4,0\n"
    vo = "t0,t1,x,y,theta,var_x,var_y,var_theta\n0,0.2,0.02,0,0,1e-4,1e-4,1e-4\n"
    truth = "t,robot,x,y,z,qw,qx,qy,qz\n0,1,0,0,0,1,0,0,0\n0.4,1,0.04,0,0,1,0,0,0\n"
    return archive([("run.yaml", text), ("odometry.csv", odo), ("gyro.csv", gyro), ("vo.csv", vo), ("truth.csv", truth)])


# fuzz_config's readers, by the input's first byte: the four sections, then the estimators in
# registry order (estimate/registry.cpp).
READERS = ["study", "simulate", "recorded_run", "noise", "dr", "drpgo", "drpgo-cov", "depgo", "rpgo", "epgo", "iekf",
           "mrpt", "dmap", "dmap-approx", "ekf", "ci-ekf", "sci-ekf"]


def configs():
    files = {}
    for p in sorted((ROOT / "configs").rglob("*.yaml")):
        files[p.relative_to(ROOT / "configs").as_posix().replace("/", "_")] = p.read_text()
    for p in sorted((DATA / "study").glob("*.yaml")):
        files["test_" + p.name] = p.read_text()
    files["noise.yaml"] = "noise:\n  k_wheel: 1e-4\n  k_yaw: 1e-4\n  robot_range_sigma: 0.05\n"
    out = {}
    for name, text in files.items():
        sections = set(re.findall(r"^([A-Za-z][\w-]*)(?:@[\w-]+)?:", text, re.M))
        for i, reader in enumerate(READERS):
            if reader in sections:
                out[f"{name}.{reader}"] = bytes([i]) + text.encode()
    return out


# Hand-made g2o graphs (tests/datasets/test_g2o_io.cpp): ids out of order, FIX, other tags.
G2O_INFO = " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 4 0 0 4 0 4"
G2O_SE3 = ("# 3-D\nVERTEX_SE3:QUAT 10 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 3 1 0 0 0 0 0.0998 0.995\n"
           "VERTEX_SE3:QUAT 7 2 0.5 0 0 0 0 1\nVERTEX_TRACKXYZ 100 1 2 3\n"
           "EDGE_SE3:QUAT 10 3 1 0 0 0 0 0.0998 0.995" + G2O_INFO + "\n"
           "EDGE_SE3:QUAT 3 7 1 0.5 0 0 0 -0.0998 0.995" + G2O_INFO + "\nFIX 10\n")
G2O_SE2 = ("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 1.5\nVERTEX_SE2 2 1 1 3\n"
           "EDGE_SE2 0 1 1 0 1.5 1 0.1 0.2 2 0.3 3\nEDGE_SE2 1 2 1 0 1.5 10 0 0 10 0 100\n")

SEEDS = {
    "measurement_set": {
        "tiny": measurement_set(DATA / "tiny"),
        "pose_cov": measurement_set(DATA / "golden/process/measurements/pose"),
        "bearing_cov": measurement_set(DATA / "golden/process/measurements/bearing"),
        "distance_cov": measurement_set(DATA / "golden/process/measurements/distance"),
        "mrclam_landmarks": measurement_set(DATA / "golden/sets/mrclam"),
        "orientation": measurement_set(DATA / "golden/sets/orientation"),
    },
    "estimates": {
        "dr": head(DATA / "golden/process/estimates/dr.csv"),
        "truth": head(DATA / "tiny/truth.csv"),
        "with_cov": estimates_with_cov(),
    },
    "config": configs(),
    "run": {"sample_ticks": run_yaml(), "velocity": velocity_run()},
    "camera": {"opencv": (SAMPLE / "calib/onboard_cam.yaml").read_text(),
               "overhead": (SAMPLE / "calib/overhead_cam.yaml").read_text(), "ros": ROS_CAMERA},
    "targets": {"sample": head(SAMPLE / "calib/targets.yaml", 40)},
    "overhead": {"sample": (SAMPLE / "calib/overhead.yaml").read_text()},
    "image_list": {"robot1": head(SAMPLE / "robots/1/images.csv"), "overhead": head(SAMPLE / "overhead/images.csv")},
    "mrclam": {"excerpt": mrclam(DATA / "mrclam_excerpt", 25), "quirks": mrclam(DATA / "mrclam_quirks", 25)},
    "g2o": {"se3": G2O_SE3, "se2": G2O_SE2},
}

for target, seeds in SEEDS.items():
    d = HERE / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    for old in d.iterdir():
        if not old.name.startswith("finding_"):  # inputs that found a bug stay (docs/testing.md)
            old.unlink()
    for name, text in seeds.items():
        if isinstance(text, bytes):
            (d / name).write_bytes(text)
        else:
            (d / name).write_text(text)
    print(f"{target}: {len(seeds)} seeds")
