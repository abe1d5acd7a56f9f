foreach(block abstract_pass_through abstract_zero_order_hold adder constant_value_source
              constant_vector_source demultiplexer gain gaussian_noise_source integrator
              jittered_hold multiplexer pass_through
              saturation sine trajectory_source vector_logger zero_order_hold)
  dac_add_test(test_${block} SOURCES ${block}_test.cpp LIBS dac::primitives dac::analysis)
endforeach()
