# register (issue 5, the paper's mode so far): a cloud onto itself converges at once, a capped run
# that cannot converge exits 1 with its diagnostics written, and each bad input exits 2.
set(REG register)
set(RD ${CLI_DATA}/register)
set(BUN ${SHARED}/bunny/bun000.ply)

roverkit_add_cli_test(reg_help EXIT 0 STDOUT "usage: register.*--init-xyzrpy.*Example:" COMMAND ${REG} --help)
roverkit_add_cli_test(reg_onto_itself EXIT 0 STDOUT "converged: true"
                      COMMAND sh -c "@BIN@/${REG} -q --fixed ${BUN} --moving ${BUN} -o @W@/T.yaml && cat @W@/T.yaml")
roverkit_add_cli_test(reg_not_converged EXIT 1 STDERR "did not converge \\(diagnostics written, converged: false\\)"
                      PRESENT "@W@/T.yaml"
                      COMMAND ${REG} -q --fixed ${BUN} --moving ${BUN} --init ${RD}/shift_1cm.yaml --max-iterations 1 -o @W@/T.yaml)
roverkit_add_cli_test(reg_nonrigid_init EXIT 2 STDERR "not a rotation|rigid|orthonormal" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init ${RD}/nonrigid.yaml -o @W@/T.yaml)
roverkit_add_cli_test(reg_missing_cloud EXIT 2 STDERR "no such file, in .*nosuch.pcd" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed @W@/nosuch.pcd --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_too_few_points EXIT 2 STDERR "100" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${CLI_DATA}/good.pcd --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_xyzrpy EXIT 2 STDERR "init-xyzrpy" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init-xyzrpy 1,2,3 -o @W@/T.yaml)
roverkit_add_cli_test(reg_dataset_without_maps EXIT 2 STDERR "at least two range maps"
                      COMMAND ${REG} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4)
# A flat, featureless patch: every registration.csv row flagged degenerate (tests/cli/register_flat.sh).
# enable when register's default mode lands (issue 5)
# roverkit_add_cli_test(reg_flat_degenerate EXIT 0 STDOUT "every row of [0-9]+ degenerate"
#                       COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/register_flat.sh @BIN@ ${PROJECT_SOURCE_DIR})
