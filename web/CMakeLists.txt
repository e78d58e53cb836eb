# The live view's static files, served by `imucalctl web`: web/src and the chart library from
# the npm packages that package-lock.json pins (npm ci in this directory), copied by build.mjs.
# Without node or those packages the view is not built, and `imucalctl web` says so.
find_program(IMUCAL_NODE node)
set(IMUCAL_WEB_OUT ${PROJECT_BINARY_DIR}/web)
set(IMUCAL_WEB_CHART ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/uplot/dist/uPlot.iife.min.js)
if(IMUCAL_NODE AND EXISTS ${IMUCAL_WEB_CHART})
  set(IMUCAL_WEB_BUILT ON PARENT_SCOPE)
  add_custom_command(
    OUTPUT ${IMUCAL_WEB_OUT}/index.html
    COMMAND ${IMUCAL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${IMUCAL_WEB_OUT}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${CMAKE_CURRENT_SOURCE_DIR}/src/index.html
            ${CMAKE_CURRENT_SOURCE_DIR}/src/app.js ${CMAKE_CURRENT_SOURCE_DIR}/src/style.css
            ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${IMUCAL_WEB_CHART}
    COMMENT "Building the live view (web/)")
  add_custom_target(imucal_web ALL DEPENDS ${IMUCAL_WEB_OUT}/index.html)
  install(DIRECTORY ${IMUCAL_WEB_OUT}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/imucald/web)
else()
  set(IMUCAL_WEB_BUILT OFF PARENT_SCOPE)
  message(STATUS "imucald: the live view is not built (needs node and npm ci in web/)")
endif()
