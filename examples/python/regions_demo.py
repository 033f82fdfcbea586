"""Simulate the stairs, extract planar regions and plot their convex polygons (top view) to a PNG."""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import planemap

sim = planemap.simulate("stairs", sensor="spinning", seed=1, num_scans=2)
pipeline = planemap.RegionPipeline()
for scan in sim.scans:
    result = pipeline.update(scan.cloud)
points, labels = sim.scans[-1].points, result.labels
fig, ax = plt.subplots(figsize=(7, 6))
ax.scatter(points[:, 0], points[:, 1], s=0.2, c=labels, cmap="tab20", vmin=-1)
for region in result.regions:
    for polygon in region.convex_polygons:
        ax.fill(polygon[:, 0], polygon[:, 1], alpha=0.35, edgecolor="k", linewidth=0.5)
ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]", title=f"{len(result.regions)} planar regions")
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "regions_demo.png", dpi=120)
