# stereo2range: a simulated pair with its rig, a dataset, a Middlebury pair through --rectified,
# and each kind of bad input (exit 2 naming the file, or 1 for an empty result; no map written).
set(S2R stereo2range)
set(EXF ${PROJECT_SOURCE_DIR}/data/datasets/example-4/frames)
set(EXRIG ${PROJECT_SOURCE_DIR}/data/datasets/example-4/rig.yaml)
set(SD ${CLI_DATA}/stereo)
set(PAIR --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png)

roverkit_add_cli_test(s2r_help EXIT 0 STDOUT "usage: stereo2range.*--rectified.*Example:" COMMAND ${S2R} --help)
roverkit_add_cli_test(s2r_pair EXIT 0 PRESENT "@W@/map.pcd" "@W@/d.pfm" "@W@/map.pcd.config.yaml"
                      COMMAND ${S2R} -q --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --disparity @W@/d.pfm)
roverkit_add_cli_test(s2r_pair_generic EXIT 0 STDOUT "kind: range_map\npoints: [0-9][0-9][0-9][0-9][0-9]"
                      COMMAND sh -c "@BIN@/${S2R} -q --rig ${EXRIG} --left ${EXF}/000002_left.png --right ${EXF}/000002_right.png --rectification generic -o - | @BIN@/inspect-file -i - --kind pcd")
roverkit_add_cli_test(s2r_middlebury EXIT 0 PRESENT "@W@/cones.pcd"
                      COMMAND ${S2R} -q --rectified --focal 3740 --baseline 0.16 --num-disparities 64
                              --left ${SHARED}/middlebury/cones/im2.png --right ${SHARED}/middlebury/cones/im6.png
                              -o @W@/cones.pcd --max-range 1000)
# A dataset: every pair to maps/; a second run finds them up to date.
roverkit_add_cli_test(s2r_dataset EXIT 0 STDERR "0 maps written, 5 up to date, 0 empty"
                      PRESENT "@W@/ds/maps/000004.pcd" "@W@/ds/maps.config.yaml"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && @BIN@/${S2R} -q --dataset ds && @BIN@/${S2R} -v --dataset ds")

# The same maps, byte for byte, from one job as from every core; a garbled frame part-way
# through is exit 2 naming it (the maps before it stay written: each is complete on its own).
roverkit_add_cli_test(s2r_dataset_jobs EXIT 0 STDOUT "same maps"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 a && cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 b && @BIN@/${S2R} -q --dataset a --jobs 1 && @BIN@/${S2R} -q --dataset b --jobs 3 && diff -r a/maps b/maps && ls a/maps/000004.pcd && echo same maps")
roverkit_add_cli_test(s2r_dataset_bad_frame EXIT 2 STDERR "000002_left.png"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && echo garbage > ds/frames/000002_left.png && @BIN@/${S2R} -q --dataset ds --jobs 2")
roverkit_add_cli_test(s2r_bad_jobs EXIT 2 STDERR "--jobs must be in \\[0, 256\\]"
                      COMMAND ${S2R} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4 --jobs 300)

roverkit_add_cli_test(s2r_pair_refined EXIT 0 STDOUT "kind: range_map\npoints: [0-9][0-9][0-9][0-9][0-9]"
                      COMMAND sh -c "@BIN@/${S2R} -q --rig ${EXRIG} --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png --subpixel-refinement -o - | @BIN@/inspect-file -i - --kind pcd")
roverkit_add_cli_test(s2r_bad_refinement_window EXIT 2 STDERR "refinement window must be odd" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} --subpixel-refinement --refinement-window 8 -o @W@/map.pcd)
roverkit_add_cli_test(s2r_size_mismatch EXIT 2 STDERR "differ in size \\(640x480 and 450x375\\), in .*im6.png"
                      ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} --left ${EXF}/000000_left.png --right ${SHARED}/middlebury/cones/im6.png -o @W@/map.pcd)
roverkit_add_cli_test(s2r_rig_size EXIT 2 STDERR "image is 450x375 but the rig's cameras are 640x480, in .*im2.png"
                      ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} --left ${SHARED}/middlebury/cones/im2.png --right ${SHARED}/middlebury/cones/im6.png -o @W@/map.pcd)
roverkit_add_cli_test(s2r_unreadable EXIT 2 STDERR "garbage.png" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} --left ${SD}/garbage.png --right ${EXF}/000000_right.png -o @W@/map.pcd)
roverkit_add_cli_test(s2r_rig_missing_field EXIT 2 STDERR "K.*rig_missing_k.yaml:[0-9]+" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${SD}/rig_missing_k.yaml ${PAIR} -o @W@/map.pcd)
roverkit_add_cli_test(s2r_rig_swapped EXIT 2 STDERR "not along \\+x of the left camera.*rig_swapped.yaml" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${SD}/rig_swapped.yaml ${PAIR} -o @W@/map.pcd)
roverkit_add_cli_test(s2r_disparity_range EXIT 2 STDERR "disparit" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --num-disparities 640)
roverkit_add_cli_test(s2r_disparity_multiple EXIT 2 STDERR "num_disparities" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --num-disparities 50)
roverkit_add_cli_test(s2r_nan_option EXIT 2 STDERR "max-range" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --max-range nan)
roverkit_add_cli_test(s2r_empty_result EXIT 1 STDERR "no valid points after matching and filtering" ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --max-range 0.01)
roverkit_add_cli_test(s2r_rectified_needs_focal EXIT 2 STDERR "--focal must be > 0"
                      COMMAND ${S2R} --rectified --baseline 0.1 --left ${SHARED}/middlebury/cones/im2.png --right ${SHARED}/middlebury/cones/im6.png -o @W@/m.pcd)
roverkit_add_cli_test(s2r_no_rig EXIT 2 STDERR "give --rig"
                      COMMAND ${S2R} ${PAIR} -o @W@/m.pcd)
# The example settings file works as --config.
roverkit_add_cli_test(s2r_config EXIT 0 PRESENT "@W@/map.pcd"
                      COMMAND ${S2R} -q --config ${PROJECT_SOURCE_DIR}/data/configs/stereo-hazcam.yaml
                              --rig ${EXRIG} ${PAIR} -o @W@/map.pcd)

# Outputs checked before the matching: the map's and the disparity's directories.
roverkit_add_cli_test(s2r_output_dir_missing EXIT 2 STDERR "output directory does not exist, in .*nodir/map.pcd"
                      ABSENT "@W@/nodir" "@W@/d.pfm"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o @W@/nodir/map.pcd --disparity @W@/d.pfm)
roverkit_add_cli_test(s2r_disparity_dir_missing EXIT 2 STDERR "output directory does not exist, in .*nodir/d.pfm"
                      ABSENT "@W@/map.pcd*" "@W@/nodir"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --disparity @W@/nodir/d.pfm)

# Audit fixes (one test per defect).
set(S2RD ${CLI_DATA}/stereo2range)
set(EX4 ${PROJECT_SOURCE_DIR}/data/datasets/example-4)
# 1. The images' size is compared with the rig's before any map of the rig's size (a plausible
#    20000x20000 rig took 12 GB before; run under a 2 GB address-space limit, not under ASan).
set(S2R_MEMCAP "ldd @BIN@/${S2R} | grep -q libasan || ulimit -v 2000000")  # then && ...
roverkit_add_cli_test(s2r_rig_size_before_maps EXIT 2
                      STDERR "image is 640x480 but the rig's cameras are 20000x20000, in .*000000_left.png"
                      ABSENT "@W@/map.pcd*"
                      COMMAND sh -c "${S2R_MEMCAP} && @BIN@/${S2R} -q --rig ${S2RD}/rig_20k.yaml --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png -o @W@/map.pcd")
roverkit_add_cli_test(s2r_dataset_rig_size_before_maps EXIT 2
                      STDERR "image is 640x480 but the rig's cameras are 20000x20000, in ds/frames/000000_left.png"
                      ABSENT "@W@/ds/maps/*.pcd"
                      COMMAND sh -c "cp -r ${EX4} ds && ${S2R_MEMCAP} && @BIN@/${S2R} -q --dataset ds --rig ${S2RD}/rig_20k.yaml")
# 2. A nonsense calibration is bad input naming the rig file and line, not "no valid points".
roverkit_add_cli_test(s2r_rig_implausible EXIT 2
                      STDERR "'left.K': cx = 99999 px is not near a 640x480 image.*, in .*rig_cx_out.yaml:7"
                      ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} --rig ${S2RD}/rig_cx_out.yaml ${PAIR} -o @W@/map.pcd)
# 3. A voxel too small for the map's extent (voxel indices overflow) is bad input, not a map
#    that silently lost 90 % of its points.
roverkit_add_cli_test(s2r_voxel_too_small EXIT 2
                      STDERR "voxel size 1e-20 m is too small for the map's extent.*, in .*scene1.row3.col3.ppm"
                      ABSENT "@W@/v.pcd*"
                      COMMAND ${S2R} --rectified --left ${SHARED}/middlebury/tsukuba/scene1.row3.col3.ppm
                              --right ${SHARED}/middlebury/tsukuba/scene1.row3.col4.ppm --focal 615 --baseline 0.1
                              --num-disparities 16 --voxel 1e-20 -o @W@/v.pcd)
# 4. --disparity - writes the PFM to standard output (no file named '-'); both on standard
#    output is a usage error.
roverkit_add_cli_test(s2r_disparity_stdout EXIT 0 STDOUT "kind: pfm\nwidth: 640\nheight: 480"
                      ABSENT "@W@/-" "@W@/.-*" PRESENT "@W@/map.pcd"
                      COMMAND sh -c "@BIN@/${S2R} -q --rig ${EXRIG} --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png -o @W@/map.pcd --disparity - | @BIN@/inspect-file -i - --kind pfm")
roverkit_add_cli_test(s2r_both_stdout EXIT 2 STDERR "-o - and --disparity - would both go to standard output"
                      ABSENT "@W@/-" "@W@/.-*"
                      COMMAND ${S2R} --rig ${EXRIG} ${PAIR} -o - --disparity -)
# 5. A run that fails late (the map cannot be written: /dev/full) leaves no disparity either.
roverkit_add_cli_test(s2r_late_failure_no_outputs EXIT 1 STDERR "writing the output failed, in /dev/full"
                      ABSENT "@W@/d.pfm" "@W@/.d.pfm*"
                      COMMAND ${S2R} -q --rig ${EXRIG} ${PAIR} -o /dev/full --disparity @W@/d.pfm)
# 6. Every odometry step needs both frames; stray frames are a warning.
roverkit_add_cli_test(s2r_dataset_missing_frame EXIT 2
                      STDERR "missing frame: odometry.csv has step 2.*, in ds/frames/000002_right.png"
                      ABSENT "@W@/ds/maps/*.pcd"
                      COMMAND sh -c "cp -r ${EX4} ds && rm ds/frames/000002_right.png && @BIN@/${S2R} -q --dataset ds")
roverkit_add_cli_test(s2r_dataset_stray_frame EXIT 0
                      STDERR "warning: ds/frames: 2 files are no odometry step's frame \\(ignored\\): 000005_left.png, foo_left.png"
                      PRESENT "@W@/ds/maps/000004.pcd" ABSENT "@W@/ds/maps/000005.pcd"
                      COMMAND sh -c "cp -r ${EX4} ds && cp ds/frames/000004_left.png ds/frames/000005_left.png && cp ds/frames/000004_left.png ds/frames/foo_left.png && @BIN@/${S2R} --dataset ds --jobs 2")
# 7. A pair failing part-way leaves the maps one job leaves: none here, where step 0 fails after
#    the workers for steps 1 and 2 have started (they wrote their maps before); no temporary file.
roverkit_add_cli_test(s2r_dataset_failure_as_one_job EXIT 2 STDERR "differ in size.*, in ds/frames/000000_right.png"
                      ABSENT "@W@/ds/maps/*.pcd" "@W@/ds/maps/.*"
                      COMMAND sh -c "cp -r ${EX4} ds && cp ${SHARED}/middlebury/cones/im6.png ds/frames/000000_right.png && @BIN@/${S2R} -q --dataset ds --jobs 3")
# 8. --help states disp12-max-diff's range as checked (it has no "off").
roverkit_add_cli_test(s2r_help_ranges EXIT 0
                      STDOUT "--disp12-max-diff INT +SGBM's left-right check \\[px\\], 1\\.\\.4096.*--pre-filter-cap INT +prefilter clip, 15\\.\\.63"
                      COMMAND ${S2R} --help)
