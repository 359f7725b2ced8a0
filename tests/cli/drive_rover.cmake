# drive-rover on the simulated rover: determinism, --force, --resume after an interruption or a
# crash, the dataset validator, and each kind of bad input (exit 2, one line, nothing written).
set(DR drive-rover)
set(DRD ${CLI_DATA}/drive_rover)
set(SRR ${PROJECT_SOURCE_DIR}/data/rovers/srr-sim.yaml)
set(EX4 ${PROJECT_SOURCE_DIR}/data/plans/example-4.yaml)
set(RUN4 "@BIN@/${DR} -q --rover ${SRR} --plan ${EX4}")

roverkit_add_cli_test(dr_help EXIT 0 STDOUT "usage: drive-rover.*--resume.*Example:" COMMAND ${DR} --help)
roverkit_add_cli_test(dr_example EXIT 0 STDOUT "^ds: ok, 5 steps, 10 frames, 0 range maps\n$"
                      PRESENT "@W@/ds/dataset.yaml" "@W@/ds/rig.yaml" "@W@/ds/odometry.csv"
                              "@W@/ds/events.log" "@W@/ds/groundtruth.tum" "@W@/ds/frames/000004_right.png"
                      COMMAND sh -c "${RUN4} --out ds && @BIN@/${DR} --check ds")
# The summary counts the range maps of maps/; the resolved configurations the tools wrote into the
# dataset (drive-rover.config.yaml, maps.config.yaml, trajectory.tum.config.yaml) pass the check.
roverkit_add_cli_test(dr_check_counts_maps EXIT 0 STDOUT "^ds: ok, 5 steps, 10 frames, 5 range maps\n$"
                      PRESENT "@W@/ds/drive-rover.config.yaml" "@W@/ds/maps.config.yaml"
                              "@W@/ds/trajectory.tum.config.yaml"
                      COMMAND sh -c "${RUN4} --out ds && @BIN@/stereo2range -q --dataset ds && @BIN@/fuse-odometry -q --dataset ds --mode dead-reckoning && @BIN@/${DR} --check ds")
# The same seed gives the same dataset, byte for byte (the resolved config names --out, so it
# differs); another seed gives another.
roverkit_add_cli_test(dr_deterministic EXIT 0
                      COMMAND sh -c "${RUN4} --out a && ${RUN4} --out b && diff -r -x drive-rover.config.yaml a b && ${RUN4} --seed 2 --out c && ! cmp -s a/groundtruth.tum c/groundtruth.tum && ! cmp -s a/frames/000002_left.png c/frames/000002_left.png")
roverkit_add_cli_test(dr_no_overwrite EXIT 2 STDERR "not empty \\(use --force to replace it\\), in ds"
                      SETUP "${RUN4} --out ds"
                      PRESENT "@W@/ds/frames/000004_left.png"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds)
roverkit_add_cli_test(dr_force EXIT 0 STDOUT "ds: ok, 5 steps"
                      COMMAND sh -c "${RUN4} --out ds && ${RUN4} --out ds --force --seed 3 && @BIN@/${DR} --check ds")
roverkit_add_cli_test(dr_force_refuses_non_dataset EXIT 2 STDERR "not a dataset \\(no dataset.yaml\\)"
                      SETUP "mkdir ds && echo keep > ds/notes.txt"
                      PRESENT "@W@/ds/notes.txt"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --force)
set(SCEN ${CMAKE_CURRENT_SOURCE_DIR}/drive_rover_scenarios.sh)
# Interrupted, then a crash mid-step: --resume ends with the uninterrupted run's dataset.
roverkit_add_cli_test(dr_resume EXIT 0 STDOUT "part: ok, 5 steps"
                      COMMAND sh ${SCEN} resume @BIN@ ${SRR} ${EX4})
roverkit_add_cli_test(dr_resume_other_plan EXIT 2 STDERR "cannot resume: plan_sha256 differs"
                      SETUP "${RUN4} --out ds --max-steps 1"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${DRD}/other_plan.yaml --out ds --resume)
roverkit_add_cli_test(dr_resume_other_seed EXIT 2 STDERR "cannot resume: seed differs"
                      SETUP "${RUN4} --out ds --max-steps 1"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --resume --seed 5)
roverkit_add_cli_test(dr_resume_nothing EXIT 2 STDERR "not a dataset directory"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out nosuch --resume)
# SIGINT mid-run: the motors stop, a fault is journalled, exit 1; --resume completes the plan.
roverkit_add_cli_test(dr_sigint EXIT 0 STDOUT "ds: ok, 36 steps"
                      COMMAND sh ${SCEN} sigint @BIN@ ${SRR} ${PROJECT_SOURCE_DIR}/data/plans/paper-35.yaml)
roverkit_add_cli_test(dr_preflight_only EXIT 0 ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --preflight-only)

# Bad input: exit 2 before anything moves or is written.
roverkit_add_cli_test(dr_unsafe_plan EXIT 2
                      STDERR "step 2: drive of 0.5 m exceeds safety.max_step_m 0.25 of .*srr-sim.yaml, in .*unsafe_plan.yaml:4"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan ${DRD}/unsafe_plan.yaml --out ds)
roverkit_add_cli_test(dr_approach_plan EXIT 2 STDERR "step 2: 'approach' steps need goal localization.*approach_plan.yaml:3"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan ${DRD}/approach_plan.yaml --out ds)
roverkit_add_cli_test(dr_plan_typo EXIT 2 STDERR "drive.*typo_plan.yaml:3"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan ${DRD}/typo_plan.yaml --out ds)
roverkit_add_cli_test(dr_unbuilt_backend EXIT 2 STDERR "devices.drive: backend 'roboclaw' is not built"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${DRD}/roboclaw_rover.yaml --plan ${EX4} --out ds --arm)
roverkit_add_cli_test(dr_hardware_needs_arm EXIT 2 STDERR "hardware backends move only with --arm"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${DRD}/roboclaw_rover.yaml --plan ${EX4} --out ds)
roverkit_add_cli_test(dr_missing_rover EXIT 2 STDERR "no such file, in .*nosuch.yaml"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover @W@/nosuch.yaml --plan ${EX4} --out ds)
roverkit_add_cli_test(dr_start_trailing_comma EXIT 2 STDERR "--start takes a name or x,y,yaw_deg"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --start 0,0,0,)
roverkit_add_cli_test(dr_bad_start EXIT 2 STDERR "no start pose 'moon'.*, in .*\\.yaml"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --start moon)
roverkit_add_cli_test(dr_needs_out EXIT 2 STDERR "--out is required"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4})

# The validator catches missing frames, non-monotonic steps and mismatched counts.
roverkit_add_cli_test(dr_check_missing_frame EXIT 2 STDERR "problem\\(s\\), the first: .*000002_right.png"
                      SETUP "${RUN4} --out ds && rm ds/frames/000002_right.png"
                      COMMAND ${DR} --check ds)
roverkit_add_cli_test(dr_check_step_order EXIT 2 STDERR "odometry.csv:[0-9]+: .*step"
                      SETUP "sh ${SCEN} swap_steps @BIN@ ${SRR} ${EX4}"
                      COMMAND ${DR} --check ds)
roverkit_add_cli_test(dr_check_counts EXIT 2 STDERR "5 steps but groundtruth.tum has 4"
                      SETUP "${RUN4} --out ds && head -n -1 ds/groundtruth.tum > g && mv g ds/groundtruth.tum"
                      COMMAND ${DR} --check ds)
roverkit_add_cli_test(dr_check_not_dataset EXIT 2 STDERR "dataset.yaml"
                      SETUP "mkdir empty" COMMAND ${DR} --check empty)

# Physically implausible input: exit 2 before anything moves or is written (audit defects 1-5).
# The plans are one short step; the rovers are srr-sim.yaml with one value changed.
set(STEP1 "printf 'steps:\\n  - {drive_m: 0.05}\\n' > p.yaml")
roverkit_add_cli_test(dr_absurd_wheel_radius EXIT 2
                      STDERR "'wheel_radius' must be a finite number in \\[0.01, 1\\] m \\(got 1e-300\\), in r.yaml:5"
                      SETUP "sed 's/^wheel_radius: .*/wheel_radius: 1e-300/' ${SRR} > r.yaml && ${STEP1}"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover r.yaml --plan p.yaml --out ds)
roverkit_add_cli_test(dr_settle_overflows EXIT 2 STDERR "'settle_s' must be in \\[0, 3600\\] s \\(got 1e\\+12\\), in p.yaml:1"
                      SETUP "printf 'settle_s: 1e12\\nsteps:\\n  - {drive_m: 0.05}\\n' > p.yaml"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out ds)
roverkit_add_cli_test(dr_step_below_encoder_resolution EXIT 2
                      STDERR "step 1: drive of 1e-05 m cannot be commanded: .* below the 5 counts .*the shortest drive of this rover is 0.000487 m.*, in p.yaml:2"
                      SETUP "printf 'steps:\\n  - {drive_m: 1e-5}\\n' > p.yaml"
                      ABSENT "@W@/ds" COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out ds)
roverkit_add_cli_test(dr_start_outside_world EXIT 2 STDERR "--start: start 'custom' at \\(1000, 0\\) m lies outside the world's extent.*, in .*pit.yaml"
                      SETUP "${STEP1}" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out ds --start 1000,0,0)
roverkit_add_cli_test(dr_out_dash EXIT 2 STDERR "--out must name a dataset directory"
                      SETUP "${STEP1}" ABSENT "@W@/-"
                      COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out -)
# The dataset is self-contained: the rover config is copied in (dataset.yaml: rover: rover.yaml).
roverkit_add_cli_test(dr_rover_copied_into_dataset EXIT 0 STDOUT "ds: ok, 2 steps, 4 frames"
                      SETUP "${STEP1}"
                      COMMAND sh -c "@BIN@/${DR} -q --rover ${SRR} --plan p.yaml --out ds && cmp ds/rover.yaml ${SRR} && grep -qx 'rover: rover.yaml' ds/dataset.yaml && @BIN@/${DR} --check ds")
# --check decodes every frame, compares sizes, and odometry.csv with the journal's step_done rows
# (on copies of the example dataset).
set(EXDS ${PROJECT_SOURCE_DIR}/data/datasets/example-4)
roverkit_add_cli_test(dr_check_truncated_png EXIT 2 STDERR "000001_left.png: cannot decode image \\(libpng error"
                      SETUP "cp -r ${EXDS} ds && head -c 3000 ${EXDS}/frames/000001_left.png > ds/frames/000001_left.png"
                      COMMAND ${DR} --check ds)
roverkit_add_cli_test(dr_check_frame_size EXIT 2 STDERR "000002_right.png is 450x375 but rig.yaml's right camera is 640x480"
                      SETUP "cp -r ${EXDS} ds && cp ${SHARED}/middlebury/cones/im2.png ds/frames/000002_right.png"
                      COMMAND ${DR} --check ds)
roverkit_add_cli_test(dr_check_odometry_vs_journal EXIT 2
                      STDERR "odometry.csv:3: odometry.csv step 1 has left_rad 2.5 but its step_done record \\(events.log:[0-9]+\\) has "
                      SETUP "cp -r ${EXDS} ds && awk -F, -v OFS=, 'NR==3{$3=2.5}1' ${EXDS}/odometry.csv > ds/odometry.csv"
                      COMMAND ${DR} --check ds)
# The slowest moves the plan bounds allow (1e-4 m/s, 1e-4 m/s^2) and the coarsest encoder a rover
# may have (16 counts per revolution, default plan values) turn a count less often than every
# stall_s: still encoders are a stall only where the profile should have moved them.
roverkit_add_cli_test(dr_slowest_plan_completes EXIT 0 STDOUT "ds: ok, 3 steps, 6 frames"
                      SETUP "printf 'speed_mps: 1e-4\\naccel_mps2: 1e-4\\nsteps:\\n  - {drive_m: 0.05}\\n  - {turn_deg: 5}\\n' > p.yaml"
                      COMMAND sh -c "@BIN@/${DR} -q --rover ${SRR} --plan p.yaml --out ds && @BIN@/${DR} --check ds")
roverkit_add_cli_test(dr_coarsest_encoder_completes EXIT 0 STDOUT "ds: ok, 2 steps, 4 frames"
                      SETUP "sed -e 's/encoder_counts_per_rev: .*/encoder_counts_per_rev: 16/' -e 's#[.][.]/#${PROJECT_SOURCE_DIR}/data/#' ${SRR} > r.yaml && printf 'steps:\\n  - {drive_m: 0.2}\\n' > p.yaml"
                      COMMAND sh -c "@BIN@/${DR} -q --rover r.yaml --plan p.yaml --out ds && @BIN@/${DR} --check ds")
# --out's missing parent is a user error (exit 2, nothing written); the dataset directory itself is
# created when its parent exists.
roverkit_add_cli_test(dr_out_missing_parent EXIT 2
                      STDERR "--out: the parent directory 'nosuch/deeper' does not exist \\(drive-rover creates the dataset directory, not its parents\\), in nosuch/deeper/ds"
                      SETUP "${STEP1}" ABSENT "@W@/nosuch"
                      COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out nosuch/deeper/ds)
roverkit_add_cli_test(dr_out_parent_not_a_directory EXIT 2
                      STDERR "--out: the parent directory 'file' is not a directory, in file/ds"
                      SETUP "${STEP1} && touch file" ABSENT "@W@/file/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out file/ds)
roverkit_add_cli_test(dr_out_created_in_existing_parent EXIT 0 STDOUT "sub/ds: ok, 2 steps, 4 frames"
                      SETUP "${STEP1} && mkdir sub"
                      COMMAND sh -c "@BIN@/${DR} -q --rover ${SRR} --plan p.yaml --out sub/ds/ && @BIN@/${DR} --check sub/ds")
# Two options that conflict are named where each came from: the flag (the message as it always
# was), or the --config key with file:line; a flag that overrides the key is the flag again.
roverkit_add_cli_test(dr_resume_force_conflict EXIT 2
                      STDERR "^drive-rover: error: --resume and --force conflict \\(see --help\\)\n$"
                      ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --resume --force)
roverkit_add_cli_test(dr_resume_force_conflict_config EXIT 2
                      STDERR "^drive-rover: error: resume and --force conflict, in c.yaml:2\n$"
                      SETUP "printf 'seed: 3\\nresume: true\\n' > c.yaml" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --config c.yaml --rover ${SRR} --plan ${EX4} --out ds --force)
roverkit_add_cli_test(dr_resume_force_conflict_config_both EXIT 2
                      STDERR "^drive-rover: error: resume and force conflict \\(resume at line 1\\), in c.yaml:2\n$"
                      SETUP "printf 'resume: true\\nforce: true\\n' > c.yaml" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --config c.yaml --rover ${SRR} --plan ${EX4} --out ds)
roverkit_add_cli_test(dr_resume_force_conflict_flag_overrides_config EXIT 2
                      STDERR "^drive-rover: error: --resume and --force conflict \\(see --help\\)\n$"
                      SETUP "printf 'resume: true\\n' > c.yaml" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --config c.yaml --rover ${SRR} --plan ${EX4} --out ds --resume --force)

# --start x,y,yaw_deg is checked before any file is read (audit defect: a finite 1e308 deg heading
# overflowed to NaN poses, exit 0): three finite numbers, the heading in [-360, 360] deg; named as
# the flag, or as the --config key with its line. The missing rover proves nothing was read.
roverkit_add_cli_test(dr_start_yaw_overflow EXIT 2
                      STDERR "^drive-rover: error: --start: the heading yaw_deg 1e\\+308 must be in \\[-360, 360\\] deg \\(x,y,yaw_deg\\) \\(see --help\\)\n$"
                      ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover @W@/nosuch.yaml --plan ${EX4} --out ds --start 0,0,1e308)
roverkit_add_cli_test(dr_start_yaw_config_key EXIT 2
                      STDERR "^drive-rover: error: start: the heading yaw_deg 400 must be in \\[-360, 360\\] deg \\(x,y,yaw_deg\\), in c.yaml:2\n$"
                      SETUP "printf 'seed: 3\\nstart: \"1,2,400\"\\n' > c.yaml" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --config c.yaml --rover ${SRR} --plan ${EX4} --out ds)
roverkit_add_cli_test(dr_start_x_not_finite EXIT 2
                      STDERR "^drive-rover: error: --start: 'inf' is not finite \\(see --help\\)\n$"
                      ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover @W@/nosuch.yaml --plan ${EX4} --out ds --start inf,0,0)
roverkit_add_cli_test(dr_start_yaw_full_turn EXIT 0 ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --start 0,0,-360 --preflight-only)
# A named start of the world is held to the same range.
roverkit_add_cli_test(dr_world_start_yaw EXIT 2
                      STDERR "^drive-rover: error: 'starts.yaw_deg' must be a finite heading in \\[-360, 360\\] deg, in w.yaml\n$"
                      SETUP "printf 'starts:\\n  far: {x_m: 1.0, y_m: 0.0, yaw_deg: 1e308}\\n' > w.yaml" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --world w.yaml --start far)

# --resume checks every committed step's files before anything moves or is written (audit defect:
# it went on without a committed image, and --check failed afterwards). hardware.md's resume redoes
# only steps without step_done, so a committed step's missing or damaged file is bad input.
roverkit_add_cli_test(dr_resume_missing_committed_frame EXIT 2
                      STDERR "^drive-rover: error: cannot resume: step 2 is committed \\(step_done at events.log:[0-9]+\\) but its right image is missing \\(a resume redoes only uncommitted steps: restore the file, or record the dataset again\\), in ds/frames/000002_right.png\n$"
                      COMMAND sh ${SCEN} resume_missing_frame @BIN@ ${SRR} ${EX4})
roverkit_add_cli_test(dr_resume_torn_committed_frame EXIT 2
                      STDERR "^drive-rover: error: cannot resume: step 1 is committed \\(step_done at events.log:[0-9]+\\) but its left image is unreadable: cannot decode image .*, in ds/frames/000001_left.png\n$"
                      COMMAND sh ${SCEN} resume_torn_frame @BIN@ ${SRR} ${EX4})
roverkit_add_cli_test(dr_resume_missing_rig EXIT 2
                      STDERR "^drive-rover: error: cannot resume: the dataset's rig: .*, in ds/rig.yaml\n$"
                      COMMAND sh ${SCEN} resume_missing_rig @BIN@ ${SRR} ${EX4})

# The world ends at its map's edge (audit defect: 30 drives of 0.25 m left the 12 m map at
# x = 6.88 m, exit 0). Before anything moves, the plan dead-reckoned from the start must stay in
# the world's safe area (the start area: |x|, |y| below 5 m here).
set(PLAN30 "printf 'steps:\\n' > p.yaml && yes '  - {drive_m: 0.25}' | head -n 30 >> p.yaml")
roverkit_add_cli_test(dr_plan_leaves_world EXIT 2
                      STDERR "^drive-rover: error: step 20: the plan's dead-reckoned path leaves the world's safe area at \\(5.00, 0.00\\) m \\(start 'origin' at \\(0.00, 0.00\\) m\\): the map of .*pit.yaml is 12 m square about the origin, and the rover must keep \\|x\\| and \\|y\\| below 5 m \\(1 m from its edge\\), in p.yaml:21\n$"
                      SETUP "${PLAN30}" ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out ds)
# Turns count: from x = -4.8 m facing +x, nine 20 deg turns face -x, and the next drive leaves.
roverkit_add_cli_test(dr_plan_turns_off_world EXIT 2
                      STDERR "^drive-rover: error: step 10: the plan's dead-reckoned path leaves the world's safe area at \\(-5.05, 0.00\\) m \\(start 'custom' at \\(-4.80, 0.00\\) m\\): .*, in p.yaml:11\n$"
                      SETUP "printf 'steps:\\n' > p.yaml && yes '  - {turn_deg: 20}' | head -n 9 >> p.yaml && echo '  - {drive_m: 0.25}' >> p.yaml"
                      ABSENT "@W@/ds"
                      COMMAND ${DR} -q --rover ${SRR} --plan p.yaml --out ds --start -4.8,0,0)
# A rover whose true wheels are 3x its nominal ones passes that check and still reaches the edge:
# the simulated drive stops there and faults (exit 1); the dataset stays consistent and resumable.
roverkit_add_cli_test(dr_sim_edge_fault EXIT 0 STDOUT "ds: ok, 3 steps, 6 frames"
                      SETUP "sed -e 's/^  true_wheel_radius: .*/  true_wheel_radius: 0.2/' -e 's#[.][.]/#${PROJECT_SOURCE_DIR}/data/#' ${SRR} > r.yaml && printf 'steps:\\n' > p.yaml && yes '  - {drive_m: 0.25}' | head -n 3 >> p.yaml"
                      COMMAND sh ${SCEN} edge_fault @BIN@ r.yaml p.yaml)

# --force replaces a previous dataset only (audit defect: it deleted notes.txt and analysis/):
# anything else in --out is refused, naming the first such entry, and nothing is deleted.
roverkit_add_cli_test(dr_force_keeps_user_files EXIT 2
                      STDERR "^drive-rover: error: --force replaces a dataset only, and 'analysis' is not a dataset file: move it out of the dataset \\(nothing was deleted\\), in ds/analysis\n$"
                      PRESENT "@W@/ds/notes.txt" "@W@/ds/analysis/fit.txt" "@W@/ds/frames/000004_left.png"
                      COMMAND sh ${SCEN} force_user_files @BIN@ ${SRR} ${EX4})
roverkit_add_cli_test(dr_force_user_file_in_frames EXIT 2
                      STDERR "^drive-rover: error: --force replaces a dataset only, and 'frames/notes.txt' is not a dataset file: .*, in ds/frames/notes.txt\n$"
                      SETUP "${RUN4} --out ds && echo keep > ds/frames/notes.txt"
                      PRESENT "@W@/ds/frames/notes.txt" "@W@/ds/frames/000004_left.png" "@W@/ds/events.log"
                      COMMAND ${DR} -q --rover ${SRR} --plan ${EX4} --out ds --force)
# What the tools write into a dataset (scripts/demo's pipeline, a make recipe's log) is replaced.
roverkit_add_cli_test(dr_force_replaces_tool_outputs EXIT 0 STDOUT "^ds: ok, 5 steps, 10 frames, 0 range maps\n$"
                      ABSENT "@W@/ds/maps" "@W@/ds/maps.config.yaml" "@W@/ds/dr.*" "@W@/ds/registration.csv.log"
                      SETUP "${RUN4} --out ds && @BIN@/stereo2range -q --dataset ds && @BIN@/fuse-odometry -q --dataset ds --mode dead-reckoning -o ds/dr.tum && @BIN@/evaluate-trajectory -q --estimate ds/dr.tum --reference ds/groundtruth.tum --align first -o ds/dr.yaml --plot ds/dr.png && echo log > ds/registration.csv.log"
                      COMMAND sh -c "${RUN4} --out ds --force --seed 3 && @BIN@/${DR} --check ds")
# A dataset another drive-rover is recording into (its lock held) is not replaced.
roverkit_add_cli_test(dr_force_locked EXIT 2
                      STDERR "^drive-rover: error: --force: the dataset is in use by another drive-rover \\(locked\\), nothing was deleted, in ds/.lock\n$"
                      SETUP "${RUN4} --out ds" PRESENT "@W@/ds/frames/000004_left.png"
                      COMMAND sh -c "flock ds/.lock @BIN@/${DR} -q --rover ${SRR} --plan ${EX4} --out ds --force")
