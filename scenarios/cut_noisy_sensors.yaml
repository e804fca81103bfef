# The paper cut with five times the sensor noise and bias.
name: cut_noisy_sensors
description: "The paper cut with five times the sensor noise and bias."
duration_s: 12.0
seed: 1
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
  cut_success: false
  cut_failure: bind         # meant to fail: five-fold noise shakes the blade in its kerf past the clearance
