# dac::visualization — the viewer's core: the Visualizer block (copies a run's state into a
# lock-free channel from the real-time tick), the ViewerFeed thread (link poses, the constraint
# surface, JSON messages for sinks), AddVisualizer (the viewer attached to any diagram with the
# scene's outputs), the robot's URDF visuals and the level-surface extraction.
# dac::replay_codec — the replay's binary arrays (quantised, delta-coded, deflated, base64):
# zlib only, built with or without the viewer (the runs' snapshots.json uses it too).
find_package(ZLIB REQUIRED)
dac_add_library(replay_codec SOURCES replay_codec.cpp PRIVATE_DEPS ZLIB::ZLIB Threads::Threads)

# The rest is the viewer, an optional component (DAC_WITH_VIEWER).
if(NOT DAC_WITH_VIEWER)
  return()
endif()
find_package(assimp REQUIRED)
find_package(nlohmann_json REQUIRED)

dac_add_library(visualization
  SOURCES robot_visuals.cpp level_surface.cpp visualizer_channel.cpp visualizer.cpp
          viewer_feed.cpp add_visualizer.cpp
  DEPS Eigen3::Eigen dac::framework dac::constraints dac::constraint_blocks dac::primitives
       dac::multibody Threads::Threads
  PRIVATE_DEPS ${urdfdom_LIBRARIES} assimp::assimp nlohmann_json::nlohmann_json)
target_include_directories(dac_visualization SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})

# The web half: ViewerServer, ReplayRecorder and the page (dac::viewer_server).
include(viewer_server.cmake)
