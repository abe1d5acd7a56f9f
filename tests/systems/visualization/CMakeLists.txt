# The viewer's core: the surface extraction and the URDF visuals (dac::visualization alone), the
# Visualizer block and its channel under the Simulator, the feed's JSON messages.
# Only in a build with the viewer (DAC_WITH_VIEWER).
if(NOT TARGET dac_visualization)
  return()
endif()
find_package(nlohmann_json REQUIRED)
dac_add_test(test_level_surface SOURCES level_surface_test.cpp LIBS dac::visualization)
dac_add_test(test_robot_visuals SOURCES robot_visuals_test.cpp LIBS dac::visualization)
dac_add_test(test_visualizer_channel SOURCES visualizer_channel_test.cpp LIBS dac::visualization)
dac_add_test(test_visualizer SOURCES visualizer_test.cpp LIBS dac::visualization dac::analysis)
dac_add_test(test_add_visualizer SOURCES add_visualizer_test.cpp LIBS dac::visualization dac::analysis)
dac_add_test(test_viewer_feed SOURCES viewer_feed_test.cpp
             LIBS dac::visualization dac::analysis nlohmann_json::nlohmann_json)
# Counts heap allocations (replaces operator new and malloc): a binary of its own, run by the
# RealtimeExecutor (dac::realtime, built under hardware/).
if(TARGET dac_realtime)
  dac_add_test(test_visualizer_allocation SOURCES visualizer_allocation_test.cpp
               LIBS dac::visualization dac::realtime)
endif()

# The web half: ViewerServer, ReplayRecorder and both in headless Chromium.
include(viewer_server_tests.cmake)
