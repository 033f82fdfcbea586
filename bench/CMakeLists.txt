# Benchmarks (Release): bench/<name>_bench.cpp -> planemap_<name>_bench, linked to all of planemap.
# Peers (OctoMap, PCL, Open3D) are measured in the same process or the same script.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(planemap_${name} ${source})
  target_link_libraries(planemap_${name} PRIVATE planemap::core benchmark::benchmark octomap octomath)
  target_compile_definitions(planemap_${name} PRIVATE PLANEMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  planemap_set_warnings(planemap_${name})
endforeach()

# The eigen bench times an internal header (src/common) against Eigen's solver.
if(TARGET planemap_eigen_bench)
  target_include_directories(planemap_eigen_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
endif()

# The odometry bench measures KITTI residuals with a nanoflann k-d tree.
if(TARGET planemap_odometry_bench)
  target_link_libraries(planemap_odometry_bench PRIVATE nanoflann::nanoflann)
endif()

# The obstacle-mesh peer (CGAL's advancing-front reconstruction) is compiled into the navigable bench.
if(TARGET planemap_navigable_bench)
  target_link_libraries(planemap_navigable_bench PRIVATE CGAL::CGAL nanoflann::nanoflann)
endif()

# PCL peer of the planar-region pipeline (normals + RegionGrowing + ConvexHull), benchmarks and
# reference only: linked into planemap_planar_region_bench and planemap_peer_accuracy, never into
# the library. Only the components it uses are requested (Debian's full PCL config drags in VTK/Qt);
# PCL's imported targets are linked to these targets alone and its headers are SYSTEM includes, so
# our warnings-as-errors flags do not apply to them.
if(TARGET planemap_planar_region_bench)
  find_package(PCL 1.13 QUIET COMPONENTS common kdtree search features segmentation surface)
  if(PCL_FOUND)
    message(STATUS "planemap: PCL ${PCL_VERSION} found: building the PCL planar-regions peer")
    add_library(planemap_pcl_peer STATIC peers/pcl_planar_regions.cpp peers/pcl_greedy_projection.cpp)
    target_include_directories(planemap_pcl_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_include_directories(planemap_pcl_peer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(planemap_pcl_peer PUBLIC planemap::core
                          PRIVATE pcl_common pcl_kdtree pcl_search pcl_features pcl_segmentation pcl_surface
                                  pcl_sample_consensus pcl_filters)
    if(PCL_DEFINITIONS)
      separate_arguments(planemap_pcl_definitions UNIX_COMMAND "${PCL_DEFINITIONS}")
      target_compile_options(planemap_pcl_peer PRIVATE ${planemap_pcl_definitions})
    endif()
    planemap_set_warnings(planemap_pcl_peer)
    target_link_libraries(planemap_planar_region_bench PRIVATE planemap_pcl_peer)
    target_compile_definitions(planemap_planar_region_bench PRIVATE PLANEMAP_HAVE_PCL=1)
    # ... and the obstacle-mesh peer (pcl::GreedyProjectionTriangulation) of the navigable bench.
    if(TARGET planemap_navigable_bench)
      target_link_libraries(planemap_navigable_bench PRIVATE planemap_pcl_peer)
      target_compile_definitions(planemap_navigable_bench PRIVATE PLANEMAP_HAVE_PCL=1)
    endif()
    add_executable(planemap_peer_accuracy peers/peer_accuracy.cpp)
    target_link_libraries(planemap_peer_accuracy PRIVATE planemap_pcl_peer planemap::core)
    planemap_set_warnings(planemap_peer_accuracy)
  else()
    message(STATUS "planemap: PCL >= 1.13 (common kdtree search features segmentation surface) not found: "
                   "the PCL planar-regions peer is skipped (apt-get install libpcl-dev)")
  endif()
endif()

# Trajectory scoring for the odometry peer scripts (no Google Benchmark): KITTI poses in, the KITTI
# metric, RPE and ATE of planemap::evaluate_trajectory out as JSON.
add_executable(planemap_evaluate_trajectory trajectory_eval.cpp)
target_link_libraries(planemap_evaluate_trajectory PRIVATE planemap::core)
planemap_set_warnings(planemap_evaluate_trajectory)

# PCL peer of scan alignment / odometry (issue 6): frame-to-frame GICP, benchmarks only, never in the
# library. Components only and SYSTEM includes, as the planar-regions peer above.
find_package(PCL 1.13 QUIET COMPONENTS common kdtree search filters features registration)
if(PCL_FOUND)
  message(STATUS "planemap: PCL ${PCL_VERSION} found: building the PCL GICP odometry peer")
  add_executable(planemap_pcl_gicp_peer peers/pcl_gicp_odometry.cpp)
  target_include_directories(planemap_pcl_gicp_peer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(planemap_pcl_gicp_peer PRIVATE planemap::core pcl_common pcl_kdtree pcl_search pcl_filters
                        pcl_features pcl_registration pcl_sample_consensus)
  if(PCL_DEFINITIONS)
    separate_arguments(planemap_pcl_gicp_definitions UNIX_COMMAND "${PCL_DEFINITIONS}")
    target_compile_options(planemap_pcl_gicp_peer PRIVATE ${planemap_pcl_gicp_definitions})
  endif()
  planemap_set_warnings(planemap_pcl_gicp_peer)
  # GCC 12 -Warray-bounds false positive on Eigen's packet loads inlined from PCL's own
  # TransformationEstimationSVD template (instantiated in this file, so SYSTEM does not hide it).
  target_compile_options(planemap_pcl_gicp_peer PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds>)
else()
  message(STATUS "planemap: PCL >= 1.13 (common kdtree search filters features registration) not found: "
                 "the PCL GICP odometry peer is skipped (apt-get install libpcl-dev)")
endif()
