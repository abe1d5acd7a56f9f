dac_add_library(primitives
  SOURCES
    adder.cpp
    argument_checks.cpp
    constant_vector_source.cpp
    demultiplexer.cpp
    gain.cpp
    gaussian_noise_source.cpp
    integrator.cpp
    jittered_hold.cpp
    multiplexer.cpp
    pass_through.cpp
    saturation.cpp
    sine.cpp
    trajectory_source.cpp
    vector_logger.cpp
    zero_order_hold.cpp
  DEPS dac::framework)
