# ctest -j runs two test programs on two cores: OpenMP threads then wait passively (no spinning on
# shared cores). Tests. Label "unit": fast, also run under AddressSanitizer + UBSan (make test-asan).
# Label "physics": production tables and long runs (release build only). Label "cli": the command.
function(tubenet_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE tubenet_lib)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
  add_test(NAME ${name} COMMAND ${name} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "unit" TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive")
endfunction()

# A "physics" test: a program of its own, or the "full" mode of a unit-test program.
function(tubenet_physics_test name program)
  if(TUBENET_SANITIZE)
    return()
  endif()
  if(NOT TARGET ${program})
    add_executable(${program} ${program}.c)
    target_link_libraries(${program} PRIVATE tubenet_lib)
    target_include_directories(${program} PRIVATE ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
  endif()
  add_test(NAME ${name} COMMAND ${program} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "physics" TIMEOUT 600
                       ENVIRONMENT "TUBENET_CACHE_DIR=${CMAKE_BINARY_DIR}/tpm-cache;OMP_WAIT_POLICY=passive")
endfunction()

tubenet_test(test_units_model)
tubenet_test(test_bonded)
tubenet_test(test_dynamics)
tubenet_test(test_neigh)
tubenet_test(test_io)
tubenet_test(test_tpm_table)
tubenet_test(test_tpm_segment)
tubenet_test(test_vdw)
tubenet_test(test_crosslink_bond)
tubenet_test(test_crosslink)
tubenet_test(test_insert)
tubenet_test(test_cl_network)
tubenet_test(test_rings)
tubenet_test(test_structure)
tubenet_test(test_build)
tubenet_test(test_walls)
tubenet_test(test_deform)
tubenet_test(test_surface)
tubenet_test(test_scaling)
tubenet_test(test_vdw_continuity ${CMAKE_CURRENT_SOURCE_DIR}/data)
tubenet_test(test_mts ${CMAKE_CURRENT_SOURCE_DIR}/data)
# A short seeded run of the reader fuzzer (`make fuzz` runs it long under ASan + UBSan).
tubenet_test(fuzz_readers ${CMAKE_CURRENT_SOURCE_DIR}/data/hostile 1500 60 1)
tubenet_physics_test(test_tpm_table_full test_tpm_table full)
tubenet_physics_test(test_tpm_segment_full test_tpm_segment full)
tubenet_physics_test(test_vdw_full test_vdw full)
tubenet_physics_test(test_vdw_continuity_full test_vdw_continuity ${CMAKE_CURRENT_SOURCE_DIR}/data full)
tubenet_physics_test(test_assembly test_assembly)
tubenet_physics_test(test_tpm_exact test_tpm_exact)
tubenet_physics_test(test_pullout test_pullout)
tubenet_physics_test(test_bundle_model test_bundle_model)

# Distributed runs under mpirun at 1, 2 and 4 processes (4 oversubscribe 2 cores; one thread each; root
# allowed, as CI runs as root). Release build only: Open MPI's own allocations upset the sanitizers.
if(MPI_C_FOUND AND NOT TUBENET_SANITIZE)
  add_executable(test_domain test_domain.c)
  target_link_libraries(test_domain PRIVATE tubenet_lib)
  target_include_directories(test_domain PRIVATE ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
  foreach(np 1 2 4)
    set(steps 300)
    if(np EQUAL 2)
      set(steps 1000)
    endif()
    add_test(NAME test_domain_np${np} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
             ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_domain> ${MPIEXEC_POSTFLAGS} ${steps})
    set_tests_properties(test_domain_np${np} PROPERTIES LABELS "mpi" TIMEOUT 600 PROCESSORS 2
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
endif()

# The Python package against the command line (release build with the shared library; Debian's python3
# with numpy, which scripts/install-deps.sh installs).
if(TARGET tubenet_shared)
  set(TUBENET_TEST_PYTHON "")
  foreach(candidate /usr/bin/python3 python3)
    find_program(python_${candidate} NAMES ${candidate} NO_CACHE)
    if(python_${candidate} AND NOT TUBENET_TEST_PYTHON)
      execute_process(COMMAND ${python_${candidate}} -c "import numpy" RESULT_VARIABLE numpy_missing OUTPUT_QUIET ERROR_QUIET)
      if(NOT numpy_missing)
        set(TUBENET_TEST_PYTHON ${python_${candidate}})
      endif()
    endif()
  endforeach()
  if(TUBENET_TEST_PYTHON)
    add_test(NAME test_python COMMAND ${TUBENET_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_python.py
             $<TARGET_FILE:tubenet> ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${TUBENET_PY_INSTALL_DIR})
    set_tests_properties(test_python PROPERTIES LABELS "cli" TIMEOUT 300
                         ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TUBENET_CACHE_DIR=${CMAKE_BINARY_DIR}/tpm-cache;OMP_WAIT_POLICY=passive")
  else()
    message(WARNING "tubenet: no python3 with numpy: the Python package is not tested (apt install python3-numpy)")
  endif()
endif()

# Command-line tests (release build only); tables cached once per build tree.
if(NOT TUBENET_SANITIZE)
  foreach(case energy library errors hostile resume lammps tpm pullout bundle analyze build recipe deform scaling assembly mpi)
    add_test(NAME cli_${case} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tubenet> ${case})
    set_tests_properties(cli_${case} PROPERTIES LABELS "cli" TIMEOUT 300 SKIP_RETURN_CODE 77
                         ENVIRONMENT "TUBENET_CACHE_DIR=${CMAKE_BINARY_DIR}/tpm-cache;OMP_WAIT_POLICY=passive")
  endforeach()
endif()
