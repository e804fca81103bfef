# The sine references of paper_sine under disturbance torques: steps on each axis and a sine
# (the paper's simulation section, third case). Torques in the body frame, N m.
name: paper_disturbance
description: Sine references under torque steps on all three axes and a 1 Hz roll/pitch torque sine.
duration_s: 8.0
seed: 1
robot: ../assets/robots/pruner.yaml
physics:
  rate_hz: 1000
controller:
  type: nftsm
  rate_hz: 500
mission:
  type: tracking
  hover_point_m: [0.0, 0.0, 20.0]
initial:
  position_m: [0.0, 0.0, 20.0]
reference:
  roll:  {type: sine, amplitude_rad: 0.15, frequency_hz: 0.5, fade_in_s: 1.0}
  pitch: {type: sine, amplitude_rad: 0.15, frequency_hz: 0.4, fade_in_s: 1.0}
  yaw:   {type: sine, amplitude_rad: 0.2, frequency_hz: 0.25, fade_in_s: 1.0}
disturbance:
  torque_steps:
    - {start_s: 2.5, torque_Nm: [4.0, 0.0, 0.0]}
    - {start_s: 3.5, torque_Nm: [0.0, -5.0, 0.0]}
    - {start_s: 4.5, end_s: 6.5, torque_Nm: [0.0, 0.0, 0.8]}
  torque_sines:
    - {start_s: 5.0, amplitude_Nm: [3.0, 3.0, 0.0], frequency_hz: 1.0}
checks:
  exit_status: completed
  max_eso_rms_error_radps2: 2.0   # the torque steps are instantaneous, the estimate takes ~0.1 s
  max_rms_roll_error_deg: 0.5
  max_rms_pitch_error_deg: 0.5
