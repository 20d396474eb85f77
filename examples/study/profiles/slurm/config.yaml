# An example Snakemake 7 profile for a SLURM cluster (not run on a cluster here:
# see ../../README.md). Use it from the study folder:
#   snakemake -s /path/to/examples/study/Snakefile --profile /path/to/examples/study/profiles/slurm
# Each job is one sbatch submission; Snakemake itself runs on the login node and
# waits for the jobs. Adapt the partition, account and limits to your cluster.
cluster: >-
  mkdir -p results/logs/slurm &&
  sbatch --parsable
  --job-name=metrack-{rule}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=results/logs/slurm/{rule}-%j.out
# How Snakemake learns that a job ended (also one SLURM killed), and stops jobs on Ctrl-C.
cluster-status: ../../scripts/slurm_status.py
cluster-cancel: scancel
# Jobs in the queue at once (hundreds of recordings: many at a time).
jobs: 200
# Cores of a single job at most (calibrate asks for calibrate_threads).
cores: 8
# Every rule's default request: 2 GB, 30 minutes (sbatch --time in minutes).
# Raise them per rule: snakemake ... --set-resources calibrate:mem_mb=16000 calibrate:runtime=240
default-resources:
  - mem_mb=2000
  - runtime=30
# The shared file system may show a job's outputs late on the submitting host.
latency-wait: 60
# Resubmit a job that failed (a node lost) once.
restart-times: 1
# The summary and the "all" target run on the submitting host (localrules).
local-cores: 1
keep-going: true
printshellcmds: true
