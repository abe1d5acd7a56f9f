find_package(CLI11 REQUIRED)
dac_add_example(dac_krc_emulator SOURCES krc_emulator.cpp LIBS dac::hardware dac::diagrams CLI11::CLI11)
