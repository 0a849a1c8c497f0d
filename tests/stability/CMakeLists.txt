# tests/stability: the stability suite (issue 6 item 3, cases/stability.md; ctest -L stability). One Python test
# per cases/stability_*.json scene, run through the launcher and checked against the issue's pass criteria
# (tests/stability/stability_case.py, figures from tools/stability_report.py). Build first with
# `cmake --build BUILD --target stability_deps`. Plus the effects tests (docs/effects.md).

# Registered only when the real solvers are configured (PFSI_ONLY may leave them out).
if(NOT (TARGET fluid_pfem AND TARGET solid_fem AND TARGET coupler))
  return()
endif()
add_custom_target(stability_deps DEPENDS fluid_pfem solid_fem coupler)
pfsi_add_python_tests(SCRIPTS impact_300:stability grazing_15:stability leading_edge:stability
                      coarse_bird:stability large_dt:stability effects:stability dt_cuts:stability LABELS "fluid" TIMEOUT 300)
pfsi_add_python_tests(SCRIPTS added_mass:stability thin_panel:stability LABELS "coupler" TIMEOUT 400)

# The five rigid-target bird scenes failed the mass criterion until 2026-12-17 evening (largest drift +2.43, +11.6,
# +17.4, +4.44, +5.23 % with the pseudo-bird's contact by gap; docs/stability.md): the remeshing's area drift. They
# now run with `remesh.conserve_area` and its momentum-neutral weights; the four plate scenes also split stretched
# contact-line triangles (`split_contact_triangles`), and the leading edge takes the plates' wall distance 0.1 h
# (docs/fluid-remeshing.md "A momentum-neutral area correction"). All five pass every criterion, unchanged
# (largest drift 0.50 / 0.35 / 1.39 / 0.50 / 0.38 %).
# stability.thin_panel passes since 2026-12-17 (mortar mapping, "decrease" line search, contact by gap: 200 steps,
# coupling converged, at most 11 iterations, mass max +1.90 %, 69 s).
