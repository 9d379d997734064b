# aerotune_module(NAME [DEPS targets...])
# Builds src/NAME/*.cpp into the static library aerotune_NAME. Public headers
# live in include/aerotune/NAME/, private ones beside the sources.
set(AEROTUNE_ALL_MODULES "" CACHE INTERNAL "")
function(aerotune_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_library(aerotune_${name} STATIC ${sources})
  # Installed and exported as aerotune::${name} (aerotune::aerotune is all of them).
  set_target_properties(aerotune_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(aerotune_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(aerotune_${name} PUBLIC Eigen3::Eigen ${ARG_DEPS})
  target_compile_definitions(aerotune_${name} PRIVATE AEROTUNE_VERSION="${PROJECT_VERSION}")
  set(AEROTUNE_ALL_MODULES ${AEROTUNE_ALL_MODULES} aerotune_${name} CACHE INTERNAL "")
endfunction()

# aerotune_test(NAME [DEPS targets...])
# Builds tests/NAME/*.cpp into the GoogleTest binary test_NAME and registers
# each test case with CTest.
function(aerotune_test name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  foreach(dep ${ARG_DEPS})
    if(dep MATCHES "^aerotune_" AND NOT TARGET ${dep})
      return()
    endif()
  endforeach()
  add_executable(test_${name} ${sources})
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(test_${name} PRIVATE
    AEROTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AEROTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()
