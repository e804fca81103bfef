# The hexacopter (assets/robots/pruner_hex.yaml) loses rotor 1 (front right) entirely three
# quarters of the way through the cut (contact at 3.49 s, through at 4.70 s); a failure detector tells the
# allocation 0.1 s later, which then flies on the five others (the failed rotor's column scaled to
# zero). The cut's checks are the quadrotor's cut_rotor_fault's. Earlier in the cut (at two thirds,
# 4.3 s, included) the loss binds the blade (docs/results.md, "The hexacopter").
# The checks are for the rigid branch (the default). With physics.branch_bending: true the case sits
# at the bind threshold: the roll after the loss tilts the blade about 0.9 deg against a bind tilt of
# about 0.8 deg and the blade binds at 1 and 10 kHz, while it cuts on at 500 Hz (the rigid run peaks
# at 0.79 deg; docs/results.md, "Branches that bend").
name: cut_rotor_fault_hex
description: "Hexacopter: rotor 1 (front right) fails three quarters of the way through the cut; the allocation flies on five."
duration_s: 12.0
seed: 1
robot: ../assets/robots/pruner_hex.yaml
controller:
  type: nftsm
contact_detection:
  lag_s: 0.05
allocation_switching: step
disturbance:
  rotor_faults:
    - {rotor: 1, start_s: 4.4, thrust_scale: 0.0, detection_lag_s: 0.1}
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
checks:
  exit_status: completed
  cut_success: true
  cut_failure: none
  max_cutting_abs_roll_deg: 2.0
  max_cutting_abs_pitch_deg: 2.0
  # It keeps flying on five: attitude held over the whole run, yaw included (the ducts make the yaw
  # the five rotors cannot).
  max_abs_roll_deg: 3.0
  max_abs_pitch_deg: 8.0
  max_abs_yaw_error_deg: 5.0
