"""Simulate the stairs, extract planar regions, plot their convex polygons (top view) to a PNG."""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import planemap

sim = planemap.simulate("stairs", sensor="spinning", seed=1, num_scans=2)
terrain = np.vstack([face.outline for face in sim.faces if face.id != 0])  # all but the ground plane
config = planemap.RegionConfig(use_box_filter=True)
config.box.min_corner, config.box.max_corner = tuple(terrain.min(0) - 0.3), tuple(terrain.max(0) + 0.3)
pipeline = planemap.RegionPipeline(config)
for scan in sim.scans:
    result = pipeline.update(scan.cloud)
points, labelled = sim.scans[-1].points, result.labels >= 0
fig, ax = plt.subplots(figsize=(8, 6))
ax.scatter(*points[labelled, :2].T, s=0.1, c=result.labels[labelled] % 20, cmap="tab20", vmin=0, vmax=19)
for region in result.regions:
    for polygon in region.convex_polygons:
        ax.fill(*polygon[:, :2].T, color=plt.cm.tab20(region.id % 20), alpha=0.5, edgecolor="k", linewidth=0.3)
ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]", title=f"{len(result.regions)} planar regions, convex polygons")
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "regions_demo.png", dpi=110, bbox_inches="tight")
