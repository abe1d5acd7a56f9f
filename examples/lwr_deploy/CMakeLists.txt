if(TARGET dac_diagrams AND TARGET dac_experiment_io)
  dac_add_example(dac_lwr_deploy SOURCES lwr_deploy.cpp
                  LIBS dac_experiment_io dac_example_common dac_viewer_attachment dac::diagrams
                       dac::realtime)
endif()
