# The branch is 12 cm to the side of where the mission believes it is: the blade passes it by.
name: cut_missed
description: "The branch is 12 cm to the side of where the mission believes it is: the blade passes it by."
duration_s: 12.0
seed: 1
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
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
  branch_position_error_m: [0.0, 0.12, 0.0]
checks:
  exit_status: completed
  cut_success: false
  cut_failure: missed
