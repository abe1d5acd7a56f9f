# What the example programs share: their command line (CLI11) and the error wrapper of main.
find_package(CLI11 REQUIRED)
add_library(dac_example_cli STATIC cli.cpp)
target_link_libraries(dac_example_cli PUBLIC CLI11::CLI11 dac::experiments)
target_include_directories(dac_example_cli PUBLIC ${DAC_EXAMPLES_INCLUDE_DIR})
dac_set_warnings(dac_example_cli)
