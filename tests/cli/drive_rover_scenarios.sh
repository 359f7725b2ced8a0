#!/bin/sh
# Multi-step drive-rover scenarios for tests/cli/drive_rover.cmake (CMake lists cannot carry ';').
#   drive_rover_scenarios.sh SCENARIO BIN ROVER PLAN
set -u
scenario=$1 bin=$2 rover=$3 plan=$4
run() { "$bin/drive-rover" -q --rover "$rover" --plan "$plan" "$@"; }
case $scenario in
resume)
  # Interrupted after 2 steps (--max-steps), then a crash mid-step 3: a torn journal line, a
  # temporary image and an uncommitted image. --resume cleans up and finishes with exactly the
  # dataset of an uninterrupted run (the journal aside, which records the resume).
  run --out full || exit 11
  run --out part --max-steps 2 || exit 12
  printf '99 1 x 3 step_start kind=drive' >> part/events.log
  echo x > part/frames/000003_left.png.tmp
  cp part/frames/000002_left.png part/frames/000003_left.png
  run --out part --resume || exit 13
  "$bin/drive-rover" --check part || exit 14
  for f in odometry.csv groundtruth.tum rig.yaml dataset.yaml frames; do
    diff -r "full/$f" "part/$f" || exit 15
  done
  grep -q ' resume from_step=3 removed_files=2 torn_record=line' part/events.log || exit 16
  ;;
sigint)
  # SIGINT mid-run: the motors stop, a fault is journalled, exit 1; --resume completes the plan.
  # The binary itself in the background (a shell function would put a subshell in between,
  # which ignores SIGINT).
  # A background job of a non-interactive shell starts with SIGINT ignored until drive-rover
  # installs its handler, so the signal goes only once the run has journalled its first step
  # (a fixed sleep lost the race on a loaded machine: the run then completed, exit 0).
  "$bin/drive-rover" -q --rover "$rover" --plan "$plan" --out ds &
  pid=$!
  waited=0
  until grep -q ' step_start ' ds/events.log 2>/dev/null; do
    [ "$waited" -lt 600 ] || { kill -KILL "$pid"; echo "no step_start in 120 s"; exit 20; }
    sleep 0.2
    waited=$((waited + 1))
  done
  kill -INT "$pid"
  wait "$pid"
  rc=$?
  [ "$rc" -eq 1 ] || { echo "exit $rc after SIGINT, expected 1"; exit 21; }
  grep -q ' fault reason=interrupted_by_SIGINT' ds/events.log || exit 22
  run --out ds --resume || exit 23
  "$bin/drive-rover" --check ds
  ;;
swap_steps)
  # Rows 2 and 3 of odometry.csv (steps 1 and 2) swapped: non-monotonic steps.
  run --out ds || exit 31
  { head -n 2 ds/odometry.csv; sed -n 4p ds/odometry.csv; sed -n 3p ds/odometry.csv; tail -n +5 ds/odometry.csv; } > o
  mv o ds/odometry.csv
  ;;
*) echo "unknown scenario $scenario"; exit 2 ;;
esac
