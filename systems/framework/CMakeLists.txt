dac_add_library(framework
  SOURCES
    context.cpp
    dependency_ticket.cpp
    diagram.cpp
    diagram_builder.cpp
    option_fields.cpp
    event.cpp
    event_engine.cpp
    input_port.cpp
    internal/context_builder.cpp
    leaf_system.cpp
    output_port.cpp
    system.cpp
    value.cpp
  DEPS Eigen3::Eigen)
