# No estimated stamp lies within 0.02 s of a reference stamp: the evaluation fails (exit 1),
# says why in one line, and writes no report.
tool: evaluate-trajectory
args: [--estimate, "${CASE}/estimate.tum", --reference, "${CASE}/reference.tum",
       -o, "${OUT}/report.yaml"]
exit_code: 1
stderr_regex: "^evaluate-trajectory: error: only 0 poses match by timestamp"
absent: [report.yaml, report.yaml.config.yaml]
