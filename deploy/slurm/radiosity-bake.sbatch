#!/bin/sh
# One bake as a plain Slurm batch job, without the service: put the scene on the shared
# filesystem and submit with its paths as arguments (no text is pasted into this script):
#   sbatch --mem=8G --time=120 deploy/slurm/radiosity-bake.sbatch /shared/scenes/building.glb /shared/bakes/building
# `radiosity serve --executor slurm` submits the same kind of job for every upload (see docs/http-api.md, "Running jobs").
#SBATCH --job-name=radiosity-bake
#SBATCH --cpus-per-task=8
#SBATCH --requeue
#SBATCH --output=%x-%j.log
set -eu
exec radiosity bake "$1" --out "$2" --threads "${SLURM_CPUS_PER_TASK:-0}"
