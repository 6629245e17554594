# The viewer's web files and the parts of three.js (from npm, viewer/node_modules) that it
# imports, copied to share/radiosity/viewer in the build tree and installed to the same place
# under the prefix: radiosity-http finds them at ../share/radiosity/viewer from its own folder.
set(three_dir ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three)
if(NOT EXISTS ${three_dir}/build/three.module.js)
  message(FATAL_ERROR "viewer: three.js is not installed in ${CMAKE_CURRENT_SOURCE_DIR}/node_modules "
                      "(run scripts/install-deps.sh, or 'npm ci' in viewer/)")
endif()

set(viewer_out ${PROJECT_BINARY_DIR}/share/radiosity/viewer)
set(viewer_sources index.html viewer.js viewer.css false_colour.js console.html console.js console.css)
# The three.js files by their place under viewer/ → under share/radiosity/viewer/three/.
set(three_files
  build/three.module.js build/three.core.js LICENSE
  examples/jsm/loaders/GLTFLoader.js examples/jsm/loaders/EXRLoader.js
  examples/jsm/controls/OrbitControls.js examples/jsm/utils/BufferGeometryUtils.js
  examples/jsm/utils/SkeletonUtils.js examples/jsm/libs/fflate.module.js)

set(copied)
foreach(file IN LISTS viewer_sources)
  add_custom_command(OUTPUT ${viewer_out}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${viewer_out}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  list(APPEND copied ${viewer_out}/${file})
endforeach()
foreach(file IN LISTS three_files)
  string(REPLACE "examples/jsm/" "addons/" target ${file})
  string(REPLACE "build/" "" target ${target})
  add_custom_command(OUTPUT ${viewer_out}/three/${target}
    COMMAND ${CMAKE_COMMAND} -E copy ${three_dir}/${file} ${viewer_out}/three/${target}
    DEPENDS ${three_dir}/${file})
  list(APPEND copied ${viewer_out}/three/${target})
endforeach()
add_custom_target(radiosity_viewer ALL DEPENDS ${copied})
install(DIRECTORY ${viewer_out} DESTINATION ${CMAKE_INSTALL_DATADIR}/radiosity)
