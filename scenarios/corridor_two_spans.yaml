# Clearing a corridor where the line turns: the tree of corridor_small_tree under the corner of two
# spans that meet at about 135 degrees 1.5 m north of the trunk. A branch intrudes when any span's
# clearance holds it.
name: corridor_two_spans
description: "A generated tree under the corner of two spans: 4 of its 7 intruding branches cut, the others reported (no route, within a stub)."
duration_s: 900.0
seed: 1
robot:
  file: ../assets/robots/pruner.yaml
  power:
    battery_capacity_Wh: 40.0      # a small pack: the corridor takes two sorties
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
tree:
  trunk_base_m: [0.0, 0.0, 0.0]
  limb_length_m: 0.6
  generator:
    species: eucalyptus
    trunk_height_m: 9.0
    trunk_diameter_m: 0.10
    branches: 10
    height_range_m: [2.0, 6.5]
    azimuths_deg: [-180.0, 180.0]
    elevations_deg: [92.0, 102.0]     # leaning 2-12 deg towards the trunk, away from the robot
    seed: 5
power_line:
  points_m: [[-12.0, -2.0, 9.0], [0.0, 1.5, 9.0], [10.0, -4.0, 9.0]]
  clearance_m: 0.5
corridor:
  clearance_m: 2.8
  cut_margin_m: 0.2
  stub_m: 0.1
cutting:
  species_file: ../assets/wood_species.yaml
initial:
  position_m: [0.0, -5.0, 2.5]
  yaw_rad: 1.5707963
mission:
  type: clear_corridor
  approach_speed_mps: 0.03
  standoff_m: 0.05
  transit_speed_mps: 0.5
  transit_margin_m: 0.1
  battery_swaps: 2
  swap_time_s: 60.0
checks:
  exit_status: completed
  # corridor_clear does not hold here, and is not checked: of 7 intruding branches 4 are cut; two
  # standing 3 cm apart leave the robot no clear route to either, and the clearance reaches within
  # a stub of the seventh's base (summary.corridor says which; README, "not finished").
  pieces_clear_of_line: true
  min_line_distance_m: 0.5
