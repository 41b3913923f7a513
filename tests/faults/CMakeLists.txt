# The fault, determinism and bad-input scripts (docs/reliability.md): they
# run the commands in bin/, so they need the apps built. ctest -L faults.
foreach(script kill-resume determinism disk-full bad-input)
  add_test(NAME faults.${script}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(faults.${script} PROPERTIES LABELS faults TIMEOUT 600)
endforeach()
