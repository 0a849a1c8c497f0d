# tests/conservation: the fluid's budgets with no correction (issue 19, docs/conservation.md; ctest -L conservation).
# Shipped scenes, shortened where they are long, run by fluid_pfem standalone; a few minutes in all.
if(NOT TARGET fluid_pfem)
  return()
endif()
pfsi_add_python_tests(SCRIPTS budgets:integration LABELS "conservation;fluid" TIMEOUT 600)
