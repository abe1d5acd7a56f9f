foreach(name wendland_kernel point_cloud point_cloud_io spatial_hash_grid brute_force_index
             kd_tree_index implicit_field field_grid motion_predictor blended_motion_predictor rigid_point_fit)
  dac_add_test(test_${name} SOURCES ${name}_test.cpp LIBS dac::constraints LABELS constraints)
endforeach()
foreach(name metaball_field point_cloud_source marker_template_source surface_motion_predictor
             cloud_motion_predictor
             uncertainty_margin phantom_dynamics
             sampled_cloud_sensor clearance_sensor)
  dac_add_test(test_${name} SOURCES ${name}_test.cpp
               LIBS dac::constraint_blocks dac::primitives dac::analysis LABELS constraints)
endforeach()
