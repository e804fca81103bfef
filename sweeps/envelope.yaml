# The cutting envelope of the default robot: 7 diameters x 6 approach speeds at the paper's
# defaults (ESO-NFTSM). Run: skyprune sweep sweeps/envelope.yaml -j 2
# The same for the baselines: sweeps/envelope_controllers.yaml.
base: ../scenarios/paper_cut_45mm.yaml
seed: 1
grid:
  branch.diameter_m: [0.01, 0.02, 0.03, 0.04, 0.045, 0.055, 0.07]
  mission.approach_speed_mps: [0.01, 0.015, 0.03, 0.06, 0.1, 0.2]
