# dac_campaign: robustness studies over the experiment scenarios (spec, design, engines,
# journal, outputs). dac_campaign_core is the library the tests link.
# Included as "examples/campaign/...", like common/ (examples/CMakeLists.txt).
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${DAC_EXAMPLES_INCLUDE_DIR}/examples/campaign SYMBOLIC)
add_library(dac_campaign_core STATIC spec.cpp design.cpp run_result.cpp local_engine.cpp
                                     statistics.cpp journal.cpp folder_lock.cpp scenario.cpp
                                     campaign.cpp)
target_link_libraries(dac_campaign_core PUBLIC dac_experiment_common Threads::Threads)
dac_set_warnings(dac_campaign_core)

dac_add_example(dac_campaign SOURCES main.cpp LIBS dac_campaign_core)
# The MPI engine (mpi_engine.h): with MPI found (Debian: libopenmpi-dev), dac_campaign runs across
# the ranks of `mpirun -n N` or `srun`; without it, MakeMpiEngine says so when launched that way.
find_package(MPI COMPONENTS C)
add_library(dac_campaign_mpi STATIC mpi_engine.cpp)
target_link_libraries(dac_campaign_mpi PUBLIC dac_campaign_core)
if(MPI_C_FOUND)
  target_link_libraries(dac_campaign_mpi PRIVATE MPI::MPI_C)
  target_compile_definitions(dac_campaign_mpi PRIVATE DAC_HAVE_MPI=1)
endif()
dac_set_warnings(dac_campaign_mpi)
target_link_libraries(dac_campaign PRIVATE dac_campaign_mpi)
target_compile_definitions(dac_campaign PRIVATE DAC_CAMPAIGN_WITH_MPI=1)
