# Hover, then fly a straight line at a set speed and hold its end point.
name: straight_path
description: From a 3 m hover, fly 6 m forward and 2 m left at 0.5 m/s, then hold.
duration_s: 20.0
seed: 1
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
mission:
  type: path
  hover_point_m: [0.0, 0.0, 3.0]
  path_end_m: [6.0, 2.0, 3.0]
  path_speed_mps: 0.5
  path_start_s: 2.0
initial:
  position_m: [0.0, 0.0, 3.0]
disturbance:
  wind:
    velocity_mps: [1.0, -0.5, 0.0]
    gust_amplitude_mps: [0.5, 0.5, 0.0]
    gust_frequency_hz: 0.3
checks:
  exit_status: completed
  max_abs_roll_deg: 10.0
  max_abs_pitch_deg: 10.0
