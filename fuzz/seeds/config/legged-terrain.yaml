# planemap preset: head-LIDAR scans of cinder-block terrain (../shared/data/legged_terrain/, Atlas's
# MultiSense SL at the DRC). Use: planemap regions SCAN.pcd --config config/legged-terrain.yaml
# Keys left out keep the defaults (`planemap config`), which are already the paper's settings for this
# sensor: 2 cm nodes, 2.5-cell growth radius, 20 deg additive angle.
#
# The one change, measured on tilted-steps.pcd and terrain_med.pcd (tests/pipeline/real_data_test.cpp,
# docs/BENCHMARKS.md): neighbouring block tops there are tilted ~13-15 deg against each other and meet at
# a common edge, so the low edge of a tilted top lies within 2 cm of its neighbour's plane and passes the
# 20 deg rule. With the default 2 cm a flat top took in a 10-16 cm strip of its tilted neighbour (16 % of
# its points off its block) or the two merged into one region (depending on the region-growing revision),
# and on terrain_med 4-5 regions spanned two tops. Node means on a real block top lie within a few mm of
# its plane, so 1 cm still grows whole tops and keeps the neighbour out: one region per top on both files.
# Cost: a few more, smaller regions on walls and clutter elsewhere in the scans.
# Lowering max_normal_angle_deg to 10 instead also separated the tops but left fewer points of the
# steeper tops in their regions (66 % instead of 72 % on tilted-steps' top A).
growing:
  max_plane_distance: 0.01  # additive rule: node mean to region plane [m] (default 0.015)
