cmake_minimum_required(VERSION 3.20)
project(aerotune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AEROTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AEROTUNE_BUILD_TESTS "Build the test suite" ON)
option(AEROTUNE_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(AEROTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency comes from Debian packages (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(SUNDIALS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# kissfft (libkissfft-dev): ident uses its header-only C++ template in
# double precision, so only the package's include directory is needed.
find_package(kissfft CONFIG REQUIRED COMPONENTS SHARED)
get_target_property(KISSFFT_INCLUDE_DIRS kissfft::kissfft-float INTERFACE_INCLUDE_DIRECTORIES)
# Ceres (libceres-dev, BSD-3; pulls in glog and gflags, BSD-3, and
# SuiteSparse, LGPL-2.1+/BSD-3, linked dynamically): the Levenberg-Marquardt
# solver of the identification fits, private to ident.
find_package(Ceres 2.0 REQUIRED)

include(cmake/AerotuneModule.cmake)

# One static library per module under src/; a module links only the layers below it.
aerotune_module(core DEPS fmt::fmt)
aerotune_module(kernels)
aerotune_module(lti DEPS aerotune_core aerotune_kernels fmt::fmt)
aerotune_module(blocks DEPS aerotune_lti fmt::fmt)
aerotune_module(architecture DEPS aerotune_blocks fmt::fmt)
aerotune_module(goals DEPS aerotune_architecture fmt::fmt)
aerotune_module(tune DEPS aerotune_goals NLopt::nlopt PkgConfig::IPOPT Threads::Threads fmt::fmt)
aerotune_module(io DEPS aerotune_architecture yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
aerotune_module(problem DEPS aerotune_io aerotune_goals aerotune_tune fmt::fmt)
aerotune_module(ident DEPS aerotune_lti fmt::fmt)
target_include_directories(aerotune_ident SYSTEM PRIVATE ${KISSFFT_INCLUDE_DIRS})
target_link_libraries(aerotune_ident PRIVATE Ceres::ceres)
aerotune_module(sim DEPS aerotune_architecture SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                 SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared fmt::fmt)
aerotune_module(export DEPS aerotune_sim aerotune_problem fmt::fmt)
aerotune_module(uncertainty DEPS aerotune_problem NLopt::nlopt Threads::Threads fmt::fmt)
aerotune_module(sweep DEPS aerotune_tune aerotune_problem aerotune_sim fmt::fmt)
aerotune_module(report DEPS aerotune_problem nlohmann_json::nlohmann_json fmt::fmt)
include(cmake/ReportAssets.cmake)  # the report page's charting library, embedded

# aerotune::aerotune: every module, for programs that use the engine.
add_library(aerotune_library INTERFACE)
set_target_properties(aerotune_library PROPERTIES EXPORT_NAME aerotune)
target_link_libraries(aerotune_library INTERFACE ${AEROTUNE_ALL_MODULES})
if(AEROTUNE_SANITIZE)
  # A sanitized package makes its consumers sanitized too: instrumented
  # archives need the runtimes, and code mixed with uninstrumented callers
  # trips the allocator checks.
  target_compile_options(aerotune_library INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(aerotune_library INTERFACE -fsanitize=address,undefined)
endif()
add_library(aerotune::aerotune ALIAS aerotune_library)

file(GLOB AEROTUNE_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(aerotune ${AEROTUNE_CLI_SOURCES})
target_include_directories(aerotune PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(aerotune PRIVATE ${AEROTUNE_ALL_MODULES} CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(aerotune PRIVATE AEROTUNE_VERSION="${PROJECT_VERSION}")

# Installation: the tool, the public headers, the static libraries and a
# CMake package, so that another project does
#   find_package(aerotune REQUIRED)
#   target_link_libraries(app PRIVATE aerotune::aerotune)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS aerotune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${AEROTUNE_ALL_MODULES} aerotune_library EXPORT aerotuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/aerotune DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(AEROTUNE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/aerotune)
install(EXPORT aerotuneTargets NAMESPACE aerotune:: DESTINATION ${AEROTUNE_CMAKE_DIR})
configure_package_config_file(cmake/aerotuneConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/aerotuneConfig.cmake
                              INSTALL_DESTINATION ${AEROTUNE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/aerotuneConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/aerotuneConfig.cmake
              ${PROJECT_BINARY_DIR}/aerotuneConfigVersion.cmake
        DESTINATION ${AEROTUNE_CMAKE_DIR})

if(AEROTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
