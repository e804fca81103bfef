# Clearing a corridor with a limb the saw cannot take: corridor_small_tree's tree with a listed
# 6.5 cm limb (5.5 cm where it would be cut, beyond the blade's 47 mm reach past its flange)
# growing up towards the line. The plan reports it (beyond_saw_depth) and does not fly to it;
# the other intruding branches are cut, and
# corridor_clear is expected to fail.
name: corridor_thick_limb
description: "The small tree with a 6.5 cm limb reaching into the clearance: the limb is reported (beyond the saw), the rest cut, corridor_clear fails as it must."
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
  branches:                         # listed and generated branches mix: this one is branch 0
    - {diameter_m: 0.065, tip_diameter_m: 0.05, species: eucalyptus, height_m: 5.0, azimuth_deg: -120.0, lean_deg: 5.0, length_m: 3.5}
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
  points_m: [[-15.0, 1.5, 9.0], [15.0, 1.5, 9.0]]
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
  corridor_clear: false           # the limb stays in the clearance
  pieces_clear_of_line: true
  min_line_distance_m: 0.5
