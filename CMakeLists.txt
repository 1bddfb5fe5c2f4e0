cmake_minimum_required(VERSION 3.18)
project(tubenet VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)  # POSIX getline, strtok_r, fsync
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

option(TUBENET_OPENMP "Build with OpenMP threads" ON)
option(TUBENET_SANITIZE "Build with -fsanitize=address,undefined" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(TUBENET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(GSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
if(TUBENET_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS C)
endif()

file(GLOB_RECURSE TUBENET_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
add_library(tubenet_lib STATIC ${TUBENET_SOURCES})
set_target_properties(tubenet_lib PROPERTIES OUTPUT_NAME tubenet)
target_include_directories(tubenet_lib PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src
                           ${RANDOM123_INCLUDE_DIR})
target_link_libraries(tubenet_lib PUBLIC GSL::gsl m)
if(TUBENET_OPENMP)
  target_link_libraries(tubenet_lib PUBLIC OpenMP::OpenMP_C)
endif()

file(GLOB TUBENET_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.c)
add_executable(tubenet ${TUBENET_APP_SOURCES})
target_link_libraries(tubenet PRIVATE tubenet_lib PkgConfig::INIH)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
