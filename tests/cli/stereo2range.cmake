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
roverkit_add_cli_test(s2r_pair_generic EXIT 0 STDOUT "kind: range_map\npoints: [0-9][0-9][0-9][0-9][0-9].*\nsensor_origin: \\[0.22, 0.05, 0.2\\]\nsensor_orientation_wxyz: \\[-?0.[0-9]*, -?0.[0-9]*, -?0.[0-9]*, -?0.[0-9]*\\]\n$"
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
# maps.config.yaml replays the run: it records the disparity count worked out from the rig
# (176 for example-4, not the option's default), so the replayed maps are the same bytes.
roverkit_add_cli_test(s2r_dataset_config_replays EXIT 0 STDOUT "num_disparities: 176\nsame maps"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 a && cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 b && @BIN@/${S2R} -q --dataset a && grep num_disparities a/maps.config.yaml && @BIN@/${S2R} -q --config a/maps.config.yaml --dataset b && diff -r a/maps b/maps && echo same maps")
roverkit_add_cli_test(s2r_dataset_bad_frame EXIT 2 STDERR "000002_left.png"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && echo garbage > ds/frames/000002_left.png && @BIN@/${S2R} -q --dataset ds --jobs 2")
# A run that fails at its first pair leaves no empty maps/ behind.
roverkit_add_cli_test(s2r_dataset_first_pair_fails EXIT 2 STDERR "000000_right.png" ABSENT "@W@/ds/maps"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && echo garbage > ds/frames/000000_right.png && @BIN@/${S2R} -q --dataset ds --jobs 1")
roverkit_add_cli_test(s2r_bad_jobs EXIT 2 STDERR "--jobs must be in \\[0, 256\\]"
                      COMMAND ${S2R} --dataset ${PROJECT_SOURCE_DIR}/data/datasets/example-4 --jobs 300)

roverkit_add_cli_test(s2r_pair_refined EXIT 0 STDOUT "kind: range_map\npoints: [0-9][0-9][0-9][0-9][0-9]"
                      COMMAND sh -c "@BIN@/${S2R} -q --rig ${EXRIG} --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png --subpixel-refinement -o - | @BIN@/inspect-file -i - --kind pcd")
roverkit_add_cli_test(s2r_bad_refinement_window EXIT 2 STDERR "--refinement-window must be odd" ABSENT "@W@/map.pcd*"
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
roverkit_add_cli_test(s2r_disparity_multiple EXIT 2 STDERR "--num-disparities must be a positive multiple of 16" ABSENT "@W@/map.pcd*"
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
#    that silently lost 90 % of its points; named as the user gave it (the flag, or the config
#    key with file:line), with the image whose map it is.
set(S2R_TSUKUBA --left ${SHARED}/middlebury/tsukuba/scene1.row3.col3.ppm
                --right ${SHARED}/middlebury/tsukuba/scene1.row3.col4.ppm --focal 615 --baseline 0.1
                --num-disparities 16)
set(S2R_VOXEL "1e-20 m is too small for the map of .*scene1.row3.col3.ppm \\(a coordinate reaches [0-9.]+ m: voxel indices would pass 2\\^62\\)")
roverkit_add_cli_test(s2r_voxel_too_small EXIT 2
                      STDERR "^stereo2range: error: --voxel ${S2R_VOXEL} \\(see --help\\)\n$"
                      ABSENT "@W@/v.pcd*"
                      COMMAND ${S2R} --rectified ${S2R_TSUKUBA} --voxel 1e-20 -o @W@/v.pcd)
roverkit_add_cli_test(s2r_voxel_too_small_key EXIT 2
                      STDERR "^stereo2range: error: voxel ${S2R_VOXEL}, in c.yaml:2\n$"
                      ABSENT "@W@/v.pcd*"
                      SETUP "printf '# too small\\nvoxel: 1e-20\\n' > c.yaml"
                      COMMAND ${S2R} --rectified --config c.yaml ${S2R_TSUKUBA} -o @W@/v.pcd)
roverkit_add_cli_test(s2r_dataset_voxel_too_small EXIT 2
                      STDERR "^stereo2range: error: --voxel 1e-20 m is too small for the map of ds/frames/000000_left.png .* \\(see --help\\)\n$"
                      ABSENT "@W@/ds/maps/*.pcd"
                      COMMAND sh -c "cp -r ${PROJECT_SOURCE_DIR}/data/datasets/example-4 ds && @BIN@/${S2R} -q --dataset ds --voxel 1e-20 --jobs 2")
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
# 9. A bad option value is named as the user gave it, never as the options struct's field
#    (voxel_size_m, min_disparity_px): the flag, or the config key with file:line. Each value
#    twice, as a flag and from a --config file; the whole error line is matched (an unmatched
#    bracket is '.': CMake's lists do not split inside brackets).
function(s2r_bad_option name flag value expect)
  string(REPLACE "-" "_" key "${flag}")
  roverkit_add_cli_test(s2r_flag_${name} EXIT 2
                        STDERR "^stereo2range: error: --${flag}${expect} \\(see --help\\)\n"
                        ABSENT "@W@/map.pcd*"
                        COMMAND ${S2R} -q --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --${flag} ${value})
  roverkit_add_cli_test(s2r_key_${name} EXIT 2
                        STDERR "^stereo2range: error: ${key}${expect}, in c.yaml:2\n"
                        ABSENT "@W@/map.pcd*"
                        SETUP "printf '# one bad value\\n${key}: ${value}\\n' > c.yaml"
                        COMMAND ${S2R} -q --config c.yaml --rig ${EXRIG} ${PAIR} -o @W@/map.pcd)
endfunction()
set(S2R_ROW "leaves 0 of 640 columns to match, needs more than half the block size, 2 \\(search fewer disparities\\)")
s2r_bad_option(block_size block-size 4 " must be odd, in 1\\.\\.31 px")
s2r_bad_option(p1 p1 -1 " must be >= 0 \\(0: 8.+channels.+block size.+\\)")
s2r_bad_option(p2 p2 -1 " must be >= 0 \\(0: 32.+channels.+block size.+\\)")
s2r_bad_option(p1_default_p2 p1 3000
               " must be less than the penalty for larger disparity changes, 800 \\(its default for these images, 32.+channels.+block size.+\\)")
s2r_bad_option(p2_default_p1 p2 100
               " must be greater than the penalty for \\+-1 px disparity changes, 200 \\(its default for these images, 8.+channels.+block size.+\\)")
s2r_bad_option(num_disparities num-disparities 50 " must be a positive multiple of 16 \\(at most 4096\\), not 50")
s2r_bad_option(num_disparities_wide num-disparities 640 ": the disparity range .0, 640\\) ${S2R_ROW}")
s2r_bad_option(min_disparity min-disparity 5000 " must be in \\[-4096, 4096\\] px")
s2r_bad_option(min_disparity_wide min-disparity 600 ": the disparity range .600, [0-9]+\\) ${S2R_ROW}")
s2r_bad_option(disp12_max_diff disp12-max-diff 0 " must be in 1\\.\\.4096 px \\(OpenCV's SGBM cannot turn its check off\\)")
s2r_bad_option(pre_filter_cap pre-filter-cap 10 " must be in 15\\.\\.63")
s2r_bad_option(uniqueness_ratio uniqueness-ratio 101 " must be in 0\\.\\.100 %")
s2r_bad_option(speckle_window speckle-window -1 " must be in \\[0, 1e6\\] px")
s2r_bad_option(speckle_range speckle-range 65 " must be in 0\\.\\.64 px")
s2r_bad_option(lr_max_diff lr-max-diff 0 " must be in \\(0, 4096. px")
s2r_bad_option(threads threads -1 " must be in 0\\.\\.1024 \\(0 = OpenCV's default\\)")
s2r_bad_option(refinement_window refinement-window 8 " must be odd and in \\[3, 31\\] px")
s2r_bad_option(refinement_iterations refinement-iterations 0 " must be in \\[1, 20\\]")
s2r_bad_option(alpha alpha 2 " must be in \\[-1, 1\\]")
s2r_bad_option(rectify_scale rectify-scale 0 " must be in \\(0, 2.")
s2r_bad_option(sigma_disparity sigma-disparity 0 " must be > 0")
s2r_bad_option(min_valid_disparity min-valid-disparity 0 " must be > 0")
s2r_bad_option(max_range max-range 0 " must be > 0")
s2r_bad_option(max_sigma max-sigma 0 " must be > 0")
s2r_bad_option(min_height min-height 2e9 " must be below the maximum height, 1e\\+09 m")
s2r_bad_option(max_height max-height -2e9 " must be above the minimum height, -1e\\+09 m")
s2r_bad_option(voxel voxel -1 " must be >= 0")
s2r_bad_option(jobs jobs 300 " must be in \\[0, 256\\]")
# Two options at odds: named after the first the user set; a config key and a flag mixed.
roverkit_add_cli_test(s2r_flag_p1_above_p2 EXIT 2
                      STDERR "^stereo2range: error: --p1 must be less than the penalty for larger disparity changes, 50 \\(see --help\\)\n"
                      ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} -q --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --p1 100 --p2 50)
roverkit_add_cli_test(s2r_key_heights_with_flag EXIT 2
                      STDERR "^stereo2range: error: min_height must be below the maximum height, 0 m, in c.yaml:2\n"
                      ABSENT "@W@/map.pcd*"
                      SETUP "printf '# the flag sets the other bound\\nmin_height: 1\\n' > c.yaml"
                      COMMAND ${S2R} -q --config c.yaml --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --max-height 0)
# --dataset and --rectified name them too.
roverkit_add_cli_test(s2r_dataset_flag_p1 EXIT 2
                      STDERR "^stereo2range: error: --p1 must be less than the penalty for larger disparity changes, 800 .* \\(see --help\\)\n"
                      ABSENT "@W@/ds/maps"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --p1 3000")
roverkit_add_cli_test(s2r_dataset_key_min_disparity EXIT 2
                      STDERR "^stereo2range: error: min_disparity: the disparity range .600, [0-9]+\\) ${S2R_ROW}, in c.yaml:2\n"
                      ABSENT "@W@/ds/maps"
                      SETUP "printf '# too many columns\\nmin_disparity: 600\\n' > c.yaml"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --config c.yaml")
roverkit_add_cli_test(s2r_rectified_key_baseline EXIT 2
                      STDERR "^stereo2range: error: baseline must be > 0 m, in c.yaml:2\n"
                      ABSENT "@W@/m.pcd*"
                      SETUP "printf '# negative\\nbaseline: -0.1\\n' > c.yaml"
                      COMMAND ${S2R} --rectified --config c.yaml --focal 3740 --left ${SHARED}/middlebury/cones/im2.png
                              --right ${SHARED}/middlebury/cones/im6.png -o @W@/m.pcd)

# 10. A binary PCD on standard output is exactly the header and the records (PCL's writer had
#     left ~4 kB of zeros after them): the bytes -o FILE writes, header + POINTS x 20 bytes
#     (x y z intensity sigma, float each).
set(S2R_PAIR_SH "--rig ${EXRIG} --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png")
roverkit_add_cli_test(s2r_stdout_pcd_exact_size EXIT 0 STDOUT "exact size, [0-9]+ points"
                      COMMAND sh -c "@BIN@/${S2R} -q ${S2R_PAIR_SH} -o - > s.pcd && @BIN@/${S2R} -q ${S2R_PAIR_SH} -o f.pcd && cmp s.pcd f.pcd && h=$(sed '/^DATA binary$/q' s.pcd | wc -c) && n=$(sed '/^DATA/q' s.pcd | sed -n 's/^POINTS //p') && test $(wc -c < s.pcd) -eq $((h + n * 20)) && echo exact size, $n points")
roverkit_add_cli_test(s2r_stdout_pcd_full EXIT 1 STDERR "writing to standard output failed"
                      COMMAND sh -c "@BIN@/${S2R} -q ${S2R_PAIR_SH} -o - > /dev/full")
# Two options that conflict are named where each came from: the flag (the message as it always
# was), or the --config key with file:line (-o's key is output).
roverkit_add_cli_test(s2r_rectified_rig_conflict EXIT 2
                      STDERR "^stereo2range: error: --rectified replaces --rig: give one of them \\(see --help\\)\n$"
                      ABSENT "@W@/m.pcd*"
                      COMMAND ${S2R} --rectified --rig ${EXRIG} ${PAIR} -o @W@/m.pcd)
roverkit_add_cli_test(s2r_rectified_rig_conflict_config EXIT 2
                      STDERR "^stereo2range: error: rectified replaces --rig: give one of them, in c.yaml:1\n$"
                      SETUP "printf 'rectified: true\\nfocal: 500\\n' > c.yaml" ABSENT "@W@/m.pcd*"
                      COMMAND ${S2R} --config c.yaml --rig ${EXRIG} ${PAIR} -o @W@/m.pcd)
roverkit_add_cli_test(s2r_dataset_conflict EXIT 2
                      STDERR "^stereo2range: error: --dataset writes maps/ itself: no --left, --right, -o, --disparity or --rectified \\(see --help\\)\n$"
                      COMMAND ${S2R} --dataset ds -o m.pcd)
roverkit_add_cli_test(s2r_dataset_conflict_config EXIT 2
                      STDERR "^stereo2range: error: --dataset writes maps/ itself: no --left, --right, output, --disparity or --rectified, in c.yaml:1\n$"
                      SETUP "printf 'output: m.pcd\\n' > c.yaml"
                      COMMAND ${S2R} --config c.yaml --dataset ds)

# An output that names an input is refused before any work; the input is left as it was.
roverkit_add_cli_test(s2r_output_is_left EXIT 2 STDERR "the output is an input \\(--left\\): nothing was written, in l.png"
                      SETUP "cp ${EXF}/000000_left.png l.png"
                      COMMAND sh -c "@BIN@/${S2R} --rig ${EXRIG} --left l.png --right ${EXF}/000000_right.png -o l.png; rc=$?; cmp -s l.png ${EXF}/000000_left.png && exit $rc")
roverkit_add_cli_test(s2r_disparity_is_rig EXIT 2 STDERR "the output is an input \\(--rig\\): nothing was written, in r.yaml"
                      SETUP "cp ${EXRIG} r.yaml"
                      COMMAND sh -c "@BIN@/${S2R} --rig r.yaml --left ${EXF}/000000_left.png --right ${EXF}/000000_right.png -o m.pcd --disparity r.yaml; rc=$?; cmp -s r.yaml ${EXRIG} && exit $rc")

# Audit fixes, second round.
# 11. A map is up to date only when it is a regular, non-empty file not older than its frames and
#     the rig, and maps.config.yaml records this run's options (all but dataset and force; jobs
#     where it can matter). Otherwise every map is remade, with an info line saying why; the
#     remade maps are those a fresh run makes, and the record then says what they were made with.
roverkit_add_cli_test(s2r_dataset_options_changed EXIT 0
                      STDERR "info: ds/maps.config.yaml records other options \\(voxel 0.05, not 0.1\\): every map is remade.*info: 5 maps written, 0 up to date, 0 empty"
                      STDOUT "voxel: 0.1\nsame maps"
                      COMMAND sh -c "cp -r ${EX4} ds && cp -r ${EX4} fresh && @BIN@/${S2R} -q --dataset ds --voxel 0.05 && @BIN@/${S2R} -v --dataset ds --voxel 0.1 && @BIN@/${S2R} -q --dataset fresh --voxel 0.1 && diff -r ds/maps fresh/maps && grep '^voxel' ds/maps.config.yaml && echo same maps")
# Options that change no map (the dataset's spelling, --jobs with one OpenCV thread a pair,
# --format pcd for the default) keep the maps up to date.
roverkit_add_cli_test(s2r_dataset_same_options_up_to_date EXIT 0 STDERR "info: 0 maps written, 5 up to date, 0 empty"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --jobs 1 && @BIN@/${S2R} -v --dataset ./ds --jobs 3 --format pcd")
# Ascii PCD maps keep their VIEWPOINT exactly too (PCL's ascii writer had kept 6 digits, and
# every map was remade on every run).
roverkit_add_cli_test(s2r_dataset_ascii_up_to_date EXIT 0 STDERR "info: 0 maps written, 5 up to date, 0 empty"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --format pcd-ascii && @BIN@/${S2R} -v --dataset ds --format pcd-ascii")
roverkit_add_cli_test(s2r_dataset_record_missing EXIT 0
                      STDERR "info: ds/maps.config.yaml is missing: every map is remade.*info: 5 maps written, 0 up to date, 0 empty"
                      PRESENT "@W@/ds/maps.config.yaml"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds && rm ds/maps.config.yaml && @BIN@/${S2R} -v --dataset ds")
roverkit_add_cli_test(s2r_dataset_empty_map_remade EXIT 0 STDERR "info: 1 maps written, 4 up to date, 0 empty"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds && : > ds/maps/000003.pcd && @BIN@/${S2R} -v --dataset ds && test -s ds/maps/000003.pcd")
# The maps carry the sensor pose (VIEWPOINT: the rectified left camera in the rover frame); a map
# without it (made before maps carried it) is remade, and gets it.
roverkit_add_cli_test(s2r_dataset_map_without_sensor_pose_remade EXIT 0
                      STDERR "info: 1 maps written, 4 up to date, 0 empty"
                      STDOUT "^VIEWPOINT 0.2[0-9]* 0.0[0-9]* 0.[0-9]* -?0.[0-9]* -?0.[0-9]* -?0.[0-9]* -?0.[0-9]*
VIEWPOINT 0.2"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds && grep -a -m 1 '^VIEWPOINT' ds/maps/000003.pcd && sed -i '0,/^VIEWPOINT/s/^VIEWPOINT.*/VIEWPOINT 0 0 0 1 0 0 0/' ds/maps/000003.pcd && @BIN@/${S2R} -v --dataset ds && grep -a -m 1 '^VIEWPOINT' ds/maps/000003.pcd")
# A directory (or a FIFO) where a map goes is bad input, refused before any map is written.
roverkit_add_cli_test(s2r_dataset_map_is_directory EXIT 2
                      STDERR "^stereo2range: error: where the map of step 2 goes is a directory, not a regular file \\(remove it\\), in ds/maps/000002.pcd\n$"
                      ABSENT "@W@/ds/maps/00000[0134].pcd" "@W@/ds/maps/.*" "@W@/ds/maps.config.yaml"
                      COMMAND sh -c "cp -r ${EX4} ds && mkdir -p ds/maps/000002.pcd && @BIN@/${S2R} -q --dataset ds")
roverkit_add_cli_test(s2r_dataset_map_is_fifo EXIT 2
                      STDERR "^stereo2range: error: where the map of step 0 goes is a FIFO, not a regular file \\(remove it\\), in ds/maps/000000.pcd\n$"
                      ABSENT "@W@/ds/maps/00000[1-4].pcd" "@W@/ds/maps.config.yaml"
                      COMMAND sh -c "cp -r ${EX4} ds && mkdir ds/maps && mkfifo ds/maps/000000.pcd && @BIN@/${S2R} -q --dataset ds --force")
# A run with other options that fails part-way removes the old record before its first map:
# no record claims maps that were made otherwise (the next run remakes them all).
roverkit_add_cli_test(s2r_dataset_stale_record_removed EXIT 2 STDERR "cannot decode image.*, in ds/frames/000002_left.png"
                      ABSENT "@W@/ds/maps.config.yaml" "@W@/ds/maps/.*" PRESENT "@W@/ds/maps/000001.pcd"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --voxel 0.05 && echo garbage > ds/frames/000002_left.png && @BIN@/${S2R} -q --dataset ds --voxel 0.1 --jobs 1")
# 12. With no --format, -o's extension chooses (.ply: PLY, anything else binary PCD); the resolved
#     config (format auto) replays the same bytes. A --format that contradicts the extension, or
#     PLY for --dataset's .pcd maps, is refused before any work.
roverkit_add_cli_test(s2r_ply_by_extension EXIT 0 STDOUT "^ply\nformat: \"auto\"\nsame bytes\n$"
                      COMMAND sh -c "@BIN@/${S2R} -q ${S2R_PAIR_SH} -o m.ply && cp m.ply first.ply && @BIN@/${S2R} -q --config m.ply.config.yaml && cmp m.ply first.ply && head -n 1 m.ply && grep '^format' m.ply.config.yaml && echo same bytes")
# PLY keeps the sensor pose in PCL's camera element (as PCD's VIEWPOINT): a rover-frame map
# written as PLY reads back with its camera's origin (single precision).
roverkit_add_cli_test(s2r_ply_keeps_sensor_pose EXIT 0 STDERR "^$"
                      STDOUT "\nsensor_origin: \\[0.22, 0.05, 0.2\\]\n"
                      COMMAND sh -c "@BIN@/${S2R} ${S2R_PAIR_SH} -o m.ply && @BIN@/inspect-file -i m.ply")
roverkit_add_cli_test(s2r_pcd_by_other_extension EXIT 0 STDOUT "^# .PCD v0.7"
                      COMMAND sh -c "@BIN@/${S2R} -q ${S2R_PAIR_SH} -o m.xyz && head -n 1 m.xyz")
roverkit_add_cli_test(s2r_format_contradicts_pcd EXIT 2
                      STDERR "^stereo2range: error: --format ply contradicts -o .*/map.pcd \\(a .pcd name\\): leave --format out, the extension chooses \\(see --help\\)\n$"
                      ABSENT "@W@/map.pcd*"
                      COMMAND ${S2R} -q --rig ${EXRIG} ${PAIR} -o @W@/map.pcd --format ply)
roverkit_add_cli_test(s2r_format_contradicts_ply EXIT 2
                      STDERR "^stereo2range: error: --format pcd-ascii contradicts -o .*/map.ply \\(a .ply name\\): leave --format out, the extension chooses \\(see --help\\)\n$"
                      ABSENT "@W@/map.ply*"
                      COMMAND ${S2R} -q --rig ${EXRIG} ${PAIR} -o @W@/map.ply --format pcd-ascii)
roverkit_add_cli_test(s2r_format_contradicts_key EXIT 2
                      STDERR "^stereo2range: error: format pcd contradicts -o .*/map.ply \\(a .ply name\\): leave format out, the extension chooses, in c.yaml:2\n$"
                      ABSENT "@W@/map.ply*"
                      SETUP "printf '# binary\\nformat: pcd\\n' > c.yaml"
                      COMMAND ${S2R} -q --config c.yaml --rig ${EXRIG} ${PAIR} -o @W@/map.ply)
roverkit_add_cli_test(s2r_dataset_format_ply EXIT 2
                      STDERR "^stereo2range: error: --format ply contradicts --dataset, whose maps are maps/NNNNNN.pcd: give pcd or pcd-ascii \\(see --help\\)\n$"
                      ABSENT "@W@/ds/maps"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --format ply")
roverkit_add_cli_test(s2r_help_format EXIT 0 STDOUT "--format TEXT +range map format \\(auto: by -o's extension, .ply PLY, else binary PCD.*\\(default: auto\\)"
                      COMMAND ${S2R} --help)
# 13. --doffs (the principal points' difference) must be less than the image width in magnitude
#     (1e308 put every point at the origin with sigma 0), named as the flag or the config key;
#     a depth no float holds is no point: a focal of 1e-300 px leaves none (exit 1, no map).
set(S2R_TEDDY --rectified --left ${SHARED}/middlebury/teddy/im2.ppm --right ${SHARED}/middlebury/teddy/im6.ppm)
roverkit_add_cli_test(s2r_doffs_range EXIT 2
                      STDERR "^stereo2range: error: --doffs must be finite and in \\(-450, 450\\) px \\(less than the image width\\) \\(see --help\\)\n$"
                      ABSENT "@W@/x.pcd*"
                      COMMAND ${S2R} ${S2R_TEDDY} --focal 500 --baseline 0.1 --doffs 1e308 -o @W@/x.pcd)
roverkit_add_cli_test(s2r_doffs_range_key EXIT 2
                      STDERR "^stereo2range: error: doffs must be finite and in \\(-450, 450\\) px \\(less than the image width\\), in c.yaml:2\n$"
                      ABSENT "@W@/x.pcd*"
                      SETUP "printf '# the width itself\\ndoffs: -450\\n' > c.yaml"
                      COMMAND ${S2R} ${S2R_TEDDY} --config c.yaml --focal 500 --baseline 0.1 -o @W@/x.pcd)
roverkit_add_cli_test(s2r_focal_underflow_no_points EXIT 1
                      STDERR "^stereo2range: error: no valid points after matching and filtering, in .*teddy/im2.ppm\n$"
                      ABSENT "@W@/x.pcd*"
                      COMMAND ${S2R} ${S2R_TEDDY} --focal 1e-300 --baseline 0.1 -o @W@/x.pcd)
# 14. The pair must be of one bit depth (a 16-bit left was scaled to 8 bits, an 8-bit right not),
#     and of a depth and channel count the matcher takes: exit 2 naming the image, no map.
set(S2R_SMALL --rectified --focal 500 --baseline 0.1 --num-disparities 16)
set(S2R_PGMS "(printf 'P5\\n64 32\\n65535\\n' && head -c 4096 /dev/zero) > l16.pgm && (printf 'P5\\n64 32\\n255\\n' && head -c 2048 /dev/zero) > r8.pgm")
roverkit_add_cli_test(s2r_depth_mismatch EXIT 2
                      STDERR "^stereo2range: error: left and right images differ in bit depth \\(16-bit and 8-bit\\), in r8.pgm\n$"
                      ABSENT "@W@/m.pcd*" SETUP "${S2R_PGMS}"
                      COMMAND ${S2R} ${S2R_SMALL} --left l16.pgm --right r8.pgm -o @W@/m.pcd)
roverkit_add_cli_test(s2r_depth_float EXIT 2
                      STDERR "^stereo2range: error: stereo images must be 8- or 16-bit, not 32-bit float, in l.pfm\n$"
                      ABSENT "@W@/m.pcd*"
                      SETUP "(printf 'Pf\\n64 32\\n-1\\n' && head -c 8192 /dev/zero) > l.pfm"
                      COMMAND ${S2R} ${S2R_SMALL} --left l.pfm --right l.pfm -o @W@/m.pcd)
roverkit_add_cli_test(s2r_four_channels EXIT 2
                      STDERR "^stereo2range: error: stereo images must be grey or colour \\(1 or 3 channels\\), not 4 channels, in a.pam\n$"
                      ABSENT "@W@/m.pcd*"
                      SETUP "(printf 'P7\\nWIDTH 64\\nHEIGHT 32\\nDEPTH 4\\nMAXVAL 255\\nTUPLTYPE RGB_ALPHA\\nENDHDR\\n' && head -c 8192 /dev/zero) > a.pam"
                      COMMAND ${S2R} ${S2R_SMALL} --left a.pam --right a.pam -o @W@/m.pcd)
roverkit_add_cli_test(s2r_dataset_force_stale_record_removed EXIT 2 STDERR "cannot decode image.*, in ds/frames/000002_left.png"
                      ABSENT "@W@/ds/maps.config.yaml" PRESENT "@W@/ds/maps/000001.pcd"
                      COMMAND sh -c "cp -r ${EX4} ds && @BIN@/${S2R} -q --dataset ds --voxel 0.05 && echo garbage > ds/frames/000002_left.png && @BIN@/${S2R} -q --dataset ds --voxel 0.1 --jobs 1 --force")
# --match-left-band: the band left of num_disparities (176 of 640 columns) matched on padded
# images gives the example pair more valid disparities (about 19 % more, the far ground seen by
# both cameras).
roverkit_add_cli_test(s2r_match_left_band EXIT 0 STDOUT "the band adds [0-9]+ disparities"
                      COMMAND sh -c "@BIN@/${S2R} -q ${S2R_PAIR_SH} -o a.pcd --disparity a.pfm && @BIN@/${S2R} -q ${S2R_PAIR_SH} -o b.pcd --disparity b.pfm --match-left-band && a=$(@BIN@/inspect-file -i a.pfm | sed -n 's/^finite_values: //p') && b=$(@BIN@/inspect-file -i b.pfm | sed -n 's/^finite_values: //p') && test $b -gt $((a + a / 10)) && echo the band adds $((b - a)) disparities")
