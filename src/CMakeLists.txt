# One static library per layer (KISS-ICP style); planemap::core is all of them together.
# Each layer's sources live in src/<layer>/ and its public headers in include/planemap/.

function(planemap_add_layer name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)  # a layer whose sources have not landed yet is left out of planemap::core
    message(STATUS "planemap: layer '${name}' has no sources yet, skipped")
    return()
  endif()
  foreach(dep ${ARG_PUBLIC_DEPS})  # ... and so is a layer above it
    if(dep MATCHES "^planemap::" AND NOT TARGET ${dep})
      message(STATUS "planemap: layer '${name}' skipped: ${dep} is not built yet")
      return()
    endif()
  endforeach()
  add_library(planemap_${name} STATIC ${sources})
  add_library(planemap::${name} ALIAS planemap_${name})
  set_target_properties(planemap_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME planemap_${name})
  target_include_directories(planemap_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(planemap_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(planemap_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  planemap_set_warnings(planemap_${name})
  install(TARGETS planemap_${name} EXPORT planemapTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set_property(GLOBAL APPEND PROPERTY PLANEMAP_LAYERS planemap::${name})
endfunction()

# common: point cloud type, errors, atomic file writes.
planemap_add_layer(common PUBLIC_DEPS Eigen3::Eigen)
# io: PCD / PLY / KITTI / XYZ readers and writers.
planemap_add_layer(io PUBLIC_DEPS planemap::common PRIVATE_DEPS liblzf::liblzf)
# sim: simulated scenes and sensors with ground truth.
planemap_add_layer(sim PUBLIC_DEPS planemap::common planemap::io PRIVATE_DEPS nlohmann_json::nlohmann_json)
# map: filters, probabilistic occupancy map with per-node surface statistics and normals.
planemap_add_layer(map PUBLIC_DEPS planemap::common PRIVATE_DEPS octomap octomath)
# geometry: concave hulls (alpha shapes) and approximate convex decomposition of polygons.
planemap_add_layer(geometry PUBLIC_DEPS planemap::common PRIVATE_DEPS CGAL::CGAL)
# regions: the regions contract (JSON, labels) and the planar-region pipeline.
planemap_add_layer(regions PUBLIC_DEPS planemap::common PRIVATE_DEPS nlohmann_json::nlohmann_json)
# render: PNG pictures of clouds and regions (top and side views).
planemap_add_layer(render PUBLIC_DEPS planemap::common planemap::regions PRIVATE_DEPS PNG::PNG)
# pipeline: the planar-region pipeline (filters -> map -> growing -> polygons), scan after scan.
planemap_add_layer(pipeline PUBLIC_DEPS planemap::map planemap::geometry planemap::regions)
# navigable: navigable space (planar leaves merged within slope and step limits), the Delaunay
# obstacle mesh and a traversability grid, from the occupancy map's leaves.
planemap_add_layer(navigable PUBLIC_DEPS planemap::map planemap::geometry planemap::regions PRIVATE_DEPS CGAL::CGAL)
# evaluation: accuracy of regions against the simulator's ground truth (tests, benchmarks, users).
planemap_add_layer(evaluation PUBLIC_DEPS planemap::sim planemap::regions planemap::geometry planemap::navigable)
# city: Velodyne ground plane from ring geometry, random plane extraction, Mean Shift segments,
# local and global city maps.
planemap_add_layer(city PUBLIC_DEPS planemap::common planemap::geometry planemap::regions PRIVATE_DEPS nanoflann::nanoflann)
# odometry: scan alignment and 6-DoF LIDAR odometry (voxel descriptors, Bhattacharyya matching,
# RANSAC + Umeyama, point-to-plane ICP on a bounded voxel map).
planemap_add_layer(odometry PUBLIC_DEPS planemap::common)
# config: all parameters as one YAML document (planemap config / --config).
planemap_add_layer(config PUBLIC_DEPS planemap::sim planemap::render planemap::pipeline planemap::city planemap::navigable planemap::odometry PRIVATE_DEPS yaml-cpp)
# viewer: the scene `planemap view` shows and its three.js page (bundled from viewer/ at build time).
planemap_add_layer(viewer PUBLIC_DEPS planemap::io planemap::regions PRIVATE_DEPS nlohmann_json::nlohmann_json)
if(TARGET planemap_viewer)
  include(${PROJECT_SOURCE_DIR}/cmake/PlanemapViewerPage.cmake)
  planemap_add_viewer_page(planemap_viewer)
endif()

add_library(planemap_core INTERFACE)
add_library(planemap::core ALIAS planemap_core)
set_target_properties(planemap_core PROPERTIES EXPORT_NAME core)
get_property(layers GLOBAL PROPERTY PLANEMAP_LAYERS)
target_link_libraries(planemap_core INTERFACE ${layers})
install(TARGETS planemap_core EXPORT planemapTargets)
