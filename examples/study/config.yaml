# metrack study workflow settings (examples/study/Snakefile). Every key can also be
# given on the command line: snakemake ... --config study_dir=/data/centre-2 method=paper-gd
# or in a file of your own: --configfile my-study.yaml (overrides this one).

# The metrack binary: a path, or a name looked up on PATH.
metrack: metrack

# The study folder: recordings/<name>/raw.wav and recordings/<name>/reference.tsv
# (the layout `metrack simulate --out recordings/<name>` writes), and the rig.
# Relative paths are relative to Snakemake's working directory (--directory).
study_dir: .

# The study's rig.json, relative to study_dir (or absolute). One rig per study:
# a rig.json inside a recording's folder is not read.
rig: rig.json

# Only these recordings (names of recordings/ folders); empty: every one found.
recordings: []

# Recordings that train the calibration; empty: those whose name starts with "train".
# Every other recording is validated.
train: []

# Calibration: lm (Levenberg-Marquardt) or paper-gd (the paper's gradient descent).
method: lm
# Range in metres for calibrate and evaluate (metrack's --max-distance).
max_distance: 0.6
# calibrate --align: none, auto (estimate each reference's clock offset) or seconds.
# evaluate takes the references as they are.
align: none
# Pairs trained in parallel by calibrate (at most the cores Snakemake is given).
calibrate_threads: 8

# Session metadata: the task of every recording, and each recording's subject
# (default: the recording's name). BIDS labels are their letters and digits.
task: walk
subjects: {}

# Exports. The gait CSV and the report analyse walking (gait recordings); the report
# (PDF) needs a metrack built with Qt.
gait_csv: true
report: true
bids_name: metrack study
bids_authors: []
