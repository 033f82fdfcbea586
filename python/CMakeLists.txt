# The planemap Python package: the private extension _planemap (python/src/) under the typed layer
# python/planemap/. The build tree's ${PROJECT_BINARY_DIR}/python is importable as it is
# (PYTHONPATH=build/ci/python); `cmake --install` puts the package into PLANEMAP_PYTHON_INSTALL_DIR.
if(NOT TARGET planemap::pipeline OR NOT TARGET planemap::sim OR NOT TARGET planemap::city OR NOT TARGET planemap::navigable OR NOT TARGET planemap::odometry)
  message(STATUS "planemap: Python module skipped until the layers it needs are built")
  return()
endif()

find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

set(PLANEMAP_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/planemap)
file(GLOB extension_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO (GCC 12 reports false -Wstringop-overflow inside std::string at the LTO link,
# which -Werror turns into a failure) and no strip; the static libraries are not LTO objects anyway.
pybind11_add_module(_planemap NO_EXTRAS ${extension_sources})
target_link_libraries(_planemap PRIVATE planemap::io planemap::sim planemap::pipeline planemap::city planemap::navigable planemap::odometry)
target_include_directories(_planemap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
planemap_set_warnings(_planemap)
set_target_properties(_planemap PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PLANEMAP_PYTHON_PACKAGE_DIR})

# The pure-Python modules, copied next to the extension at build time (edits are picked up).
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/planemap/*.py)
set(package_copies)
foreach(source ${package_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${PLANEMAP_PYTHON_PACKAGE_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${PLANEMAP_PYTHON_PACKAGE_DIR}/${name}
                     DEPENDS ${source} VERBATIM)
  list(APPEND package_copies ${PLANEMAP_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(planemap_python ALL DEPENDS ${package_copies} _planemap)

# Install: a venv's or a prefix's site-packages (relative to CMAKE_INSTALL_PREFIX), or any absolute
# directory, e.g. -DPLANEMAP_PYTHON_INSTALL_DIR=$(python3 -c 'import sysconfig; print(sysconfig.get_path("platlib"))').
set(PLANEMAP_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where cmake --install puts the planemap Python package (relative: to the prefix)")
install(TARGETS _planemap LIBRARY DESTINATION ${PLANEMAP_PYTHON_INSTALL_DIR}/planemap COMPONENT python)
install(FILES ${package_sources} DESTINATION ${PLANEMAP_PYTHON_INSTALL_DIR}/planemap COMPONENT python)

if(PLANEMAP_BUILD_TESTS)
  add_test(NAME python
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python PROPERTIES TIMEOUT 600 LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PLANEMAP_SHARED_DATA_DIR=${PROJECT_SOURCE_DIR}/../shared/data")
  add_test(NAME python_install
           COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR} -DPYTHON=${Python3_EXECUTABLE}
                   -DINSTALL_DIR=${PLANEMAP_PYTHON_INSTALL_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
  set_tests_properties(python_install PROPERTIES TIMEOUT 300 LABELS python)
  if(TARGET planemap)  # the CLI the results are compared with
    set_property(TEST python APPEND PROPERTY ENVIRONMENT "PLANEMAP_CLI=$<TARGET_FILE:planemap>")
  endif()
endif()
