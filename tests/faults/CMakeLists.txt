# The fault and determinism scripts (docs/reliability.md): they run the
# commands in build/bin, so they need the apps built; label "faults".
foreach(script kill-resume determinism disk-full bad-input)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh)
    add_test(NAME faults.${script}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(faults.${script} PROPERTIES LABELS faults TIMEOUT 600)
  endif()
endforeach()
