# SPDX-License-Identifier: MIT
# Command-line edges: good input gives the documented output, bad input a message and status 2.

# exo_cli_case(NAME STATUS REGEX COMMAND...)
function(exo_cli_case name status regex)
  add_test(NAME cli-${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_cli ${status} ${regex} -- ${ARGN})
  set_tests_properties(cli-${name} PROPERTIES LABELS "unit;cli")
endfunction()

set(tool $<TARGET_FILE:exo-tool>)
set(paper_filter --order -0.5 --sections 21 --band 1e-3 1e3 --ts 1e-3)

# Section table: the reference's first row (oustaloup_tables.out, r = -0.5, k = 1).
exo_cli_case(oustaloup-coeffs 0 "^1,0\\.00163789370695[0-9]*,0\\.00117876863479[0-9]*,1\\.000000229562[0-9]*,-0\\.999998591669[0-9]*,-0\\.999998821232[0-9]*$"
  ${tool} oustaloup ${paper_filter} --coeffs)
# Discrete step: y[2] = 0.0515224071 (oustaloup_tables.out).
exo_cli_case(oustaloup-step 0 "^2,0\\.05152240[67][0-9]*$"
  ${tool} oustaloup ${paper_filter} --input step --samples 3)
exo_cli_case(oustaloup-float-sine 0 "^5,"
  ${tool} oustaloup ${paper_filter} --scalar float --input sine:1 --samples 5)
exo_cli_case(oustaloup-mpz 0 "^21,"
  ${tool} oustaloup ${paper_filter} --discretization mpz --coeffs)
exo_cli_case(oustaloup-nyquist 2 "Nyquist"
  ${tool} oustaloup --order -0.5 --sections 21 --band 1e-3 4e3 --ts 1e-3 --coeffs)
exo_cli_case(oustaloup-order 2 "order must lie in"
  ${tool} oustaloup --order 2.5 --sections 21 --band 1e-3 1e3 --ts 1e-3 --coeffs)
exo_cli_case(oustaloup-not-a-number 2 "--order"
  ${tool} oustaloup --order abc --sections 21 --band 1e-3 1e3 --ts 1e-3 --coeffs)
exo_cli_case(oustaloup-bad-input 2 "step or sine"
  ${tool} oustaloup ${paper_filter} --input ramp --samples 3)
exo_cli_case(oustaloup-no-mode 2 "either --coeffs or --input"
  ${tool} oustaloup ${paper_filter})
exo_cli_case(oustaloup-bad-scalar 2 "scalar"
  ${tool} oustaloup ${paper_filter} --scalar half --input step --samples 1)
exo_cli_case(no-subcommand 2 "subcommand"
  ${tool})
