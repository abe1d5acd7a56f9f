dac_add_example(dac_lwr_deploy SOURCES lwr_deploy.cpp
                LIBS dac_example_cli dac::experiments dac::diagrams dac::realtime)
