dac_add_example(dac_lwr_deploy SOURCES lwr_deploy.cpp
                LIBS dac_example_cli dac::experiments dac::diagrams dac::realtime)
# The browser viewer (--viewer) when the build has it (DAC_WITH_VIEWER).
target_compile_definitions(dac_lwr_deploy PRIVATE
  DAC_LWR_DEPLOY_WITH_VIEWER=$<IF:$<TARGET_EXISTS:dac_viewer_server>,1,0>)
