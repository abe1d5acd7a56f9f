# The LWR phantom experiment (dac_lwr_phantom, §IV.B) under what a real setup changes: the
# tracker's latency, noise and lost frames, a faster or larger phantom motion, the operator's push
# force, and a simulated arm that is not the controller's model (Simbody's dynamics, mass and
# inertia errors, torque noise, joint friction, command jitter). 500 Latin-hypercube points x 2
# seeds = 1000 runs. Each run is the first 6.2 s of the flagship's hand path: the approach, the
# engage (about 4 s) and the push 2 cm into the surface (4 s to 6 s, saturating at max_force).
# A run fails when the tool goes through the TRUE surface (min_signed_clearance_m < 0).
#
#   dac_campaign examples/campaigns/robustness.yaml --out out/campaigns   (see README.md here)
name: robustness
scenario: lwr_phantom
base:
  run: {duration: 6.2, integrator: rk3}   # see README.md here: rk3 suits the plant effects
  compensation: {model: constant_acceleration}  # the latency compensation (the default where latency > 0)
parameters:
  sensor.latency: {range: [0.0, 0.15]}          # s (the paper's tracker: a few ms)
  sensor.noise_sigma: {range: [0.0, 0.001]}     # m per coordinate of each sensed point
  sensor.frame_dropout: {range: [0.0, 0.3]}     # probability a 40 Hz frame is lost
  actuator.amplitude: {range: [0.005, 0.02]}    # m (the paper's: 0.01)
  actuator.frequency_hz: {range: [0.2, 0.9]}    # Hz (the paper's: 0.45)
  hand.max_force: {range: [10.0, 40.0]}         # N, the push (the paper's: up to 20)
  plant.dynamics: {values: [nominal, nominal, nominal, nominal, nominal, nominal, nominal, simbody]}  # 1 in 8 on Simbody
  plant.mass_percent: {range: [0.0, 10.0]}
  plant.inertia_percent: {range: [0.0, 10.0]}
  plant.torque_noise_sigma: {range: [0.0, 0.2]}  # N m, every joint
  plant.coulomb_friction: {range: [0.0, 0.3]}    # N m, every joint
  plant.period_jitter: {range: [0.0, 0.0002]}    # s, of the 1 ms controller period
design: {type: latin_hypercube, points: 500}
seeds: 2
seed: 2026
metrics: [min_signed_clearance_m, min_clearance_m, penetration, time_inside_s, first_engage_s,
          level_set_rms_engaged, max_abs_torque_nm, realtime_factor]
failure: {metric: min_signed_clearance_m, below: 0.0}
worst: 5
map: [sensor.latency, hand.max_force]   # the failure map: where does the clearance reach zero?
