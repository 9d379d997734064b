# A program of your own that uses aerotune as a library:
#   cmake --install build --prefix /opt/aerotune
#   cmake -S examples/consumer -B consumer -DCMAKE_PREFIX_PATH=/opt/aerotune
#   cmake --build consumer && consumer/tune_reference specs/r50-inner-loop.yaml
cmake_minimum_required(VERSION 3.20)
project(aerotune_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(aerotune REQUIRED)
add_executable(tune_reference tune_reference.cpp)
target_link_libraries(tune_reference PRIVATE aerotune::aerotune)
