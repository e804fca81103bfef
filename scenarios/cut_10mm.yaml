# A 1 cm twig at 3 cm/s: the smallest branch of the envelope.
name: cut_10mm
description: "A 1 cm twig at 3 cm/s: the smallest branch of the envelope."
duration_s: 12.0
seed: 1
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
branch:
  diameter_m: 0.01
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
