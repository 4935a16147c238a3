"""Baselines the thesis compares state-action maps with: value functions (plain, tile-coded,
interpolated; Sec. 2.4) acted on by Monte Carlo look-ahead, and tree-structured maps."""
