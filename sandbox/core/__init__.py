"""The pure simulation: scenarios, the pymunk world, the paper's graph, coverage and reward, the env. No pygame, no agents."""
