// The city model as a Wavefront OBJ (issue 4, step 5): opens in Blender, MeshLab, CloudCompare.
#include <cstdio>
#include <sstream>

#include "planemap/atomic_file.hpp"
#include "planemap/city_map.hpp"

namespace planemap {

void write_regions_obj(const std::filesystem::path& file, const RegionsDocument& document) {
  std::ostringstream out;
  out.precision(10);  // georeferenced coordinates keep millimetres
  out << "# planemap city model (" << document.frame << " frame): " << document.regions.size()
      << " regions, one object per region, its convex pieces as faces\n";
  std::size_t next_vertex = 1;  // OBJ indices start at 1
  for (const PlanarRegion& region : document.regions) {
    const std::vector<Polygon3d> outline{region.boundary};
    const auto& polygons = region.convex_polygons.empty() ? outline : region.convex_polygons;
    out << "o region_" << region.id << "_" << region.kind << "\n";
    for (const Polygon3d& polygon : polygons) {
      if (polygon.size() < 3) continue;
      for (const auto& v : polygon) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
      out << "f";
      for (std::size_t k = 0; k < polygon.size(); ++k) out << ' ' << next_vertex + k;
      out << "\n";
      next_vertex += polygon.size();
    }
  }
  write_text_file_atomically(file, out.str());
}

}  // namespace planemap
