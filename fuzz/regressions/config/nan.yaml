growing:
  max_plane_distance: .nan
