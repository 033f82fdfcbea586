# The viewer page: viewer/src (three.js from viewer/node_modules) bundled by viewer/build.mjs into a
# generated C++ source of the planemap::viewer layer. Needs node and `npm ci` in viewer/ (done by
# scripts/install-deps.sh); nothing is fetched here. Without them the rest builds, and the page
# functions say that this build has no page.
function(planemap_add_viewer_page target)
  set(dir ${PROJECT_SOURCE_DIR}/viewer)
  # The bundle and the stub are two files: a stub left from a configure without node_modules is
  # newer than the page sources, and under the bundle's name it would never be rebuilt.
  set(out ${CMAKE_CURRENT_BINARY_DIR}/viewer_page_assets.cpp)
  find_program(PLANEMAP_NODE NAMES node nodejs)
  # Re-configure when `npm ci` creates or updates node_modules.
  file(GLOB installed CONFIGURE_DEPENDS ${dir}/node_modules/.package-lock.json)
  if(PLANEMAP_NODE AND installed AND EXISTS ${dir}/node_modules/esbuild/package.json
     AND EXISTS ${dir}/node_modules/three/package.json)
    file(GLOB page_sources CONFIGURE_DEPENDS ${dir}/src/*)
    add_custom_command(OUTPUT ${out}
      COMMAND ${PLANEMAP_NODE} ${dir}/build.mjs --out ${out} --dist ${CMAKE_CURRENT_BINARY_DIR}/viewer_dist
      DEPENDS ${dir}/build.mjs ${dir}/package-lock.json ${page_sources}
      WORKING_DIRECTORY ${dir}
      COMMENT "Bundling the viewer page (three.js + viewer/src/viewer.js)"
      VERBATIM)
    set(PLANEMAP_VIEWER_PAGE ON CACHE INTERNAL "")
    message(STATUS "planemap: viewer page bundled from viewer/ with ${PLANEMAP_NODE}")
  else()
    set(out ${CMAKE_CURRENT_BINARY_DIR}/viewer_page_stub.cpp)
    file(WRITE ${out}.new
      "// No viewer page in this build: node or viewer/node_modules were missing at configure time.\n"
      "#include <cstddef>\n"
      "namespace planemap::viewer_detail {\n"
      "extern const bool kPageBuilt = false;\n"
      "extern const char* const kPageTemplate = \"\";\n"
      "extern const std::size_t kPageTemplateSize = 0;\n"
      "extern const char* const kPageScript = \"\";\n"
      "extern const std::size_t kPageScriptSize = 0;\n"
      "}  // namespace planemap::viewer_detail\n")
    file(COPY_FILE ${out}.new ${out} ONLY_IF_DIFFERENT)
    set(PLANEMAP_VIEWER_PAGE OFF CACHE INTERNAL "")
    message(STATUS "planemap: viewer page NOT built (needs node and `npm ci` in viewer/, see scripts/install-deps.sh); "
                   "`planemap view` will say so")
  endif()
  target_sources(${target} PRIVATE ${out})
  # The page is one long string literal.
  set_source_files_properties(${out} PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")
endfunction()
