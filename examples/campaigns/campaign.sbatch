#!/bin/bash
# campaign.sbatch — one campaign as one Slurm job, its runs spread over the job's tasks (MPI ranks).
#
#   sbatch [--ntasks=N ...] examples/campaigns/campaign.sbatch SPEC OUT [dac_campaign options]
#
# Options given to sbatch override the #SBATCH lines below. DAC_CAMPAIGN names the program
# (default: dac_campaign on PATH); sbatch passes the submitting shell's environment to the job.
# --mpi=pmix: Debian's OpenMPI 4.1 talks to srun through PMIx only (it is built without Slurm's
# PMI-1/PMI-2 library, so --mpi=pmi2 and --mpi=none fail in MPI_Init).
# tests/examples/campaign/campaign_slurm_test.cpp submits this file as it is.
#SBATCH --job-name=dac_campaign
#SBATCH --ntasks=64
#SBATCH --output=dac_campaign-%j.out
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch campaign.sbatch SPEC OUT [dac_campaign options]" >&2
  exit 2
fi
spec="$1"
out="$2"
shift 2
srun --mpi=pmix "${DAC_CAMPAIGN:-dac_campaign}" "$spec" --out "$out" "$@"
