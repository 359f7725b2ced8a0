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
