find_package(GTest REQUIRED)
include(GoogleTest)

aerotune_test(kernels DEPS aerotune_kernels)
aerotune_test(lti DEPS aerotune_lti nlohmann_json::nlohmann_json)
aerotune_test(io DEPS aerotune_io)
aerotune_test(problem DEPS aerotune_problem)
aerotune_test(blocks DEPS aerotune_blocks)
aerotune_test(architecture DEPS aerotune_architecture aerotune_problem)
aerotune_test(goals DEPS aerotune_goals aerotune_problem)
aerotune_test(ident DEPS aerotune_ident aerotune_problem aerotune_sim)  # spec and sim: the R-50 loops of the reference spec
aerotune_test(sim DEPS aerotune_sim aerotune_problem)
aerotune_test(export DEPS aerotune_export aerotune_problem)
if(TARGET test_export)
  add_dependencies(test_export aerotune)
  target_compile_definitions(test_export PRIVATE AEROTUNE_EXE="$<TARGET_FILE:aerotune>")
endif()
aerotune_test(tune DEPS aerotune_tune aerotune_problem)
aerotune_test(uncertainty DEPS aerotune_uncertainty aerotune_problem)
aerotune_test(sweep DEPS aerotune_sweep aerotune_problem)
aerotune_test(report DEPS aerotune_report aerotune_problem)
# The report opened in Debian's chromium, driven by playwright-core from
# third_party/node (tests/report/browser_test.mjs; screenshots in report-test/).
find_program(AEROTUNE_NODE node)
add_test(NAME ReportInBrowser
         COMMAND ${AEROTUNE_NODE} ${PROJECT_SOURCE_DIR}/tests/report/browser_test.mjs
                 --aerotune $<TARGET_FILE:aerotune> --out ${PROJECT_BINARY_DIR}/report-test)
set_tests_properties(ReportInBrowser PROPERTIES TIMEOUT 300)
aerotune_test(cli DEPS aerotune_problem aerotune_ident aerotune_sim nlohmann_json::nlohmann_json)
if(TARGET test_cli)
  add_dependencies(test_cli aerotune)
  target_compile_definitions(test_cli PRIVATE AEROTUNE_EXE="$<TARGET_FILE:aerotune>")
endif()

if(AEROTUNE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/benchmarks/*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(bench_name ${src} NAME_WE)
    add_executable(${bench_name} ${src})
    target_include_directories(${bench_name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
    target_link_libraries(${bench_name} PRIVATE ${AEROTUNE_ALL_MODULES} benchmark::benchmark)
    target_compile_definitions(${bench_name} PRIVATE AEROTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  # bench_report and bench_large_model also time the command itself.
  add_dependencies(bench_report aerotune)
  target_compile_definitions(bench_report PRIVATE AEROTUNE_EXE="$<TARGET_FILE:aerotune>")
  add_dependencies(bench_large_model aerotune)
  target_compile_definitions(bench_large_model PRIVATE AEROTUNE_EXE="$<TARGET_FILE:aerotune>")
endif()

# The installed package, used by a separate project (examples/consumer).
add_test(NAME InstallAndConsume
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install-and-consume
                 -P ${PROJECT_SOURCE_DIR}/tests/consumer/install_and_consume.cmake)
set_tests_properties(InstallAndConsume PROPERTIES TIMEOUT 600)
