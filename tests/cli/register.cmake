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
roverkit_add_cli_test(reg_negative_max_range EXIT 2 STDERR "--max-range must be >= 0" ABSENT "@W@/T.yaml*"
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
roverkit_add_cli_test(reg_bad_stop_factor EXIT 2 STDERR "--stop-factor must be in \\(0, 1\\)" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --stop-factor 0 -o @W@/T.yaml)
# --verbose: one line per pyramid level after the summary, the finest (level 0) last.
roverkit_add_cli_test(reg_verbose_levels EXIT 0
                      STDERR "converged, [^\n]* s\n(register: info: level [1-9][^\n]*\n)+register: info: level 0: voxel [0-9.e-]+ mm, gate [0-9.e-]+ mm, 40256 / 40256 points, [0-9]+ steps?, [0-9]+ pairs, moved [0-9.e-]+ mm, [0-9.e-]+ ms\n$"
                      COMMAND ${REG} -v --fixed ${BUN} --moving ${BUN} --init ${RD}/shift_1cm.yaml -o @W@/T.yaml)
# --aligned: the moving map moved into the fixed frame by the result (PLY for a .ply name);
# registered onto the fixed map again it gives the identity. Written also when the registration
# does not converge; refused before any work where it would collide with -o or an input.
roverkit_add_cli_test(reg_aligned_is_the_moving_map_moved EXIT 0 STDOUT "^ply\naligned ok\n$"
                      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/register_aligned.sh @BIN@ ${SHARED} @W@)
roverkit_add_cli_test(reg_aligned_written_when_not_converged EXIT 1 STDERR "did not converge"
                      PRESENT "@W@/T.yaml" "@W@/al.pcd"
                      COMMAND ${REG} -q --fixed ${BUN} --moving ${BUN} --init ${RD}/shift_1cm.yaml --max-iterations 1 -o @W@/T.yaml --aligned @W@/al.pcd)
roverkit_add_cli_test(reg_aligned_and_output_on_stdout EXIT 2
                      STDERR "^register: error: -o - and --aligned - would both go to standard output: give one a file \\(see --help\\)\n$"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} -o - --aligned -)
roverkit_add_cli_test(reg_aligned_is_the_output EXIT 2
                      STDERR "^register: error: --aligned names the same file as -o or its resolved config, in .*T.yaml.config.yaml \\(see --help\\)\n$"
                      ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} -o @W@/T.yaml --aligned @W@/T.yaml.config.yaml)
roverkit_add_cli_test(reg_aligned_is_an_input EXIT 2 STDERR "the output is an input \\(--moving\\)"
                      ABSENT "@W@/T.yaml*"
                      COMMAND sh -c "cp ${BUN} @W@/m.ply && @BIN@/${REG} --fixed ${BUN} --moving @W@/m.ply -o @W@/T.yaml --aligned @W@/m.ply")
roverkit_add_cli_test(reg_aligned_with_dataset EXIT 2
                      STDERR "--dataset registers its own maps: no --fixed, --moving, --init or --aligned"
                      COMMAND ${REG} --dataset @W@ --aligned @W@/al.pcd)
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

# Outputs checked before any work (exit 2 naming the path, nothing written): a missing directory
# (with --dataset, reported before the dataset's maps are even looked at), a directory where the
# resolved config goes; an output that is a symlink to a device is written through, the link kept
# and no sidecar beside it.
roverkit_add_cli_test(reg_output_dir_missing EXIT 2 STDERR "output directory does not exist, in .*nodir/T.yaml"
                      ABSENT "@W@/nodir"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} -o @W@/nodir/T.yaml)
roverkit_add_cli_test(reg_dataset_output_dir_missing EXIT 2 STDERR "output directory does not exist, in .*nodir/r.csv"
                      ABSENT "@W@/nodir"
                      COMMAND ${REG} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4 -o @W@/nodir/r.csv)
roverkit_add_cli_test(reg_config_sidecar_is_directory EXIT 2 STDERR "output is a directory, in .*out.yaml.config.yaml"
                      SETUP "mkdir out.yaml.config.yaml"
                      ABSENT "@W@/out.yaml" "@W@/.out.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} -o @W@/out.yaml)
roverkit_add_cli_test(reg_output_symlink_to_dev_null EXIT 0 STDOUT "^null.yaml
link kept
$"
                      SETUP "ln -s /dev/null null.yaml"
                      ABSENT "@W@/null.yaml.config.yaml"
                      COMMAND sh -c "@BIN@/${REG} -q --fixed ${BUN} --moving ${BUN} -o @W@/null.yaml && ls -A @W@ && test -L @W@/null.yaml && test -c /dev/null && echo link kept")
# List options: a trailing comma is an empty value like "0,,0".
roverkit_add_cli_test(reg_xyzrpy_trailing_comma EXIT 2 STDERR "--init-xyzrpy: empty value" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init-xyzrpy 0,0,0,0,0,0, -o @W@/T.yaml)
# A bad option value is named as the user gave it: the flag, or the config key with file:line.
roverkit_add_cli_test(reg_bad_voxel_flag EXIT 2 STDERR "error: --voxel must be >= 0" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --voxel -1 -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_voxel_config EXIT 2 STDERR "error: voxel must be >= 0, in .*bad_voxel.yaml:3"
                      SETUP "printf 'mode: default\\n\\nvoxel: -1\\n' > bad_voxel.yaml"
                      ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --config @W@/bad_voxel.yaml --fixed ${BUN} --moving ${BUN} -o @W@/T.yaml)

# Audit of 18 Dec 2026: a scan whose every point is repeated registers as the clean scan (its
# spacing had been 0: an internal error); one garbage point at 1e20 m is dropped with a warning
# (it had moved the working centre 2.5e15 m out); a map-level error names the map's file; a
# negative --turn-guesses-above-deg is refused before any work.
set(BUN_VARIANT "sh ${CMAKE_CURRENT_SOURCE_DIR}/bunny_variant.sh ${BUN}")
roverkit_add_cli_test(reg_duplicated_points EXIT 0 STDOUT "converged: true"
                      STDERR "twice.ply: 40256 exact duplicate point\\(s\\) dropped"
                      SETUP "${BUN_VARIANT} twice twice.ply"
                      COMMAND sh -c "@BIN@/${REG} -v --fixed @W@/twice.ply --moving ${BUN} --init ${RD}/shift_1cm.yaml -o @W@/T.yaml && cat @W@/T.yaml")
roverkit_add_cli_test(reg_far_outlier EXIT 0 STDOUT "converged: true"
                      STDERR "warning: .*far.ply: 1 far outlier point\\(s\\) dropped"
                      SETUP "${BUN_VARIANT} far far.ply"
                      COMMAND sh -c "@BIN@/${REG} --fixed @W@/far.ply --moving ${BUN} --init ${RD}/shift_1cm.yaml -o @W@/T.yaml && cat @W@/T.yaml")
roverkit_add_cli_test(reg_one_place_names_the_file EXIT 2
                      STDERR "1 usable points in the moving map .*39999 exact duplicates dropped.*, in .*one_place.ply"
                      ABSENT "@W@/T.yaml*"
                      SETUP "${BUN_VARIANT} one_place one_place.ply"
                      COMMAND ${REG} --fixed ${BUN} --moving @W@/one_place.ply -o @W@/T.yaml)
roverkit_add_cli_test(reg_bad_turn_guesses EXIT 2 STDERR "--turn-guesses-above-deg must be in \\[0, 360\\]"
                      ABSENT "@W@/r.csv*"
                      COMMAND ${REG} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4 --turn-guesses-above-deg -5 -o @W@/r.csv)
roverkit_add_cli_test(reg_voxel_too_small_names_the_map EXIT 2
                      STDERR "over 2\\^21 voxels.*, in .*bun000.ply" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --voxel 1e-30 -o @W@/T.yaml)
# The example dataset with every default, from outside the repository: its rover.yaml makes it
# self-contained, and its raw stereo maps' drives converge (they need up to 143 steps at the
# finest level: the default max_iterations is 150).
roverkit_add_cli_test(reg_example4_defaults_converge EXIT 0 STDOUT "0,1,.*,1\n1,2,.*,1\n2,3,.*,1\n3,4,.*,1\n"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && @BIN@/stereo2range -q --dataset ds && @BIN@/${REG} -q --dataset ds && cut -d, -f1-3,12 ds/registration.csv")
# Two options that conflict are named where each came from: the flag (the message as it always
# was), or the --config key with file:line.
roverkit_add_cli_test(reg_init_conflict EXIT 2
                      STDERR "^register: error: give --init or --init-xyzrpy, not both \\(see --help\\)\n$"
                      ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init ${CLI_DATA}/transform.yaml --init-xyzrpy 0,0,0,0,0,0 -o @W@/T.yaml)
roverkit_add_cli_test(reg_init_conflict_config EXIT 2
                      STDERR "^register: error: give --init or init_xyzrpy, not both, in c.yaml:1\n$"
                      SETUP "printf 'init_xyzrpy: \"0,0,0,0,0,0\"\\n' > c.yaml" ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --config c.yaml --fixed ${BUN} --moving ${BUN} --init ${CLI_DATA}/transform.yaml -o @W@/T.yaml)
roverkit_add_cli_test(reg_dataset_conflict EXIT 2
                      STDERR "^register: error: --dataset registers its own maps: no --fixed, --moving, --init or --aligned \\(see --help\\)\n$"
                      COMMAND ${REG} --dataset ds --fixed ${BUN})
roverkit_add_cli_test(reg_dataset_conflict_config EXIT 2
                      STDERR "^register: error: dataset registers its own maps: no --fixed, --moving, --init or --aligned, in c.yaml:1\n$"
                      SETUP "printf 'dataset: ds\\n' > c.yaml"
                      COMMAND ${REG} --config c.yaml --fixed ${BUN})

# An output that names an input (the same file, through a link too, or a file of the dataset
# registered) is refused before any work, and the input is left as it was.
roverkit_add_cli_test(reg_output_is_input EXIT 2 STDERR "the output is an input \\(--moving\\): nothing was written, in m.ply"
                      SETUP "cp ${BUN} m.ply"
                      COMMAND sh -c "@BIN@/${REG} --fixed ${BUN} --moving m.ply -o m.ply; rc=$?; cmp -s m.ply ${BUN} && exit $rc")
roverkit_add_cli_test(reg_output_is_input_by_link EXIT 2 STDERR "the output is an input \\(--fixed\\): nothing was written, in m.ply"
                      SETUP "cp ${BUN} m.ply && ln -s m.ply l.ply"
                      COMMAND sh -c "@BIN@/${REG} --fixed l.ply --moving ${BUN} -o m.ply; rc=$?; cmp -s m.ply ${BUN} && exit $rc")
roverkit_add_cli_test(reg_dataset_output_is_map EXIT 2 STDERR "the output is an input \\(the dataset's maps/000001.pcd\\): nothing was written, in ds/maps/000001.pcd"
                      SETUP "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && mkdir ds/maps && printf x > ds/maps/000001.pcd"
                      COMMAND sh -c "@BIN@/${REG} --dataset ds -o ds/maps/000001.pcd; rc=$?; test \"$(cat ds/maps/000001.pcd)\" = x && exit $rc")
roverkit_add_cli_test(reg_dataset_output_is_odometry EXIT 2 STDERR "the output is an input \\(the dataset's odometry.csv\\)"
                      SETUP "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds"
                      COMMAND sh -c "@BIN@/${REG} --dataset ds -o ds/odometry.csv; rc=$?; cmp -s ds/odometry.csv ${PROJECT_SOURCE_DIR}/data/datasets/example-4/odometry.csv && exit $rc")

# The --init file must hold T_fixed_moving; T_moving_fixed is inverted (the same registration as
# the T_fixed_moving file of its inverse), any other pair of frames is refused.
roverkit_add_cli_test(reg_init_moving_fixed_inverted EXIT 0 STDOUT "same"
                      SETUP "printf 'T_moving_fixed: [1, 0, 0, -0.01, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\\n' > inv.yaml"
                      COMMAND sh -c "@BIN@/${REG} -q --fixed ${BUN} --moving ${BUN} --voxel 0.003 --init inv.yaml -o a.yaml && @BIN@/${REG} -q --fixed ${BUN} --moving ${BUN} --voxel 0.003 --init ${RD}/shift_1cm.yaml -o b.yaml && grep -v time_s a.yaml > a && grep -v time_s b.yaml > b && cmp a b && echo same")
roverkit_add_cli_test(reg_init_other_frames EXIT 2 STDERR "the initial guess must be T_fixed_moving \\(or T_moving_fixed, inverted\\), not T_world_rover, in .*w.yaml"
                      SETUP "printf 'T_world_rover: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\\n' > w.yaml"
                      ABSENT "@W@/T.yaml*"
                      COMMAND ${REG} --fixed ${BUN} --moving ${BUN} --init w.yaml -o @W@/T.yaml)
roverkit_add_cli_test(reg_two_stdin_inputs EXIT 2 STDERR "only one of --fixed and --moving can be standard input"
                      COMMAND ${REG} --fixed - --moving - -o @W@/T.yaml)

# In a dataset, a pair the odometry's guess leaves without overlap (here a map that is another
# scene) is a failed pair: every row is written, that one converged 0, and the run exits 1. A map
# of a step the odometry lacks is left out with a warning.
set(REG_MAPS "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && @BIN@/stereo2range --dataset ds --voxel 0.05 -q")
roverkit_add_cli_test(reg_dataset_pair_without_overlap EXIT 1
                      STDERR "registrations did not converge \\(rows written, converged 0\\), in .*r.csv"
                      SETUP "${REG_MAPS} && cp ${SHARED}/bunny/pcl_test/bun0.pcd ds/maps/000002.pcd"
                      COMMAND sh -c "@BIN@/${REG} -q --dataset ds -o r.csv; rc=$?; test $(grep -c '^2,3,.*,0,0,0,' r.csv) -eq 1 && test $(wc -l < r.csv) -eq 5 && exit $rc")
roverkit_add_cli_test(reg_dataset_stray_map EXIT 0 STDERR "000009.pcd: no odometry row for step 9: left out"
                      SETUP "${REG_MAPS} && cp ds/maps/000004.pcd ds/maps/000009.pcd"
                      COMMAND sh -c "@BIN@/${REG} --dataset ds -o r.csv 2>&1 >/dev/null | grep 'left out' >&2 && test $(wc -l < r.csv) -eq 5")
# Two raw hazcam maps (example-4 frames 0 and 1, 13.8 cm apart) without a guess, default options:
# the hybrid coarse levels cross the 13.8 cm (Walker's steps alone crept 16 mm at the top level
# and the finest level then slid for 150 iterations to 8 deg off, exit 1).
roverkit_add_cli_test(reg_raw_hazcam_maps_without_guess EXIT 0 STDOUT "converged, x 0.13[789]"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && @BIN@/stereo2range -q --dataset ds && @BIN@/${REG} -q --fixed ds/maps/000000.pcd --moving ds/maps/000001.pcd -o T.yaml && grep -q 'converged: true' T.yaml && echo converged, x $(grep '^T_fixed_moving:' T.yaml | cut -d, -f4)")
