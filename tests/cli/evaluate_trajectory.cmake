# evaluate-trajectory on good and bad input.
set(ET evaluate-trajectory)
set(GOOD ${CLI_DATA}/good.tum)

roverkit_add_cli_test(et_help EXIT 0 STDOUT "usage: evaluate-trajectory.*--align.*default: se3.*Example:"
                      COMMAND ${ET} --help)
roverkit_add_cli_test(et_version EXIT 0 STDOUT "evaluate-trajectory \\(roverkit\\) [0-9]+\\.[0-9]+"
                      COMMAND ${ET} --version)
roverkit_add_cli_test(et_self_is_zero EXIT 0 STDOUT "ate:\n  rmse: 0\n"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --align none)
roverkit_add_cli_test(et_writes_report_and_config EXIT 0
                      PRESENT @W@/report.yaml @W@/report.yaml.config.yaml @W@/plot.png
                      ABSENT "@W@/.*tmp*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} -o @W@/report.yaml
                              --plot @W@/plot.png)
roverkit_add_cli_test(et_stdin_pipe EXIT 0 STDOUT "matched: 10"
                      COMMAND sh -c "cat ${GOOD} | @BIN@/${ET} --estimate - --reference ${GOOD}")
roverkit_add_cli_test(et_config_and_override EXIT 0 STDOUT "mode: se3.*delta: 2\n"
                      COMMAND ${ET} --config ${CLI_DATA}/config_first.yaml --align se3
                              --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_config_applies EXIT 0 STDOUT "mode: first"
                      COMMAND ${ET} --config ${CLI_DATA}/config_first.yaml
                              --estimate ${GOOD} --reference ${GOOD})
# The resolved config replays the run: same report, byte for byte.
roverkit_add_cli_test(et_config_replay EXIT 0
                      COMMAND sh -c "@BIN@/${ET} --estimate ${GOOD} --reference ${GOOD} --align first --delta 2 --max-difference 0.5 -o @W@/a.yaml && @BIN@/${ET} --config @W@/a.yaml.config.yaml -o @W@/b.yaml && cmp @W@/a.yaml @W@/b.yaml")

# Bad input: exit 2, one line naming the file (and line), no output left behind.
roverkit_add_cli_test(et_missing_file EXIT 2
                      STDERR "^evaluate-trajectory: error: no such file, in .*nosuch\\.tum\n$"
                      ABSENT "@W@/report.yaml*"
                      COMMAND ${ET} --estimate @W@/nosuch.tum --reference ${GOOD} -o @W@/report.yaml)
roverkit_add_cli_test(et_bad_columns EXIT 2
                      STDERR "expected 8 numbers .*, got 7, in .*bad_columns\\.tum:5"
                      ABSENT "@W@/report.yaml*"
                      COMMAND ${ET} --estimate ${CLI_DATA}/bad_columns.tum --reference ${GOOD} -o @W@/report.yaml)
roverkit_add_cli_test(et_nan_value EXIT 2 STDERR "tx: 'nan' is not finite, in .*nan\\.tum:4"
                      ABSENT "@W@/report.yaml*"
                      COMMAND ${ET} --estimate ${CLI_DATA}/nan.tum --reference ${GOOD} -o @W@/report.yaml)
roverkit_add_cli_test(et_unsorted EXIT 2 STDERR "is not after the previous one.*unsorted\\.tum:5"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${CLI_DATA}/unsorted.tum)
roverkit_add_cli_test(et_kitti_as_tum EXIT 2 STDERR "got 12, in .*KITTI_00_gt\\.txt:1"
                      COMMAND ${ET} --estimate ${SHARED}/trajectories/KITTI_00_gt.txt --reference ${GOOD})
roverkit_add_cli_test(et_garbage_config EXIT 2 STDERR "invalid YAML .*, in .*garbage\\.yaml:[0-9]+"
                      ABSENT "@W@/report.yaml*"
                      COMMAND ${ET} --config ${CLI_DATA}/garbage.yaml --estimate ${GOOD} --reference ${GOOD} -o @W@/report.yaml)
roverkit_add_cli_test(et_unknown_config_key EXIT 2 STDERR "unknown key 'deltta', in .*unknown_key\\.yaml:3"
                      COMMAND ${ET} --config ${CLI_DATA}/unknown_key.yaml --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_nan_config_value EXIT 2 STDERR "'\\.nan' is not a number, in .*nan_value\\.yaml:1"
                      COMMAND ${ET} --config ${CLI_DATA}/nan_value.yaml --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_unknown_flag EXIT 2 STDERR "^evaluate-trajectory: error: unrecognised option '--bogus'"
                      COMMAND ${ET} --bogus --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_bad_choice EXIT 2 STDERR "option --align: 'affine' is not one of none, first, first-yaw, se3, sim3"
                      COMMAND ${ET} --align affine --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_nan_parameter EXIT 2 STDERR "option --delta: 'nan' is not finite"
                      COMMAND ${ET} --delta nan --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_negative_delta EXIT 2 STDERR "--delta must be > 0"
                      COMMAND ${ET} --delta=-1 --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_missing_required EXIT 2 STDERR "missing required option --reference"
                      COMMAND ${ET} --estimate ${GOOD})
roverkit_add_cli_test(et_both_stdin EXIT 2 STDERR "only one of --estimate and --reference"
                      COMMAND ${ET} --estimate - --reference -)
# An output into a missing directory is bad usage (exit 2), found before any work: nothing is
# written, not even the report when only the plot cannot be.
roverkit_add_cli_test(et_unwritable_output EXIT 2 STDERR "output directory does not exist, in .*nodir/report\\.yaml"
                      ABSENT "@W@/nodir*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} -o @W@/nodir/report.yaml)
roverkit_add_cli_test(et_unwritable_plot_writes_nothing EXIT 2 STDERR "output directory does not exist, in .*nodir/plot\\.png"
                      ABSENT "@W@/report.yaml*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} -o @W@/report.yaml
                              --plot @W@/nodir/plot.png)
# NEES from the estimate's covariance sidecar (shifted.tum: good.tum 10 cm along x; its
# shifted.cov.csv puts 0.01 m^2 there: NEES 1 at the 9 poses after the first).
roverkit_add_cli_test(et_nees_from_sidecar EXIT 0 STDOUT "consistency:\n  nees_count: 9\n  anees: 1(\\.0+[0-9]*)?\n"
                      COMMAND ${ET} --estimate ${CLI_DATA}/shifted.tum --reference ${GOOD} --align none)
roverkit_add_cli_test(et_nees_none EXIT 0 STDOUT "max_horizontal_error: [^\n]*\n$"
                      COMMAND ${ET} --estimate ${CLI_DATA}/shifted.tum --reference ${GOOD} --align none --covariance none)
roverkit_add_cli_test(et_nees_wrong_rows EXIT 2 STDERR "2 covariance rows for 10 estimated poses, in .*short.cov.csv"
                      ABSENT "@W@/r.yaml*"
                      COMMAND ${ET} --estimate ${CLI_DATA}/shifted.tum --reference ${GOOD} --align none
                              --covariance ${CLI_DATA}/short.cov.csv -o @W@/r.yaml)

# A trailing comma in a list is an empty value, like "0.5,,1".
roverkit_add_cli_test(et_kitti_lengths_trailing_comma EXIT 2 STDERR "--kitti-lengths: empty value"
                      ABSENT "@W@/report.yaml*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --kitti --kitti-lengths 0.5,1, -o @W@/report.yaml)
# A replayed resolved config holds the default kitti_lengths: no warning about them (review:
# every replay warned); lengths set without --kitti still warn.
roverkit_add_cli_test(et_replay_no_lengths_warning EXIT 0 STDERR "^$"
                      SETUP "@BIN@/${ET} --estimate ${GOOD} --reference ${GOOD} -o r.yaml"
                      COMMAND ${ET} --config r.yaml.config.yaml -o r2.yaml)
roverkit_add_cli_test(et_lengths_without_kitti_warn EXIT 0 STDERR "warning: --kitti-lengths has no effect without --kitti"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --kitti-lengths 50 -o @W@/r.yaml)
# Two options that conflict are named where each came from: the flag (the message as it always
# was), or the --config key with file:line.
roverkit_add_cli_test(et_times_need_kitti EXIT 2
                      STDERR "^evaluate-trajectory: error: --estimate-times/--reference-times need --format kitti \\(see --help\\)\n$"
                      ABSENT "@W@/r.yaml*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --estimate-times t.txt -o @W@/r.yaml)
roverkit_add_cli_test(et_times_need_kitti_config EXIT 2
                      STDERR "^evaluate-trajectory: error: estimate_times/--reference-times need format kitti \\(format at line 1\\), in c.yaml:2\n$"
                      SETUP "printf 'format: tum\\nestimate_times: t.txt\\n' > c.yaml" ABSENT "@W@/r.yaml*"
                      COMMAND ${ET} --config c.yaml --estimate ${GOOD} --reference ${GOOD} -o @W@/r.yaml)
roverkit_add_cli_test(et_both_stdin_config EXIT 2
                      STDERR "^evaluate-trajectory: error: only one of estimate and --reference can be standard input, in c.yaml:1\n$"
                      SETUP "printf 'estimate: \"-\"\\n' > c.yaml"
                      COMMAND ${ET} --config c.yaml --reference -)

# An output that names an input, or -o and --plot naming one file, is refused before any work.
roverkit_add_cli_test(et_output_is_estimate EXIT 2 STDERR "the output is an input \\(--estimate\\): nothing was written, in e.tum"
                      SETUP "cp ${GOOD} e.tum"
                      COMMAND sh -c "@BIN@/${ET} --estimate e.tum --reference ${GOOD} -o e.tum; rc=$?; cmp -s e.tum ${GOOD} && exit $rc")
roverkit_add_cli_test(et_plot_is_output EXIT 2 STDERR "--plot names the same file as -o or its resolved config, in .*w.png"
                      ABSENT "@W@/w.png*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --plot @W@/w.png -o @W@/w.png)

# A UTF-8 byte-order mark before the first line (an editor's) is not part of the data.
roverkit_add_cli_test(et_bom_tum EXIT 0 STDOUT "matched: 10"
                      SETUP "printf '\\357\\273\\277' > bom.tum && cat ${GOOD} >> bom.tum"
                      COMMAND ${ET} --estimate bom.tum --reference ${GOOD})

# The plot's path is checked before any work (review: p.txt and - computed everything, then
# failed with exit 1 and OpenCV's message): a .png file in any case, never standard output.
roverkit_add_cli_test(et_plot_not_png EXIT 2
                      STDERR "^evaluate-trajectory: error: --plot must name a .png file, not '.*p.txt' \\(see --help\\)\n$"
                      ABSENT "@W@/r.yaml*" "@W@/p.txt*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} -o @W@/r.yaml --plot @W@/p.txt)
roverkit_add_cli_test(et_plot_stdout EXIT 2 STDOUT "^$"
                      STDERR "^evaluate-trajectory: error: --plot: a PNG on standard output is not supported \\(give a .png file\\) \\(see --help\\)\n$"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --plot -)
roverkit_add_cli_test(et_plot_config_not_png EXIT 2
                      STDERR "^evaluate-trajectory: error: plot must name a .png file, not 'p.jpg', in c.yaml:2\n$"
                      SETUP "printf 'align: first\\nplot: p.jpg\\n' > c.yaml" ABSENT "@W@/r.yaml*" "@W@/p.jpg*"
                      COMMAND ${ET} --config c.yaml --estimate ${GOOD} --reference ${GOOD} -o r.yaml)
roverkit_add_cli_test(et_plot_upper_case_png EXIT 0 PRESENT "@W@/P.PNG" "@W@/r.yaml" ABSENT "@W@/.P*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} -o @W@/r.yaml --plot @W@/P.PNG)

# An empty -o names no file: bad usage, as for register and stereo2range (review: exit 1).
roverkit_add_cli_test(et_empty_output EXIT 2 STDOUT "^$"
                      STDERR "^evaluate-trajectory: error: -o is empty: give a file, or - for standard output \\(see --help\\)\n$"
                      COMMAND sh -c "@BIN@/${ET} --estimate ${GOOD} --reference ${GOOD} -o ''")
roverkit_add_cli_test(et_empty_output_config EXIT 2 STDOUT "^$"
                      STDERR "^evaluate-trajectory: error: output is empty: give a file, or - for standard output, in c.yaml:1\n$"
                      SETUP "printf 'output: \\047\\047\\n' > c.yaml"
                      COMMAND ${ET} --config c.yaml --estimate ${GOOD} --reference ${GOOD})

# RPE with no pair (review: exit 0, all .nan, no word): a warning, as for the KITTI metric; the
# report keeps its fields with pair_count 0. A delta in frames that can pair nothing on any
# trajectory (<= 0.5 with all pairs: the nearest pose is the pose itself; not a whole number with
# consecutive pairs) is refused before any work.
roverkit_add_cli_test(et_rpe_no_pairs_warns EXIT 0 STDOUT "  pair_count: 0\n  trans_rmse: .nan\n"
                      STDERR "^evaluate-trajectory: warning: --delta 9 frames \\(--rpe-pairs all\\) forms no RPE pair among the 10 matched poses: its figures are .nan in the report \\(pair_count: 0\\)\n$"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --delta 9)
roverkit_add_cli_test(et_rpe_no_pairs_metres_warns EXIT 0 STDOUT "  pair_count: 0\n"
                      STDERR "warning: --delta 1e-300 m \\(--rpe-pairs all\\) forms no RPE pair"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --delta 1e-300 --delta-unit m)
roverkit_add_cli_test(et_rpe_pairs_no_warning EXIT 0 STDERR "^$" STDOUT "  pair_count: 8\n"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --delta 1)
roverkit_add_cli_test(et_delta_frames_too_small EXIT 2
                      STDERR "^evaluate-trajectory: error: --delta must be > 0.5 in frames \\(the pose nearest to i \\+ delta is then i itself: no pair\\) \\(see --help\\)\n$"
                      ABSENT "@W@/r.yaml*"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --delta 1e-320 -o @W@/r.yaml)
roverkit_add_cli_test(et_delta_frames_too_small_config EXIT 2
                      STDERR "^evaluate-trajectory: error: delta must be > 0.5 in frames .*, in c.yaml:1\n$"
                      SETUP "printf 'delta: 0.5\\n' > c.yaml"
                      COMMAND ${ET} --config c.yaml --estimate ${GOOD} --reference ${GOOD})
roverkit_add_cli_test(et_delta_consecutive_not_whole EXIT 2
                      STDERR "^evaluate-trajectory: error: --delta must be a whole number >= 1 in frames for consecutive pairs \\(see --help\\)\n$"
                      COMMAND ${ET} --estimate ${GOOD} --reference ${GOOD} --delta 1.5 --rpe-pairs consecutive)
