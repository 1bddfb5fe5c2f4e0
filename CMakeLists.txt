cmake_minimum_required(VERSION 3.18)
project(tubenet VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)  # ISO C11; POSIX calls through _POSIX_C_SOURCE
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

option(TUBENET_OPENMP "Build with OpenMP threads" ON)
option(TUBENET_MPI "Build with MPI (distributed runs by spatial decomposition) when an MPI library is found" ON)
option(TUBENET_SANITIZE "Build with -fsanitize=address,undefined" OFF)

add_compile_definitions(_POSIX_C_SOURCE=200809L)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter -Werror=implicit-function-declaration)
# sqrt and friends inline without the errno branch (no code reads errno after a math call; results unchanged)
add_compile_options(-fno-math-errno)
# No fused multiply-adds formed from separate * and + (clang's default would fuse them): the results do not
# depend on the instruction set below, nor on the compiler.
add_compile_options(-ffp-contract=off)
# Instruction set (-march): this machine's by default, as GROMACS and LAMMPS builds do; the same results
# bitwise (checked on the bench films), 1-6 % faster on them (docs/architecture.md).
# TUBENET_ARCH=generic builds a portable x86-64 (or other base) binary, e.g. for a cluster whose compute
# nodes differ from the machine that builds.
set(TUBENET_ARCH "native" CACHE STRING "-march of the build: native (this machine), generic (no -march), or a name such as x86-64-v3")
set(tubenet_arch_used "generic")
if(TUBENET_ARCH AND NOT TUBENET_ARCH STREQUAL "generic")
  include(CheckCCompilerFlag)
  string(MAKE_C_IDENTIFIER "TUBENET_HAS_MARCH_${TUBENET_ARCH}" tubenet_march_ok)
  check_c_compiler_flag("-march=${TUBENET_ARCH}" ${tubenet_march_ok})
  if(${tubenet_march_ok})
    add_compile_options(-march=${TUBENET_ARCH})
    set(tubenet_arch_used "${TUBENET_ARCH}")
  else()
    message(WARNING "tubenet: the compiler does not take -march=${TUBENET_ARCH}; building without -march")
  endif()
endif()
# Profile-guided optimization (gcc; scripts/pgo_build.sh and `make pgo` run the two builds and the training
# between them): generate = an instrumented build that writes its profile to TUBENET_PGO_DIR, use = a build
# optimized with that profile (code layout, inlining, branches; the results stay bitwise the same).
set(TUBENET_PGO "off" CACHE STRING "profile-guided optimization (gcc): off, generate or use")
set(TUBENET_PGO_DIR "${CMAKE_BINARY_DIR}/pgo-profile" CACHE PATH "where the profile of TUBENET_PGO is written and read")
if(NOT TUBENET_PGO STREQUAL "off")
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "GNU")
    message(FATAL_ERROR "tubenet: TUBENET_PGO=${TUBENET_PGO} needs gcc")
  elseif(TUBENET_PGO STREQUAL "generate")
    add_compile_options(-fprofile-generate -fprofile-dir=${TUBENET_PGO_DIR}) # trained on one thread
    add_link_options(-fprofile-generate)
  elseif(TUBENET_PGO STREQUAL "use")
    # a source changed since the training: its functions are built without the profile (a warning, not an error)
    add_compile_options(-fprofile-use -fprofile-partial-training -fprofile-dir=${TUBENET_PGO_DIR} -Wno-missing-profile
                        -Wno-error=coverage-mismatch)
  else()
    message(FATAL_ERROR "tubenet: TUBENET_PGO must be off, generate or use (not ${TUBENET_PGO})")
  endif()
endif()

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
else()
  add_compile_options(-Wno-unknown-pragmas)  # the OpenMP pragmas of a serial build
endif()

if(TUBENET_MPI)
  find_package(MPI COMPONENTS C)
endif()

file(GLOB_RECURSE TUBENET_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
add_library(tubenet_lib STATIC ${TUBENET_SOURCES})
set_target_properties(tubenet_lib PROPERTIES OUTPUT_NAME tubenet)
# The public API: include/tubenet/tubenet.h and the module headers of src/ except the internal ones
# below. A program includes "tubenet/tubenet.h" and module headers such as "sim/context.h"
# (pkg-config tubenet gives both directories). In the build they are copied to build/include/tubenet/,
# the only include path the library exports: the command (apps/) sees the public headers only, so a
# public header that includes an internal one breaks its build. Tests and benchmarks also see src/.
set(TUBENET_INTERNAL_HEADERS analysis/percolation.h core/rng.h core/union_find.h core/vec3.h ff/stretch.h
    ff/term_scratch.h ff/tpm_segment.h io/text_reader.h io/thermo.h)
file(GLOB_RECURSE TUBENET_ALL_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/src/*.h)
set(TUBENET_PUBLIC_HEADERS ${TUBENET_ALL_HEADERS})
list(REMOVE_ITEM TUBENET_PUBLIC_HEADERS ${TUBENET_INTERNAL_HEADERS})
foreach(h ${TUBENET_PUBLIC_HEADERS})
  configure_file(${CMAKE_SOURCE_DIR}/src/${h} ${CMAKE_BINARY_DIR}/include/tubenet/${h} COPYONLY)
endforeach()
configure_file(${CMAKE_SOURCE_DIR}/include/tubenet/tubenet.h ${CMAKE_BINARY_DIR}/include/tubenet/tubenet/tubenet.h COPYONLY)
# The shared library libtubenet.so (the same sources, position-independent) serves the Python package
# (python/tubenet, through ctypes); the command and the tests link the static one. Not in sanitizer builds.
option(TUBENET_SHARED "Build the shared library libtubenet.so (for the Python package)" ON)
set(TUBENET_LIBRARIES tubenet_lib)
if(TUBENET_SHARED AND NOT TUBENET_SANITIZE)
  add_library(tubenet_shared SHARED ${TUBENET_SOURCES})
  set_target_properties(tubenet_shared PROPERTIES OUTPUT_NAME tubenet VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR})
  list(APPEND TUBENET_LIBRARIES tubenet_shared)
endif()
foreach(target ${TUBENET_LIBRARIES})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                             $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include/tubenet> $<INSTALL_INTERFACE:include>
                             $<INSTALL_INTERFACE:include/tubenet>)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
  target_link_libraries(${target} PUBLIC GSL::gsl m)
  if(TUBENET_OPENMP)
    target_link_libraries(${target} PUBLIC OpenMP::OpenMP_C)
  endif()
  if(MPI_C_FOUND)
    target_compile_definitions(${target} PRIVATE TUBENET_HAVE_MPI=1)  # no public header depends on it
    target_link_libraries(${target} PUBLIC MPI::MPI_C)
  endif()
endforeach()
set(TUBENET_PC_MPI "")
if(MPI_C_FOUND)
  foreach(lib ${MPI_C_LIBRARIES})
    string(APPEND TUBENET_PC_MPI " ${lib}")
  endforeach()
  message(STATUS "tubenet: MPI found (MPI ${MPI_C_VERSION}): distributed runs on")
else()
  message(STATUS "tubenet: no MPI: one process per run")
endif()

file(GLOB TUBENET_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.c)
add_executable(tubenet ${TUBENET_APP_SOURCES})
target_link_libraries(tubenet PRIVATE tubenet_lib PkgConfig::INIH)
# Link-time optimization of the command (gcc, release builds): the library's objects carry their LTO form
# beside ordinary code (-ffat-lto-objects), so the tests and library users link as before and only `tubenet`
# is optimized across files (2 % fewer instructions in the tubular term; the same results bitwise).
option(TUBENET_LTO "Link the tubenet command with link-time optimization (gcc)" ON)
set(tubenet_lto_used "no")
if(TUBENET_LTO AND CMAKE_C_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT TUBENET_SANITIZE)
  target_compile_options(tubenet_lib PRIVATE -flto=auto -ffat-lto-objects)
  target_compile_options(tubenet PRIVATE -flto=auto)
  target_link_options(tubenet PRIVATE -flto=auto)
  set(tubenet_lto_used "yes")
endif()
# What the command was built with, for `tubenet --version` and `md --json` (benchmark figures name their build).
target_compile_definitions(tubenet PRIVATE TUBENET_BUILD="${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}, march ${tubenet_arch_used}, LTO ${tubenet_lto_used}, PGO ${TUBENET_PGO}")

include(GNUInstallDirs)
install(TARGETS tubenet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${TUBENET_LIBRARIES} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_SOURCE_DIR}/include/tubenet/tubenet.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tubenet)
foreach(h ${TUBENET_PUBLIC_HEADERS})
  get_filename_component(dir ${h} DIRECTORY)
  install(FILES ${CMAKE_SOURCE_DIR}/src/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tubenet/${dir})
endforeach()
set(TUBENET_PC_OPENMP "")
if(TUBENET_OPENMP)
  set(TUBENET_PC_OPENMP "-fopenmp")
endif()
configure_file(${CMAKE_SOURCE_DIR}/tubenet.pc.in ${CMAKE_BINARY_DIR}/tubenet.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/tubenet.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

add_subdirectory(python)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
