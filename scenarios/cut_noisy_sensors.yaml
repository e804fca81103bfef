# The paper cut with five times the sensor noise and bias. Over seeds 1-20 the cut snaps through in
# 14, binds in 5 and misses the branch in 1, alike at 1 and 2 kHz physics: the noise shakes the
# blade in its kerf, and where it passes the side clearance the blade binds. Seed 2 is the lowest
# whose outcome is the same at every accepted physics rate (500 Hz to 10 kHz): it cuts through,
# its attitude still inside the paper's bounds. cut_bind_gust is the bind.
name: cut_noisy_sensors
description: "The paper cut with five times the sensor noise and bias: it still cuts through (14 of 20 seeds)."
duration_s: 12.0
seed: 2
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
sensors:
  gyro: {noise_std_radps: 0.01, bias_std_radps: 0.005}
  attitude: {noise_std_rad: 0.0025}
  position: {noise_std_m: 0.025, velocity_noise_std_mps: 0.05}
branch:
  diameter_m: 0.045
  species: eucalyptus
  lean_deg: 10.0
  cut_height_m: 0.5
  base_m: [1.5, 0.0, 2.0]
cutting:
  species_file: ../assets/wood_species.yaml
mission:
  type: cut
  approach_speed_mps: 0.03
  standoff_m: 0.05
checks:
  exit_status: completed
  cut_success: true
  cut_failure: none
  max_cut_duration_s: 1.65          # as the paper cut's
  max_cutting_abs_roll_deg: 2.0
  max_cutting_abs_pitch_deg: 2.0
