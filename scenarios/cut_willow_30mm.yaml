# A 3 cm willow branch (MOR 33 MPa, softer and weaker than eucalyptus) at 3 cm/s.
name: cut_willow_30mm
description: "A 3 cm willow branch (MOR 33 MPa, softer and weaker than eucalyptus) at 3 cm/s."
duration_s: 12.0
seed: 1
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
branch:
  diameter_m: 0.03
  species: willow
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
