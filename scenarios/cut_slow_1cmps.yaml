# A 4.5 cm branch fed at 1 cm/s. The ducts only push: the airframe, once moving, coasts into the
# branch at ~2 cm/s and the cut feeds at 1.5-2 cm/s (seen in the telemetry), not 1.
name: cut_slow_1cmps
description: "A 4.5 cm branch fed at 1 cm/s (the ducts cannot brake: it coasts in at ~2 cm/s)."
duration_s: 16.0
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
  approach_speed_mps: 0.01
  standoff_m: 0.05
checks:
  exit_status: completed
  cut_success: true
  cut_failure: none
  max_cutting_abs_roll_deg: 2.0
  max_cutting_abs_pitch_deg: 2.0
