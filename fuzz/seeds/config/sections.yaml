# A few keys of several sections; the rest keep their defaults.
simulation:
  scene: stairs
  sensor: velodyne
  seed: 7
  num_scans: 2
  trajectory: true
growing:
  max_plane_distance: 0.02
render:
  width: 640
