# inspect-file: every reader through a built binary, on good and corrupt files.
set(IF inspect-file)

roverkit_add_cli_test(if_help EXIT 0 STDOUT "usage: inspect-file.*Example:" COMMAND ${IF} --help)
roverkit_add_cli_test(if_pcd EXIT 0 STDOUT "points: 50\nfields: \\[x, y, z, intensity, sigma\\]"
                      COMMAND ${IF} -i ${CLI_DATA}/good.pcd)
roverkit_add_cli_test(if_pcd_stdin EXIT 0 STDOUT "points: 50"
                      COMMAND sh -c "cat ${CLI_DATA}/good.pcd | @BIN@/${IF} -i - --kind pcd")
roverkit_add_cli_test(if_ply_bunny EXIT 0 STDOUT "points: 40256" COMMAND ${IF} -i ${SHARED}/bunny/bun000.ply)
roverkit_add_cli_test(if_pcd_pcl_test EXIT 0 STDOUT "points: 397" COMMAND ${IF} -i ${SHARED}/bunny/pcl_test/bun0.pcd)
roverkit_add_cli_test(if_odometry EXIT 0 STDOUT "rows: 3" COMMAND ${IF} -i ${CLI_DATA}/odometry.csv)
roverkit_add_cli_test(if_transform EXIT 0 STDOUT "name: T_fixed_moving" COMMAND ${IF} -i ${CLI_DATA}/transform.yaml)
roverkit_add_cli_test(if_kitti EXIT 0 STDOUT "poses: 4541" COMMAND ${IF} --kind kitti -i ${SHARED}/trajectories/KITTI_00_gt.txt)

roverkit_add_cli_test(if_truncated_pcd EXIT 2
                      STDERR "^inspect-file: error: truncated PCD file.*, in .*truncated\\.pcd\n$"
                      ABSENT "@W@/summary.yaml*"
                      COMMAND ${IF} -i ${CLI_DATA}/truncated.pcd -o @W@/summary.yaml)
roverkit_add_cli_test(if_garbage_pcd EXIT 2 STDERR "error: .*, in .*garbage\\.pcd"
                      ABSENT "@W@/summary.yaml*"
                      COMMAND ${IF} -i ${CLI_DATA}/garbage.pcd -o @W@/summary.yaml)
roverkit_add_cli_test(if_missing EXIT 2 STDERR "no such file, in .*nosuch\\.pcd"
                      COMMAND ${IF} -i @W@/nosuch.pcd)
roverkit_add_cli_test(if_csv_wrong_header EXIT 2
                      STDERR "wrong CSV header: expected 'step,time_s,left_rad,right_rad', in .*wrong_header\\.csv:1"
                      ABSENT "@W@/summary.yaml*"
                      COMMAND ${IF} --kind odometry -i ${CLI_DATA}/wrong_header.csv -o @W@/summary.yaml)
roverkit_add_cli_test(if_csv_unknown EXIT 2 STDERR "unrecognised CSV header.*wrong_header\\.csv:1"
                      COMMAND ${IF} -i ${CLI_DATA}/wrong_header.csv)
roverkit_add_cli_test(if_csv_nan EXIT 2 STDERR "column 'left_rad': 'nan' is not finite, in .*odometry_nan\\.csv:3"
                      COMMAND ${IF} -i ${CLI_DATA}/odometry_nan.csv)
roverkit_add_cli_test(if_csv_repeated_step EXIT 2 STDERR "step 1 is out of order or repeated, in .*odometry_repeat\\.csv:4"
                      COMMAND ${IF} -i ${CLI_DATA}/odometry_repeat.csv)
roverkit_add_cli_test(if_garbage_yaml EXIT 2 STDERR "invalid YAML .*, in .*garbage\\.yaml:[0-9]+"
                      ABSENT "@W@/summary.yaml*"
                      COMMAND ${IF} --kind transform -i ${CLI_DATA}/garbage.yaml -o @W@/summary.yaml)
roverkit_add_cli_test(if_transform_15 EXIT 2 STDERR "expected 16 numbers, got 15, in .*transform_15\\.yaml:1"
                      COMMAND ${IF} -i ${CLI_DATA}/transform_15.yaml)
roverkit_add_cli_test(if_stdin_needs_kind EXIT 2 STDERR "give --kind" COMMAND ${IF} -i -)
roverkit_add_cli_test(if_png EXIT 0 STDOUT "width: 450\nheight: 375" COMMAND ${IF} -i ${SHARED}/middlebury/cones/im2.png)
# libpng's own complaint goes into our one error line, not onto stderr beside it.
roverkit_add_cli_test(if_truncated_png EXIT 2
                      STDERR "^inspect-file: error: cannot decode image \\(libpng error: [^\n]*\\), in .*truncated\\.png\n$"
                      COMMAND ${IF} -i ${CLI_DATA}/truncated.png)
# PCL's PLYReader aborts on a list property in the vertex element; our header check refuses it.
roverkit_add_cli_test(if_ply_vertex_list EXIT 2 STDERR "PLY vertex element has a list property, in .*vertex_list\\.ply"
                      COMMAND ${IF} -i ${CLI_DATA}/vertex_list.ply)

# The simulation's files (issue 3): plans, rigs, rovers, worlds, journals, a dataset with its check.
set(D ${PROJECT_SOURCE_DIR}/data)
roverkit_add_cli_test(if_plan EXIT 0 STDOUT "kind: plan\nname: \"paper-35\"\nsteps: 35\ndrives: 20\nturns: 15"
                      COMMAND ${IF} -i ${D}/plans/paper-35.yaml)
roverkit_add_cli_test(if_rig EXIT 0 STDOUT "kind: stereo_rig.*baseline_m: 0.1\n" COMMAND ${IF} -i ${D}/rigs/hazcam.yaml)
roverkit_add_cli_test(if_rover EXIT 0 STDOUT "kind: rover\nname: \"srr-sim\"\nwheels: 4" COMMAND ${IF} -i ${D}/rovers/srr-sim.yaml)
roverkit_add_cli_test(if_world EXIT 0 STDOUT "kind: world\nseed: 1\nsize_m: 12.*objects: 2" COMMAND ${IF} -i ${D}/worlds/pit.yaml)
roverkit_add_cli_test(if_events EXIT 0 STDOUT "kind: events\nrecords: [0-9]+\nsteps_done: 5\nfaults: 0\ntorn_last_record: false"
                      COMMAND ${IF} -i ${D}/datasets/example-4/events.log)
roverkit_add_cli_test(if_example_dataset EXIT 0 STDOUT "stereo_frames: 5.*groundtruth_poses: 5\ncheck_problems: 0"
                      COMMAND ${IF} -i ${D}/datasets/example-4)
roverkit_add_cli_test(if_plan_typo EXIT 2 STDERR "drive.*typo_plan.yaml:3"
                      COMMAND ${IF} -i ${CLI_DATA}/drive_rover/typo_plan.yaml)
roverkit_add_cli_test(if_events_corrupt EXIT 2 STDERR "corrupt event log record: bad CRC .*events.log:1\n"
                      SETUP "printf '0 0 x - a crc=00000000\\n1 0 x - b crc=00000000\\n' > events.log"
                      COMMAND ${IF} -i @W@/events.log)

roverkit_add_cli_test(if_output_dir_missing EXIT 2 STDERR "output directory does not exist, in .*nodir/s.yaml"
                      ABSENT "@W@/nodir"
                      COMMAND ${IF} -i ${CLI_DATA}/good.pcd -o @W@/nodir/s.yaml)

# A dataset is checked as drive-rover --check checks it, and its problems exit 2 after the
# summary, which lists them; a journal with a lost record is corrupt (audit defects 7, 8).
roverkit_add_cli_test(if_dataset_with_problems EXIT 2
                      STDOUT "check_problems: 1\nproblems:\n  - \"[^\n]*000002_left.png: cannot decode image"
                      STDERR "the dataset has 1 problem\\(s\\), the first: .*000002_left.png"
                      SETUP "cp -r ${D}/datasets/example-4 ds && head -c 3000 ${D}/datasets/example-4/frames/000002_left.png > ds/frames/000002_left.png"
                      COMMAND ${IF} -i ds)
roverkit_add_cli_test(if_events_lost_record EXIT 2 STDERR "seq jumps from 2 to 4 \\(expected 3\\), in .*events.log:4\n"
                      SETUP "sed 4d ${D}/datasets/example-4/events.log > events.log"
                      COMMAND ${IF} -i @W@/events.log)
# Auto-detection (defect 9): comment lines before a CSV header; resolved configurations; a kind
# guessed from YAML keys is named when the file does not read as one.
roverkit_add_cli_test(if_csv_comment_before_header EXIT 0 STDOUT "kind: registration\nrows: 3"
                      COMMAND ${IF} -i ${CLI_DATA}/fuse_odometry/example4_registration.csv)
roverkit_add_cli_test(if_resolved_config EXIT 0 STDOUT "kind: resolved_config\ntool: \"stereo2range\"\noptions: 3"
                      SETUP "printf '# resolved configuration of stereo2range 0.1.0 (x) (replay with --config)\\nleft: \"l.png\"\\nright: \"r.png\"\\noutput: \"m.pcd\"\\n' > m.pcd.config.yaml"
                      COMMAND ${IF} -i m.pcd.config.yaml)
roverkit_add_cli_test(if_guessed_kind_is_named EXIT 2 STDERR "read as a rig file \\(guessed from its keys; give --kind otherwise\\): .*, in .*x.yaml"
                      SETUP "printf 'left: 1\\nright: 2\\n' > x.yaml"
                      COMMAND ${IF} -i x.yaml)
# PFM (defect 10): exactly the pixels after a three-line header.
roverkit_add_cli_test(if_pfm_trailing_bytes EXIT 2 STDERR "PFM has 2 bytes after the 1x1 pixels.*, in .*t.pfm"
                      SETUP "printf 'Pf\\n1 1\\n-1\\n\\000\\000\\200\\077xx' > t.pfm"
                      COMMAND ${IF} -i t.pfm)
roverkit_add_cli_test(if_pfm_three_value_size_line EXIT 2 STDERR "bad PFM size line: expected '<width> <height>', got 3 values, in .*t.pfm"
                      SETUP "printf 'Pf\\n1 1 5\\n-1\\n\\000\\000\\200\\077' > t.pfm"
                      COMMAND ${IF} -i t.pfm)
# A dataset's maps/ (stereo2range --dataset) is checked too, by inspect-file and drive-rover
# --check alike (io::check_dataset): every map reads, and is a step's map (audit).
roverkit_add_cli_test(if_dataset_maps_ok EXIT 0 STDOUT "range_maps: 2\n.*check_problems: 0\n"
                      SETUP "cp -r ${D}/datasets/example-4 ds && mkdir ds/maps && cp ${CLI_DATA}/good.pcd ds/maps/000000.pcd && cp ${CLI_DATA}/good.pcd ds/maps/000004.pcd"
                      COMMAND ${IF} -i ds)
set(BAD_MAPS "cp -r ${D}/datasets/example-4 ds && mkdir ds/maps && cp ${CLI_DATA}/good.pcd ds/maps/000000.pcd && cp ${CLI_DATA}/truncated.pcd ds/maps/000001.pcd && cp ${CLI_DATA}/good.pcd ds/maps/000009.pcd")
roverkit_add_cli_test(if_dataset_bad_maps EXIT 2
                      STDOUT "check_problems: 2\nproblems:\n  - \"[^\n]*ds/maps/000001.pcd: range map maps/000001.pcd: truncated PCD file[^\n]*\"\n  - \"[^\n]*ds/maps/000009.pcd: extra range map: maps/000009.pcd is for step 9, which odometry.csv does not have\"\n$"
                      STDERR "the dataset has 2 problem\\(s\\), the first: [^\n]*ds/maps/000001.pcd: range map maps/000001.pcd: truncated PCD file"
                      SETUP "${BAD_MAPS}"
                      COMMAND ${IF} -i ds)
roverkit_add_cli_test(if_dataset_bad_maps_drive_rover_check EXIT 2
                      STDOUT "^ds/maps/000001.pcd: range map maps/000001.pcd: truncated PCD file[^\n]*\nds/maps/000009.pcd: extra range map[^\n]*\n$"
                      STDERR "^drive-rover: error: the dataset has 2 problem\\(s\\), the first: ds/maps/000001.pcd: "
                      SETUP "${BAD_MAPS}"
                      COMMAND drive-rover --check ds)
# A resolved configuration is read by its tool's own option table, as that tool's --config reads
# it (audit: any mapping had passed): what the tool refuses exits 2 with the tool's message.
set(RESOLVED "# resolved configuration of")
roverkit_add_cli_test(if_config_replays EXIT 0 STDOUT "kind: resolved_config\ntool: \"evaluate-trajectory\"\noptions: [1-9][0-9]*\n"
                      SETUP "@BIN@/evaluate-trajectory -q --estimate ${CLI_DATA}/good.tum --reference ${CLI_DATA}/good.tum -o r.yaml"
                      COMMAND ${IF} -i r.yaml.config.yaml)
roverkit_add_cli_test(if_config_unknown_key EXIT 2
                      STDERR "^inspect-file: error: unknown key 'voxle', in T.yaml.config.yaml:3\n$"
                      SETUP "printf '${RESOLVED} register 0.1.0 (replay with --config)\\nvoxel: 0.01\\nvoxle: 2\\n' > T.yaml.config.yaml"
                      COMMAND ${IF} -i T.yaml.config.yaml)
roverkit_add_cli_test(if_config_bad_choice EXIT 2
                      STDERR "^inspect-file: error: key 'format': 'tiff' is not one of auto, pcd, pcd-ascii, ply, in m.pcd.config.yaml:2\n$"
                      SETUP "printf '${RESOLVED} stereo2range 0.1.0 (replay with --config)\\nformat: \"tiff\"\\n' > m.pcd.config.yaml"
                      COMMAND ${IF} -i m.pcd.config.yaml)
roverkit_add_cli_test(if_config_second_document EXIT 2
                      STDERR "^inspect-file: error: more than one YAML document \\(a second one starts at '---'\\), in t.tum.config.yaml:3\n$"
                      SETUP "printf '${RESOLVED} fuse-odometry 0.1.0 (replay with --config)\\nmode: \"ekf\"\\n---\\nmode: \"registration\"\\n' > t.tum.config.yaml"
                      COMMAND ${IF} -i t.tum.config.yaml)
roverkit_add_cli_test(if_config_wrong_type EXIT 2
                      STDERR "^inspect-file: error: key 'delta' needs a single value, in r.yaml.config.yaml:2\n$"
                      SETUP "printf '${RESOLVED} evaluate-trajectory 0.1.0 (replay with --config)\\ndelta: [1, 2]\\n' > r.yaml.config.yaml"
                      COMMAND ${IF} -i r.yaml.config.yaml)
roverkit_add_cli_test(if_config_bad_number_stdin EXIT 2
                      STDERR "^inspect-file: error: key 'seed': must not be negative, in <stdin>:2\n$"
                      SETUP "printf '${RESOLVED} drive-rover 0.1.0 (replay with --config)\\nseed: -3\\n' > c.yaml"
                      COMMAND sh -c "cat c.yaml | @BIN@/${IF} -i - --kind config")
roverkit_add_cli_test(if_config_without_tool_line EXIT 2
                      STDERR "^inspect-file: error: a resolved configuration starts with '# resolved configuration of <tool> <version>'.*, in x.config.yaml:1\n$"
                      SETUP "printf 'voxel: 0.01\\n' > x.config.yaml"
                      COMMAND ${IF} -i x.config.yaml)
# The checks each tool makes of its option values after parsing apply too (audit: register's
# voxel: -1 had passed here), with the tool's message: the config key with its line where the
# tool names it so (OptionSet::validate), else the tool's words and the file. What a command
# line adds (inputs, a rig) is not asked for.
roverkit_add_cli_test(if_config_value_check_register EXIT 2
                      STDERR "^inspect-file: error: voxel must be >= 0, in T.yaml.config.yaml:2\n$"
                      SETUP "printf '${RESOLVED} register 0.1.0 (replay with --config)\\nvoxel: -1\\n' > T.yaml.config.yaml"
                      COMMAND ${IF} -i T.yaml.config.yaml)
roverkit_add_cli_test(if_config_value_check_register_pairs_back EXIT 2
                      STDERR "^inspect-file: error: pairs_back must be in \\[1, 16\\], in T.yaml.config.yaml:2\n$"
                      SETUP "printf '${RESOLVED} register 0.1.0 (replay with --config)\\npairs_back: 0\\n' > T.yaml.config.yaml"
                      COMMAND ${IF} -i T.yaml.config.yaml)
roverkit_add_cli_test(if_config_value_check_stereo2range EXIT 2
                      STDERR "^inspect-file: error: jobs must be in \\[0, 256\\], in m.pcd.config.yaml:3\n$"
                      SETUP "printf '${RESOLVED} stereo2range 0.1.0 (replay with --config)\\nleft: \"l.png\"\\njobs: 300\\n' > m.pcd.config.yaml"
                      COMMAND ${IF} -i m.pcd.config.yaml)
roverkit_add_cli_test(if_config_value_check_rectified EXIT 2
                      STDERR "^inspect-file: error: baseline must be > 0 m, in m.pcd.config.yaml:3\n$"
                      SETUP "printf '${RESOLVED} stereo2range 0.1.0 (replay with --config)\\nrectified: true\\nbaseline: -0.1\\n' > m.pcd.config.yaml"
                      COMMAND ${IF} -i m.pcd.config.yaml)
roverkit_add_cli_test(if_config_rectified_focal_from_command_line EXIT 0 STDOUT "tool: \"stereo2range\"\noptions: 2\n"
                      SETUP "printf '${RESOLVED} stereo2range 0.1.0 (replay with --config)\\nrectified: true\\nbaseline: 0.1\\n' > m.pcd.config.yaml"
                      COMMAND ${IF} -i m.pcd.config.yaml)
roverkit_add_cli_test(if_config_value_check_fuse_odometry EXIT 2
                      STDERR "^inspect-file: error: q_phi must be finite and >= 0, in t.tum.config.yaml:2\n$"
                      SETUP "printf '${RESOLVED} fuse-odometry 0.1.0 (replay with --config)\\nq_phi: -1\\n' > t.tum.config.yaml"
                      COMMAND ${IF} -i t.tum.config.yaml)
roverkit_add_cli_test(if_config_value_check_evaluate_trajectory EXIT 2
                      STDERR "^inspect-file: error: delta must be > 0, in r.yaml.config.yaml:2\n$"
                      SETUP "printf '${RESOLVED} evaluate-trajectory 0.1.0 (replay with --config)\\ndelta: 0\\n' > r.yaml.config.yaml"
                      COMMAND ${IF} -i r.yaml.config.yaml)
roverkit_add_cli_test(if_config_value_check_drive_rover EXIT 2
                      STDERR "^inspect-file: error: resume and force conflict \\(resume at line 2\\), in drive-rover.config.yaml:3\n$"
                      SETUP "printf '${RESOLVED} drive-rover 0.1.0 (replay with --config)\\nresume: true\\nforce: true\\n' > drive-rover.config.yaml"
                      COMMAND ${IF} -i drive-rover.config.yaml)
# The dataset check reads the dataset's resolved configurations too (*.config.yaml beside
# dataset.yaml): one its tool refuses is a problem naming the file and line.
set(BAD_CONFIG "cp -r ${D}/datasets/example-4 ds && printf '${RESOLVED} register 0.1.0 (replay with --config)\\ndataset: \"ds\"\\nvoxel: -1\\n' > ds/registration.csv.config.yaml && printf 'voxel: 0.01\\n' > ds/maps.config.yaml")
roverkit_add_cli_test(if_dataset_bad_configs EXIT 2
                      STDOUT "check_problems: 2\nproblems:\n  - \"ds/maps.config.yaml:1: a resolved configuration starts with [^\n]*\"\n  - \"ds/registration.csv.config.yaml:3: voxel must be >= 0\"\n$"
                      STDERR "^inspect-file: error: the dataset has 2 problem\\(s\\), the first: ds/maps.config.yaml:1: a resolved configuration starts with"
                      SETUP "${BAD_CONFIG}"
                      COMMAND ${IF} -i ds)
roverkit_add_cli_test(if_dataset_bad_configs_drive_rover_check EXIT 2
                      STDOUT "^ds/maps.config.yaml:1: a resolved configuration starts with [^\n]*\nds/registration.csv.config.yaml:3: voxel must be >= 0\n$"
                      STDERR "^drive-rover: error: the dataset has 2 problem\\(s\\), the first: ds/maps.config.yaml:1: "
                      SETUP "${BAD_CONFIG}"
                      COMMAND drive-rover --check ds)
# A tool's record goes beside its output, also in a dataset's subdirectory: stereo2range -o
# ds/maps/000000.pcd writes ds/maps/000000.pcd.config.yaml. The check reads it (it is a record,
# not a stray map), and one its tool refuses is a problem; so is a *.config.yaml there that is
# no resolved configuration, as beside dataset.yaml.
roverkit_add_cli_test(if_dataset_map_record_ok EXIT 0 STDOUT "^ds: ok, 5 steps, 10 frames, 1 range maps\n$"
                      SETUP "cp -r ${D}/datasets/example-4 ds && mkdir ds/maps && @BIN@/stereo2range -q --rig ds/rig.yaml --left ds/frames/000000_left.png --right ds/frames/000000_right.png -o ds/maps/000000.pcd"
                      PRESENT "@W@/ds/maps/000000.pcd.config.yaml"
                      COMMAND drive-rover --check ds)
set(MAP_RECORDS "cp -r ${D}/datasets/example-4 ds && mkdir ds/maps && cp ${CLI_DATA}/good.pcd ds/maps/000000.pcd && printf '${RESOLVED} stereo2range 0.1.0 (replay with --config)\\nleft: \"l.png\"\\njobs: 300\\n' > ds/maps/000000.pcd.config.yaml && printf '${RESOLVED} register 0.1.0 (replay with --config)\\nvoxel: 0.01\\n' > ds/maps/T.yaml.config.yaml && printf 'voxel: 0.01\\n' > ds/maps/notes.config.yaml")
roverkit_add_cli_test(if_dataset_map_records EXIT 2
                      STDOUT "range_maps: 1\n.*check_problems: 2\nproblems:\n  - \"ds/maps/000000.pcd.config.yaml:3: jobs must be in \\[0, 256\\]\"\n  - \"ds/maps/notes.config.yaml:1: a resolved configuration starts with [^\n]*\"\n$"
                      STDERR "^inspect-file: error: the dataset has 2 problem\\(s\\), the first: ds/maps/000000.pcd.config.yaml:3: jobs must be in"
                      SETUP "${MAP_RECORDS}"
                      COMMAND ${IF} -i ds)
roverkit_add_cli_test(if_dataset_map_records_drive_rover_check EXIT 2
                      STDOUT "^ds/maps/000000.pcd.config.yaml:3: jobs must be in \\[0, 256\\]\nds/maps/notes.config.yaml:1: a resolved configuration starts with [^\n]*\n$"
                      STDERR "^drive-rover: error: the dataset has 2 problem\\(s\\), the first: ds/maps/000000.pcd.config.yaml:3: "
                      SETUP "${MAP_RECORDS}"
                      COMMAND drive-rover --check ds)

# The summary may not replace its input, nor go into the dataset it inspects.
roverkit_add_cli_test(if_output_is_input EXIT 2 STDERR "the output is an input \\(--input\\): nothing was written, in x.tum"
                      SETUP "cp ${CLI_DATA}/good.tum x.tum"
                      COMMAND sh -c "@BIN@/${IF} -i x.tum -o x.tum; rc=$?; cmp -s x.tum ${CLI_DATA}/good.tum && exit $rc")
roverkit_add_cli_test(if_output_in_dataset EXIT 2 STDERR "the output lies in the dataset being inspected: write it elsewhere, in ds/s.yaml"
                      SETUP "cp -r ${D}/datasets/example-4 ds"
                      ABSENT "@W@/ds/s.yaml"
                      COMMAND ${IF} -i ds -o ds/s.yaml)

# --kind png asks for a PNG: another image format the decoder would take is refused.
roverkit_add_cli_test(if_png_kind_not_png EXIT 2 STDERR "not a PNG file \\(no PNG signature\\), in .*im2.ppm"
                      COMMAND ${IF} -i ${SHARED}/middlebury/teddy/im2.ppm --kind png)
