# Unit and physics tests. Label "unit": also run under AddressSanitizer + UBSan (make test-asan).
function(tubenet_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE tubenet_lib)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "unit" TIMEOUT 300)
endfunction()

tubenet_test(test_units_model)
tubenet_test(test_bonded)
tubenet_test(test_dynamics)
tubenet_test(test_neigh)
tubenet_test(test_io)

# Command-line tests (release build only).
if(NOT TUBENET_SANITIZE)
  foreach(case energy errors resume lammps tpm)
    add_test(NAME cli_${case} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tubenet> ${case})
    set_tests_properties(cli_${case} PROPERTIES LABELS "cli" TIMEOUT 300 SKIP_RETURN_CODE 77)
  endforeach()
endif()

tubenet_test(test_tpm_table)
if(NOT TUBENET_SANITIZE)
  add_test(NAME test_tpm_table_full COMMAND test_tpm_table full)
  set_tests_properties(test_tpm_table_full PROPERTIES LABELS "physics" TIMEOUT 600)
endif()
