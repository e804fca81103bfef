# Clearing a corridor over generated trees: corridor_small_tree with ten generator seeds (each
# another tree of the same allometry). results.csv tabulates, per tree, the intruding branches
# before and after, the cleared fraction, the batteries and the time and energy.
# Run: skyprune sweep sweeps/corridor_seeds.yaml -j 2
base: ../scenarios/corridor_small_tree.yaml
seed: 1
grid:
  tree.generator.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
