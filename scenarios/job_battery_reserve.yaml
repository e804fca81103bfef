# The three-branch pruning job on a battery too small for all of it, with the check before each
# target. Three branches (2, 3.5 and 4.5 cm) of one eucalyptus, cut one after another, with a
# power line 3 m north of the trunk. Transit flights round the tree (ducts and saw off), then each
# branch as the paper's cut: stand-off hover, spin-up, advance at 3 cm/s on the ducts, cut, back off.
name: job_battery_reserve
description: "The three-branch job on a 35 Wh battery, 15 % kept in reserve: two branches cut, the third skipped, home with the reserve."
duration_s: 150.0
seed: 1
robot:
  file: ../assets/robots/pruner.yaml
  power:
    battery_capacity_Wh: 35.0      # the whole job needs ~33 Wh, and its reserve another 5
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
tree:
  trunk_base_m: [0.0, 0.0, 0.0]
  trunk_diameter_m: 0.3
  limb_length_m: 0.8
  branches:
    - {diameter_m: 0.02, species: eucalyptus, height_m: 2.0, azimuth_deg: 200.0, lean_deg: 10.0, cut_height_m: 0.4}
    - {diameter_m: 0.035, species: eucalyptus, height_m: 2.5, azimuth_deg: 270.0, lean_deg: 10.0, cut_height_m: 0.5}
    - {diameter_m: 0.045, species: eucalyptus, height_m: 3.0, azimuth_deg: 340.0, lean_deg: 10.0, cut_height_m: 0.5}
power_line:
  points_m: [[-15.0, 3.0, 5.0], [15.0, 3.0, 5.0]]
  clearance_m: 1.0
cutting:
  species_file: ../assets/wood_species.yaml
initial:
  position_m: [0.0, -5.0, 2.5]
  yaw_rad: 1.5707963
mission:
  type: pruning_job
  order: given
  approach_speed_mps: 0.03
  standoff_m: 0.05
  transit_speed_mps: 0.5
  battery_reserve_fraction: 0.15   # before each target: go on only if it and the way home leave 15 % (5.25 Wh)
checks:
  exit_status: completed            # home before the battery ran out
  all_targets_cut: false            # the third branch was skipped
  pieces_clear_of_line: true
  robot_clear_of_tree: true
  min_line_distance_m: 1.0
  max_energy_Wh: 29.75              # the capacity less its reserve
