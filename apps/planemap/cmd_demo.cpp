// The quick start's main job: the planar-region pipeline on the built-in default scene (stairs beside
// a cinder-block field) seen by the head LIDAR: regions JSON, labels, PLYs, a picture, ground truth.

#include <iostream>

#include "cli.hpp"
#include "planemap/io.hpp"
#include "planemap/regions.hpp"
#include "planemap/render.hpp"
#include "planemap/simulate.hpp"
#include "planemap/viewer.hpp"

namespace planemap::cli {

void add_demo_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("demo", "Run the main job on the built-in default scene");
  static std::filesystem::path output = "demo";
  static int scans = 4;
  command->add_option("-o,--output", output, "Output directory (created)")->capture_default_str();
  command->add_option("--scans", scans, "Sweeps of the standing head LIDAR accumulated in the map")->capture_default_str();
  command->footer(
      "Examples:\n"
      "  planemap demo -o demo                  # demo/regions.json, labels.bin, regions.ply, scan.ply, demo.png\n"
      "  planemap demo --config my.yaml -o demo # with the simulation/render sections of my.yaml");
  command->callback([&context] {
    const auto start = std::chrono::steady_clock::now();
    ensure_directory(output);
    SimulationConfig simulation_config = context.config.simulation;
    simulation_config.num_scans = scans;
    const Simulation simulation = simulate(simulation_config);
    const double simulate_ms = elapsed_ms(start);
    write_simulation(output, simulation);
    std::vector<PointCloud> clouds;
    for (const auto& scan : simulation.scans) clouds.push_back(scan.cloud);
    const PointCloud& cloud = clouds.back();
    // The paper's bounding-box filter: the terrain in front of the robot, not the whole horizon.
    PlanarRegionConfig regions_config = context.config.regions;
    if (!regions_config.use_box_filter) {
      regions_config.use_box_filter = true;
      const Eigen::AlignedBox3d terrain = simulation.truth.terrain_bounds(0.5);
      regions_config.box.min_corner = terrain.min();
      regions_config.box.max_corner = terrain.max();
    }
    PlanarRegionPipeline pipeline(regions_config);
    const PlanarRegionSequenceResult run = update_sequence(pipeline, clouds);
    const std::vector<std::int32_t> last_labels(run.labels.end() - static_cast<std::ptrdiff_t>(cloud.size()), run.labels.end());
    write_regions(output / "regions.json", run.last.document);
    write_labels(output / "labels.bin", run.labels);
    write_regions_ply(output / "regions.ply", run.last.document);
    write_cloud(output / "scan.ply", cloud);
    write_png(output / "demo.png", render_regions(cloud, last_labels, run.last.document, regions_config, context.config.render));
    // The viewer page next to the JSON: every sweep coloured by region, the regions' polygons.
    const std::filesystem::path viewer_file = output / "viewer.html";
    if (viewer_page_available()) {
      ViewerScene scene;
      scene.title = "planemap demo: " + std::string(to_string(simulation.config.scene));
      auto begin = run.labels.begin();  // labels of all sweeps, one after the other
      for (std::size_t i = 0; i < clouds.size(); ++i) {
        const auto end = begin + static_cast<std::ptrdiff_t>(clouds[i].size());
        add_viewer_cloud(scene, clouds[i], "sweep " + std::to_string(i), std::vector<std::int32_t>(begin, end));
        begin = end;
      }
      scene.regions.push_back({"regions.json", run.last.document});
      write_viewer_html(viewer_file, scene);
    }
    if (context.quiet) return;
    std::cout << "planemap demo: scene '" << to_string(simulation.config.scene) << "' seen by the "
              << to_string(simulation.config.sensor) << " sensor\n"
              << "  scans:       " << clouds.size() << " x (" << cloud.width << " x " << cloud.height << "), "
              << cloud.count_finite() << " returns in the last (" << static_cast<int>(simulate_ms) << " ms to simulate)\n"
              << "  truth:       " << simulation.truth.faces.size() << " planar faces, "
              << simulation.truth.objects.size() << " non-planar objects\n"
              << "  wrote:       " << (output / "regions.json").string() << ", labels.bin, regions.ply, scan.ply,"
              << " scan_000000.pcd, ground_truth.json, demo.png\n";
    print_regions_summary(run.last, clouds.size(), cloud.size() * clouds.size());
    if (viewer_page_available()) {
      std::cout << "  viewer:      " << viewer_file.string() << " (open it in a browser)\n";
    } else {
      std::cout << "  viewer:      not written: this planemap was built without the viewer page (npm ci in viewer/)\n";
    }
    std::cout
              << "  total:       " << static_cast<int>(elapsed_ms(start)) << " ms\n";
  });
}

}  // namespace planemap::cli
