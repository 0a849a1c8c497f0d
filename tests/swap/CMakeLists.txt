# tests/swap: the Python structural participant swapped in for solid_fem (issue 5). Python unittest scripts run by
# /usr/bin/python3; the coupled ones start real processes through the launcher and need `swap_deps` built.
add_custom_target(swap_deps DEPENDS coupler fluid_pfem mock_fluid)
pfsi_add_python_tests(SCRIPTS piston_protocol:unit modal_beam:unit coupled_energy_report:unit swap_coupled:integration LABELS "solid;swap" TIMEOUT 180)
