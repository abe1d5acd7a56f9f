# Tiny campaigns of dac::campaigns (its pieces: tests/diagrams/campaign,
# tests/systems/analysis/campaign).
dac_add_test(test_campaign SOURCES campaign_test.cpp LIBS dac::campaigns)
# The examples a worst config is rerun with (dac_lwr_phantom, dac_planar_known, dac_planar_unknown).
add_dependencies(test_campaign dac_lwr_phantom dac_planar_known dac_planar_unknown dac_campaign)

# dac_campaign killed with SIGKILL and resumed; and across a real `mpirun -n N`: the table, the
# engine (its probe program, with fault injection) and a bad spec on every rank; two campaigns
# on one folder (the lock, also under mpirun); under a one-node Slurm (srun, sbatch). Label mpi;
# the MPI cases skip in a build without MPI.
find_package(MPI COMPONENTS C)
set(_mpiexec "")
if(MPI_C_FOUND)
  set(_mpiexec "${MPIEXEC_EXECUTABLE}")
  add_executable(campaign_mpi_probe campaign_mpi_probe.cpp)
  dac_link_executable(campaign_mpi_probe dac::campaign_mpi MPI::MPI_C)
endif()
foreach(_t campaign_resume campaign_mpi campaign_lock campaign_slurm)
  dac_add_test(test_${_t} SOURCES ${_t}_test.cpp LIBS dac::campaigns LABELS mpi TIMEOUT 120)
  target_compile_definitions(test_${_t} PRIVATE DAC_MPIEXEC="${_mpiexec}")
  add_dependencies(test_${_t} dac_campaign)
endforeach()
if(MPI_C_FOUND)
  target_compile_definitions(test_campaign_mpi
                             PRIVATE DAC_CAMPAIGN_MPI_PROBE="$<TARGET_FILE:campaign_mpi_probe>")
  add_dependencies(test_campaign_mpi campaign_mpi_probe)
else()
  target_compile_definitions(test_campaign_mpi PRIVATE DAC_CAMPAIGN_MPI_PROBE="")
endif()

# A one-node Slurm cluster (munged, slurmctld, slurmd) started by the test: srun and sbatch of
# examples/campaigns/campaign.sbatch; skips without MPI or without Debian's Slurm packages.
target_compile_definitions(test_campaign_slurm PRIVATE
  DAC_CAMPAIGN_SBATCH="${PROJECT_SOURCE_DIR}/examples/campaigns/campaign.sbatch")

# The shipped study's spec stays valid as the scenario's keys change (every point is applied
# through the scenario's config reader; no run).
add_test(NAME campaign_robustness_spec_is_valid
         COMMAND dac_campaign ${PROJECT_SOURCE_DIR}/examples/campaigns/robustness.yaml --dry-run)
set_tests_properties(campaign_robustness_spec_is_valid PROPERTIES
                     PASS_REGULAR_EXPRESSION "1000 runs of dac_lwr_phantom")
