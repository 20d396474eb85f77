"""Reads a calibration set with h5py as another lab's tool would, and checks
the layout docs/user/formats/calibration-set-format.md documents.

usage: check_calibration_set.py SET.h5 CALIBRATION.json [FILE ...]
Each FILE is a recording's file that the set must name, with its SHA-256.
Prints "ok <recordings> <pairs> <frames>" or one line saying what is wrong,
and exits non-zero then.
"""
import hashlib
import json
import os
import sys

import h5py


def fail(message):
    print("FAIL " + message)
    sys.exit(1)


def main():
    path, calibration = sys.argv[1], sys.argv[2]
    f = h5py.File(path, "r")
    fmt = f.attrs["format"]
    fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
    if fmt != "metrack-calibration-set/1":
        fail("format is %r" % fmt)
    for key in ("software_version", "created_utc", "operator", "method", "max_distance_m",
                "rig_fingerprint"):
        if key not in f.attrs:
            fail("root attribute %s missing" % key)
    cal_text = f["calibration_json"][()]
    cal_text = cal_text.decode() if isinstance(cal_text, bytes) else cal_text
    with open(calibration) as c:
        if c.read() != cal_text:
            fail("/calibration_json differs from " + calibration)
    cal = json.loads(cal_text)
    rig_text = f["rig_json"][()]
    json.loads(rig_text.decode() if isinstance(rig_text, bytes) else rig_text)
    meta = f["set_json"][()]
    meta = json.loads(meta.decode() if isinstance(meta, bytes) else meta)
    if meta["method"] != cal["method"]:
        fail("set_json method %s, calibration %s" % (meta["method"], cal["method"]))
    for pair in cal["pairs"]:
        if f["phases_rad"][pair].shape != (3, 3):
            fail("phases_rad/%s shape %s" % (pair, f["phases_rad"][pair].shape))
        if len(f["cost_curves_m2"][pair]) < 1:
            fail("cost_curves_m2/%s empty" % pair)
    named = set()
    for rec in meta["recordings"]:
        named.add((rec["file_name"], rec["sha256"]))
        named.add((rec["reference_file"], rec["reference_sha256"]))
    for name in sys.argv[3:]:
        with open(name, "rb") as data:
            digest = hashlib.sha256(data.read()).hexdigest()
        if (os.path.basename(name), digest) not in named:
            fail("no recording names %s with its SHA-256 %s" % (name, digest))
    frames = 0
    pairs = 0
    groups = sorted(f["recordings"].keys())
    if len(groups) != len(meta["recordings"]):
        fail("%d recording groups, set_json lists %d" % (len(groups), len(meta["recordings"])))
    for index, rec in zip(groups, meta["recordings"]):
        g = f["recordings"][index]
        if rec["role"] not in ("training", "validation"):
            fail("role %r" % rec["role"])
        for key in ("file_name", "sha256", "duration_s", "subject", "task", "reference_offset_s",
                    "alignment"):
            if key not in rec:
                fail("recording %s: %s missing" % (index, key))
        for p in rec["pairs"]:
            pg = g["pairs"][p["name"]]
            n = pg["time_s"].shape[0]
            if n != p["frames"]:
                fail("%s/%s: %d frames, set_json %d" % (index, p["name"], n, p["frames"]))
            if pg["z"].shape != (n, 3, 3, 2) or pg["valid"].shape != (n,) or \
                    pg["reference_m"].shape != (n,):
                fail("%s/%s: shapes %s %s %s" % (index, p["name"], pg["z"].shape,
                                                 pg["valid"].shape, pg["reference_m"].shape))
            if pg["valid"].dtype != "uint8" or pg["z"].dtype != "float64":
                fail("%s/%s: dtypes" % (index, p["name"]))
            frames += n
            pairs += 1
    for row in meta["results"]:
        for key in ("role", "recording", "pair", "count", "mae_before_m", "mae_after_m"):
            if key not in row:
                fail("results row without " + key)
    print("ok %d %d %d" % (len(groups), pairs, frames))


main()
