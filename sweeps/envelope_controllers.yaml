# The cutting envelope for each controller: 7 diameters x 6 approach speeds x ESO-NFTSM, MPC, PID
# (126 runs). Run: skyprune sweep sweeps/envelope_controllers.yaml -j 2, then
# scripts/plot_envelope.py out/sweep/envelope_controllers/results.csv envelope.png
base: ../scenarios/paper_cut_45mm.yaml
seed: 1
grid:
  controller.type: [nftsm, mpc, pid]
  branch.diameter_m: [0.01, 0.02, 0.03, 0.04, 0.045, 0.055, 0.07]
  mission.approach_speed_mps: [0.01, 0.015, 0.03, 0.06, 0.1, 0.2]
