dac_add_example(dac_lwr_phantom SOURCES lwr_phantom.cpp LIBS dac_example_cli)
