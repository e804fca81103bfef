# A coarse 4-tooth blade fed at 12 cm/s: each tooth takes more chip than its gullet carries.
name: cut_gullet_overload
description: "A coarse 4-tooth blade fed at 12 cm/s: each tooth takes more chip than its gullet carries."
duration_s: 12.0
seed: 1
robot:
  file: ../assets/robots/pruner.yaml
  saw: {teeth: 4}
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
  approach_speed_mps: 0.12
  standoff_m: 0.05
checks:
  exit_status: completed
  cut_success: false
  cut_failure: gullet_overload
