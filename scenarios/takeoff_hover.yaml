# Take off from the ground and hold a hover point: the outer position loop and the attitude
# stack together. The collective at hover must come out at m g.
name: takeoff_hover
description: Take off from rest on the skids, climb to 3 m and hold the point.
duration_s: 10.0
seed: 1
robot: ../assets/robots/pruner.yaml
controller:
  type: nftsm
mission:
  type: hover
  hover_point_m: [0.0, 0.0, 3.0]
initial:
  position_m: [0.0, 0.0, 0.0]
  on_ground: true
checks:
  exit_status: completed
  max_abs_roll_deg: 5.0
  max_abs_pitch_deg: 5.0
