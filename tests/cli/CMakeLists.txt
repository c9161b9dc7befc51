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
# TV-2 (it2_typereduction_ref.out): exact [y_l, y_r] = [-17/40, 5/22].
set(tv2 --yl=-1,-0.55,-0.1,0.4,0.9 --yr=-0.8,-0.35,0.1,0.6,1.1 --flo=0.05,0.2,0.4,0.1,0 --fhi=0.25,0.55,0.8,0.35,0.1)
foreach(method km ekm eiasc)
  exo_cli_case(it2-${method} 0 "^-0\\.42(4999999999999|5000000000000)[0-9]*,0\\.2272727272727[0-9]*,-0\\.0988636363636[0-9]*$"
    ${tool} it2-tr --method ${method} ${tv2})
endforeach()
exo_cli_case(it2-nt 0 "-0\\.10089285714285[0-9]*$" ${tool} it2-tr --method nt ${tv2})
exo_cli_case(it2-bmm 0 "-0\\.1048373983739[0-9]*$" ${tool} it2-tr --method bmm ${tv2})
exo_cli_case(it2-wm 0 ",-0\\.08648469[0-9]*$" ${tool} it2-tr --method wm ${tv2})
exo_cli_case(it2-paper 0 "^-?[0-9.e-]+,-?[0-9.e-]+,-?[0-9.e-]+$" ${tool} it2-tr --method paper ${tv2})
exo_cli_case(it2-lengths 2 "same length" ${tool} it2-tr --method km --yl=0,1 --yr=0,1 --flo=0.1 --fhi=0.2,0.3)
exo_cli_case(it2-negative 2 "negative" ${tool} it2-tr --method km --yl=0,1 --yr=0,1 --flo=-0.1,0 --fhi=0.2,0.3)
exo_cli_case(it2-inverted 2 "inverted firing" ${tool} it2-tr --method km --yl=0,1 --yr=0,1 --flo=0.5,0 --fhi=0.2,0.3)
exo_cli_case(it2-method 2 "unknown reducer" ${tool} it2-tr --method magic --yl=0 --yr=0 --flo=0 --fhi=1)
exo_cli_case(it2-not-number 2 "not a number" ${tool} it2-tr --method km --yl=0,x --yr=0,1 --flo=0,0 --fhi=1,1)
# Hanging posture q = 0: cuff at (60.35 mm + scap, 0, -(link - elbow offset + fullarm)).
exo_cli_case(fk-hanging 0 "^cuff_m,0\\.14035[0-9]*,[-0-9.e]+,-0\\.5290000[0-9]*$" ${tool} fk --q 0,0,0,0,0)
exo_cli_case(fk-jacobian 0 "^J_z," ${tool} fk --q 0.4,0.4,-0.1,-0.1,0.1)
# At rest tau = G; the row labels are documented output.
exo_cli_case(dyn-rows 0 "^M_5,.*" ${tool} dyn --q 0.4,0.4,-0.1,-0.1,0.1 --qd 0,0,0,0,0)
exo_cli_case(dyn-tau 0 "^tau," ${tool} dyn --q 0.4,0.4,-0.1,-0.1,0.1 --qd=-0.4,0.6,-1.5,-1.5,1 --qdd 1,0,0,0,0)
exo_cli_case(fk-count 2 "expected 5 comma-separated values, got 2" ${tool} fk --q 1,2)
exo_cli_case(fk-not-number 2 "'x' is not a number" ${tool} fk --q 1,2,3,4,x)
exo_cli_case(dyn-missing-qd 2 "qd" ${tool} dyn --q 0,0,0,0,0)
exo_cli_case(dyn-not-finite 2 "not a finite number" ${tool} dyn --q 0,0,0,0,0 --qd 0,0,0,0,inf)
set(study $<TARGET_FILE:exo-study>)
set(scenarios ${PROJECT_SOURCE_DIR}/sim-host/scenarios)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_key.toml "name = \"x\"\nspeed = 3\n")
exo_cli_case(study-run 0 "^run: s3 gravity: ise" ${study} run --scenario ${scenarios}/s3.toml --controller gravity
  --out ${CMAKE_CURRENT_BINARY_DIR}/study-run)
exo_cli_case(study-bad-controller 2 "unknown controller 'afitsm'" ${study} run --scenario ${scenarios}/s1.toml
  --controller afitsm --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(study-bad-file 2 "bad_key.toml:2: unknown key 'speed'" ${study} run
  --scenario ${CMAKE_CURRENT_BINARY_DIR}/bad_key.toml --controller smc --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(study-missing-file 2 "cannot open scenario file" ${study} run --scenario /nonexistent.toml
  --controller smc --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
# The device description: the shipped file, a bad one (file and line), and a run that trips the
# device's limits ends there (SMC with the paper's gains chatters past joint speed limits).
set(device ${PROJECT_SOURCE_DIR}/firmware/boards/host/device.toml)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_device.toml "colour = 3\n")
exo_cli_case(study-run-device 0 "^run: s3 afitsmc: ise" ${study} run --scenario ${scenarios}/s3.toml
  --controller afitsmc --device ${device} --out ${CMAKE_CURRENT_BINARY_DIR}/study-run-device)
exo_cli_case(study-bad-device 2 "bad_device.toml:1: unknown key 'colour'" ${study} run
  --scenario ${scenarios}/s3.toml --controller afitsmc --device ${CMAKE_CURRENT_BINARY_DIR}/bad_device.toml
  --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(study-run-trip 0 "supervisor fault at tick [0-9]+: velocity-limit.*the run ends there" ${study}
  run --scenario ${scenarios}/s1.toml --controller smc --out ${CMAKE_CURRENT_BINARY_DIR}/study-run-trip)
exo_cli_case(study-missing-option 2 "--out" ${study} run --scenario ${scenarios}/s1.toml --controller smc)
exo_cli_case(study-bad-budget 2 "budget" ${study} paper --out ${CMAKE_CURRENT_BINARY_DIR}/unused --budget 0)
# The endurance study on a 2 s cut of endurance.toml with 1 s blocks (the full one: docs/results.md).
file(READ ${scenarios}/endurance.toml endurance_text)
string(REGEX REPLACE "duration_s = [0-9.]+" "duration_s = 2.0" short_endurance "${endurance_text}")
string(REGEX REPLACE "force_period_s = [0-9.]+" "force_period_s = 1.0" short_endurance
       "${short_endurance}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/short_endurance.toml "${short_endurance}")
exo_cli_case(study-endurance 0 "^endurance: wrote .*/summary.md" ${study} endurance
  --scenario ${CMAKE_CURRENT_BINARY_DIR}/short_endurance.toml --no-plots
  --out ${CMAKE_CURRENT_BINARY_DIR}/study-endurance)
# Population sweeps (the engines and merge checks: tests/sweep, unit/study/sweep_test.cpp).
set(ci_sweep ${PROJECT_SOURCE_DIR}/tests/sweep/ci.toml)
exo_cli_case(sweep-case 0 "^run: s2#7 passivity: ise" ${study} sweep --sweep ${ci_sweep} --case 7
  --controller passivity --out ${CMAKE_CURRENT_BINARY_DIR}/sweep-case)
exo_cli_case(sweep-bad-file 2 "s1\\.toml:4: unknown key 'description'" ${study} sweep
  --sweep ${scenarios}/s1.toml --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(sweep-bad-shard 2 "--shard '4/4': K must lie in 0 to N - 1" ${study} sweep
  --sweep ${ci_sweep} --shard 4/4 --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(sweep-shard-syntax 2 "--shard '1-4': expected K/N" ${study} sweep
  --sweep ${ci_sweep} --shard 1-4 --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(sweep-case-range 2 "--case 64: the sweep has 64 cases" ${study} sweep
  --sweep ${ci_sweep} --case 64 --controller gravity --out ${CMAKE_CURRENT_BINARY_DIR}/unused)
exo_cli_case(merge-missing-shard 2 "nothing.jsonl: cannot open shard file" ${study} merge
  --out ${CMAKE_CURRENT_BINARY_DIR}/unused ${CMAKE_CURRENT_BINARY_DIR}/nothing.jsonl)
# Tuning runs every case per evaluation: a 3-case cut of the CI sweep keeps it to seconds.
file(READ ${ci_sweep} ci_sweep_text)
string(REPLACE "count = 64" "count = 3" tune_sweep_text "${ci_sweep_text}")
string(REPLACE "../../sim-host/scenarios" "${scenarios}" tune_sweep_text "${tune_sweep_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tune_sweep.toml "${tune_sweep_text}")
exo_cli_case(tune-sweep 0 "^tune: passivity 2 evaluations, objective [0-9.e+-]+ .*worst:peak_force, trips [0-9]+ \\(defaults [0-9]+\\)$"
  ${study} tune --sweep ${CMAKE_CURRENT_BINARY_DIR}/tune_sweep.toml --controller passivity
  --objective worst:peak_force --budget 2)
exo_cli_case(tune-sweep-objective 2 "STAT must be median, mean, p95 or worst" ${study} tune
  --sweep ${ci_sweep} --controller passivity --objective p50:ise --budget 1)
exo_cli_case(tune-sweep-and-scenario 2 "excludes" ${study} tune --sweep ${ci_sweep}
  --scenario ${scenarios}/tune.toml --controller passivity --budget 1)
exo_cli_case(study-endurance-bad-csv-every 2 "--csv-every" ${study} endurance
  --out ${CMAKE_CURRENT_BINARY_DIR}/unused --csv-every 0)
exo_cli_case(no-subcommand 2 "subcommand"
  ${tool})

# The firmware's host board and the plant: bad options and files are refused before any bus is
# touched (status 2); a missing bus is status 1 with the way out in the message.
set(fw $<TARGET_FILE:exo-fw>)
set(plant $<TARGET_FILE:exo-plant>)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_fault.toml
  "name = \"x\"\nforce = []\n[initial]\nq = [0,0,0,0,0]\nqd = [0,0,0,0,0]\n[faults]\nsilent_motor = 6\n")
exo_cli_case(fw-bad-controller 2 "unknown controller 'pid'" ${fw} --controller pid)
exo_cli_case(fw-bad-mode 2 "--mode" ${fw} --mode fast)
exo_cli_case(fw-bad-rate 2 "--rate" ${fw} --rate 0)
exo_cli_case(fw-bad-overruns 2 "--max-overruns" ${fw} --max-overruns -1)
exo_cli_case(fw-no-bus 1 "cannot open nocan0 and nocan1" ${fw} --bus0 nocan0 --bus1 nocan1)
exo_cli_case(fw-bad-device 2 "bad_device.toml:1: unknown key 'colour'" ${fw}
  --device ${CMAKE_CURRENT_BINARY_DIR}/bad_device.toml)
exo_cli_case(plant-no-scenario 2 "--scenario" ${plant})
exo_cli_case(plant-bad-scenario 2 "bad_key.toml:2: unknown key 'speed'" ${plant}
  --scenario ${CMAKE_CURRENT_BINARY_DIR}/bad_key.toml)
exo_cli_case(plant-bad-fault-file 2 "bad_fault.toml:7: 'faults.silent_motor' must be a joint, 1 to 5" ${plant}
  --scenario ${CMAKE_CURRENT_BINARY_DIR}/bad_fault.toml)
exo_cli_case(plant-bad-fault-key 2 "--fault: unknown key 'explode'" ${plant}
  --scenario ${scenarios}/s1.toml --fault explode=1)
exo_cli_case(plant-bad-fault-value 2 "--fault: 'faults.loss_bus1' must be in \\[0, 1\\]" ${plant}
  --scenario ${scenarios}/s1.toml --fault loss_bus1=1.5)
exo_cli_case(plant-bad-fault-syntax 2 "--fault: expected KEY=VALUE" ${plant}
  --scenario ${scenarios}/s1.toml --fault silent_motor)
exo_cli_case(plant-bad-device 2 "bad_device.toml:1: unknown key 'colour'" ${plant}
  --scenario ${scenarios}/s1.toml --device ${CMAKE_CURRENT_BINARY_DIR}/bad_device.toml)
exo_cli_case(plant-no-bus 1 "cannot open nocan0 and nocan1" ${plant} --scenario ${scenarios}/s1.toml
  --bus0 nocan0 --bus1 nocan1)
exo_cli_case(study-run-fixed 0 "^run: s3 afitsmc: ise" ${study} run --scenario ${scenarios}/s3.toml --controller afitsmc
  --scalar fixed --out ${CMAKE_CURRENT_BINARY_DIR}/study-run-fixed)
exo_cli_case(study-bad-scalar 2 "--scalar" ${study} run --scenario ${scenarios}/s3.toml --controller afitsmc
  --scalar half --out ${CMAKE_CURRENT_BINARY_DIR}/unused)

# SIGINT/SIGTERM end a run at the next tick, with the firmware's safe stop and the outputs written.
file(READ ${scenarios}/s3.toml long_s3_text)
string(REGEX REPLACE "duration_s = [0-9.]+" "duration_s = 600" long_s3 "${long_s3_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/long_s3.toml "${long_s3}")
foreach(signal INT TERM)
  add_test(NAME cli-study-sig${signal}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_signal ${signal} 1.5 ${CMAKE_CURRENT_BINARY_DIR}/sig${signal} --
            ${study} run --scenario ${CMAKE_CURRENT_BINARY_DIR}/long_s3.toml --controller gravity
            --out ${CMAKE_CURRENT_BINARY_DIR}/sig${signal})
  set_tests_properties(cli-study-sig${signal} PROPERTIES LABELS "unit;cli" TIMEOUT 120)
endforeach()
