# planemap preset: head-LIDAR scans of cinder-block terrain (../shared/data/legged_terrain/,
# Atlas's MultiSense SL during the DRC). Use: planemap regions SCAN.pcd --config config/legged-terrain.yaml
# Keys left out keep the defaults (`planemap config`), which are already the paper's settings for this
# sensor: 2 cm nodes, 2.5-cell growth radius, 20 deg additive angle.
#
# The one change, measured on tilted-steps.pcd (tests/pipeline/real_data_test.cpp, docs/BENCHMARKS.md):
# neighbouring block tops there are tilted ~13 deg against each other and meet at a common edge, so the
# low edge of a tilted top lies within 2 cm of a flat neighbour's plane and passes the 20 deg rule: with
# the default 2 cm the flat top's region took in a 10-16 cm strip of its tilted neighbour (16 % of its
# points off its block). Node means on a real block top lie within a few mm of its plane, so 1 cm still
# grows whole tops (every top stays one region) and keeps the neighbour out (2 % of its points off its block).
# Cost: a few more, smaller regions on uneven walls and clutter elsewhere in the scan (32 instead of 29
# on tilted-steps.pcd, 3 % less total area).
growing:
  max_plane_distance: 0.01  # additive rule: node mean to region plane [m] (default 0.02)
