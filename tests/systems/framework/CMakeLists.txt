foreach(name value context leaf_system input_port output_port diagram diagram_builder
            event_engine option_fields)
  dac_add_test(test_${name} SOURCES ${name}_test.cpp LIBS dac::framework)
endforeach()
