# The paper cut in a 2 m/s wind gusting by 1 m/s at 0.5 Hz across the approach.
name: cut_wind_gusts
description: "The paper cut in a 2 m/s wind gusting by 1 m/s at 0.5 Hz across the approach."
duration_s: 12.0
seed: 1
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
disturbance:
  wind:
    velocity_mps: [0.0, 2.0, 0.0]
    gust_amplitude_mps: [0.5, 1.0, 0.0]
    gust_frequency_hz: 0.5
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
  max_cutting_abs_roll_deg: 2.0
  max_cutting_abs_pitch_deg: 2.0
