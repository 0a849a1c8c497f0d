# tests/study: tools/run_study (docs/accuracy.md), Python unittest run by /usr/bin/python3. The integration test
# runs a two-level h ladder (W/6, W/12; ~47 s of CPU) of cases/study_water_jet.json through the launcher with this
# build's fluid_pfem.
pfsi_add_python_tests(SCRIPTS study_units:unit study_ladder:integration LABELS "fluid" TIMEOUT 420)
