# The report page's embedded text (src/report/report_assets.hpp): the
# charting library from the npm package that scripts/install-deps.sh
# installs under third_party/node (pinned in its package-lock.json), its
# licence, and the page's own script and style, compiled into
# aerotune_report so that the aerotune binary needs nothing at run time.
set(AEROTUNE_PLOTLY_DIR ${PROJECT_SOURCE_DIR}/third_party/node/node_modules/plotly.js-basic-dist-min)
if(NOT EXISTS ${AEROTUNE_PLOTLY_DIR}/plotly-basic.min.js)
  message(FATAL_ERROR "The report's charting library is missing (${AEROTUNE_PLOTLY_DIR}): "
                      "run scripts/install-deps.sh (it runs npm ci in third_party/node).")
endif()
set(AEROTUNE_REPORT_ASSETS ${PROJECT_BINARY_DIR}/generated/report_assets.cpp)
set(report_inputs
    ${AEROTUNE_PLOTLY_DIR}/plotly-basic.min.js ${AEROTUNE_PLOTLY_DIR}/LICENSE
    ${PROJECT_SOURCE_DIR}/src/report/report_page.js ${PROJECT_SOURCE_DIR}/src/report/report_page.css)
add_custom_command(
  OUTPUT ${AEROTUNE_REPORT_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${AEROTUNE_REPORT_ASSETS}
          -DPACKAGE_JSON=${AEROTUNE_PLOTLY_DIR}/package.json
          "-DENTRIES=kPlotlyJs=${AEROTUNE_PLOTLY_DIR}/plotly-basic.min.js|kPlotlyLicense=${AEROTUNE_PLOTLY_DIR}/LICENSE|kPageJs=${PROJECT_SOURCE_DIR}/src/report/report_page.js|kPageCss=${PROJECT_SOURCE_DIR}/src/report/report_page.css"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${report_inputs} ${AEROTUNE_PLOTLY_DIR}/package.json ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the report page's script, style and charting library"
  VERBATIM)
target_sources(aerotune_report PRIVATE ${AEROTUNE_REPORT_ASSETS})
