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
