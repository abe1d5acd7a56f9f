find_package(CLI11 REQUIRED)
dac_add_example(dac_mass_spring SOURCES mass_spring.cpp LIBS dac::primitives dac::analysis
                dac::experiments CLI11::CLI11)
