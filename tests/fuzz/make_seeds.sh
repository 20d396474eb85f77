#!/usr/bin/env bash
# Regenerates the seed corpora in tests/fuzz/corpus/<name>/ (tests/fuzz/README.md).
#
#   bash tests/fuzz/make_seeds.sh [METRACK_CLI (default build-helper/app/metrack)]
#
# Valid inputs come from the CLI (simulate, process, record); the near-valid
# variants (a key missing, a wrong type, n/a, CRLF, truncated, empty) are
# derived from them here. Needs python3, a C++ compiler with libsndfile (the
# audio variants) and /usr/bin/python3 with h5py (python3-h5py, the session
# variants). Overwrites the files it writes; never deletes other seeds.
# Session files carry their creation time, so they differ byte-wise per run.
#
# A variant that crashes a reader today must not go into corpus/ (ctest
# replays it): move it to tests/fuzz/pending/<name>/.
set -euo pipefail
cd "$(dirname "$0")/../.."
cli=$(realpath "${1:-build-helper/app/metrack}")
[ -x "$cli" ] || { echo "make_seeds: $cli: no metrack CLI (build it first)" >&2; exit 1; }
out=$PWD/tests/fuzz/corpus
for n in rig calibration reference distances audio session characterization_session calibration_set session_exports; do mkdir -p "$out/$n"; done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$cli" simulate --scenario gait --duration 0.2 --out "$work/sim" >/dev/null 2>&1
"$cli" simulate --scenario gait --duration 0.2 --rig-phases --out "$work/sim-phases" >/dev/null 2>&1
"$cli" process --rig "$work/sim/rig.json" --audio "$work/sim/raw.wav" --out "$work/d.tsv" >/dev/null 2>&1
"$cli" record --device sim --fast --duration 0.05 --no-raw --out "$work/s.h5" >/dev/null 2>&1
# 0.03 s of raw samples make a 119 KB file; 0.012 s (one frame) 58 KB.
"$cli" record --device sim --fast --duration 0.012 --out "$work/s-raw.h5" >/dev/null 2>&1
# A recording killed while running (real time): HDF5's "open for writing" flag
# stays set, so the reader takes its SWMR fallback (recovered()).
"$cli" record --device sim --duration 5 --no-raw --out "$work/killed.h5" >/dev/null 2>&1 &
pid=$!
sleep 0.6
kill -9 "$pid"
{ wait "$pid"; } 2>/dev/null || true

# --- rig, calibration, reference, distances: text variants -------------------
python3 - "$work" "$out" <<'EOF'
import copy, json, sys
work, out = sys.argv[1], sys.argv[2]

def put(name, path, data):
    if isinstance(data, str):
        data = data.encode()
    with open(f"{out}/{name}/{path}", "wb") as f:
        f.write(data)

def crlf(text):
    return text.replace("\r\n", "\n").replace("\n", "\r\n")

# rig
text = open(f"{work}/sim/rig.json").read()
rig = json.loads(text)
put("rig", "valid.json", text)
put("rig", "valid-carrier-phases.json", open(f"{work}/sim-phases/rig.json").read())
put("rig", "valid-crlf.json", crlf(text))
put("rig", "valid-compact.json", json.dumps(rig, separators=(",", ":")))
def rig_variant(path, edit):
    r = copy.deepcopy(rig)
    edit(r)
    put("rig", path, json.dumps(r, indent=1))
rig_variant("unknown-keys.json", lambda r: r.update(comment="kept", extra={"a": [1, None]}))
rig_variant("missing-sample-rate.json", lambda r: r.pop("sample_rate_hz"))
rig_variant("frame-size-string.json", lambda r: r.update(frame_size="512"))
rig_variant("frame-size-float.json", lambda r: r.update(frame_size=512.5))
rig_variant("wrong-format.json", lambda r: r.update(format="metrack-rig/2"))
rig_variant("axis-w.json", lambda r: r["actuators"][0]["coils"][1].update(axis="w"))
rig_variant("duplicate-channel.json",
            lambda r: r["sensors"][1]["elements"][0].update(input_channel=0))
rig_variant("no-sensors.json", lambda r: r.update(sensors=[]))
rig_variant("sensors-object.json", lambda r: r.update(sensors={}))
rig_variant("element-null.json", lambda r: r["sensors"][0]["elements"].__setitem__(0, None))
rig_variant("phase-string.json",
            lambda r: r["sensors"][0]["elements"][0].update(carrier_phase_deg=[0, "a", 0]))
rig_variant("negative-shunt.json", lambda r: r.update(shunt_ohm=-1))
# Numeric extremes: inside JSON, outside every plausible range (core/plausible_range.h).
def element(r, s=0, i=0):
    return r["sensors"][s]["elements"][i]
rig_variant("bandwidth-1e-300.json", lambda r: element(r, 1, 2).update(bandwidth_hz=1e-300))
rig_variant("bandwidth-denormal.json", lambda r: element(r, 0, 1).update(bandwidth_hz=5e-324))
rig_variant("center-frequency-1e-300.json",
            lambda r: element(r, 2, 0).update(center_frequency_hz=1e-300))
rig_variant("sensitivity-1e308.json", lambda r: element(r, 3, 2).update(sensitivity_v_per_t=1e308))
rig_variant("moment-1e29.json",
            lambda r: r["actuators"][0]["coils"][1].update(moment_per_ampere_m2=1e29))
rig_variant("carrier-denormal.json",
            lambda r: r["actuators"][1]["coils"][2].update(frequency_hz=5e-324))
rig_variant("shunt-1e308.json", lambda r: r.update(shunt_ohm=1e308))
rig_variant("input-full-scale-1e308.json", lambda r: r.update(input_full_scale_v=1e308))
rig_variant("frame-size-1.json", lambda r: r.update(frame_size=1))
rig_variant("phase-1e308.json",
            lambda r: element(r).update(carrier_phase_deg=[0, 0, 1e308, 0, 0, 0]))
# JSON depth: the bound (256) is accepted inside an unknown key, one more is refused.
def nest(depth):
    return json.loads("[" * depth + "]" * depth)
rig_variant("depth-256.json", lambda r: r.update(extra=nest(255)))
rig_variant("depth-257.json", lambda r: r.update(extra=nest(256)))
put("rig", "truncated.json", text[: len(text) // 2])
put("rig", "array.json", "[]")
put("rig", "empty.json", "")

# calibration (hand-written: metrack calibrate is too slow for 0.2 s of data)
pairs = [f"A{a}-S{s}" for a in range(2) for s in range(4)]
def pair_record(i):
    w = []
    for k in range(3):
        for r in range(3):
            for c in range(3):
                w.append((1.0 if r == c else 0.0) + 0.001 * (i + 1) * (k - 1) + 0.0001 * (3 * r + c))
    return {"weights": w,
            "phase_deg": [[round(10.5 * i + 3 * e + j, 6) for j in range(3)] for e in range(3)],
            "train_mae_m": {"before": 0.0123, "after": 0.0021},
            "train_samples": 1200, "iterations": 2000, "stop_reason": "max iterations"}
cal = {"format": "metrack-calibration/1", "method": "paper-gd", "max_distance_m": 0.6,
       "training": ["gait-a.wav:gait-a.tsv"],
       "pairs": {p: pair_record(i) for i, p in enumerate(pairs)}}
ctext = json.dumps(cal, indent=2) + "\n"
put("calibration", "valid.json", ctext)
put("calibration", "valid-crlf.json", crlf(ctext))
def cal_variant(path, edit, indent=None):
    c = copy.deepcopy(cal)
    edit(c)
    put("calibration", path, json.dumps(c, indent=indent))
cal_variant("one-pair.json", lambda c: c.update(pairs={"A0-S0": c["pairs"]["A0-S0"]}), 1)
cal_variant("lm-with-fingerprint.json",
            lambda c: c.update(method="lm", rig_fingerprint="0123456789abcdef"))
def drop_optional(c):
    for k in ("method", "max_distance_m", "training"):
        c.pop(k)
    for p in c["pairs"].values():
        for k in ("train_mae_m", "train_samples", "iterations", "stop_reason"):
            p.pop(k)
cal_variant("no-optional-keys.json", drop_optional)
cal_variant("unknown-pair.json", lambda c: c["pairs"].update({"A7-S9": c["pairs"]["A0-S0"]}))
cal_variant("missing-weights.json", lambda c: c["pairs"]["A0-S1"].pop("weights"))
cal_variant("weights-26.json", lambda c: c["pairs"]["A0-S1"]["weights"].pop())
cal_variant("weight-string.json", lambda c: c["pairs"]["A1-S0"]["weights"].__setitem__(4, "1"))
cal_variant("phase-2x3.json", lambda c: c["pairs"]["A0-S2"]["phase_deg"].pop())
cal_variant("phase-row-short.json", lambda c: c["pairs"]["A0-S2"]["phase_deg"][1].pop())
cal_variant("wrong-format.json", lambda c: c.update(format="metrack-rig/1"))
cal_variant("format-number.json", lambda c: c.update(format=1))
cal_variant("no-pairs.json", lambda c: c.pop("pairs"))
cal_variant("pairs-array.json", lambda c: c.update(pairs=[]))
cal_variant("pair-not-object.json", lambda c: c["pairs"].update({"A0-S3": [1, 2, 3]}))
cal_variant("training-mixed.json", lambda c: c.update(training=["a", 1, None]))
# Numeric extremes and degenerate weight blocks (docs/user/formats/formats.md).
for v, name in ((0, "0"), (1e-300, "1e-300"), (1e300, "1e300")):
    cal_variant(f"weights-all-{name}.json",
                lambda c, v=v: c["pairs"]["A0-S1"].update(weights=[v] * 27))
cal_variant("weights-rank-2.json", lambda c: c["pairs"]["A1-S2"]["weights"].__setitem__(13, 0.0))
cal_variant("phase-1e308.json", lambda c: c["pairs"]["A0-S2"]["phase_deg"][1].__setitem__(2, 1e308))
cal_variant("max-distance-1e308.json", lambda c: c.update(max_distance_m=1e308))
cal_variant("depth-257.json",
            lambda c: c.update(notes=json.loads('{"a":' * 257 + "1" + "}" * 257)))
put("calibration", "truncated.json", ctext[: len(ctext) // 3])
put("calibration", "empty.json", "")

# reference
lines = open(f"{work}/sim/reference.tsv").read().splitlines()
def tsv(rows):
    return "\n".join(rows) + "\n"
put("reference", "valid.tsv", tsv(lines))
put("reference", "valid-crlf.tsv", crlf(tsv(lines[:8])))
put("reference", "valid-no-trailing-newline.tsv", "\n".join(lines[:4]))
def cells(line):
    return line.split("\t")
hdr = cells(lines[0])
def with_cell(row, col, value):
    c = cells(row)
    c[col] = value
    return "\t".join(c)
put("reference", "na-values.tsv", tsv([lines[0], with_cell(lines[1], 1, "n/a"),
                                      with_cell(with_cell(lines[2], 5, "n/a"), 9, "n/a"), lines[3]]))
put("reference", "positions-only.tsv",
    tsv(["\t".join(c[:19]) for c in map(cells, lines[:6])]))
put("reference", "missing-z.tsv", tsv(["\t".join(c[:3]) for c in map(cells, lines[:4])]))
put("reference", "time-not-first.tsv",
    tsv(["\t".join(c[1:4] + c[:1]) for c in map(cells, lines[:4])]))
put("reference", "time-decreasing.tsv", tsv([lines[0], lines[2], lines[1]]))
put("reference", "time-na.tsv", tsv([lines[0], with_cell(lines[1], 0, "n/a"), lines[2]]))
put("reference", "nan-spelled.tsv", tsv([lines[0], with_cell(lines[1], 2, "nan"), lines[2]]))
put("reference", "not-a-number.tsv", tsv([lines[0], with_cell(lines[1], 2, "1.2.3"), lines[2]]))
put("reference", "short-row.tsv", tsv([lines[0], lines[1], "\t".join(cells(lines[2])[:-1])]))
put("reference", "one-sample.tsv", tsv(lines[:2]))
put("reference", "blank-lines.tsv", tsv([lines[0], "", lines[1], "\r", lines[2]]))
put("reference", "header-only.tsv", tsv(lines[:1]))
put("reference", "empty.tsv", "")

# distances
dl = open(f"{work}/d.tsv").read().splitlines()
put("distances", "valid.tsv", tsv(dl))
put("distances", "valid-crlf.tsv", crlf(tsv(dl[:5])))
put("distances", "na-values.tsv", tsv([dl[0], with_cell(dl[1], 1, "n/a"), with_cell(dl[2], 8, "n/a")]))
put("distances", "header-only.tsv", tsv(dl[:1]))
put("distances", "no-pairs.tsv", "time_s\n0.1\n0.2\n")
put("distances", "missing-time.tsv", tsv(["\t".join(c[1:]) for c in map(cells, dl[:3])]))
put("distances", "short-row.tsv", tsv([dl[0], "\t".join(cells(dl[1])[:-2])]))
put("distances", "long-row.tsv", tsv([dl[0], dl[1] + "\t0.5"]))
put("distances", "not-a-number.tsv", tsv([dl[0], with_cell(dl[1], 3, "0.4m")]))
put("distances", "inf-spelled.tsv", tsv([dl[0], with_cell(dl[1], 3, "inf")]))
put("distances", "blank-lines.tsv", tsv([dl[0], "", dl[1], "\r", dl[2]]))
put("distances", "empty.tsv", "")
EOF

# --- audio: libsndfile writes every container it reads -----------------------
cat >"$work/audio_seeds.cpp" <<'EOF'
// Reads the simulated raw.wav and writes small files in several containers.
#include <sndfile.h>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

static std::vector<float> in;
static int in_channels = 0;

static void write(const std::string& path, int format, int channels, int frames) {
  SF_INFO info{};
  info.samplerate = 48000;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (!f) { std::fprintf(stderr, "%s: %s\n", path.c_str(), sf_strerror(nullptr)); std::exit(1); }
  std::vector<float> buf(static_cast<size_t>(frames) * channels);
  for (int i = 0; i < frames; ++i)
    for (int c = 0; c < channels; ++c) buf[i * channels + c] = in[i * in_channels + c % in_channels];
  if (sf_writef_float(f, buf.data(), frames) != frames) { std::fprintf(stderr, "%s: short\n", path.c_str()); std::exit(1); }
  sf_close(f);
}

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  SF_INFO info{};
  SNDFILE* f = sf_open(argv[1], SFM_READ, &info);
  if (!f) return 1;
  in_channels = info.channels;
  in.resize(static_cast<size_t>(info.frames) * info.channels);
  sf_readf_float(f, in.data(), info.frames);
  sf_close(f);
  const std::string d = argv[2];
  // The two the brief asks for: 18 channels as recorded (float32 is cut to
  // 1300 frames to stay under 100 KB; 16-bit PCM keeps 2100 frames).
  write(d + "/wav-float32-18ch.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 18, 1300);
  write(d + "/wav-pcm16-18ch.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 18, 2100);
  write(d + "/wavex-float32-18ch.wav", SF_FORMAT_WAVEX | SF_FORMAT_FLOAT, 18, 64);
  write(d + "/rf64-float32-4ch.wav", SF_FORMAT_RF64 | SF_FORMAT_FLOAT, 4, 256);
  write(d + "/w64-pcm24-2ch.w64", SF_FORMAT_W64 | SF_FORMAT_PCM_24, 2, 256);
  write(d + "/caf-float32-2ch.caf", SF_FORMAT_CAF | SF_FORMAT_FLOAT, 2, 256);
  write(d + "/aiff-pcm24-2ch.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_24, 2, 256);
  write(d + "/flac-pcm16-8ch.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 8, 1024);
  write(d + "/wav-double-1ch.wav", SF_FORMAT_WAV | SF_FORMAT_DOUBLE, 1, 128);
  write(d + "/wav-float32-18ch-0frames.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 18, 0);
  return 0;
}
EOF
c++ -O1 -o "$work/audio_seeds" "$work/audio_seeds.cpp" $(pkg-config --cflags --libs sndfile)
"$work/audio_seeds" "$work/sim/raw.wav" "$out/audio"
python3 - "$out/audio" <<'EOF'
import sys
d = sys.argv[1]
full = open(f"{d}/wav-float32-18ch.wav", "rb").read()
# The data chunk ends early: the header promises 1300 frames, 300 are there.
open(f"{d}/truncated-data.wav", "wb").write(full[:44 + 300 * 18 * 4 + 100])
open(f"{d}/header-only.wav", "wb").write(full[:44])
open(f"{d}/empty.wav", "wb").write(b"")
EOF

# --- session: as recorded, and damaged / foreign / other-version variants ----
cp "$work/s.h5" "$out/session/no-raw.h5"
cp "$work/s-raw.h5" "$out/session/raw-one-frame.h5"
cp "$work/killed.h5" "$out/session/killed-while-recording.h5"
/usr/bin/python3 - "$work" "$out/session" "$PWD/tests/fuzz" <<'EOF'
import sys
import h5py, numpy as np
work, d = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
import h5_variants
src = f"{work}/s.h5"
h5_variants.cut_copies(src, d, signature_only=True)
with h5py.File(f"{d}/foreign.h5", "w") as f:
    f.create_dataset("x", data=np.arange(4.0))
def variant(name, edit):
    h5_variants.variant(src, work, d, name, edit)
variant("format-v2.h5", lambda f: f.attrs.modify("format", "metrack-session/2"))
variant("no-format.h5", lambda f: f.attrs.__delitem__("format"))
variant("missing-time.h5", lambda f: f.__delitem__("frames/time_s"))
def reshape(f):
    del f["frames/distance_m"]
    f.create_dataset("frames/distance_m", data=np.zeros((5, 7)))
variant("distance-shape.h5", reshape)
variant("input-channels-int32.h5",
        lambda f: f.attrs.modify("input_channels", np.int32(18)))
EOF
# The classes of structured damage every session reader refuses by name
# (h5_class_variants.py); the exports target starts from a valid session and
# replays these seeds too (tests/fuzz/CMakeLists.txt).
/usr/bin/python3 tests/fuzz/h5_class_variants.py session "$work/s.h5" "$work/s-raw.h5" "$work" \
  "$out/session"
cp "$work/s.h5" "$out/session_exports/valid-no-raw.h5"
# --- characterization_session: as the writer makes them, and variants -------
seed_tool=$(dirname "$cli")/../tests/fuzz/fuzz_seed_characterization_session
[ -x "$seed_tool" ] || { echo "make_seeds: $seed_tool: not built" >&2; exit 1; }
"$seed_tool" "$work" >/dev/null
cp "$work/finished.h5" "$work/no-results.h5" "$out/characterization_session/"
cp "$out/session/no-raw.h5" "$out/characterization_session/acquisition-session.h5"
/usr/bin/python3 - "$work" "$out/characterization_session" "$PWD/tests/fuzz" <<'EOF'
import sys
import numpy as np
work, d = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
import h5_variants
src = f"{work}/finished.h5"
h5_variants.cut_copies(src, d)
def variant(name, edit):
    h5_variants.variant(src, work, d, name, edit)
variant("format-v2.h5", lambda f: f.attrs.modify("format", "metrack-characterization-session/2"))
variant("frames-wrong.h5", lambda f: f.attrs.modify("frames", np.int64(99999)))
def raw_float64(f):
    del f["raw/samples"]
    f.create_dataset("raw/samples", data=np.zeros((10, 2)))
variant("raw-float64.h5", raw_float64)
variant("no-setup.h5", lambda f: f.__delitem__("setup_json"))
EOF
/usr/bin/python3 tests/fuzz/h5_class_variants.py characterization_session "$work/finished.h5" \
  "$work" "$out/characterization_session"

# --- calibration_set: a real set (calibrate --set-out) and h5py variants ----
# (about 100 KB each: few variants; the fuzzer mutates the rest)
"$cli" simulate --scenario gait --duration 0.35 --out "$work/cs" >/dev/null 2>&1
"$cli" calibrate --rig "$work/cs/rig.json" --train "$work/cs/raw.wav:$work/cs/reference.tsv" \
  --method lm --out "$work/cs.json" --set-out "$out/calibration_set/valid.h5" --force >/dev/null 2>&1
/usr/bin/python3 - "$work" "$out/calibration_set" "$PWD/tests/fuzz" <<'EOF'
import json, sys
import numpy as np
work, d = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
import h5_variants
src = f"{d}/valid.h5"
h5_variants.cut_copies(src, d)
def variant(name, edit):
    h5_variants.variant(src, work, d, name, edit)
def set_json(f, edit):
    doc = json.loads(f["set_json"][()])
    edit(doc)
    del f["set_json"]
    f["set_json"] = json.dumps(doc)
variant("format-v2.h5", lambda f: f.attrs.modify("format", "metrack-calibration-set/2"))
def not_json(f):
    del f["set_json"]
    f["set_json"] = "{not json"
variant("set-json-broken.h5", not_json)
variant("frames-wrong.h5", lambda f: set_json(f, lambda doc: doc["recordings"][0]["pairs"][0].update(frames=7)))
def z_shape(f):
    g = f["recordings/000/pairs/A0-S0"]
    z = g["z"][()]
    del g["z"]
    g["z"] = z.reshape(z.shape[0], 9, 2)
variant("z-shape.h5", z_shape)
def z_int(f):
    g = f["recordings/000/pairs/A0-S1"]
    z = g["z"][()]
    del g["z"]
    g["z"] = (z * 1000).astype(np.int32)
variant("z-int32.h5", z_int)
def phase_nan(f):
    p = f["phases_rad/A0-S0"]
    v = p[()]
    v[1, 1] = np.nan
    p[...] = v
variant("phase-nan.h5", phase_nan)
EOF
/usr/bin/python3 tests/fuzz/h5_class_variants.py calibration_set "$out/calibration_set/valid.h5" \
  "$work" "$out/calibration_set"
echo "make_seeds: $(find "$out" -type f ! -name README.md | wc -l) files, $(du -sh "$out" | cut -f1)"
