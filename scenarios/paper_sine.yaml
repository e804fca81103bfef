# Periodic attitude references, no disturbance (the paper's simulation section, second case).
name: paper_sine
description: Sinusoidal roll, pitch and yaw references from level hover, no disturbance.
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
checks:
  exit_status: completed
  max_eso_rms_error_radps2: 1.0   # no disturbance: noise and coupling only
  max_rms_roll_error_deg: 0.5
  max_rms_pitch_error_deg: 0.5
