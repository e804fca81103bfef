# The paper's cut (paper_cut_45mm) flown with the blade's spin axis tilted 20 deg about x_B: the kerf
# is cut inclined across the branch and the main cutting force has a part along z_B (docs/model.md,
# "Tilted blades"). Everything else the same: stand-off hover, spin-up, advance on the ducts, cut,
# back off, hover.
name: cut_tilted_blade
description: blade tilted 20 deg about x_B; 4.5 cm eucalyptus branch, 3 cm/s approach, ESO-NFTSM, step switch after a 0.05 s contact lag.
duration_s: 12.0
seed: 1
robot:
  file: ../assets/robots/pruner.yaml
  saw:
    spin_axis_B: [0.0, -0.3420201433, 0.9396926208]   # 20 deg about +x_B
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
  approach_speed_mps: 0.03
  standoff_m: 0.05
checks:
  exit_status: completed
  cut_success: true
  cut_failure: none
  max_cut_duration_s: 1.65
  max_cutting_abs_roll_deg: 2.0
  max_cutting_abs_pitch_deg: 2.0
