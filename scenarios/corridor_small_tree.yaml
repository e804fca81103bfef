# Clearing a line's corridor: a generated eucalyptus of 24 branches on 1 m limbs under a power line
# 1.5 m north of the trunk and 9 m up (11 of them intrude; some stand within a rotor's reach of
# another, and the robot comes at those turned from facing the trunk). Every branch whose wood
# comes within 3.2 m of the conductor is cut 0.2 m outside that clearance, the outermost first;
# the robot flies home for a fresh battery when the next target and the way home do not fit in
# what is left.
name: corridor_small_tree
description: "A generated tree beside one span: every branch inside the 3.2 m clearance cut, in sorties."
duration_s: 900.0
seed: 1
robot:
  file: ../assets/robots/pruner.yaml
  power:
    battery_capacity_Wh: 60.0      # a small pack: the corridor takes four sorties
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
tree:
  trunk_base_m: [0.0, 0.0, 0.0]
  limb_length_m: 1.0
  generator:
    species: eucalyptus
    trunk_height_m: 9.0
    trunk_diameter_m: 0.10
    branches: 24
    height_range_m: [2.0, 6.0]
    azimuths_deg: [-180.0, 180.0]
    elevations_deg: [92.0, 102.0]     # leaning 2-12 deg towards the trunk, away from the robot
    seed: 5
power_line:
  points_m: [[-15.0, 1.5, 9.0], [15.0, 1.5, 9.0]]
  clearance_m: 0.5
corridor:
  clearance_m: 3.2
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
  battery_swaps: 3
  swap_time_s: 60.0
checks:
  exit_status: completed
  corridor_clear: true
  pieces_clear_of_line: true
  min_line_distance_m: 0.5
