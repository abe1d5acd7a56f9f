# dac_constraints — pure math of the metaball constraint field (paper §III.A, eqs. 1–3): point
# clouds and their loaders, the Wendland kernel, spatial indices and the implicit field.
# dac_constraints knows nothing of the systems framework or of Simbody.
find_package(nanoflann REQUIRED)
find_package(assimp REQUIRED)

dac_add_library(constraints
  SOURCES
    point_cloud.cpp
    point_cloud_io.cpp
    wendland_kernel.cpp
    spatial_hash_grid.cpp
    brute_force_index.cpp
    kd_tree_index.cpp
    implicit_field.cpp
    field_grid.cpp
    blended_motion_predictor.cpp
    motion_predictor.cpp
    rigid_point_fit.cpp
  DEPS Eigen3::Eigen nanoflann::nanoflann dac::framework
  PRIVATE_DEPS assimp::assimp)

# dac_constraint_blocks — the systems-framework blocks on top of the math above (paper §III.A,
# §III.D): MetaballField, point-cloud sources, the gel phantom, the sampled range sensor and the
# tool's clearance to the true surface.
dac_add_library(constraint_blocks
  SOURCES
    metaball_field.cpp
    point_cloud_source.cpp
    marker_template_source.cpp
    surface_motion_predictor.cpp
    cloud_motion_predictor.cpp
    uncertainty_margin.cpp
    phantom_dynamics.cpp
    sampled_cloud_sensor.cpp
    clearance_sensor.cpp
  DEPS dac::constraints dac::framework)
