dac_add_library(analysis
  SOURCES simulator.cpp simulator_config.cpp
  DEPS dac::framework ${DAC_SUNDIALS_TARGETS})

# dac::campaign_engine — how a study's runs are executed, whatever they run: the local thread
# pool, the run result's one-line JSON (the journal's format), the journal, the output folder's
# lock and the statistics of the table (campaign/). The scenario side is dac::campaigns
# (diagrams/campaign).
find_package(nlohmann_json REQUIRED)
dac_add_library(campaign_engine
  SOURCES campaign/run_result.cpp campaign/local_engine.cpp campaign/journal.cpp
          campaign/folder_lock.cpp campaign/statistics.cpp
  DEPS nlohmann_json::nlohmann_json Threads::Threads)

# dac::campaign_mpi — the same runs over the ranks of `mpirun -n N` or `srun` (MakeMpiEngine):
# with MPI found (Debian: libopenmpi-dev); without it MakeMpiEngine says so when launched that way.
find_package(MPI COMPONENTS C)
set(DAC_WITH_MPI ${MPI_C_FOUND} CACHE INTERNAL "dac::campaign_mpi uses MPI")
dac_add_library(campaign_mpi SOURCES campaign/mpi_engine.cpp DEPS dac::campaign_engine)
# MPI by its library files rather than the MPI::MPI_C target: a consumer of the installed package
# then needs no find_package(MPI), which asks for the C language a C++ project may not enable.
if(MPI_C_FOUND)
  target_include_directories(dac_campaign_mpi SYSTEM PRIVATE ${MPI_C_INCLUDE_DIRS})
  target_link_libraries(dac_campaign_mpi PRIVATE ${MPI_C_LIBRARIES})
  target_compile_definitions(dac_campaign_mpi PRIVATE DAC_HAVE_MPI=1)
endif()
