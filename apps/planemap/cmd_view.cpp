// planemap view: point clouds, regions, labels, meshes and trajectories in the browser, served on the
// loopback interface by an embedded HTTP server, or written as one self-contained HTML file.

#include <csignal>
#include <iostream>
#include <pthread.h>
#include <thread>
#include <unistd.h>

#include "cli.hpp"
#include "planemap/error.hpp"
#include "planemap/viewer.hpp"

#if PLANEMAP_HAVE_HTTPLIB
#include <httplib.h>
#endif

namespace planemap::cli {
namespace {

struct ViewOptions {
  std::vector<std::filesystem::path> inputs;
  int port = 0;  ///< 0: any free port.
  std::filesystem::path html;
  bool apply_poses = false;
};

std::string describe(const ViewerScene& scene) {
  std::size_t points = 0, regions = 0;
  for (const auto& cloud : scene.clouds) points += cloud.points.size();
  for (const auto& document : scene.regions) regions += document.document.regions.size();
  return std::to_string(points) + " points in " + std::to_string(scene.clouds.size()) + " cloud(s), " +
         std::to_string(regions) + " regions, " + std::to_string(scene.meshes.size()) + " mesh(es), " +
         std::to_string(scene.trajectories.size()) + " trajectory(ies)";
}

// Serves the page and the scene on 127.0.0.1 until SIGINT or SIGTERM.
void serve(const ViewerScene& scene, int port, bool quiet) {
#if PLANEMAP_HAVE_HTTPLIB
  const std::string page = viewer_html("", scene.title);  // fetches scene.json
  const std::string data = viewer_scene_json(scene);
  httplib::Server server;
  server.Get("/", [&page](const httplib::Request&, httplib::Response& response) {
    response.set_content(page, "text/html; charset=utf-8");
  });
  server.Get("/scene.json", [&data](const httplib::Request&, httplib::Response& response) {
    response.set_content(data, "application/json");
  });
  const int bound = port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", port) ? port : -1);
  if (bound < 0) throw OutputError("cannot listen on 127.0.0.1:" + std::to_string(port) + " (is the port in use?)");
  // The signals wait in this thread (sigwait), blocked in every other: the server's threads inherit the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::thread listener([&server] {
    server.listen_after_bind();
    ::kill(::getpid(), SIGTERM);  // wakes sigwait when listening stops on its own (harmless after stop())
  });
  if (!quiet) {
    std::cout << "planemap view: " << describe(scene) << "\n";
  }
  // The URL is printed even with --quiet: it is what the command is for.
  std::cout << "planemap view: serving http://127.0.0.1:" << bound << "/ (Ctrl-C to stop)" << std::endl;
  int received = 0;
  sigwait(&signals, &received);
  server.stop();
  listener.join();
  if (!quiet) std::cout << "planemap view: stopped" << std::endl;
#else
  (void)scene;
  (void)port;
  (void)quiet;
  throw Error("this planemap was built without cpp-httplib (Debian libcpp-httplib-dev): use --html FILE");
#endif
}

}  // namespace

void add_view_command(CLI::App& app, Context& context) {
  auto* command = app.add_subcommand("view", "Show clouds, regions, labels, meshes and trajectories in the browser");
  static ViewOptions options;
  command->add_option("PATH", options.inputs, "Inputs, each kind decided by its extension and content (below)")->required();
  command->add_option("--port", options.port, "Port on 127.0.0.1 (0: any free one, printed)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  command->add_option("--html", options.html, "Write one self-contained HTML file instead of serving (opens without a server)");
  command->add_flag("--apply-poses", options.apply_poses,
                    "Place each cloud with its pose from the poses file (clouds in their sensor frame, as `planemap city --poses`)");
  command->footer(
      "Inputs:\n"
      "  .pcd .xyz .csv .las, .bin (KITTI), .ply without faces, .txt not a poses file   point cloud\n"
      "  .json                                  regions (planemap.regions/1)\n"
      "  .labels .label, .bin whose name has 'label'   int32 region id per point: labels all clouds\n"
      "                                         together when the count is their total (NaN points counted,\n"
      "                                         as --labels-out writes them), else the first unlabelled cloud\n"
      "                                         of that size\n"
      "  .obj, .ply with faces                  mesh (city.obj, regions.ply, obstacle meshes)\n"
      "  .txt whose first line has 12 numbers   KITTI poses: a trajectory\n"
      "The page colours points by region / height / label, draws concave boundaries, convex pieces and\n"
      "normals, lists the regions (click one, or click it in the view, for its area and normal).\n"
      "Examples:\n"
      "  planemap view demo/regions.json demo/scan_00000*.pcd demo/labels.bin     # serves http://127.0.0.1:PORT/\n"
      "  planemap view --html regions.html regions.json scan.pcd labels.bin       # one file, opens offline\n"
      "  planemap view city/regions.json city/city.obj sim/street/poses.txt --port 8080\n"
      "  planemap view mixed_nav/navigable.json mixed_nav/obstacles.ply mixed/scan_000000.pcd");
  command->callback([&context] {
    ViewerLoadOptions load;
    load.apply_poses = options.apply_poses;
    const ViewerScene scene = load_viewer_scene(options.inputs, load);
    if (!viewer_page_available()) (void)viewer_html("");  // throws the message saying how to build the page
    if (options.html.empty()) {
      serve(scene, options.port, context.quiet);
      return;
    }
    write_viewer_html(options.html, scene);
    if (!context.quiet) std::cout << "planemap view: " << describe(scene) << "\n  wrote: " << options.html.string() << "\n";
  });
}

}  // namespace planemap::cli
