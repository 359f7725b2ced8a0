# register (issue 5): a cloud onto itself converges at once (default and paper modes), a capped
# run that cannot converge exits 1 with its diagnostics written, each bad input exits 2, and a
# flat patch is flagged degenerate.
set(REG register)
set(RD ${CLI_DATA}/register)
set(BUN ${SHARED}/bunny/bun000.ply)

roverkit_add_cli_test(reg_help EXIT 0 STDOUT "usage: register.*--init-xyzrpy.*Example:" COMMAND ${REG} --help)
roverkit_add_cli_test(reg_onto_itself EXIT 0 STDOUT "converged: true"
                      COMMAND sh -c "@BIN@/${REG} -q --fixed ${BUN} --moving ${BUN} -o @W@/T.yaml && cat @W@/T.yaml")
roverkit_add_cli_test(reg_paper_onto_itself EXIT 0 STDOUT "mode: paper.*converged: true"
                      COMMAND sh -c "@BIN@/${REG} -q --mode paper --fixed ${BUN} --moving ${BUN} -o @W@/T.yaml && cat @W@/T.yaml")
roverkit_add_cli_test(reg_covariance_written EXIT 0 STDOUT "covariance: .*degenerate: false"
                      COMMAND sh -c "@BIN@/${REG} -q --fixed ${BUN} --moving ${BUN} --init ${RD}/shift_1cm.yaml -o @W@/T.yaml && cat @W@/T.yaml")
roverkit_add_cli_test(reg_not_converged EXIT 1 STDERR "did not converge: no convergence in 1 iterations.*\\(diagnostics written, converged: false\\)"
                      PRESENT "@W@/T.yaml"
                      COMMAND ${REG} -q --fixed ${BUN} --moving ${BUN} --init ${RD}/shift_1cm.yaml --max-iterations 1 -o @W@/T.yaml)
roverkit_add_cli_test(reg_nonrigid_init EXIT 2 STDERR "not a rotation|rigid|orthonormal" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init ${RD}/nonrigid.yaml -o @W@/T.yaml)
roverkit_add_cli_test(reg_negative_max_range EXIT 2 STDERR "max_range_m must be >= 0" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --max-range -1 -o @W@/T.yaml)
roverkit_add_cli_test(reg_missing_cloud EXIT 2 STDERR "no such file, in .*nosuch.pcd" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed @W@/nosuch.pcd --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_too_few_points EXIT 2 STDERR "100" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${CLI_DATA}/good.pcd --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_empty_cloud EXIT 2 STDERR "no finite points, in .*empty.pcd" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${RD}/empty.pcd --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_only_nan EXIT 2 STDERR "no finite points, in .*only_nan.pcd" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${RD}/only_nan.pcd -o @W@/T.yaml)
roverkit_add_cli_test(reg_no_overlap EXIT 2 STDERR "too few points in overlap" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init-xyzrpy 10,0,0,0,0,0 -o @W@/T.yaml)
roverkit_add_cli_test(reg_no_xyz_field EXIT 2 STDERR "no 'x' field, in .*no_xyz.pcd" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${RD}/no_xyz.pcd --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_init_unknown_key EXIT 2 STDERR "unknown key 'sclae', in .*unknown_key.yaml:2" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init ${RD}/unknown_key.yaml -o @W@/T.yaml)
roverkit_add_cli_test(reg_config_unknown_key EXIT 2 STDERR "unknown key 'robustt', in .*unknown_config.yaml:2" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --config ${RD}/unknown_config.yaml --fixed ${BUN} --moving ${BUN} -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_robust EXIT 2 STDERR "robust" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --robust median -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_stop_factor EXIT 2 STDERR "stop_factor" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --stop-factor 0 -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_xyzrpy EXIT 2 STDERR "init-xyzrpy" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init-xyzrpy 1,2,3 -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_pairs_back EXIT 2 STDERR "--pairs-back must be in \\[1, 16\\]"
                      COMMAND ${REG} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4 --pairs-back 0)
roverkit_add_cli_test(reg_bad_jobs EXIT 2 STDERR "--jobs must be in \\[0, 256\\]"
                      COMMAND ${REG} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4 --jobs -1)
roverkit_add_cli_test(reg_dataset_without_maps EXIT 2 STDERR "at least two range maps"
                      COMMAND ${REG} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4)
# A flat, featureless patch: every registration.csv row flagged degenerate (tests/cli/register_flat.sh).
roverkit_add_cli_test(reg_flat_degenerate EXIT 0 STDOUT "every row of [0-9]+ degenerate, with large y and yaw variances; the same rows with --jobs 1"
                      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/register_flat.sh @BIN@ ${PROJECT_SOURCE_DIR})
