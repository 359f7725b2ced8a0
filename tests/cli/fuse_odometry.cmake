# fuse-odometry: dead reckoning and the registration-only track (a hand-written registration.csv
# over example-4's odometry: two rows registered, one not converged and one missing, bridged),
# through --odometry and through --dataset, and each bad input (exit 2, one line, nothing written).
set(FO fuse-odometry)
set(FOD ${CLI_DATA}/fuse_odometry)
set(EX4DS ${PROJECT_SOURCE_DIR}/data/datasets/example-4)
set(FO_IN --odometry ${EX4DS}/odometry.csv --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml)

roverkit_add_cli_test(fo_help EXIT 0 STDOUT "usage: fuse-odometry.*registration.*--registration.*Example:"
                      COMMAND ${FO} --help)
roverkit_add_cli_test(fo_dead_reckoning EXIT 0 STDOUT "# timestamp tx ty tz qx qy qz qw\n0 0 0 0 0 0 0 1\n5.1166666670000005 0.1"
                      COMMAND ${FO} -q ${FO_IN} --mode dead-reckoning -o -)
# Step 2: 0.138 m, then a 0.16 rad turn (qz = sin 0.08); step 3 onwards from the wheel arcs.
roverkit_add_cli_test(fo_registration EXIT 0
                      STDOUT "\n7.733333334 0.138 0 0 0 0 0.07991[0-9]+ 0.9968[0-9]+\n14.1"
                      STDERR "2 intervals registered, 2 bridged with wheel odometry"
                      COMMAND ${FO} -v ${FO_IN} --mode registration --registration ${FOD}/example4_registration.csv -o -)
roverkit_add_cli_test(fo_registration_dataset EXIT 0
                      PRESENT "@W@/ds/trajectory.tum" "@W@/ds/trajectory.tum.config.yaml"
                      STDOUT "mode: .registration.\n"
                      COMMAND sh -c "cp -r ${EX4DS} ds && cp ${FOD}/example4_registration.csv ds/registration.csv && @BIN@/${FO} -q --dataset ds --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml --mode registration && grep -c . ds/trajectory.tum && cat ds/trajectory.tum.config.yaml")
roverkit_add_cli_test(fo_registration_bad_step EXIT 2
                      STDERR "registration row 1 -> 9: step 9 is not an odometry step, in .*bad_step.csv:4"
                      ABSENT "@W@/t.tum*"
                      COMMAND ${FO} ${FO_IN} --mode registration --registration ${FOD}/bad_step.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_registration_missing EXIT 2 STDERR "no registration.csv in the dataset \\(run register --dataset first, or use --mode dead-reckoning\\), in .*ds/registration.csv"
                      ABSENT "@W@/ds/trajectory.tum*"
                      SETUP "cp -r ${EX4DS} ds"
                      COMMAND ${FO} --dataset ds --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml --mode registration)
roverkit_add_cli_test(fo_registration_needs_file EXIT 2 STDERR "--registration is required with --odometry"
                      ABSENT "@W@/t.tum*"
                      COMMAND ${FO} ${FO_IN} --mode registration -o @W@/t.tum)
roverkit_add_cli_test(fo_registration_only_in_its_mode EXIT 2 STDERR "--registration is read only by --mode registration"
                      ABSENT "@W@/t.tum*"
                      COMMAND ${FO} ${FO_IN} --mode dead-reckoning --registration ${FOD}/example4_registration.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_bad_mode EXIT 2 STDERR "mode" ABSENT "@W@/t.tum*"
                      COMMAND ${FO} ${FO_IN} --mode ekf -o @W@/t.tum)

# --mode ekf (issue 6, started): the same rows through the filter, with the covariance sidecar;
# a negative noise density and a row naming an unknown step exit 2 with nothing written.
roverkit_add_cli_test(fo_ekf EXIT 0 STDERR "step 4: no registration row ends here: propagated.*ekf \\(clone\\) over 5 steps: 2 registrations used.*1 not converged, 1 steps without a row"
                      PRESENT "@W@/t.tum" "@W@/t.cov.csv"
                      COMMAND ${FO} -v ${FO_IN} --mode ekf --registration ${FOD}/example4_registration.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_ekf_negative_noise EXIT 2 STDERR "--q-long must be finite and >= 0" ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_IN} --mode ekf --q-long -1 --registration ${FOD}/example4_registration.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_ekf_bad_step EXIT 2
                      STDERR "registration row 1 -> 9: step 9 is not an odometry step, in .*bad_step.csv:4"
                      ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_IN} --mode ekf --registration ${FOD}/bad_step.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_ekf_nan EXIT 2 STDERR "column 'dyaw': 'nan' is not finite, in .*nan_dyaw.csv:4" ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_IN} --mode ekf --registration ${FOD}/nan_dyaw.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_ekf_not_positive_definite EXIT 2 STDERR "not positive definite, in .*not_pd.csv:3" ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_IN} --mode ekf --registration ${FOD}/not_pd.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_ekf_steps_out_of_order EXIT 2 STDERR "step 1 is out of order or repeated, in .*odometry_unordered.csv:4"
                      ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} --odometry ${FOD}/odometry_unordered.csv --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml
                              --mode ekf --registration ${FOD}/example4_registration.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_ekf_config_negative_noise EXIT 2 STDERR "q_phi must be finite and >= 0, in .*negative_noise.yaml:3"
                      ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} --config ${FOD}/negative_noise.yaml ${FO_IN} --registration ${FOD}/example4_registration.csv -o @W@/t.tum)

# ekf is the default mode: the covariance sidecar is written without --mode; a dataset without
# registration.csv says what to run.
roverkit_add_cli_test(fo_default_is_ekf EXIT 0 PRESENT "@W@/t.tum" "@W@/t.cov.csv"
                      STDOUT "mode: .ekf.\n"
                      COMMAND sh -c "@BIN@/${FO} -q --odometry ${EX4DS}/odometry.csv --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml --registration ${FOD}/example4_registration.csv -o @W@/t.tum && cat @W@/t.tum.config.yaml")
roverkit_add_cli_test(fo_default_needs_registration EXIT 2 STDERR "no registration.csv in the dataset"
                      ABSENT "@W@/ds/trajectory.tum*"
                      SETUP "cp -r ${EX4DS} ds"
                      COMMAND ${FO} --dataset ds --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml)

# Outputs checked before any work: a missing directory, a directory at the covariance sidecar's
# path (nothing written); a symlink to a device is written through with no sidecar beside it.
set(FO_EKF ${FO_IN} --registration ${FOD}/example4_registration.csv)
string(REPLACE ";" " " FO_EKF_SH "${FO_EKF}")
roverkit_add_cli_test(fo_output_dir_missing EXIT 2 STDERR "output directory does not exist, in .*nodir/t.tum"
                      ABSENT "@W@/nodir"
                      COMMAND ${FO} ${FO_EKF} -o @W@/nodir/t.tum)
roverkit_add_cli_test(fo_cov_sidecar_is_directory EXIT 2 STDERR "output is a directory, in .*t.cov.csv"
                      SETUP "mkdir t.cov.csv"
                      ABSENT "@W@/t.tum" "@W@/t.tum.config.yaml" "@W@/.t.*"
                      COMMAND ${FO} ${FO_EKF} -o @W@/t.tum)
roverkit_add_cli_test(fo_output_symlink_to_dev_null EXIT 0 STDOUT "^t.tum
link kept
$"
                      SETUP "ln -s /dev/null t.tum"
                      ABSENT "@W@/t.cov.csv" "@W@/t.tum.config.yaml"
                      COMMAND sh -c "@BIN@/${FO} -q ${FO_EKF_SH} -o @W@/t.tum && ls -A @W@ && test -L @W@/t.tum && test -c /dev/null && echo link kept")
roverkit_add_cli_test(fo_bad_sigma_flag EXIT 2 STDERR "error: --registration-sigma-xy must be finite and > 0"
                      ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_EKF} --registration-sigma-xy 0 -o @W@/t.tum)
# Two options that conflict are named where each came from: the flag (the message as it always
# was, fo_registration_only_in_its_mode), or the --config key with file:line.
roverkit_add_cli_test(fo_registration_only_in_its_mode_config EXIT 2
                      STDERR "^fuse-odometry: error: --registration is read only by mode registration and ekf, in c.yaml:1\n$"
                      SETUP "printf 'mode: dead-reckoning\\n' > c.yaml" ABSENT "@W@/t.tum*"
                      COMMAND ${FO} --config c.yaml ${FO_IN} --registration ${FOD}/example4_registration.csv -o @W@/t.tum)
roverkit_add_cli_test(fo_dataset_odometry_conflict EXIT 2
                      STDERR "^fuse-odometry: error: give --dataset DIR or --odometry FILE \\(see --help\\)\n$"
                      COMMAND ${FO} ${FO_IN} --dataset ${EX4DS})
roverkit_add_cli_test(fo_dataset_odometry_conflict_config EXIT 2
                      STDERR "^fuse-odometry: error: give --dataset DIR or odometry FILE, in c.yaml:1\n$"
                      SETUP "printf 'odometry: o.csv\\n' > c.yaml"
                      COMMAND ${FO} --config c.yaml --dataset ${EX4DS})

# An output that names what the run reads (an input flag's file, or the dataset's own files) is
# refused before any work; the file is left as it was.
roverkit_add_cli_test(fo_output_is_odometry EXIT 2 STDERR "the output is an input \\(the dataset's odometry.csv\\): nothing was written"
                      SETUP "cp -r ${EX4DS} ds"
                      COMMAND sh -c "@BIN@/${FO} --dataset ds --mode dead-reckoning -o ds/odometry.csv; rc=$?; cmp -s ds/odometry.csv ${EX4DS}/odometry.csv && exit $rc")
roverkit_add_cli_test(fo_output_is_registration EXIT 2 STDERR "the output is an input \\(--registration\\): nothing was written, in r.csv"
                      SETUP "cp ${FOD}/example4_registration.csv r.csv"
                      COMMAND sh -c "@BIN@/${FO} --odometry ${EX4DS}/odometry.csv --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml --registration r.csv --mode ekf -o r.csv; rc=$?; cmp -s r.csv ${FOD}/example4_registration.csv && exit $rc")

# The covariance sidecar never describes another trajectory (review: an ekf run's t.cov.csv
# stayed beside a later dead-reckoning t.tum, and evaluate-trajectory took its covariance for
# that trajectory's: ANEES in the hundreds). A mode without covariance removes it once its
# trajectory is written; a directory there is left alone; a sidecar path that is an input is
# refused before any work; ekf to standard output warns that its covariance has nowhere to go.
string(REPLACE ";" " " FO_IN_SH "${FO_IN}")
roverkit_add_cli_test(fo_dead_reckoning_removes_stale_sidecar EXIT 0
                      STDERR "info: removed .*t.cov.csv, the covariance sidecar of an earlier trajectory \\(this one has none\\)"
                      SETUP "@BIN@/${FO} -q ${FO_EKF_SH} -o t.tum && test -f t.cov.csv"
                      PRESENT "@W@/t.tum" "@W@/t.tum.config.yaml" ABSENT "@W@/t.cov.csv" "@W@/.t.*"
                      COMMAND ${FO} -v ${FO_IN} --mode dead-reckoning -o @W@/t.tum)
roverkit_add_cli_test(fo_registration_removes_stale_sidecar EXIT 0
                      SETUP "@BIN@/${FO} -q ${FO_EKF_SH} -o t.tum && test -f t.cov.csv"
                      PRESENT "@W@/t.tum" ABSENT "@W@/t.cov.csv" "@W@/.t.*"
                      COMMAND ${FO} -q ${FO_EKF} --mode registration -o @W@/t.tum)
# The pipeline of the review: ekf, then dead reckoning to the same file, then the evaluation,
# which finds no sidecar and so reports no consistency block.
roverkit_add_cli_test(fo_stale_sidecar_not_evaluated EXIT 0 STDOUT "max_horizontal_error: [^\n]*\n$"
                      ABSENT "@W@/t.cov.csv"
                      COMMAND sh -c "@BIN@/${FO} -q ${FO_EKF_SH} -o t.tum && @BIN@/${FO} -q ${FO_IN_SH} --mode dead-reckoning -o t.tum && @BIN@/evaluate-trajectory -q --estimate t.tum --reference ${EX4DS}/groundtruth.tum --align first")
roverkit_add_cli_test(fo_ekf_replaces_sidecar EXIT 0 STDOUT "^step,alpha,cov00,cov01,cov02,cov11,cov12,cov22\n0,"
                      SETUP "printf 'step,alpha,cov00,cov01,cov02,cov11,cov12,cov22\\n7,0,1,0,0,1,0,1\\n' > t.cov.csv"
                      COMMAND sh -c "@BIN@/${FO} -q ${FO_EKF_SH} -o t.tum && head -2 t.cov.csv")
roverkit_add_cli_test(fo_stale_sidecar_directory_left EXIT 0 SETUP "mkdir t.cov.csv"
                      PRESENT "@W@/t.tum" "@W@/t.cov.csv"
                      COMMAND ${FO} -q ${FO_IN} --mode dead-reckoning -o @W@/t.tum)
roverkit_add_cli_test(fo_sidecar_path_is_input EXIT 2
                      STDERR "^fuse-odometry: error: the output is an input \\(--odometry\\): nothing was written, in t.cov.csv \\(see --help\\)\n$"
                      SETUP "cp ${EX4DS}/odometry.csv t.cov.csv"
                      ABSENT "@W@/t.tum*"
                      COMMAND sh -c "@BIN@/${FO} --odometry t.cov.csv --rover ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml --mode dead-reckoning -o t.tum; rc=$?; cmp -s t.cov.csv ${EX4DS}/odometry.csv && exit $rc")
roverkit_add_cli_test(fo_ekf_stdout_warns_no_sidecar EXIT 0 STDOUT "^# timestamp tx ty tz qx qy qz qw\n0 0 0 0 0 0 0 1\n"
                      STDERR "^fuse-odometry: warning: the ekf covariance is not written: standard output \\(-o -\\) carries no covariance sidecar\n$"
                      ABSENT "@W@/*.cov.csv" "@W@/-*"
                      COMMAND ${FO} ${FO_EKF} -o -)
roverkit_add_cli_test(fo_ekf_stdout_quiet EXIT 0 STDERR "^$" COMMAND ${FO} -q ${FO_EKF} -o -)

# A registration row whose motion no rover step can be (review: dx = 1e308 chained into poses
# at 1e308 m, exit 0) is bad input at its line: translation beyond 10 m + 10 times the wheels'
# travel between its steps, or an angle beyond 2 pi. Rows the mode does not use (not
# converged) are not held to it; a large but possible motion still passes.
roverkit_add_cli_test(fo_registration_absurd_dx EXIT 2
                      STDERR "^fuse-odometry: error: registration row 0 -> 1: its translation, 100 m, is far beyond the wheels' travel between the steps, 0.149911 m \\(limit 11.4991 m: 10 m \\+ 10 times the travel\\), in r.csv:3\n$"
                      SETUP "sed 's/^0,1,0.138,/0,1,100,/' ${FOD}/example4_registration.csv > r.csv"
                      ABSENT "@W@/t.tum*"
                      COMMAND ${FO} ${FO_IN} --mode registration --registration r.csv -o t.tum)
roverkit_add_cli_test(fo_ekf_absurd_dx EXIT 2
                      STDERR "registration row 0 -> 1: its translation, 100 m, is far beyond .*, in r.csv:3\n$"
                      SETUP "sed 's/^0,1,0.138,/0,1,100,/' ${FOD}/example4_registration.csv > r.csv"
                      ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_IN} --mode ekf --registration r.csv -o t.tum)
roverkit_add_cli_test(fo_ekf_absurd_dyaw EXIT 2
                      STDERR "^fuse-odometry: error: column 'dyaw': 1e\\+300 rad is not the angle of one step \\(\\|angle\\| <= 2 pi\\), in r.csv:4\n$"
                      SETUP "sed 's/^1,2,0,0,0,0,0,0.16,/1,2,0,0,0,0,0,1e300,/' ${FOD}/example4_registration.csv > r.csv"
                      ABSENT "@W@/t.tum*" "@W@/t.cov.csv"
                      COMMAND ${FO} ${FO_IN} --mode ekf --registration r.csv -o t.tum)
roverkit_add_cli_test(fo_registration_absurd_row_not_used EXIT 0 PRESENT "@W@/t.tum"
                      SETUP "sed 's/^2,3,0.5,/2,3,100,/' ${FOD}/example4_registration.csv > r.csv"
                      COMMAND ${FO} -q ${FO_IN} --mode registration --registration r.csv -o t.tum)
# Beyond any rover step (|d| > 1e4 m), whatever the odometry: the reader's own bound.
roverkit_add_cli_test(fo_registration_dx_beyond_any_step EXIT 2
                      STDERR "^fuse-odometry: error: column 'dx': 1e\\+308 m is beyond any rover step \\(\\|d\\| <= 1e4 m\\), in r.csv:3\n$"
                      SETUP "sed 's/^0,1,0.138,/0,1,1e308,/' ${FOD}/example4_registration.csv > r.csv"
                      ABSENT "@W@/t.tum*"
                      COMMAND ${FO} ${FO_IN} --mode registration --registration r.csv -o t.tum)
roverkit_add_cli_test(fo_registration_large_motion_passes EXIT 0 STDOUT "\n5.1166666670000005 11 0 0 0 0 0 1\n"
                      SETUP "sed 's/^0,1,0.138,/0,1,11,/' ${FOD}/example4_registration.csv > r.csv"
                      COMMAND ${FO} -q ${FO_IN} --mode registration --registration r.csv -o -)
