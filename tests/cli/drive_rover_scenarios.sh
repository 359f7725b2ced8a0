#!/bin/sh
# Multi-step drive-rover scenarios for tests/cli/drive_rover.cmake (CMake lists cannot carry ';').
#   drive_rover_scenarios.sh SCENARIO BIN ROVER PLAN
set -u
scenario=$1 bin=$2 rover=$3 plan=$4
run() { "$bin/drive-rover" -q --rover "$rover" --plan "$plan" "$@"; }
# unchanged DIR CMD...: runs CMD and exits with its code, or with 40 when DIR changed (a file
# written, deleted or altered, or a record journalled: nothing may move or be written). The
# differences go to stdout: an error's stderr stays one line.
unchanged() {
  dir=$1
  shift
  rm -rf "$dir.before"
  cp -a "$dir" "$dir.before" || exit 39
  "$@"
  rc=$?
  diff -r "$dir.before" "$dir" || { echo "$dir changed"; exit 40; }
  exit "$rc"
}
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
resume_missing_frame | resume_torn_frame | resume_missing_rig)
  # A committed step's file missing or damaged (audit defect: --resume went on, and --check failed
  # afterwards): exit 2 naming it, before anything moves or is written. The torn journal line and
  # the uncommitted image, which a resume would repair and delete, are left as they are.
  run --out ds --max-steps 2 || exit 41
  printf '99 1 x 3 step_start kind=drive' >> ds/events.log
  cp ds/frames/000002_left.png ds/frames/000003_left.png
  case $scenario in
  resume_missing_frame) rm ds/frames/000002_right.png ;;
  resume_torn_frame) head -c 3000 ds/frames/000001_left.png > t && mv t ds/frames/000001_left.png ;;
  resume_missing_rig) rm ds/rig.yaml ;;
  esac
  unchanged ds run --out ds --resume
  ;;
force_user_files)
  # --force replaces a previous dataset only: a user's file or directory in it is refused, and
  # nothing is deleted (audit defect: notes.txt and analysis/ were removed).
  run --out ds || exit 51
  echo keep > ds/notes.txt
  mkdir ds/analysis
  echo keep > ds/analysis/fit.txt
  unchanged ds run --out ds --force --seed 3
  ;;
edge_fault)
  # ROVER's true wheels are larger than its nominal ones, so it goes much farther than the plan
  # says: the plan passes the dead-reckoned pre-flight check, and the simulated rover reaches the
  # map's edge in step 3. The drive stops there: a fault (exit 1), journalled; the committed
  # steps pass --check, and the message says to shorten the plan; --resume redoes step 3 and
  # faults the same way.
  run --out ds --start 4,0,0 2> err
  rc=$?
  cat err
  [ "$rc" -eq 1 ] || { echo "exit $rc at the edge, expected 1"; exit 61; }
  grep -q '^drive-rover: error: fault at step 3: sim drive: the rover reached the edge of the world at (5.72, 0.00) m.*(the motors are stopped; the plan leaves the world from here: shorten it before --resume)' err || exit 62
  grep -q ' 3 fault reason=drive_fault detail=sim_drive:_the_rover_reached_the_edge' ds/events.log || exit 63
  grep -q ' step_done ' ds/events.log || exit 64
  ! grep -q ' 3 step_done ' ds/events.log || exit 65
  "$bin/drive-rover" --check ds || exit 66
  run --out ds --start 4,0,0 --resume 2> err
  rc=$?
  [ "$rc" -eq 1 ] || { cat err; echo "exit $rc on resume at the edge, expected 1"; exit 67; }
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
