# A branch leaning 25 deg towards the robot, cut from its compression side: the kerf closes on the blade.
name: cut_pinch
description: "A branch leaning 25 deg towards the robot, cut from its compression side: the kerf closes on the blade."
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
  lean_deg: -25.0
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
  cut_failure: pinch
