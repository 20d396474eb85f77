"""make_seeds.sh's structured HDF5 seeds: one edited copy of a valid file per
class of damage that the readers must refuse by name (docs/user/formats/
session-format.md, "What every reader checks"): datasets resized past what
the file stores, retyped, attributes out of range, names duplicated, JSON
datasets deeply nested or holding numeric extremes. Each function writes its
variants into the corpus folder d (edited in work first, h5_variants.variant).

    python3 h5_class_variants.py KIND SRC [RAW_SRC] WORK D
    (KIND: session, characterization_session, calibration_set)"""
import json
import sys

import numpy as np

import h5_variants


def _names(f):
    return [s.decode() if isinstance(s, bytes) else s for s in f.attrs["pair_names"]]


def _set_valid(f, frame, pair, value):
    d, r = f["frames/distance_m"], f["frames/reason"]
    x, y = d[frame], r[frame]
    x[pair], y[pair] = value, 0
    d[frame], r[frame] = x, y


def _replace_text(f, name, text):
    if name in f:
        del f[name]
    f[name] = text


def _rechunk(g, name, rows):
    """name recreated extensible (chunked) and resized to rows: the extent
    says rows, the file stores only the original chunks."""
    data = g[name][()]
    del g[name]
    g.create_dataset(name, data=data, maxshape=(None,) + data.shape[1:],
                     chunks=(max(1, min(64, data.shape[0])),) + data.shape[1:])
    g[name].resize(rows, axis=0)


def nested(depth, inner="1"):
    return "[" * depth + inner + "]" * depth


def session(src, raw_src, work, d):
    def variant(name, edit, source=src):
        h5_variants.variant(source, work, d, name, edit)

    # Sizes the file cannot hold.
    variant("raw-rows-1e12.h5", lambda f: f["raw/samples"].resize(10**12, axis=0), raw_src)
    variant("frames-rows-1e9.h5",
            lambda f: [f["frames/" + k].resize(10**9, axis=0) for k in f["frames"].keys()])
    variant("time-rows-1e12.h5", lambda f: f["frames/time_s"].resize(10**12, axis=0))
    variant("events-rows-1e12.h5",
            lambda f: [f["events/" + k].resize(10**12, axis=0) for k in ("time_s", "label")])
    # Retyped.
    def retype_time(f):
        t = f["frames/time_s"][()]
        del f["frames/time_s"]
        f.create_dataset("frames/time_s", data=(t * 1000).astype(np.int32), maxshape=(None,),
                         chunks=(32,))
    variant("time-int32.h5", retype_time)
    # Frame times.
    def time_at(i, v):
        def edit(f):
            t = f["frames/time_s"]
            t[i] = v if v is not None else t[i - 1]
        return edit
    variant("time-inf-last.h5", time_at(-1, np.inf))
    variant("time-nan.h5", time_at(1, np.nan))
    variant("time-repeated.h5", time_at(1, None))
    variant("time-1e308.h5", time_at(0, 1e308))
    # Distances marked valid that are no measurement.
    variant("distance-valid-negative.h5", lambda f: _set_valid(f, 0, 0, -0.2751))
    variant("distance-valid-nan.h5", lambda f: _set_valid(f, 1, 1, np.nan))
    variant("distance-valid-inf.h5", lambda f: _set_valid(f, 0, 2, np.inf))
    variant("distance-valid-1e308.h5", lambda f: _set_valid(f, 0, 3, 1e308))
    variant("reference-negative.h5",
            lambda f: f["frames/reference_distance_m"].__setitem__((0, 0), -1.0))
    # Names.
    def names(edit):
        def apply(f):
            n = _names(f)
            edit(n)
            f.attrs["pair_names"] = n
        return apply
    variant("pair-names-swapped.h5", names(lambda n: n.__setitem__(slice(0, 2), n[1::-1])))
    variant("pair-names-duplicated.h5", names(lambda n: n.__setitem__(1, n[0])))
    variant("pair-names-non-ascii.h5", names(lambda n: n.__setitem__(0, "A0-S\u00e9")))
    variant("pair-names-empty.h5", lambda f: f.attrs.__setitem__("pair_names", np.array([], dtype="S1")))
    # Root attributes out of range.
    for name, value in [("0", 0.0), ("negative", -48000.0), ("nan", np.nan), ("1e300", 1e300),
                        ("44100", 44100.0)]:
        variant(f"sample-rate-{name}.h5",
                lambda f, v=value: f.attrs.__setitem__("sample_rate_hz", np.float64(v)))
    for value in (0, 513, 10**12):
        variant(f"frame-size-{value}.h5",
                lambda f, v=value: f.attrs.__setitem__("frame_size", np.int64(v)))
    variant("input-channels-1e12.h5",
            lambda f: f.attrs.__setitem__("input_channels", np.int64(10**12)))
    variant("coil-count-negative.h5", lambda f: f.attrs.__setitem__("coil_count", np.int64(-6)))
    variant("estimator-bogus.h5", lambda f: f.attrs.__setitem__("estimator", "bogus"))
    # Events.
    def event(t):
        def edit(f):
            f["events/time_s"].resize(1, axis=0)
            f["events/label"].resize(1, axis=0)
            f["events/time_s"][0] = t
            f["events/label"][0] = b"step"
        return edit
    variant("event-time-nan.h5", event(np.nan))
    variant("event-time-inf.h5", event(-np.inf))
    # JSON datasets: broken, deeply nested (within what the parser takes),
    # numeric extremes.
    variant("rig-json-broken.h5", lambda f: _replace_text(f, "rig_json", '{"format": '))
    variant("rig-json-nested-1000.h5", lambda f: _replace_text(f, "rig_json", nested(1000)))
    def rig_number(key, value):
        def edit(f):
            rig = json.loads(f["rig_json"][()])
            rig[key] = value
            _replace_text(f, "rig_json", json.dumps(rig))
        return edit
    variant("rig-json-rate-1e308.h5", rig_number("sample_rate_hz", 1e308))
    variant("rig-json-rate-5e-324.h5", rig_number("sample_rate_hz", 5e-324))
    variant("rig-json-frame-size-513.h5", rig_number("frame_size", 513))
    variant("calibration-json-broken.h5",
            lambda f: _replace_text(f, "calibration_json", '{"format": "metrack-calibration/1"'))
    variant("calibration-json-empty-object.h5", lambda f: _replace_text(f, "calibration_json", "{}"))
    variant("calibration-json-nested-1000.h5",
            lambda f: _replace_text(f, "calibration_json", nested(1000, "{}")))


def characterization_session(src, work, d):
    def variant(name, edit):
        h5_variants.variant(src, work, d, name, edit)

    def raw_and_frames(f):
        f["raw/samples"].resize(10**12, axis=0)
        f.attrs.modify("frames", np.int64(10**12))
    variant("raw-rows-1e12.h5", raw_and_frames)
    variant("frames-attr-1e12.h5", lambda f: f.attrs.modify("frames", np.int64(10**12)))
    variant("setup-json-nested-1000.h5", lambda f: _replace_text(f, "setup_json", nested(1000)))
    def setup_number(key, value):
        def edit(f):
            doc = json.loads(f["setup_json"][()])
            doc[key] = value
            _replace_text(f, "setup_json", json.dumps(doc))
        return edit
    variant("setup-json-rate-1e308.h5", setup_number("sample_rate_hz", 1e308))


def calibration_set(src, work, d):
    def variant(name, edit):
        h5_variants.variant(src, work, d, name, edit)

    def phase(v):
        def edit(f):
            p = f["phases_rad/A0-S0"]
            x = p[()]
            x[0, 0] = v
            p[...] = x
        return edit
    variant("phase-1e308.h5", phase(1e308))
    variant("phase-deleted.h5", lambda f: f.__delitem__("phases_rad/A0-S1"))
    def reference_inf(f):
        r = f["recordings/000/pairs/A0-S0/reference_m"]
        x = r[()]
        x[0] = np.inf
        r[...] = x
    variant("reference-inf.h5", reference_inf)
    def time_repeated(f):
        t = f["recordings/000/pairs/A0-S0/time_s"]
        x = t[()]
        x[1] = x[0]
        t[...] = x
    variant("time-repeated.h5", time_repeated)
    variant("time-rows-1e12.h5",
            lambda f: _rechunk(f["recordings/000/pairs/A0-S0"], "time_s", 10**12))
    def drop_operator(f):
        doc = json.loads(f["set_json"][()])
        del doc["operator"]
        _replace_text(f, "set_json", json.dumps(doc))
    variant("set-json-no-operator.h5", drop_operator)
    variant("set-json-nested-1000.h5", lambda f: _replace_text(f, "set_json", nested(1000)))


if __name__ == "__main__":
    kind = sys.argv[1]
    if kind == "session":
        session(*sys.argv[2:6])
    elif kind == "characterization_session":
        characterization_session(*sys.argv[2:5])
    elif kind == "calibration_set":
        calibration_set(*sys.argv[2:5])
    else:
        sys.exit(f"h5_class_variants: unknown kind {kind}")
